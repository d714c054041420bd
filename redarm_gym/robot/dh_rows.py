"""The DH chain over a chunk of configurations at once, one joint at a time (structure of arrays).

A batch kernel that walks the chain configuration by configuration runs one lane of the CPU's
vector unit. Here a chunk of up to ``CHUNK`` configurations is laid out as rows of one scratch
array (``scratch``): the joint variables, their cosines and sines (``load_chunk``), and the
frame ^0_iT, 12 values per configuration (R row by row, then p [m]), with room to keep each
^0_iT (``save_frame``). Each step (``compose_rows``: ^0_{i-1}T -> ^0_iT in place) is then one
loop over the configurations of the chunk with no branch and no call, which the compiler
vectorises. Every step is ``dh_step.compose_kind`` (as ``compose_cs``) on the same numbers,
and the sines and cosines are ``trig.sin_cos``'s, so the results are the bits of the
one-configuration chain.

The loops live in functions of their own (not inlined): inlined into a larger kernel, numba's
loops over rows of one array are left scalar.
"""

from __future__ import annotations

import math

import numpy as np

from redarm_gym.robot.dh_step import ALPHA_OTHER, ALPHA_RIGHT, ALPHA_ZERO, alpha_kind, compose_kind
from redarm_gym.robot.kernel_cache import njit
from redarm_gym.robot.trig import POLY_RANGE, sin_cos_poly
from redarm_gym.robot.vec3 import dh_transform

N_JOINTS = 6
CHUNK = 128  # configurations per chunk: the scratch (N_ROWS x CHUNK) stays in the L2 cache
VAR = 0  # rows 0..5: joint variables q_i [rad or m]
COS = 6  # rows 6..11: cos theta_i
SIN = 12  # rows 12..17: sin theta_i
FRAME = 18  # rows 18..29: the current frame ^0_iT (R row by row, then p [m])
SAVED = 30  # rows SAVED + 12 (i - 1) .. + 11: ^0_iT, i = 1..6, as kept by ``save_frame``
N_ROWS = SAVED + 12 * N_JOINTS


@njit(fastmath=False, nogil=True, inline="always")
def saved_row(i: int) -> int:
    """The first row of ^0_iT (i = 1..6) kept by ``save_frame``."""
    return SAVED + 12 * (i - 1)


def scratch() -> np.ndarray:
    """The working rows of the chunk kernels (``N_ROWS``, ``CHUNK``)."""
    return np.empty((N_ROWS, CHUNK))


@njit(fastmath=False, nogil=True, _nrt=False)
def sin_cos_row(x: np.ndarray, s: np.ndarray, c: np.ndarray, m: int) -> None:
    """s[k], c[k] = sin, cos of x[k] [rad] for k < m: ``trig.sin_cos`` value for value."""
    beyond = False
    for k in range(m):
        sk, ck = sin_cos_poly(x[k])
        s[k] = sk
        c[k] = ck
        beyond |= abs(x[k]) > POLY_RANGE
    if beyond:  # rare: angles beyond the polynomial's range
        for k in range(m):
            if abs(x[k]) > POLY_RANGE:
                s[k] = math.sin(x[k])
                c[k] = math.cos(x[k])


@njit(fastmath=False, nogil=True, _nrt=False)
def load_chunk(q: np.ndarray, k0: int, k1: int, dh: np.ndarray, rows: np.ndarray) -> None:
    """Rows k0..k1-1 of q (N, 6) into the VAR rows of ``rows``, and the COS / SIN rows:
    ``dh_step.joint_cos_sin`` of each (dh: ``kinematics.DH_TABLE``)."""
    m = k1 - k0
    for k in range(m):
        for i in range(N_JOINTS):
            rows[VAR + i, k] = q[k0 + k, i]
    for i in range(N_JOINTS):
        if dh[i, 4] > 0.5:  # prismatic: the constant theta_i
            for k in range(m):
                rows[COS + i, k] = dh[i, 7]
                rows[SIN + i, k] = dh[i, 8]
        else:
            sin_cos_row(rows[VAR + i], rows[SIN + i], rows[COS + i], m)


@njit(fastmath=False, nogil=True, _nrt=False)
def _compose_rows(rows: np.ndarray, i: int, kind: int, a: float, ca: float, sa: float,
                  d_i: float, prismatic: bool, m: int) -> None:
    """``compose_rows`` with the table's values as scalars (loads from the table inside the
    loop could alias the stores: the loop would stay scalar)."""
    f0, f1, f2, f3 = rows[FRAME], rows[FRAME + 1], rows[FRAME + 2], rows[FRAME + 3]
    f4, f5, f6, f7 = rows[FRAME + 4], rows[FRAME + 5], rows[FRAME + 6], rows[FRAME + 7]
    f8, f9, f10, f11 = rows[FRAME + 8], rows[FRAME + 9], rows[FRAME + 10], rows[FRAME + 11]
    x, c, s = rows[VAR + i], rows[COS + i], rows[SIN + i]
    for k in range(m):
        d = x[k] if prismatic else d_i
        if i == 0:  # ^0_1T itself (``dh_step.first_frame``)
            g = dh_transform(a, ca, sa, d, c[k], s[k])
        else:
            g = compose_kind((f0[k], f1[k], f2[k], f3[k], f4[k], f5[k], f6[k], f7[k], f8[k],
                              f9[k], f10[k], f11[k]), kind, a, ca, sa, d, c[k], s[k])
        f0[k], f1[k], f2[k], f3[k] = g[0], g[1], g[2], g[3]
        f4[k], f5[k], f6[k], f7[k] = g[4], g[5], g[6], g[7]
        f8[k], f9[k], f10[k], f11[k] = g[8], g[9], g[10], g[11]


@njit(fastmath=False, nogil=True, _nrt=False, inline="always")
def compose_rows(rows: np.ndarray, i: int, dh_row: np.ndarray, m: int) -> None:
    """The FRAME rows ^0_iT -> ^0_{i+1}T for the first m configurations of the chunk; joint i
    is 0-based, dh_row its row of ``kinematics.DH_TABLE``."""
    a, ca, sa, d, prismatic = dh_row[0], dh_row[5], dh_row[6], dh_row[2], dh_row[4] > 0.5
    kind = alpha_kind(ca, sa)  # a constant per loop: one loop each, no branch inside
    if kind == ALPHA_ZERO:
        _compose_rows(rows, i, ALPHA_ZERO, a, ca, sa, d, prismatic, m)
    elif kind == ALPHA_RIGHT:
        _compose_rows(rows, i, ALPHA_RIGHT, a, ca, sa, d, prismatic, m)
    else:
        _compose_rows(rows, i, ALPHA_OTHER, a, ca, sa, d, prismatic, m)


@njit(fastmath=False, nogil=True, _nrt=False)
def save_frame(rows: np.ndarray, i: int, m: int) -> None:
    """Keep the FRAME rows, ^0_iT (i = 1..6), of the first m configurations at ``saved_row``."""
    r = saved_row(i)
    for j in range(12):
        src, dst = rows[FRAME + j], rows[r + j]
        for k in range(m):
            dst[k] = src[k]
