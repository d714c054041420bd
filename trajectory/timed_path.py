"""A geometric path timed by a piecewise-constant path acceleration (TOPP-RA's output)."""

from __future__ import annotations

import numba
import numpy as np

from trajectory.base import Trajectory, TrajectorySample, _clamp_index
from trajectory.path import BlendedPath


class TimedPath(Trajectory):
    """q(t) = P(s(t)) with s(t) piecewise quadratic between gridpoints.

    Between gridpoints s_i, s_{i+1} the path acceleration is the constant
    sdd_i = (sd_{i+1}^2 - sd_i^2) / (2 (s_{i+1} - s_i)) and the time step is
    dt_i = 2 (s_{i+1} - s_i) / (sd_i + sd_{i+1}). Joint derivatives follow the chain rule:
    qd = P' sd, qdd = P' sdd + P'' sd^2, qddd = P''' sd^3 + 3 P'' sd sdd (inside a piece).
    """

    def __init__(self, path: BlendedPath, gridpoints: np.ndarray, sd: np.ndarray) -> None:
        self.path = path
        self.gridpoints = np.asarray(gridpoints, dtype=float)
        self.sd = np.asarray(sd, dtype=float)
        ds = np.diff(self.gridpoints)
        dt = 2.0 * ds / np.maximum(self.sd[1:] + self.sd[:-1], 1e-300)
        self.sdd = (self.sd[1:] ** 2 - self.sd[:-1] ** 2) / (2.0 * ds)
        self.times = np.concatenate([[0.0], np.cumsum(dt)])
        self._start = path.waypoints_[0].copy()
        self._end = path.waypoints_[-1].copy()

    @property
    def duration(self) -> float:
        return float(self.times[-1])

    @property
    def dof(self) -> int:
        return self.path.dof

    def path_state(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Path position s, velocity sd and acceleration sdd at flat times t (N,)."""
        i = _clamp_index(np.searchsorted(self.times, t, side="right") - 1, len(self.sdd))
        tau = t - self.times[i]
        sdd = self.sdd[i]
        sd = self.sd[i] + sdd * tau
        s = self.gridpoints[i] + self.sd[i] * tau + 0.5 * sdd * tau**2
        s = np.minimum(s, self.gridpoints[i + 1])
        return s, np.maximum(sd, 0.0), sdd

    def _sample(self, t: np.ndarray) -> TrajectorySample:
        s, sd, sdd = self.path_state(t)
        return self._joint_state(s, sd, sdd)

    def sample_at_path(self, s: np.ndarray) -> TrajectorySample:
        """Joint states where the motion passes path parameters s (N,) (no time needed)."""
        s = np.minimum(np.maximum(np.asarray(s, dtype=float), 0.0), self.path.total_length)
        i = _clamp_index(np.searchsorted(self.gridpoints, s, side="right") - 1, len(self.sdd))
        sdd = self.sdd[i]
        sd = np.sqrt(np.maximum(self.sd[i] ** 2 + 2.0 * sdd * (s - self.gridpoints[i]), 0.0))
        return self._joint_state(s, sd, sdd)

    def _joint_state(self, s: np.ndarray, sd: np.ndarray, sdd: np.ndarray) -> TrajectorySample:
        p0, p1, p2, p3 = self.path.derivatives(s)
        qd, qdd, qddd = np.empty_like(p1), np.empty_like(p1), np.empty_like(p1)
        _chain_rule(p1, p2, p3, sd, sdd, sd**3, qd, qdd, qddd)
        return TrajectorySample(p0, qd, qdd, qddd)

    def _time_scaled(self, factor: float) -> TimedPath:
        return TimedPath(self.path, self.gridpoints, self.sd / factor)


@numba.njit(cache=True)
def _chain_rule(p1: np.ndarray, p2: np.ndarray, p3: np.ndarray, sd: np.ndarray,
                sdd: np.ndarray, sd3: np.ndarray, qd: np.ndarray, qdd: np.ndarray,
                qddd: np.ndarray) -> None:
    """qd = P' sd, qdd = P' sdd + P'' sd^2, qddd = P''' sd^3 + 3 P'' sd sdd, row by row (N, dof)
    (numpy broadcasting of the (N, 1) factors runs a length-dof inner loop per row)."""
    for i in range(p1.shape[0]):
        for j in range(p1.shape[1]):
            qd[i, j] = p1[i, j] * sd[i]
            qdd[i, j] = p1[i, j] * sdd[i] + p2[i, j] * (sd[i] * sd[i])
            qddd[i, j] = p3[i, j] * sd3[i] + 3.0 * p2[i, j] * sd[i] * sdd[i]
