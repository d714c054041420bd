"""Jerk limiting with Ruckig along the blended path: exact path following, no stops.

The community Ruckig has no intermediate waypoints (and the pip build sends
``intermediate_positions`` to a cloud service, so it is never used here). Scheme:

1. The path is C2 (see :mod:`trajectory.path`): lines joined by polynomial blends whose
   curvature is 0 at both ends.
2. Each blend is traversed at a constant path speed c (sdd = 0), so its joint velocity, acceleration
   and jerk are P' c, P'' c^2 and P''' c^3. Their maxima over the blend are closed-form
   (|P'_j| <= max(|y1_j|, |y2_j|), |P''_j| <= 0.75 |dy_j| / l, |P'''_j| <= 1.5 |dy_j| / l^2), which
   gives the largest admissible c; c is also capped by the TOPP-RA profile in the blend (the
   time-optimal profile bounds every feasible one, and it carries the effort limits).
3. Each line is a one-dimensional Ruckig problem in the line coordinate (0 -> length) between the
   speeds of its neighbouring blends, with zero path acceleration at both ends, under the scalar
   limits min_j(limit_j / |y_j|): exactly straight (the joints are phase-synchronised by
   construction) and time-optimal under velocity, acceleration and jerk limits.
4. A forward and a backward pass lower the blend speeds until every line is long enough to
   change speed with an S-curve (distance (v1 + v2)/2 * T(|v2 - v1|)), so no line overshoots.

The arm stops only at the ends and at cusps (path reversals). Because the motion follows the
same path as TOPP-RA under stricter constraints, its duration is >= the TOPP-RA duration.
Effort limits (tau = a sdd + b sd^2 + c along the path,
:func:`trajectory.effort.effort_coefficients`) enter as sufficient scalar caps at the TOPP-RA
gridpoints: a blend speed c needs |b| c^2 + |c| <= L; a line gets
v^2 <= EFFORT_SPEED_SHARE * min (L - |c|) / |b| and then acceleration
min (L - |c| - |b| v^2) / |a|. Between gridpoints these are not guaranteed: the caller re-checks
efforts and slows the result down uniformly if needed.
"""

from __future__ import annotations

import math

import numpy as np
from ruckig import InputParameter, Result, Ruckig, RuckigError
from ruckig import Trajectory as RuckigTrajectory

from trajectory.effort import InverseDynamics, effort_coefficients
from trajectory.errors import InfeasibleTrajectoryError
from trajectory.following import PathFollowingTrajectory
from trajectory.limits import Limits
from trajectory.path import BlendedPath
from trajectory.piecewise import PiecewiseJerkTrajectory, ruckig_pieces
from trajectory.timed_path import TimedPath

EFFORT_SPEED_SHARE = 0.5  # share of the effort margin (L - |gravity|) a line gives to speed


def _effort_caps(coeffs: tuple[np.ndarray, np.ndarray, np.ndarray], rows: np.ndarray,
                 limits: Limits) -> tuple[float, float]:
    """(speed cap, acceleration cap) from the effort limits at the gridpoint ``rows``, given
    the effort coefficients (a, b, c) of all gridpoints."""
    a, b, c = (x[rows] for x in coeffs)
    margin = limits.max_effort - np.abs(c)
    if np.any(margin <= 0.0):
        raise InfeasibleTrajectoryError("effort limit below the static load on the path")
    with np.errstate(divide="ignore"):
        v2 = float(np.min(margin / np.abs(b)))
        acc = float(np.min((margin - np.abs(b) * EFFORT_SPEED_SHARE * v2) / np.abs(a)))
    return math.sqrt(v2), acc


def _rows(ref: TimedPath, lo: float, hi: float) -> np.ndarray:
    """Indices of the gridpoints in [lo, hi] (at least the nearest one)."""
    rows = np.nonzero((ref.gridpoints >= lo) & (ref.gridpoints <= hi))[0]
    if rows.size == 0:
        rows = np.array([int(np.argmin(np.abs(ref.gridpoints - 0.5 * (lo + hi))))])
    return rows


def scurve_distance(v1: float, v2: float, a: float, j: float) -> float:
    """Shortest distance to change speed v1 -> v2 (zero acceleration at both ends) [path units]."""
    dv = abs(v2 - v1)
    t = 2.0 * math.sqrt(dv / j) if dv <= a * a / j else dv / a + a / j
    return 0.5 * (v1 + v2) * t


def _reachable(v_from: float, cap: float, length: float, a: float, j: float) -> float:
    """Largest speed <= cap reachable from v_from within ``length`` (S-curve)."""
    if cap <= v_from or scurve_distance(v_from, cap, a, j) <= length:
        return cap
    lo, hi = v_from, cap
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if scurve_distance(v_from, mid, a, j) <= length:
            lo = mid
        else:
            hi = mid
    return lo


def _line_limits(direction: np.ndarray, limits: Limits) -> tuple[float, float, float]:
    """Scalar (velocity, acceleration, jerk) limits along a unit joint-space direction."""
    mag = np.abs(direction)
    used = mag > 1e-15
    return (float(np.min(limits.max_velocity[used] / mag[used])),
            float(np.min(limits.max_acceleration[used] / mag[used])),
            float(np.min(limits.max_jerk[used] / mag[used])))


