"""The Newton-Euler recursion over a chunk of states at once, one link at a time (``dynamics``).

As ``dh_rows`` does for the DH chain: the states of up to ``dh_rows.CHUNK`` configurations are
rows of one scratch array (``scratch``): q and its cosines and sines (``dh_rows.load_chunk``),
qd, qdd, the motion (w, wd, vd) of the current link, each link's inertial force and moment, the
wrench passed inward and tau. Each link's step is one loop over the chunk with no branch and no
call (the compiler vectorises it), through ``rnea_step``'s functions in the order of the
one-state kernel: the same bits.
"""

from __future__ import annotations

import numpy as np

from redarm_gym.robot.dh_rows import CHUNK, COS, N_JOINTS, SIN, VAR, load_chunk
from redarm_gym.robot.kernel_cache import njit
from redarm_gym.robot.rnea_step import Vec9, add_link_wrench, child_wrench, link_motion, link_wrench
from redarm_gym.robot.vec3 import dh_transform

QD = 18  # rows 18..23: joint rates [rad/s or m/s]
QDD = 24  # rows 24..29: joint accelerations
STATE = 30  # rows 30..38: w, wd, vd of the current link (``rnea_step.link_motion``)
WRENCH = 39  # rows 39 + 6 i ..: F, N of link i at its CoM (``rnea_step.link_wrench``)
FN = WRENCH + 6 * N_JOINTS  # 6 rows: f, n passed inward
TAU = FN + 6  # rows TAU + i: tau_i
N_ROWS = TAU + N_JOINTS


def scratch() -> np.ndarray:
    """The working rows of ``rnea_kernel`` (``N_ROWS``, ``dh_rows.CHUNK``)."""
    return np.empty((N_ROWS, CHUNK))


@njit(fastmath=False, nogil=True, _nrt=False)
def _motion_rows(rows: np.ndarray, i: int, a: float, ca: float, sa: float, d_i: float,
                 prismatic: bool, m: int) -> None:
    """STATE rows of link i -> of link i+1 for the first m states (joint i 0-based, its table
    values as scalars)."""
    x, c, s, qd, qdd = rows[VAR + i], rows[COS + i], rows[SIN + i], rows[QD + i], rows[QDD + i]
    s0, s1, s2 = rows[STATE], rows[STATE + 1], rows[STATE + 2]
    s3, s4, s5 = rows[STATE + 3], rows[STATE + 4], rows[STATE + 5]
    s6, s7, s8 = rows[STATE + 6], rows[STATE + 7], rows[STATE + 8]
    for k in range(m):
        d = x[k] if prismatic else d_i
        r = dh_transform(a, ca, sa, d, c[k], s[k])
        st = link_motion((s0[k], s1[k], s2[k], s3[k], s4[k], s5[k], s6[k], s7[k], s8[k]),
                         (r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8]), r[9], r[10],
                         r[11], qd[k], qdd[k], prismatic)
        s0[k], s1[k], s2[k], s3[k], s4[k], s5[k] = st[0], st[1], st[2], st[3], st[4], st[5]
        s6[k], s7[k], s8[k] = st[6], st[7], st[8]


@njit(fastmath=False, nogil=True, _nrt=False)
def _wrench_rows(rows: np.ndarray, i: int, gx: float, gy: float, gz: float, mass: float,
                 inertia: Vec9, m: int) -> None:
    """WRENCH rows of link i (0-based) from its STATE rows, for the first m states; CoM [m],
    mass [kg], inertia [kg m^2] as scalars. A loop of its own: with ``_motion_rows`` in one loop
    it touches too many rows for the compiler to vectorise."""
    s0, s1, s2 = rows[STATE], rows[STATE + 1], rows[STATE + 2]
    s3, s4, s5 = rows[STATE + 3], rows[STATE + 4], rows[STATE + 5]
    s6, s7, s8 = rows[STATE + 6], rows[STATE + 7], rows[STATE + 8]
    o = WRENCH + 6 * i
    w0, w1, w2 = rows[o], rows[o + 1], rows[o + 2]
    w3, w4, w5 = rows[o + 3], rows[o + 4], rows[o + 5]
    for k in range(m):
        wr = link_wrench((s0[k], s1[k], s2[k], s3[k], s4[k], s5[k], s6[k], s7[k], s8[k]), gx,
                         gy, gz, mass, inertia)
        w0[k], w1[k], w2[k], w3[k], w4[k], w5[k] = wr[0], wr[1], wr[2], wr[3], wr[4], wr[5]


