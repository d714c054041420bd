"""TOPP-RA's reachability recursion on canonical linear stage constraints (numba kernels).

The problem (Pham & Pham, "A new approach to time-optimal path parameterization based on
reachability analysis", 2018) in the state x = sd^2 and control u = sdd over gridpoints
s_0 < ... < s_N with steps D_i = s_{i+1} - s_i: stage i (0 <= i < N) allows the pairs (u, x) with

    A[i, k] u + B[i, k] x + C[i, k] <= 0   for every row k,      0 <= x <= x_max[i],

and moves to x_{i+1} = x_i + 2 D_i u_i. Motion is rest to rest (x_0 = x_N = 0).

1. Backward pass: the controllable sets K_N = [0, 0] and, for i = N-1 .. 0,
   K_i = [min x, max x] over the stage's pairs with x + 2 D_i u in K_{i+1}: two linear
   programs in two variables each.
2. Forward pass: from x_0 = 0, the largest u keeping x_i + 2 D_i u in K_{i+1} (one variable);
   the next state is lowered by ``PULL_IN_ABS`` or by ``PULL_IN`` of itself, whichever is less,
   and clipped to K_{i+1}; a stage whose one-variable problem is infeasible by rounding is
   retried with x_i lowered likewise (``RETRY_LOWER``, at most ``RETRIES`` times). toppra's
   forward pass does the same, so the two agree to rounding.

The two-variable programs are solved by an incremental (Seidel-style, in fixed order) method:
the optimum of the rows so far is kept; a row it violates moves the optimum onto that row's
boundary line, where a one-variable program over the earlier rows finds it. Exact up to the
rounding tolerances below; the stage has only a few dozen rows.
"""

from __future__ import annotations

import math

import numba
import numpy as np

FEASIBLE_SLACK = 1e-10  # a row value below this counts as satisfied
PARALLEL = 1e-12  # |row normal . line direction| below this (relative) counts as parallel
BOX = 1e8  # |u| <= BOX and x <= BOX on every stage: the programs are bounded
PULL_IN_ABS = 1e-8  # each forward step's end state is lowered by this [x units] ...
PULL_IN = 1e-4  # ... or by this share of itself, whichever is less (keeps it inside K_{i+1})
RETRIES = 10  # forward-pass retries of a stage with a lowered state ...
RETRY_LOWER = 1e-3  # ... each lowering it by this share or by PULL_IN_ABS, whichever is less
START_SLACK = 1e-5  # x_0 = 0 may lie this far outside K_0

OK = 0
UNCONTROLLABLE = 1  # the backward pass found an empty controllable set (at ``stage``)
FORWARD_FAILED = 2  # the forward pass could not continue (at ``stage``)


@numba.njit(cache=True)
def _stage_rows(A: np.ndarray, B: np.ndarray, C: np.ndarray, x_max: np.ndarray,
                deltas: np.ndarray, i: int, k_lo: float, k_hi: float,
                ra: np.ndarray, rb: np.ndarray, rc: np.ndarray) -> None:
    """Fill (ra, rb, rc) with stage i's rows: the box, the two rows of x + 2 D_i u in
    [k_lo, k_hi], then the constraint rows."""
    m = A.shape[1]
    two_d = 2.0 * deltas[i]
    x_hi = min(x_max[i], BOX)
    box = ((1.0, 0.0, -BOX), (-1.0, 0.0, -BOX), (0.0, 1.0, -x_hi), (0.0, -1.0, 0.0),
           (two_d, 1.0, -k_hi), (-two_d, -1.0, k_lo))
    for j in range(6):
        ra[j], rb[j], rc[j] = box[j]
    for k in range(m):
        ra[6 + k], rb[6 + k], rc[6 + k] = A[i, k], B[i, k], C[i, k]


