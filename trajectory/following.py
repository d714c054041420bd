"""The jerk-limited result: lines (constant-jerk pieces) and constant-speed blends on a path."""

from __future__ import annotations

import numpy as np

from trajectory.base import Trajectory, TrajectorySample, _clamp_index
from trajectory.path import BlendedPath
from trajectory.piecewise import PiecewiseJerkTrajectory


class PathFollowingTrajectory(Trajectory):
    """Segment i (= path piece i) on [offsets[i], offsets[i+1]] [s]: either a blend of ``path``
    run at the constant path speed ``speed[i]`` from parameter ``s_start[i]``, or a line, whose
    constant-jerk pieces (absolute times) are all in ``lines``. Sampling evaluates all blend
    samples in one path call and all line samples in one piecewise call.
    """

    def __init__(self, path: BlendedPath, offsets: np.ndarray, is_blend: np.ndarray,
                 s_start: np.ndarray, speed: np.ndarray, lines: PiecewiseJerkTrajectory,
                 start: np.ndarray, end: np.ndarray) -> None:
        self.path = path
        self.offsets = np.asarray(offsets, dtype=float)
        self.is_blend = np.asarray(is_blend, dtype=bool)
        self.s_start = np.asarray(s_start, dtype=float)
        self.speed = np.asarray(speed, dtype=float)
        self.lines = lines
        self._start = np.asarray(start, dtype=float).copy()
        self._end = np.asarray(end, dtype=float).copy()

    @property
    def duration(self) -> float:
        return float(self.offsets[-1])

    @property
    def dof(self) -> int:
        return self.path.dof

    def _sample(self, t: np.ndarray) -> TrajectorySample:
        seg = _clamp_index(np.searchsorted(self.offsets, t, side="right") - 1,
                           len(self.is_blend))
        blend = self.is_blend[seg]
        fields = [np.empty((t.shape[0], self.dof)) for _ in range(4)]
        rows = np.nonzero(blend)[0]
        if rows.size:
            k = seg[rows]
            c = self.speed[k][:, None]
            s = self.s_start[k] + self.speed[k] * (t[rows] - self.offsets[k])
            s = np.minimum(s, self.s_start[k] + self.path.length[k])
            for order, (f, d) in enumerate(zip(fields, self.path.derivatives(s), strict=True)):
                f[rows] = d * c**order
        rows = np.nonzero(~blend)[0]
        if rows.size:
            for f, val in zip(fields, self.lines._sample(t[rows]), strict=True):
                f[rows] = val
        return TrajectorySample(*fields)

    def _time_scaled(self, factor: float) -> PathFollowingTrajectory:
        return PathFollowingTrajectory(self.path, self.offsets * factor, self.is_blend,
                                       self.s_start, self.speed / factor,
                                       self.lines._time_scaled(factor), self._start, self._end)
