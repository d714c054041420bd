"""Closed-form inverse kinematics of section 2.2 (Eqs. (4)-(9), corrected), batched over targets.

Geometry (from the DH product, docs/errata.md, errata 2-4). With L6 = -d6 = 1.33 m, S = d3 + d4 and
e(a) = (sin a, cos a), the tool origin in the plane of the boom obeys

    theta1 = atan2(p_y, p_x) - atan2(d2, +sqrt(p_x^2 + p_y^2 - d2^2))              (Eq. 4, fixed)
    w = (rho, z) = (c1 p_x + s1 p_y, p_z - d1) = -S e(theta2) - L6 e(theta2 + theta5)
    cos theta5 = (|w|^2 - S^2 - L6^2) / (2 S L6)                        (Eq. 5 with d6 -> |d6|)
    theta2 = atan2(-rho, -z) - atan2(L6 s5, S + L6 c5)    (the root of Eq. 6 with theta5 >= 0)

The "+" root of Eq. (4) is the only one whose theta2 lies in Table 1's range (rho > 0 there).

Redundancy rules (paper 2.2): a position target fixes |w| but not how it is shared between the
telescope S and the wrist angle theta5: theta5 is kept at its previous value (``q_prev``, else
``Q_HOME``) and S solves Eq. (8); when that violates a range, theta5 moves the least amount that
makes S, theta2 and theta5 all feasible (each constraint is monotonic in theta5, so the
feasible set is one interval). theta6 keeps its previous value. A full pose fixes theta2 +
theta5 by the tool z axis, so S and theta5 follow; theta6 comes from the x/y axes (Eq. (7) as
printed is ill-formed: its numerator is identically zero; we use theta6 = atan2(-s1 r11 + c1 r21,
c25 (c1 r11 + s1 r21) - s25 r31), the same denominator), picking the 2 pi branch nearest the
previous theta6.

Split of S over d3, d4: ``"eq9"`` (default, the paper): Eq. (9) on [3.275, 7.325] m; above
7.325 m d3 saturates at 2.625 m and d4 takes the rest (up to Table 1's 5.7 m, S <= 8.325 m).
``"min_change"``: the change of S relative to ``q_prev`` is shared in Eq. (9)'s ratio 2300:1750
(the same normalised travel on both joints), a joint at its limit passing the rest to the other.

One compiled kernel (``_solve_kernel``, a loop over targets) serves batches (``solve``) and
single targets (``solve_one``, the fast path of ``RedArm.ik``), so both give the same bits.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from redarm_gym.robot.errors import UnreachableError
from redarm_gym.robot.kernel_cache import njit
from redarm_gym.robot.spec import (
    D1,
    D2,
    D3_INITIAL,
    D3_TRAVEL,
    D4_INITIAL,
    D4_TRAVEL,
    D6,
    JOINTS,
    S_INITIAL,
    S_RULE_MAX,
    S_RULE_MIN,
)
from redarm_gym.robot.validation import copy_finite, finite_row

L6 = -D6  # 1.33 m, the wrist length
LOWER = np.array([j.lower for j in JOINTS])
UPPER = np.array([j.upper for j in JOINTS])
S_MIN = LOWER[2] + LOWER[3]  # 3.275 m
S_MAX = UPPER[2] + UPPER[3]  # 8.325 m (Table 1)
_EPS = 1e-12

Split = Literal["eq9", "min_change"]

# reason codes of an unreachable target (0 = reachable)
_REASONS = {
    1: "it is closer than d2 = 0.825 m to the base z axis (Eq. (4) has no real root)",
    2: "it needs theta1 outside its range [-45, 45] deg",
    3: "it needs d3 + d4 outside its range [3.275, 8.325] m (joints 3 and 4)",
    4: "it needs theta2 outside its range [-135, -90] deg",
    5: "it needs theta5 outside its range [0, 90] deg",
    6: "theta2, theta5 and d3 + d4 cannot be in their ranges together (each alone can)",
    7: "its orientation is not reachable: the tool z axis must lie in the boom plane of "
       "theta1 (the arm has 5 independent DOF, d3 and d4 are collinear)",
}


# Parameters of the kernels, passed as one array (numba would freeze module globals into its
# on-disk cache, which does not notice a change of spec.py): scalars first, then the limits.
(_D1, _D2, _L6, _S_MIN, _S_MAX, _S_INITIAL, _S_RULE_MIN, _S_RULE_MAX, _D3_INITIAL, _D3_TRAVEL,
 _D4_INITIAL, _D4_TRAVEL, _LOWER) = range(13)
_UPPER = _LOWER + 6
PARAMS = np.array([D1, D2, L6, S_MIN, S_MAX, S_INITIAL, S_RULE_MIN, S_RULE_MAX, D3_INITIAL,
                   D3_TRAVEL, D4_INITIAL, D4_TRAVEL, *LOWER, *UPPER])
SPLITS: dict[str, int] = {"eq9": 0, "min_change": 1}


@njit()
def _clip(x: float, lo: float, hi: float) -> float:
    """numpy.clip of scalars (NaN propagates)."""
    return np.minimum(np.maximum(x, lo), hi)


@njit()
def _wrap(a: float) -> float:
    """An angle wrapped to [-pi, pi) [rad]."""
    return (a + math.pi) % (2 * math.pi) - math.pi


@njit()
def _split_eq9(s: np.ndarray, par: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (9) of S = d3 + d4 [m] (scalars or arrays); see ``split_eq9``."""
    frac = (np.minimum(s, par[_S_RULE_MAX]) - par[_S_INITIAL]) / (par[_S_RULE_MAX]
                                                                  - par[_S_RULE_MIN])
    d3 = par[_D3_INITIAL] + frac * par[_D3_TRAVEL]
    d4 = par[_D4_INITIAL] + frac * par[_D4_TRAVEL] + np.maximum(s - par[_S_RULE_MAX], 0.0)
    return d3, d4