@numba.njit(cache=True)
def lp2_max(cu: float, cx: float, ra: np.ndarray, rb: np.ndarray, rc: np.ndarray,
            n: int) -> tuple[bool, float, float]:
    """max cu u + cx x subject to ra[k] u + rb[k] x + rc[k] <= 0 (k < n).

    Rows 0..3 must be a box (u <= U, -u <= U, x <= X, -x <= -X0) with U, X finite, so the
    program is bounded. Returns (feasible, u, x) with (u, x) an optimum (any one of them if
    the optimum is not unique; the optimal value is)."""
    u = -rc[0] if cu > 0.0 else rc[1]
    x = -rc[2] if cx > 0.0 else rc[3]
    for k in range(4, n):
        a, b, c = ra[k], rb[k], rc[k]
        if a * u + b * x + c <= FEASIBLE_SLACK:
            continue
        norm = math.sqrt(a * a + b * b)
        if norm == 0.0:
            return False, u, x  # 0 <= -c < 0
        # the new optimum lies on a u + b x + c = 0: p(t) = p0 + t d, |d| = 1
        pu, px = -a * c / norm**2, -b * c / norm**2
        du, dx = -b / norm, a / norm
        t_lo, t_hi = -np.inf, np.inf
        for j in range(k):
            den = ra[j] * du + rb[j] * dx  # row j along the line: den t <= rhs
            rhs = -(ra[j] * pu + rb[j] * px + rc[j])
            if abs(den) <= PARALLEL * (abs(ra[j]) + abs(rb[j])):
                if rhs < -FEASIBLE_SLACK:
                    return False, u, x  # parallel to the line and excluding it
            elif den > 0.0:
                t_hi = min(t_hi, rhs / den)
            else:
                t_lo = max(t_lo, rhs / den)
        if t_lo > t_hi + FEASIBLE_SLACK:
            return False, u, x
        t = t_hi if cu * du + cx * dx > 0.0 else min(t_lo, t_hi)
        u, x = pu + t * du, px + t * dx
    return True, u, x


@numba.njit(cache=True)
def _max_control(x: float, ra: np.ndarray, rb: np.ndarray, rc: np.ndarray,
                 n: int) -> tuple[bool, float]:
    """max u subject to ra[k] u + rb[k] x + rc[k] <= 0 (k < n) at the given state x."""
    lo, hi = -np.inf, np.inf
    for k in range(n):
        rhs = -(rb[k] * x + rc[k])
        if abs(ra[k]) <= PARALLEL * (abs(rb[k]) + 1.0):
            if rhs < -FEASIBLE_SLACK:
                return False, 0.0
        elif ra[k] > 0.0:
            hi = min(hi, rhs / ra[k])
        else:
            lo = max(lo, rhs / ra[k])
    return lo <= hi, hi


@numba.njit(cache=True)
def controllable_sets(A: np.ndarray, B: np.ndarray, C: np.ndarray, x_max: np.ndarray,
                      deltas: np.ndarray) -> tuple[int, int, np.ndarray]:
    """Backward pass: (status, stage, K (N+1, 2)); status UNCONTROLLABLE names the stage."""
    n_stages, m = A.shape
    K = np.zeros((n_stages + 1, 2))
    ra, rb, rc = np.empty(m + 6), np.empty(m + 6), np.empty(m + 6)
    for i in range(n_stages - 1, -1, -1):
        _stage_rows(A, B, C, x_max, deltas, i, K[i + 1, 0], K[i + 1, 1], ra, rb, rc)
        ok_hi, _, x_hi = lp2_max(0.0, 1.0, ra, rb, rc, m + 6)
        ok_lo, _, x_lo = lp2_max(0.0, -1.0, ra, rb, rc, m + 6)
        if not (ok_hi and ok_lo):
            return UNCONTROLLABLE, i, K
        K[i, 0], K[i, 1] = max(x_lo, 0.0), x_hi
    return OK, -1, K


@numba.njit(cache=True)
def forward_pass(A: np.ndarray, B: np.ndarray, C: np.ndarray, x_max: np.ndarray,
                 deltas: np.ndarray, K: np.ndarray) -> tuple[int, int, np.ndarray]:
    """Forward pass from rest: (status, stage, x (N+1,)), x = sd^2 at every gridpoint."""
    n_stages, m = A.shape
    xs = np.zeros(n_stages + 1)
    ra, rb, rc = np.empty(m + 6), np.empty(m + 6), np.empty(m + 6)
    if START_SLACK < K[0, 0]:
        return FORWARD_FAILED, 0, xs
    for i in range(n_stages):
        _stage_rows(A, B, C, x_max, deltas, i, K[i + 1, 0], K[i + 1, 1], ra, rb, rc)
        ok, u = False, 0.0
        for _ in range(RETRIES + 1):
            ok, u = _max_control(xs[i], ra, rb, rc, m + 6)
            if ok:
                break
            xs[i] = max(xs[i] - PULL_IN_ABS, (1.0 - RETRY_LOWER) * xs[i])
        if not ok:
            return FORWARD_FAILED, i, xs
        x_next = xs[i] + 2.0 * deltas[i] * u
        x_next = max(x_next - PULL_IN_ABS, (1.0 - PULL_IN) * x_next)
        xs[i + 1] = min(K[i + 1, 1], max(K[i + 1, 0], x_next))
    return OK, -1, xs
