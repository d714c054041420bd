"""Timed plans: a jerk-limited trajectory sampled once, started at some time, maybe slowed down.

``time_path`` times a joint-space path within the arm's limits; ``TimedPlan.sample`` samples
the trajectory once and ``TimedPlan.started`` gives the same samples another start time and
slow-down (no resampling), so candidate timings of one path share their samples.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

import trajectory as trj

NO_MOTION = 1e-6  # [rad|m] a path whose waypoints all lie this close to its start: no motion
SAMPLES_PER_PERIOD = 4  # plan samples per control period


def time_path(waypoints: np.ndarray, arm: Any) -> Any:
    """The jerk-limited timing of ``waypoints`` (K, 6) within the arm's limits, or None.

    None when the path has no motion (every waypoint within ``NO_MOTION`` of the first: the
    arm is already there) or when ``trajectory.time_parameterize`` finds no trajectory within
    the limits (``InfeasibleTrajectoryError``). Any other error (malformed waypoints or
    limits) is a bug and propagates.
    """
    w = np.asarray(waypoints, dtype=np.float64)
    if np.max(np.abs(w - w[:1]), initial=0.0) <= NO_MOTION:
        return None
    try:
        return trj.time_parameterize(w, arm.max_velocity, arm.max_acceleration,
                                     max_jerk=arm.max_jerk)
    except trj.InfeasibleTrajectoryError:
        return None


@dataclass(frozen=True, eq=False)
class TimedPlan:
    """``trajectory`` run from absolute time ``t0`` [s], ``scale`` (>= 1) times slower.

    ``grid_q`` (n, 6) holds the trajectory's positions every ``grid_h`` [s] of its own time;
    the plan is at its start before ``t0`` and at its end after ``end_time``.
    """

    trajectory: Any
    grid_q: np.ndarray
    grid_h: float
    t0: float = 0.0
    scale: float = 1.0

    @classmethod
    def sample(cls, traj: Any, control_dt: float) -> TimedPlan:
        """``traj`` sampled every control_dt / ``SAMPLES_PER_PERIOD``, started at 0."""
        h = control_dt / SAMPLES_PER_PERIOD
        n = max(2, int(np.ceil(traj.duration / h)) + 1)
        taus = np.minimum(np.arange(n) * h, traj.duration)
        grid_q = np.asarray(traj.sample(taus).positions).reshape(n, -1)
        grid_q.setflags(write=False)
        return cls(traj, grid_q, h)

    def started(self, t0: float, scale: float = 1.0) -> TimedPlan:
        """The same samples started at ``t0`` [s] and run ``scale`` times slower."""
        return replace(self, t0=t0, scale=scale)

    @property
    def duration(self) -> float:
        """[s] of the trajectory at its own speed (scale 1)."""
        return float(self.trajectory.duration)

    @property
    def end_time(self) -> float:
        """Absolute time [s] at which the plan arrives."""
        return self.t0 + self.trajectory.duration * self.scale

    def reference(self, t: float | np.ndarray) -> np.ndarray:
        """Plan configuration(s) (..., 6) at absolute time(s) t (...) [s], interpolated linearly
        between samples."""
        x = (np.asarray(t, dtype=np.float64) - self.t0) / (self.grid_h * self.scale)
        x = np.clip(x, 0.0, len(self.grid_q) - 1.0)
        i = np.minimum(x.astype(np.int64), len(self.grid_q) - 2)
        w = (x - i)[..., None]
        return (1.0 - w) * self.grid_q[i] + w * self.grid_q[i + 1]
