"""Independent checks of a timed trajectory: limits, path deviation, space-time clearance."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from trajectory.base import Trajectory
from trajectory.effort import InverseDynamics
from trajectory.errors import InvalidLimitsError, TrajectoryError
from trajectory.limits import Limits
from trajectory.waypoints import polyline_deviation

ClearanceFn = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class ValidationReport:
    """Result of :func:`validate`. Ratios are max |value| / limit per joint, shape (dof,).

    ``*_ratio`` use the trajectory's own derivatives; ``fd_*_ratio`` use finite differences of
    the sampled positions only (forward differences of order 1, 2, 3 at ``rate``).
    ``None`` where the limit or the input needed was not given.
    """

    rate: float  # [Hz]
    n_samples: int
    duration: float  # [s]
    velocity_ratio: np.ndarray
    acceleration_ratio: np.ndarray
    fd_velocity_ratio: np.ndarray
    fd_acceleration_ratio: np.ndarray
    jerk_ratio: np.ndarray | None = None
    fd_jerk_ratio: np.ndarray | None = None
    effort_ratio: np.ndarray | None = None
    max_path_deviation: float | None = None  # [joint-space Euclidean]
    min_clearance: float | None = None  # [m], signed (negative = penetration)
    min_clearance_time: float | None = None  # [s]
    start_error: float = 0.0  # max |q(0) - waypoints[0]| [rad|m]
    end_error: float = 0.0
    details: dict = field(default_factory=dict)

    def max_ratio(self) -> float:
        """Largest ratio to any limit, by either method."""
        ratios = [self.velocity_ratio, self.acceleration_ratio, self.fd_velocity_ratio,
                  self.fd_acceleration_ratio, self.jerk_ratio, self.fd_jerk_ratio,
                  self.effort_ratio]
        return float(max(np.max(r) for r in ratios if r is not None))

    def within_limits(self, rel_tol: float = 1e-6) -> bool:
        """True if every ratio is <= 1 + rel_tol."""
        return self.max_ratio() <= 1.0 + rel_tol


def validate(
    trajectory: Trajectory,
    limits: Limits,
    *,
    waypoints: np.ndarray | None = None,
    clearance_fn: ClearanceFn | None = None,
    inverse_dynamics: InverseDynamics | None = None,
    rate: float = 1000.0,
) -> ValidationReport:
    """Sample ``trajectory`` at ``rate`` [Hz] and measure it against ``limits``.

    ``waypoints`` (M, dof): the planner's piecewise-linear path (default: the trajectory's own
    ``waypoints``, set by time_parameterize) for the deviation and the end-point errors.
    ``clearance_fn(q (N, dof), t (N,)) -> (N,)`` [m]: a space-time clearance (e.g. a collision
    checker against moving obstacles at time t); its minimum along the motion is reported.
    ``inverse_dynamics`` gives the effort ratios; it is required when ``limits.max_effort`` is
    set (:class:`InvalidLimitsError` otherwise: an effort limit is never silently unchecked).
    """
    if not (np.isfinite(rate) and rate > 0):
        raise TrajectoryError(f"rate must be a positive number of Hz, got {rate}")
    if limits.max_effort is not None and inverse_dynamics is None:
        raise InvalidLimitsError("max_effort needs inverse_dynamics(q, qd, qdd) to evaluate it")
    t, smp = trajectory.sample_uniform(rate, min_samples=4)  # 3rd differences need 4
    dt = float(t[1] - t[0])
    q = smp.positions

    def ratio(values: np.ndarray, lim: np.ndarray) -> np.ndarray:
        return np.max(np.abs(values), axis=0) / lim

    fd1 = np.diff(q, axis=0) / dt
    fd2 = np.diff(q, n=2, axis=0) / dt**2
    fd3 = np.diff(q, n=3, axis=0) / dt**3
    jerk_ratio = fd_jerk = effort = None
    if limits.max_jerk is not None:
        jerk_ratio = ratio(smp.jerks, limits.max_jerk)
        fd_jerk = ratio(fd3, limits.max_jerk)
    if limits.max_effort is not None:
        tau = np.asarray(inverse_dynamics(q, smp.velocities, smp.accelerations), dtype=float)
        effort = ratio(tau, limits.max_effort)
    if waypoints is None:
        waypoints = trajectory.waypoints
    deviation = start_err = end_err = None
    if waypoints is not None:
        w = np.asarray(waypoints, dtype=float)
        deviation = float(polyline_deviation(q, w).max())
        start_err = float(np.max(np.abs(q[0] - w[0])))
        end_err = float(np.max(np.abs(q[-1] - w[-1])))
    min_clear = min_clear_t = None
    if clearance_fn is not None:
        clear = np.asarray(clearance_fn(q, t), dtype=float).reshape(-1)
        k = int(np.argmin(clear))
        min_clear, min_clear_t = float(clear[k]), float(t[k])
    return ValidationReport(
        rate=float(rate), n_samples=int(t.shape[0]), duration=trajectory.duration,
        velocity_ratio=ratio(smp.velocities, limits.max_velocity),
        acceleration_ratio=ratio(smp.accelerations, limits.max_acceleration),
        fd_velocity_ratio=ratio(fd1, limits.max_velocity),
        fd_acceleration_ratio=ratio(fd2, limits.max_acceleration),
        jerk_ratio=jerk_ratio, fd_jerk_ratio=fd_jerk, effort_ratio=effort,
        max_path_deviation=deviation, min_clearance=min_clear, min_clearance_time=min_clear_t,
        start_error=start_err or 0.0, end_error=end_err or 0.0,
    )
