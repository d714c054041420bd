"""Joint limits as one validated, immutable value."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from trajectory.errors import InvalidLimitsError


def as_limit(value: object, name: str, dof: int | None = None) -> np.ndarray:
    """Return ``value`` as a float vector, checking it is finite and strictly positive.

    A scalar is broadcast to ``dof`` joints when ``dof`` is given.
    """
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0 and dof is not None:
        arr = np.full(dof, float(arr))
    if arr.ndim != 1 or (dof is not None and arr.shape != (dof,)):
        raise InvalidLimitsError(
            f"{name} must be a vector of shape ({dof if dof is not None else 'dof'},), "
            f"got shape {np.shape(value)}"
        )
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0.0):
        raise InvalidLimitsError(f"{name} must be finite and strictly positive, got {arr}")
    return arr.copy()


@dataclass(frozen=True)
class Limits:
    """Symmetric per-joint limits: |qd| <= max_velocity, |qdd| <= max_acceleration, ...

    Units follow the joints: [rad/s], [rad/s^2], [rad/s^3] for revolute joints, [m/s], ... for
    prismatic ones, effort in [N m] or [N]. ``max_jerk`` and ``max_effort`` are optional.
    """

    max_velocity: np.ndarray
    max_acceleration: np.ndarray
    max_jerk: np.ndarray | None = None
    max_effort: np.ndarray | None = None

    def __post_init__(self) -> None:
        vel = as_limit(self.max_velocity, "max_velocity")
        dof = vel.shape[0]
        object.__setattr__(self, "max_velocity", vel)
        object.__setattr__(self, "max_acceleration",
                           as_limit(self.max_acceleration, "max_acceleration", dof))
        if self.max_jerk is not None:
            object.__setattr__(self, "max_jerk", as_limit(self.max_jerk, "max_jerk", dof))
        if self.max_effort is not None:
            object.__setattr__(self, "max_effort", as_limit(self.max_effort, "max_effort", dof))

    @property
    def dof(self) -> int:
        """Number of joints."""
        return int(self.max_velocity.shape[0])

    def scaled(self, factor: float) -> Limits:
        """The same limits, each multiplied by ``factor`` (> 0)."""
        return Limits(
            self.max_velocity * factor,
            self.max_acceleration * factor,
            None if self.max_jerk is None else self.max_jerk * factor,
            None if self.max_effort is None else self.max_effort * factor,
        )