def blend_speed(path: BlendedPath, k: int, limits: Limits) -> float:
    """Largest constant path speed keeping joint velocity/acceleration/jerk within limits."""
    y1, dy, ell = path.axis_x[k], path.axis_y[k], path.half[k]
    y2 = y1 + dy
    with np.errstate(divide="ignore"):
        c_v = limits.max_velocity / np.maximum(np.abs(y1), np.abs(y2))
        c_a = np.sqrt(limits.max_acceleration * ell / (0.75 * np.abs(dy)))
        c_j = np.cbrt(limits.max_jerk * ell**2 / (1.5 * np.abs(dy)))
    return float(min(c_v.min(), c_a.min(), c_j.min()))


def _line_pieces(origin: np.ndarray, direction: np.ndarray, length: float, v0: float,
                 v1: float, lim: tuple[float, float, float], otg: Ruckig,
                 inp: InputParameter, out: RuckigTrajectory) -> tuple[np.ndarray, ...]:
    """1-D Ruckig along a line, mapped to joint space: (times (K+1,), p, v, a, j (K, dof))."""
    inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [v0], [0.0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [length], [v1], [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [lim[0]], [lim[1]], [lim[2]]
    try:
        result = otg.calculate(inp, out)
    except RuckigError as exc:  # e.g. an input Ruckig judges inconsistent
        raise InfeasibleTrajectoryError(f"Ruckig rejected a line: {exc}") from exc
    if result not in (Result.Working, Result.Finished):
        raise InfeasibleTrajectoryError(f"Ruckig failed ({result}) on a line of length {length}")
    times, p, v, a, j = ruckig_pieces(out, 1)
    return times, origin + p * direction, v * direction, a * direction, j * direction


def jerk_limited(ref: TimedPath, limits: Limits,
                 inverse_dynamics: InverseDynamics | None = None) -> PathFollowingTrajectory:
    """Jerk-limited motion along ``ref.path`` (see the module docstring); efforts are capped
    when ``limits.max_effort`` and ``inverse_dynamics`` are given."""
    if limits.max_jerk is None:
        raise ValueError("jerk_limited needs limits.max_jerk")
    path = ref.path
    n = len(path.s0)
    ends = path.s0 + path.length
    # node speeds at piece boundaries 0..n; blends force equal speed at both of their ends
    cap = np.full(n + 1, np.inf)
    cap[0] = cap[-1] = 0.0
    for s in path.cusps:
        cap[np.argmin(np.abs(path.piece_boundaries - s))] = 0.0
    use_effort = limits.max_effort is not None and inverse_dynamics is not None
    coeffs = (effort_coefficients(path, ref.gridpoints, inverse_dynamics) if use_effort
              else None)
    for k in np.nonzero(path.is_blend)[0]:
        inside = (ref.gridpoints >= path.s0[k]) & (ref.gridpoints <= ends[k])
        c = min(blend_speed(path, k, limits), float(ref.sd[inside].min(initial=np.inf)))
        if use_effort:
            c = min(c, _effort_caps(coeffs, _rows(ref, path.s0[k], ends[k]), limits)[0])
        cap[k] = min(cap[k], c)
        cap[k + 1] = min(cap[k + 1], c)
    line_lim: list[tuple[float, float, float] | None] = []
    for k in range(n):
        if path.is_blend[k]:
            line_lim.append(None)
            continue
        v, a, j = _line_limits(path.axis_x[k], limits)
        if use_effort:
            v_eff, a_eff = _effort_caps(coeffs, _rows(ref, path.s0[k], ends[k]), limits)
            v, a = min(v, math.sqrt(EFFORT_SPEED_SHARE) * v_eff), min(a, a_eff)
        line_lim.append((v, a, j))
    for k in range(n):
        if line_lim[k] is not None:
            cap[k] = min(cap[k], line_lim[k][0])
            cap[k + 1] = min(cap[k + 1], line_lim[k][0])
    speed = cap.copy()
    for k in range(n):  # forward pass
        if path.is_blend[k]:
            speed[k + 1] = min(speed[k + 1], speed[k])
        else:
            lim = line_lim[k]
            speed[k + 1] = _reachable(speed[k], speed[k + 1], path.length[k], lim[1], lim[2])
    for k in range(n - 1, -1, -1):  # backward pass
        if path.is_blend[k]:
            speed[k] = min(speed[k], speed[k + 1])
        else:
            lim = line_lim[k]
            speed[k] = _reachable(speed[k + 1], speed[k], path.length[k], lim[1], lim[2])
    otg, inp, out = Ruckig(1), InputParameter(1), RuckigTrajectory(1)
    offsets = [0.0]
    pieces: list[tuple[np.ndarray, ...]] = []
    for k in range(n):
        if path.is_blend[k]:
            if speed[k] <= 0.0:
                raise InfeasibleTrajectoryError(f"blend {k} admits no positive speed")
            offsets.append(offsets[-1] + float(path.length[k] / speed[k]))
            continue
        times, p, v, a, j = _line_pieces(path.origin[k], path.axis_x[k], path.length[k],
                                         speed[k], speed[k + 1], line_lim[k], otg, inp, out)
        pieces.append((offsets[-1] + times[:-1], p, v, a, j))
        offsets.append(offsets[-1] + float(times[-1]))
    if pieces:
        lines = PiecewiseJerkTrajectory(
            np.concatenate([*(x[0] for x in pieces), [offsets[-1]]]),
            *(np.concatenate([x[i] for x in pieces]) for i in range(1, 5)),
            ref.start, ref.end)
    else:  # only blends: an empty placeholder that is never sampled
        zero = np.zeros((1, path.dof))
        lines = PiecewiseJerkTrajectory(np.array([0.0, offsets[-1]]), zero, zero, zero, zero,
                                        ref.start, ref.end)
    return PathFollowingTrajectory(path, np.asarray(offsets), path.is_blend, path.s0,
                                   speed[:-1], lines, ref.start, ref.end)