@njit(fastmath=False, nogil=True, _nrt=False)
def _inward_rows(rows: np.ndarray, i: int, has_child: bool, a: float, ca: float, sa: float,
                 d_c: float, child_prismatic: bool, gx: float, gy: float, gz: float,
                 prismatic: bool, m: int) -> None:
    """FN rows: the wrench on link i+1 (if ``has_child``; its table values a .. child_prismatic)
    -> on link i, and tau_i into row TAU + i, for the first m states."""
    j = i + 1 if has_child else i
    x, c, s = rows[VAR + j], rows[COS + j], rows[SIN + j]
    f0, f1, f2 = rows[FN], rows[FN + 1], rows[FN + 2]
    f3, f4, f5 = rows[FN + 3], rows[FN + 4], rows[FN + 5]
    o = WRENCH + 6 * i
    w0, w1, w2 = rows[o], rows[o + 1], rows[o + 2]
    w3, w4, w5 = rows[o + 3], rows[o + 4], rows[o + 5]
    tau = rows[TAU + i]
    for k in range(m):
        fn = (f0[k], f1[k], f2[k], f3[k], f4[k], f5[k])
        if has_child:
            d = x[k] if child_prismatic else d_c
            r = dh_transform(a, ca, sa, d, c[k], s[k])
            fn = child_wrench(fn, (r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8]), r[9],
                              r[10], r[11])
        fn = add_link_wrench(fn, (w0[k], w1[k], w2[k], w3[k], w4[k], w5[k]), gx, gy, gz)
        f0[k], f1[k], f2[k], f3[k], f4[k], f5[k] = fn[0], fn[1], fn[2], fn[3], fn[4], fn[5]
        tau[k] = fn[2] if prismatic else fn[5]


@njit(fastmath=False, nogil=True, _nrt=False)
def rnea_kernel(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, gravity: np.ndarray,
                dh: np.ndarray, mass: np.ndarray, com: np.ndarray, inertia: np.ndarray,
                rows: np.ndarray, out: np.ndarray) -> None:
    """tau (N, 6) of (q, qd, qdd) rows (N, 6) into out; gravity (3,) in the base frame; the
    model as in ``dynamics``; rows is ``scratch()``."""
    n, chunk, nj = q.shape[0], rows.shape[1], dh.shape[0]
    for k0 in range(0, n, chunk):
        k1 = min(k0 + chunk, n)
        m = k1 - k0
        load_chunk(q, k0, k1, dh, rows)
        for k in range(m):
            for i in range(nj):
                rows[QD + i, k] = qd[k0 + k, i]
                rows[QDD + i, k] = qdd[k0 + k, i]
        for j in range(9):  # w = wd = 0, vd = -g at the base
            v = -gravity[j - 6] if j >= 6 else 0.0
            for k in range(m):
                rows[STATE + j, k] = v
        for i in range(nj):
            _motion_rows(rows, i, dh[i, 0], dh[i, 5], dh[i, 6], dh[i, 2], dh[i, 4] > 0.5, m)
            ic = inertia[i]
            _wrench_rows(rows, i, com[i, 0], com[i, 1], com[i, 2], mass[i],
                         (ic[0, 0], ic[0, 1], ic[0, 2], ic[1, 0], ic[1, 1], ic[1, 2], ic[2, 0],
                          ic[2, 1], ic[2, 2]), m)
        for j in range(6):
            for k in range(m):
                rows[FN + j, k] = 0.0
        for i in range(nj - 1, -1, -1):
            c = min(i + 1, nj - 1)
            _inward_rows(rows, i, i < nj - 1, dh[c, 0], dh[c, 5], dh[c, 6], dh[c, 2],
                         dh[c, 4] > 0.5, com[i, 0], com[i, 1], com[i, 2], dh[i, 4] > 0.5, m)
        for k in range(m):
            for i in range(nj):
                out[k0 + k, i] = rows[TAU + i, k]
