"""A trajectory made of consecutive sub-trajectories (lines and blends of the jerk scheme)."""

from __future__ import annotations

import numpy as np

from trajectory.base import Trajectory, TrajectorySample


class CompositeTrajectory(Trajectory):
    """Sub-trajectories played one after the other; segment i spans [offsets[i], offsets[i+1]].

    Each segment is sampled through its own ``_sample`` (its interior states, not rest), so the
    segments need not start or end at rest; ``start``/``end`` are the exact end waypoints.
    """

    def __init__(self, segments: list[Trajectory], start: np.ndarray, end: np.ndarray) -> None:
        self.segments = list(segments)
        self.offsets = np.concatenate([[0.0], np.cumsum([s.duration for s in self.segments])])
        self._start = np.asarray(start, dtype=float).copy()
        self._end = np.asarray(end, dtype=float).copy()

    @property
    def duration(self) -> float:
        return float(self.offsets[-1])

    @property
    def dof(self) -> int:
        return self.segments[0].dof

    def _sample(self, t: np.ndarray) -> TrajectorySample:
        idx = np.clip(np.searchsorted(self.offsets, t, side="right") - 1, 0,
                      len(self.segments) - 1)
        fields = [np.empty((t.shape[0], self.dof)) for _ in range(4)]
        order = np.argsort(idx, kind="stable")
        bounds = np.searchsorted(idx[order], np.arange(len(self.segments) + 1))
        for i in range(len(self.segments)):
            rows = order[bounds[i]:bounds[i + 1]]
            if rows.size == 0:
                continue
            seg = self.segments[i]
            local = np.clip(t[rows] - self.offsets[i], 0.0, seg.duration)
            for f, val in zip(fields, seg._sample(local), strict=True):
                f[rows] = val
        return TrajectorySample(*fields)

    def time_scaled(self, factor: float) -> CompositeTrajectory:
        return CompositeTrajectory([s.time_scaled(factor) for s in self.segments],
                                   self._start, self._end)