@njit()
def _split_min_change(s: np.ndarray, d3_prev: np.ndarray, d4_prev: np.ndarray,
                      par: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The ``min_change`` split of S (scalars or arrays); see ``split_min_change``."""
    ds = s - (d3_prev + d4_prev)
    t3, t4 = par[_D3_TRAVEL], par[_D4_TRAVEL]
    d3 = np.minimum(np.maximum(d3_prev + ds * t3 / (t3 + t4), par[_LOWER + 2]), par[_UPPER + 2])
    d4 = np.minimum(np.maximum(s - d3, par[_LOWER + 3]), par[_UPPER + 3])
    d3 = s - d4
    return d3, d4


def split_eq9(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (9): d3, d4 [m] of S = d3 + d4 [m]; above 7.325 m d3 = 2.625 m and d4 takes the rest."""
    return _split_eq9(np.asarray(s, dtype=np.float64), PARAMS)


def split_min_change(s: np.ndarray, d3_prev: np.ndarray, d4_prev: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Share S - (d3_prev + d4_prev) in the ratio 2300:1750, overflow at a limit to the other."""
    return _split_min_change(*(np.asarray(a, dtype=np.float64) for a in (s, d3_prev, d4_prev)),
                             PARAMS)


@njit()
def _theta5_interval(r: float, beta: float, par: np.ndarray) -> tuple[float, float, int]:
    """Feasible theta5 interval [lo, hi] [rad] for |w| = r and beta = atan2(-rho, -z); a code."""
    l6, s_min, s_max = par[_L6], par[_S_MIN], par[_S_MAX]
    lo5, hi5 = par[_LOWER + 4], par[_UPPER + 4]
    # S(theta5) increases with theta5: S >= S_MIN gives a lower bound, S <= S_MAX an upper one.
    c_at_min = (r * r - s_min * s_min - l6 * l6) / (2 * s_min * l6)
    c_at_max = (r * r - s_max * s_max - l6 * l6) / (2 * s_max * l6)
    lo_s = np.inf if c_at_min < -1.0 else math.acos(_clip(c_at_min, -1.0, 1.0))
    hi_s = -np.inf if c_at_max > 1.0 else math.acos(_clip(c_at_max, -1.0, 1.0))
    # phi = beta - theta2 = asin(L6 s5 / r) increases with theta5, up to phi_max = asin(L6 / r).
    phi_max = math.asin(_clip(l6 / r, 0.0, 1.0))
    phi_lo, phi_hi = beta - par[_UPPER + 1], beta - par[_LOWER + 1]
    # theta5 at which beta - theta2 = phi: asin(r sin(phi) / L6)
    if phi_lo <= 0.0:
        lo_2 = 0.0
    elif phi_lo > phi_max:
        lo_2 = np.inf
    else:
        lo_2 = math.asin(_clip(r * math.sin(phi_lo) / l6, 0.0, 1.0))
    if phi_hi < 0.0:
        hi_2 = -np.inf
    elif phi_hi >= phi_max:
        hi_2 = np.pi / 2
    else:
        hi_2 = math.asin(_clip(r * math.sin(phi_hi) / l6, 0.0, 1.0))
    lo = np.maximum(np.maximum(lo_s, lo_2), lo5)
    hi = np.minimum(np.minimum(hi_s, hi_2), hi5)
    code = 0
    if np.maximum(lo_s, lo5) > np.minimum(hi_s, hi5) + _EPS:
        code = 3
    elif np.maximum(lo_2, lo5) > np.minimum(hi_2, hi5) + _EPS:
        code = 4
    elif lo > hi + _EPS:
        code = 6
    if code != 0:  # keep unreachable rows finite (they are flagged)
        return 0.0, 0.0, code
    return lo, np.maximum(hi, lo), code


@njit()
def _position_branch(rho: float, z: float, t5_pref: float, par: np.ndarray
                     ) -> tuple[float, float, float, int]:
    """theta2, S, theta5 and a code for an in-plane target (rho, z), theta5 nearest t5_pref."""
    l6 = par[_L6]
    r = math.hypot(rho, z)
    beta = math.atan2(-rho, -z)
    lo, hi, code = _theta5_interval(r, beta, par)
    t5 = _clip(t5_pref, lo, hi)
    c5, s5 = math.cos(t5), math.sin(t5)
    s = -l6 * c5 + math.sqrt(np.maximum(r * r - (l6 * s5) * (l6 * s5), 0.0))  # Eq. (8), + root
    t2 = _wrap(beta - math.atan2(l6 * s5, s + l6 * c5))
    return t2, s, t5, code


@njit()
def _pose_branch(rho: float, z: float, th1: float, t: np.ndarray, par: np.ndarray
                 ) -> tuple[float, float, float, float, int]:
    """theta2, S, theta5, theta6 (principal) and a code for a pose t (16,), row-major."""
    l6 = par[_L6]
    r00, r02, r10, r12, r20, r22 = t[0], t[2], t[4], t[6], t[8], t[10]
    c1, s1 = math.cos(th1), math.sin(th1)
    t25 = math.atan2(c1 * r02 + s1 * r12, r22)
    s25, c25 = math.sin(t25), math.cos(t25)
    # w + L6 e(theta25) = -S e(theta2)
    bx, bz = rho + l6 * s25, z + l6 * c25
    s = math.hypot(bx, bz)
    t2 = math.atan2(-bx, -bz)
    t5 = _wrap(t25 - t2)
    t6 = math.atan2(-s1 * r00 + c1 * r10, c25 * (c1 * r00 + s1 * r10) - s25 * r20)
    # the tool z axis must lie in the boom plane: its component along (-s1, c1, 0) vanishes
    code = 0
    if abs(-s1 * r02 + c1 * r12) > 1e-8:
        code = 7
    elif (s < par[_S_MIN] - 1e-9) or (s > par[_S_MAX] + 1e-9):
        code = 3
    elif (t2 < par[_LOWER + 1] - 1e-9) or (t2 > par[_UPPER + 1] + 1e-9):
        code = 4
    elif (t5 < par[_LOWER + 4] - 1e-9) or (t5 > par[_UPPER + 4] + 1e-9):
        code = 5
    return t2, s, t5, t6, code


@njit()
def _nearest_branch(t6: float, t6_prev: float, lo: float, hi: float) -> float:
    """theta6 + 2 pi k nearest t6_prev inside [lo, hi] = [-2 pi, 2 pi] [rad]."""
    k = np.round((t6_prev - t6) / (2 * math.pi))
    out = t6 + 2 * math.pi * k
    if out > hi:
        out = out - 2 * math.pi
    if out < lo:
        out = out + 2 * math.pi
    return out


@njit(nogil=True)
def _solve_kernel(target: np.ndarray, q_prev: np.ndarray, split: int, par: np.ndarray,
                  q: np.ndarray, code: np.ndarray) -> None:
    """IK of each row of target: (N, 3) positions or (N, 16) row-major poses, q_prev (N, 6);
    writes q (N, 6) and a reason code (N,)."""
    is_pose = target.shape[1] == 16
    lower, upper = par[_LOWER:_UPPER], par[_UPPER:_UPPER + 6]
    for k in range(target.shape[0]):
        t = target[k]
        px, py, pz = (t[3], t[7], t[11]) if is_pose else (t[0], t[1], t[2])
        # theta1 (Eq. 4) and rho
        r2 = px * px + py * py - par[_D2] * par[_D2]
        c = 1 if r2 < 0.0 else 0
        rho = math.sqrt(np.maximum(r2, 0.0))
        th1 = math.atan2(py, px) - math.atan2(par[_D2], rho)
        if c == 0 and ((th1 < lower[0] - _EPS) or (th1 > upper[0] + _EPS)):
            c = 2
        th1 = _clip(th1, lower[0], upper[0])
        z = pz - par[_D1]
        if is_pose:
            t2, s, t5, t6, c_b = _pose_branch(rho, z, th1, t, par)
            t6 = _nearest_branch(t6, q_prev[k, 5], lower[5], upper[5])
        else:
            t2, s, t5, c_b = _position_branch(rho, z, q_prev[k, 4], par)
            t6 = q_prev[k, 5]
        code[k] = c_b if c == 0 else c
        s = _clip(s, par[_S_MIN], par[_S_MAX])
        if split == 0:
            d3, d4 = _split_eq9(s, par)
        else:
            d3, d4 = _split_min_change(s, q_prev[k, 2], q_prev[k, 3], par)
        row = q[k]
        row[0], row[1], row[2], row[3], row[4], row[5] = th1, t2, d3, d4, t5, t6
        for j in range(6):
            row[j] = _clip(row[j], lower[j], upper[j])


def solve(target: np.ndarray, q_prev: np.ndarray, split: Split = "eq9"
          ) -> tuple[np.ndarray, np.ndarray]:
    """IK of validated targets: positions (N, 3) or poses (N, 4, 4), q_prev (N, 6).

    Returns q (N, 6) and a reason code per target (0 = reachable, see ``reason``); rows with a
    non-zero code are not meaningful.
    """
    if split not in SPLITS:
        raise ValueError(f"split must be 'eq9' or 'min_change', got {split!r}")
    n = target.shape[0]
    q, code = np.empty((n, 6)), np.empty(n, dtype=np.int64)
    rows = np.ascontiguousarray(target.reshape(n, 16 if target.ndim == 3 else 3))
    _solve_kernel(rows, np.ascontiguousarray(q_prev), SPLITS[split], PARAMS, q, code)
    return q, code


@njit(nogil=True)
def _is_rigid(t: np.ndarray) -> bool:
    """The test of ``validation.as_target`` for one pose t (4, 4): R^T R = I to 1e-6, det R > 0,
    last row 0 0 0 1 to 1e-12."""
    for j in range(3):
        for k in range(3):
            dot = t[0, j] * t[0, k] + t[1, j] * t[1, k] + t[2, j] * t[2, k]
            if abs(dot - (1.0 if j == k else 0.0)) > 1e-6:
                return False
    for j in range(4):
        if abs(t[3, j] - (1.0 if j == 3 else 0.0)) > 1e-12:
            return False
    det = (t[0, 0] * (t[1, 1] * t[2, 2] - t[1, 2] * t[2, 1])
           - t[0, 1] * (t[1, 0] * t[2, 2] - t[1, 2] * t[2, 0])
           + t[0, 2] * (t[1, 0] * t[2, 1] - t[1, 1] * t[2, 0]))
    return det >= 0.0


@njit(nogil=True)
def _solve_rows_one(row: np.ndarray, q_prev: np.ndarray, split: int, par: np.ndarray,
                    out: np.ndarray) -> int:
    """``_solve_kernel`` of one target row (1, 3 or 16): its code, -1 if q_prev is not finite."""
    prev, finite = finite_row(q_prev)
    if not finite:
        return -1
    code = np.empty(1, dtype=np.int64)
    _solve_kernel(row, prev, split, par, out.reshape((1, 6)), code)
    return code[0]


@njit(nogil=True)
def _solve_position_one(p: np.ndarray, q_prev: np.ndarray, split: int, par: np.ndarray,
                        out: np.ndarray) -> int:
    """IK of one position p (3,) into out (6,): its reason code, -1 if an input is not finite."""
    row, finite = finite_row(p)
    return _solve_rows_one(row, q_prev, split, par, out) if finite else -1


@njit(nogil=True)
def _solve_pose_one(t: np.ndarray, q_prev: np.ndarray, split: int, par: np.ndarray,
                    out: np.ndarray) -> int:
    """IK of one pose t (4, 4) into out (6,): its reason code, -1 if an input is not finite or
    t is not a rigid transform."""
    row = np.empty((1, 16))
    for i in range(4):
        if not copy_finite(t[i], row[0, 4 * i: 4 * i + 4]):
            return -1
    if not _is_rigid(t):
        return -1
    return _solve_rows_one(row, q_prev, split, par, out)


def solve_one(target: np.ndarray, q_prev: np.ndarray, split: Split = "eq9") -> np.ndarray | None:
    """q (6,) of one float64 target, a position (3,) or a pose (4, 4), and q_prev (6,).

    None if the target is unreachable or an input is not valid (NaN, not rigid): the batched
    path then gives NaN or says what is wrong.
    """
    out = np.empty(6)
    kernel = _solve_pose_one if target.ndim == 2 else _solve_position_one
    return out if kernel(target, q_prev, SPLITS[split], PARAMS, out) == 0 else None


def reason(code: int) -> str:
    """Text of an unreachable-target reason code returned by ``solve``."""
    return _REASONS[int(code)]


def raise_unreachable(code: np.ndarray, batch_shape: tuple[int, ...]) -> None:
    """Raise ``UnreachableError`` for the first unreachable target, naming the violated range."""
    bad = np.flatnonzero(code)
    if bad.size == 0:
        return
    first = bad[0]
    where = np.unravel_index(first, batch_shape) if batch_shape else ()
    raise UnreachableError(
        f"target {tuple(int(i) for i in where)} is unreachable: {reason(code[first])} "
        f"({bad.size} of {code.size} targets unreachable)"
    )
