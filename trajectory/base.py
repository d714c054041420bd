"""The timed-trajectory interface shared by every trajectory type."""

from __future__ import annotations

import abc
import math
from typing import TYPE_CHECKING, NamedTuple, TypeVar

import numpy as np

from trajectory.errors import TrajectoryError

if TYPE_CHECKING:
    from trajectory.path import BlendedPath

T = TypeVar("T", bound="Trajectory")
_PROVENANCE = ("waypoints", "path", "path_tolerance", "topp_duration")  # kept by time_scaled


def _clamp_index(i: np.ndarray, n: int) -> np.ndarray:
    """Indices clamped to 0..n-1 (np.clip is slow on small arrays)."""
    return np.minimum(np.maximum(i, 0), n - 1)


class TrajectorySample(NamedTuple):
    """States at sample times t (...,): each field (..., dof).

    positions [rad|m], velocities [/s], accelerations [/s^2], jerks [/s^3].
    """

    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    jerks: np.ndarray


class Trajectory(abc.ABC):
    """A timed joint trajectory on [0, duration], at rest at both ends.

    ``sample`` clamps t to [0, duration]: before the start and after the end the arm rests at the
    first / last waypoint (zero velocity, acceleration and jerk).

    What :func:`~trajectory.time_parameterize` made it from (``None`` on a trajectory built
    otherwise; :meth:`time_scaled` keeps them): ``waypoints`` (M, dof) the merged waypoints,
    ``path`` the blended path, ``path_tolerance`` its tolerance, ``topp_duration`` [s] the raw
    TOPP-RA duration before any slowdown (the time-optimal reference).
    """

    waypoints: np.ndarray | None = None
    path: BlendedPath | None = None
    path_tolerance: float | None = None
    topp_duration: float | None = None

    @property
    @abc.abstractmethod
    def duration(self) -> float:
        """Total time [s]."""

    @property
    @abc.abstractmethod
    def dof(self) -> int:
        """Number of joints."""

    @abc.abstractmethod
    def _sample(self, t: np.ndarray) -> TrajectorySample:
        """States at flat times t (N,) inside [0, duration]."""

    @abc.abstractmethod
    def _time_scaled(self: T, factor: float) -> T:
        """The same motion slowed down by ``factor`` (checked: finite, >= 1)."""

    def time_scaled(self: T, factor: float) -> T:
        """The same motion slowed down by ``factor`` >= 1 (duration * factor): velocities / k,
        accelerations / k^2, jerks / k^3; ``waypoints``, ``path``, ``path_tolerance`` and
        ``topp_duration`` are kept. Raises :class:`TrajectoryError` for any other factor
        (NaN, inf, < 1: speeding up would leave the limits the motion was timed for)."""
        try:
            k = float(factor)
        except (TypeError, ValueError):
            k = math.nan
        if not (math.isfinite(k) and k >= 1.0):
            raise TrajectoryError(f"time_scaled factor must be finite and >= 1, got {factor!r}")
        out = self._time_scaled(k)
        for name in _PROVENANCE:
            setattr(out, name, getattr(self, name))
        return out

    _start: np.ndarray  # set by subclasses: the exact end points
    _end: np.ndarray

    @property
    def start(self) -> np.ndarray:
        """First waypoint (dof,), exactly: ``sample(0).positions``."""
        return self._start.copy()

    @property
    def end(self) -> np.ndarray:
        """Last waypoint (dof,), exactly: ``sample(duration).positions``."""
        return self._end.copy()

    def sample(self, t: object) -> TrajectorySample:
        """Positions, velocities, accelerations, jerks at times t [s] (...,) -> (..., dof)."""
        arr = np.asarray(t, dtype=float)
        if not np.all(np.isfinite(arr)):
            raise TrajectoryError(
                f"sample times must be finite, got {int(np.sum(~np.isfinite(arr)))} NaN/inf")
        flat = arr.reshape(-1)
        clamped = np.minimum(np.maximum(flat, 0.0), self.duration)
        out = self._sample(clamped)
        before, after = flat <= 0.0, flat >= self.duration
        fields = []
        for k, field in enumerate(out):
            f = np.array(field, dtype=float)
            if k == 0:
                f[before] = self.start
                f[after] = self.end
            else:
                f[before | after] = 0.0
            fields.append(f.reshape((*arr.shape, self.dof)))
        return TrajectorySample(*fields)

    def sample_uniform(self, rate: float = 1000.0,
                       min_samples: int = 2) -> tuple[np.ndarray, TrajectorySample]:
        """Times at ``rate`` [Hz] (or ``min_samples`` if more) from 0 to duration (both
        included) and the states there."""
        n = max(min_samples, int(np.ceil(self.duration * rate)) + 1)
        t = np.linspace(0.0, self.duration, n)
        return t, self.sample(t)
