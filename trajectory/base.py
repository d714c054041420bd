"""The timed-trajectory interface shared by every trajectory type."""

from __future__ import annotations

import abc
from typing import NamedTuple

import numpy as np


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
    """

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
    def time_scaled(self, factor: float) -> Trajectory:
        """The same motion slowed down by ``factor`` >= 1 (duration * factor)."""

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
            raise ValueError("sample times must be finite")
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
