"""Capsule placement: the arm's capsules in the world frame for configurations q.

``place_capsules`` walks the DH chain of one configuration (``robot.dh_step``), ``place_chunk``
a chunk of configurations at once as rows (``robot.dh_rows``, vectorised) with the same bits.
"""
from __future__ import annotations

import numpy as np

from redarm_gym.collision.kernel_base import njit as _njit
from redarm_gym.robot.dh_rows import FRAME, compose_rows, load_chunk
from redarm_gym.robot.dh_step import IDENTITY, compose, first_frame


@_njit(inline="always")
def place_capsules(q: np.ndarray, dh: np.ndarray, cap_link: np.ndarray, cap_local: np.ndarray,
                   world: np.ndarray) -> None:
    """World endpoints (C, 6) = (p0, p1) [m] of the capsules for one configuration q (6,).

    Walks the chain with ``robot.dh_step`` (Eq. (1), the robot's DH table); ``place_chunk``
    gives the same bits for many configurations at once. Capsules must be sorted by link.
    """
    f = IDENTITY
    n_caps = cap_link.shape[0]
    c = 0
    for link in range(dh.shape[0] + 1):
        if link == 1:
            f = first_frame(dh[0], q[0])
        elif link > 1:
            f = compose(f, dh[link - 1], q[link - 1])
        while c < n_caps and cap_link[c] == link:
            for e in range(2):
                x, y, z = cap_local[c, 3 * e], cap_local[c, 3 * e + 1], cap_local[c, 3 * e + 2]
                world[c, 3 * e] = f[0] * x + f[1] * y + f[2] * z + f[9]
                world[c, 3 * e + 1] = f[3] * x + f[4] * y + f[5] * z + f[10]
                world[c, 3 * e + 2] = f[6] * x + f[7] * y + f[8] * z + f[11]
            c += 1


@_njit()
def place_capsules_batch(q: np.ndarray, dh: np.ndarray, cap_link: np.ndarray,
                         cap_local: np.ndarray, world: np.ndarray) -> None:
    """``place_capsules`` for every configuration of q (N, 6) into world (N, C, 6)."""
    for k in range(q.shape[0]):
        place_capsules(q[k], dh, cap_link, cap_local, world[k])


@_njit(_nrt=False)
def _endpoint_rows(chain: np.ndarray, x: float, y: float, z: float, ox: np.ndarray,
                   oy: np.ndarray, oz: np.ndarray, m: int) -> None:
    """World point (ox, oy, oz)[k] [m] of the link point (x, y, z) [m] under the frame in the
    FRAME rows of ``chain`` (``robot.dh_rows``), for the first m configurations."""
    f0, f1, f2, f3 = chain[FRAME], chain[FRAME + 1], chain[FRAME + 2], chain[FRAME + 3]
    f4, f5, f6, f7 = chain[FRAME + 4], chain[FRAME + 5], chain[FRAME + 6], chain[FRAME + 7]
    f8, f9, f10, f11 = chain[FRAME + 8], chain[FRAME + 9], chain[FRAME + 10], chain[FRAME + 11]
    for k in range(m):
        ox[k] = f0[k] * x + f1[k] * y + f2[k] * z + f9[k]
        oy[k] = f3[k] * x + f4[k] * y + f5[k] * z + f10[k]
        oz[k] = f6[k] * x + f7[k] * y + f8[k] * z + f11[k]


@_njit(_nrt=False)
def place_chunk(q: np.ndarray, k0: int, k1: int, dh: np.ndarray, cap_link: np.ndarray,
                cap_local: np.ndarray, chain: np.ndarray, placed: np.ndarray) -> None:
    """``place_capsules`` for rows k0..k1-1 of q (N, 6) at once (vectorised): endpoint
    coordinate j of capsule c of configuration k into placed[6 c + j, k - k0]. chain is a
    ``robot.dh_rows.scratch()``."""
    m = k1 - k0
    load_chunk(q, k0, k1, dh, chain)
    n_caps = cap_link.shape[0]
    c = 0
    for link in range(dh.shape[0] + 1):
        if link > 0:
            compose_rows(chain, link - 1, dh[link - 1], m)
        while c < n_caps and cap_link[c] == link:
            for e in range(2):
                x, y, z = cap_local[c, 3 * e], cap_local[c, 3 * e + 1], cap_local[c, 3 * e + 2]
                r = 6 * c + 3 * e
                if link == 0:  # the identity frame, as ``place_capsules`` applies it
                    i0, i1, i2, i9 = IDENTITY[0], IDENTITY[1], IDENTITY[2], IDENTITY[9]
                    i3, i4, i5, i10 = IDENTITY[3], IDENTITY[4], IDENTITY[5], IDENTITY[10]
                    i6, i7, i8, i11 = IDENTITY[6], IDENTITY[7], IDENTITY[8], IDENTITY[11]
                    for k in range(m):
                        placed[r, k] = i0 * x + i1 * y + i2 * z + i9
                        placed[r + 1, k] = i3 * x + i4 * y + i5 * z + i10
                        placed[r + 2, k] = i6 * x + i7 * y + i8 * z + i11
                else:
                    _endpoint_rows(chain, x, y, z, placed[r], placed[r + 1], placed[r + 2], m)
            c += 1


@_njit(inline="always")
def capsule_midpoint(world: np.ndarray, c: int, mid: np.ndarray) -> float:
    """Write capsule c's segment midpoint into ``mid[c]`` [m]; return its half length squared
    [m^2]."""
    hx = 0.5 * (world[c, 3] - world[c, 0])
    hy = 0.5 * (world[c, 4] - world[c, 1])
    hz = 0.5 * (world[c, 5] - world[c, 2])
    mid[c, 0] = world[c, 0] + hx
    mid[c, 1] = world[c, 1] + hy
    mid[c, 2] = world[c, 2] + hz
    return hx * hx + hy * hy + hz * hz
