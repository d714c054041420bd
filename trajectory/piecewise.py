"""Piecewise constant-jerk trajectories (Ruckig's output) with exact derivatives."""

from __future__ import annotations

import numpy as np

from trajectory.base import Trajectory, TrajectorySample, _clamp_index
from trajectory.errors import InfeasibleTrajectoryError


class PiecewiseJerkTrajectory(Trajectory):
    """Per-joint cubic pieces on common breakpoints.

    ``times`` (K + 1,) [s]; ``p``, ``v``, ``a`` (K, dof) the state at each piece start and
    ``j`` (K, dof) the constant jerk in the piece. ``start``/``end`` are the exact end states.
    """

    def __init__(self, times: np.ndarray, p: np.ndarray, v: np.ndarray, a: np.ndarray,
                 j: np.ndarray, start: np.ndarray, end: np.ndarray) -> None:
        self.times = np.asarray(times, dtype=float)
        self.p, self.v, self.a, self.j = (np.asarray(x, dtype=float) for x in (p, v, a, j))
        self._start = np.asarray(start, dtype=float).copy()
        self._end = np.asarray(end, dtype=float).copy()

    @property
    def duration(self) -> float:
        return float(self.times[-1])

    @property
    def dof(self) -> int:
        return int(self.p.shape[1])

    def _sample(self, t: np.ndarray) -> TrajectorySample:
        i = _clamp_index(np.searchsorted(self.times, t, side="right") - 1, len(self.p))
        tau = (t - self.times[i])[:, None]
        p, v, a, j = self.p[i], self.v[i], self.a[i], self.j[i]
        return TrajectorySample(
            p + tau * (v + tau * (a / 2.0 + tau * j / 6.0)),
            v + tau * (a + tau * j / 2.0),
            a + tau * j,
            j.copy(),
        )

    def _time_scaled(self, factor: float) -> PiecewiseJerkTrajectory:
        k = factor
        return PiecewiseJerkTrajectory(self.times * k, self.p, self.v / k, self.a / k**2,
                                       self.j / k**3, self._start, self._end)


def ruckig_pieces(trajectory: object, dof: int) -> tuple[np.ndarray, ...]:
    """Convert a single-section ``ruckig.Trajectory`` to common-breakpoint cubic pieces.

    Returns ``(times (K + 1,), p, v, a, j (K, dof))`` with times relative to its start. Each
    joint's profile is its brake phases (if any) followed by the seven jerk phases. Raises
    :class:`InfeasibleTrajectoryError` if a joint has Ruckig's post-phase ``accel`` (a brake
    profile bringing the final state within the limits), which is not converted.
    """
    phase_start, phase_j, phase_p, phase_v, phase_a = [], [], [], [], []
    for d, prof in enumerate(trajectory.profiles[0]):
        brake = prof.brake
        dur = [*brake.t, *prof.t] if brake.duration > 0.0 else list(prof.t)
        jj = [*brake.j, *prof.j] if brake.duration > 0.0 else list(prof.j)
        pp = [*brake.p, *prof.p[:7]] if brake.duration > 0.0 else list(prof.p[:7])
        vv = [*brake.v, *prof.v[:7]] if brake.duration > 0.0 else list(prof.v[:7])
        aa = [*brake.a, *prof.a[:7]] if brake.duration > 0.0 else list(prof.a[:7])
        if prof.accel.duration > 0.0:
            raise InfeasibleTrajectoryError(
                f"Ruckig's profile of joint {d} has an 'accel' post-phase "
                f"({prof.accel.duration:.3g} s, bringing the final state within the limits), "
                "which is not supported: give a target state within the limits")
        phase_start.append(np.concatenate([[0.0], np.cumsum(dur)[:-1]]))
        phase_j.append(np.asarray(jj))
        phase_p.append(np.asarray(pp))
        phase_v.append(np.asarray(vv))
        phase_a.append(np.asarray(aa))
    total = float(trajectory.duration)
    bounds = np.unique(np.concatenate([*phase_start, [total]]))
    bounds = bounds[bounds <= total]
    starts = bounds[:-1]
    k = starts.shape[0]
    p, v, a, j = (np.empty((k, dof)) for _ in range(4))
    for d in range(dof):
        idx = np.searchsorted(phase_start[d], starts, side="right") - 1
        tau = starts - phase_start[d][idx]
        jd, ad, vd, pd = phase_j[d][idx], phase_a[d][idx], phase_v[d][idx], phase_p[d][idx]
        p[:, d] = pd + tau * (vd + tau * (ad / 2.0 + tau * jd / 6.0))
        v[:, d] = vd + tau * (ad + tau * jd / 2.0)
        a[:, d] = ad + tau * jd
        j[:, d] = jd
    return bounds, p, v, a, j
