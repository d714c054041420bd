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
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from redarm_gym.robot.errors import UnreachableError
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


def wrap(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to [-pi, pi) [rad]."""
    return (a + math.pi) % (2 * math.pi) - math.pi


def split_eq9(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (9): d3, d4 [m] of S = d3 + d4 [m]; above 7.325 m d3 = 2.625 m and d4 takes the rest."""
    frac = (np.minimum(s, S_RULE_MAX) - S_INITIAL) / (S_RULE_MAX - S_RULE_MIN)
    d3 = D3_INITIAL + frac * D3_TRAVEL
    d4 = D4_INITIAL + frac * D4_TRAVEL + np.maximum(s - S_RULE_MAX, 0.0)
    return d3, d4


def split_min_change(s: np.ndarray, d3_prev: np.ndarray, d4_prev: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Share S - (d3_prev + d4_prev) in the ratio 2300:1750, overflow at a limit to the other."""
    ds = s - (d3_prev + d4_prev)
    d3 = np.clip(d3_prev + ds * D3_TRAVEL / (D3_TRAVEL + D4_TRAVEL), LOWER[2], UPPER[2])
    d4 = np.clip(s - d3, LOWER[3], UPPER[3])
    d3 = s - d4
    return d3, d4


def _theta1(p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """theta1 [rad] (Eq. 4), rho [m] and a reason code per target position p (N, 3)."""
    r2 = p[:, 0] ** 2 + p[:, 1] ** 2 - D2**2
    code = np.where(r2 < 0.0, 1, 0)
    rho = np.sqrt(np.maximum(r2, 0.0))
    th1 = np.arctan2(p[:, 1], p[:, 0]) - np.arctan2(D2, rho)
    code = np.where((code == 0) & ((th1 < LOWER[0] - _EPS) | (th1 > UPPER[0] + _EPS)), 2, code)
    return np.clip(th1, LOWER[0], UPPER[0]), rho, code


def _theta5_interval(r: np.ndarray, beta: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                                 np.ndarray]:
    """Feasible theta5 interval [lo, hi] [rad] for |w| = r and beta = atan2(-rho, -z); a code."""
    inf = np.full_like(r, np.inf)
    # S(theta5) increases with theta5: S >= S_MIN gives a lower bound, S <= S_MAX an upper one.
    c_at_min = (r**2 - S_MIN**2 - L6**2) / (2 * S_MIN * L6)
    c_at_max = (r**2 - S_MAX**2 - L6**2) / (2 * S_MAX * L6)
    lo_s = np.where(c_at_min < -1.0, inf, np.arccos(np.clip(c_at_min, -1.0, 1.0)))
    hi_s = np.where(c_at_max > 1.0, -inf, np.arccos(np.clip(c_at_max, -1.0, 1.0)))
    # phi = beta - theta2 = asin(L6 s5 / r) increases with theta5, up to phi_max = asin(L6 / r).
    phi_max = np.arcsin(np.clip(L6 / r, 0.0, 1.0))
    phi_lo, phi_hi = beta - UPPER[1], beta - LOWER[1]

    def sin_to_t5(phi: np.ndarray) -> np.ndarray:  # theta5 at which beta - theta2 = phi
        return np.arcsin(np.clip(r * np.sin(phi) / L6, 0.0, 1.0))

    lo_2 = np.where(phi_lo <= 0.0, 0.0, np.where(phi_lo > phi_max, inf, sin_to_t5(phi_lo)))
    hi_2 = np.where(phi_hi < 0.0, -inf, np.where(phi_hi >= phi_max, np.pi / 2, sin_to_t5(phi_hi)))
    lo = np.maximum(np.maximum(lo_s, lo_2), LOWER[4])
    hi = np.minimum(np.minimum(hi_s, hi_2), UPPER[4])
    code = np.zeros(r.shape, dtype=int)
    code = np.where(lo > hi + _EPS, 6, code)
    code = np.where(np.maximum(lo_2, LOWER[4]) > np.minimum(hi_2, UPPER[4]) + _EPS, 4, code)
    code = np.where(np.maximum(lo_s, LOWER[4]) > np.minimum(hi_s, UPPER[4]) + _EPS, 3, code)
    lo = np.where(code == 0, lo, 0.0)  # keep unreachable rows finite (they are flagged)
    return lo, np.where(code == 0, np.maximum(hi, lo), 0.0), code


def _position_branch(rho: np.ndarray, z: np.ndarray, t5_pref: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """theta2, S, theta5 and a code for in-plane targets (rho, z), theta5 nearest ``t5_pref``."""
    r = np.hypot(rho, z)
    beta = np.arctan2(-rho, -z)
    lo, hi, code = _theta5_interval(r, beta)
    t5 = np.clip(t5_pref, lo, hi)
    c5, s5 = np.cos(t5), np.sin(t5)
    s = -L6 * c5 + np.sqrt(np.maximum(r**2 - (L6 * s5) ** 2, 0.0))  # Eq. (8), positive root
    t2 = wrap(beta - np.arctan2(L6 * s5, s + L6 * c5))
    return t2, s, t5, code


def _pose_branch(rho: np.ndarray, z: np.ndarray, th1: np.ndarray, rot: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """theta2, S, theta5, theta6 (principal) and a code for full poses."""
    c1, s1 = np.cos(th1), np.sin(th1)
    t25 = np.arctan2(c1 * rot[:, 0, 2] + s1 * rot[:, 1, 2], rot[:, 2, 2])
    s25, c25 = np.sin(t25), np.cos(t25)
    # w + L6 e(theta25) = -S e(theta2)
    bx, bz = rho + L6 * s25, z + L6 * c25
    s = np.hypot(bx, bz)
    t2 = np.arctan2(-bx, -bz)
    t5 = wrap(t25 - t2)
    t6 = np.arctan2(-s1 * rot[:, 0, 0] + c1 * rot[:, 1, 0],
                    c25 * (c1 * rot[:, 0, 0] + s1 * rot[:, 1, 0]) - s25 * rot[:, 2, 0])
    # the tool z axis must lie in the boom plane: its component along (-s1, c1, 0) vanishes
    off_plane = np.abs(-s1 * rot[:, 0, 2] + c1 * rot[:, 1, 2]) > 1e-8
    code = np.zeros(rho.shape, dtype=int)
    code = np.where((t5 < LOWER[4] - 1e-9) | (t5 > UPPER[4] + 1e-9), 5, code)
    code = np.where((t2 < LOWER[1] - 1e-9) | (t2 > UPPER[1] + 1e-9), 4, code)
    code = np.where((s < S_MIN - 1e-9) | (s > S_MAX + 1e-9), 3, code)
    code = np.where(off_plane, 7, code)
    return t2, s, t5, t6, code


def _nearest_branch(t6: np.ndarray, t6_prev: np.ndarray) -> np.ndarray:
    """theta6 + 2 pi k nearest t6_prev inside [-2 pi, 2 pi] [rad]."""
    k = np.round((t6_prev - t6) / (2 * math.pi))
    out = t6 + 2 * math.pi * k
    out = np.where(out > UPPER[5], out - 2 * math.pi, out)
    return np.where(out < LOWER[5], out + 2 * math.pi, out)


def solve(target: np.ndarray, q_prev: np.ndarray, split: Split = "eq9"
          ) -> tuple[np.ndarray, np.ndarray]:
    """IK of validated targets: positions (N, 3) or poses (N, 4, 4), q_prev (N, 6).

    Returns q (N, 6) and a reason code per target (0 = reachable, see ``reason``); rows with a
    non-zero code are not meaningful.
    """
    is_pose = target.ndim == 3
    p = target[:, :3, 3] if is_pose else target
    th1, rho, code = _theta1(p)
    z = p[:, 2] - D1
    if is_pose:
        t2, s, t5, t6, code_b = _pose_branch(rho, z, th1, target)
        t6 = _nearest_branch(t6, q_prev[:, 5])
    else:
        t2, s, t5, code_b = _position_branch(rho, z, q_prev[:, 4])
        t6 = q_prev[:, 5].copy()
    code = np.where(code == 0, code_b, code)
    s = np.clip(s, S_MIN, S_MAX)
    if split == "eq9":
        d3, d4 = split_eq9(s)
    elif split == "min_change":
        d3, d4 = split_min_change(s, q_prev[:, 2], q_prev[:, 3])
    else:
        raise ValueError(f"split must be 'eq9' or 'min_change', got {split!r}")
    q = np.stack([th1, t2, d3, d4, t5, t6], axis=-1)
    return np.clip(q, LOWER, UPPER), code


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
