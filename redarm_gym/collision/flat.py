"""One-configuration queries with every array in two flat buffers (``pack``, ``query_flat``).

Calling a compiled kernel from Python converts each array argument (about as long as the
query itself for the two dozen arrays of ``kernel.query_kernel``). ``pack`` copies the arm,
the static obstacles, the margin and room for the working arrays into one float64 and one
int64 buffer; ``query_flat`` cuts them back into views, without allocating or reference
counting, and runs ``kernel.query_core`` on one configuration.

A packed pair holds its own working arrays: one call at a time per pair (the kernels hold
the GIL, so threads are serialised).
"""
from __future__ import annotations

import math

import numpy as np

from redarm_gym.collision.kernel import (
    ArmArrays,
    ObstacleArrays,
    _njit,
    cut_scratch,
    query_core,
    scratch_size,
)
from redarm_gym.collision.views import cut, cut1, view

_HEADER = 8  # ints: capsules, floor capsules, self pairs, obstacles, DH rows, hierarchy, 0, 0


def pack(arm: ArmArrays, obs: ObstacleArrays, centers: np.ndarray, margin: float,
         use_tree: bool) -> tuple[np.ndarray, np.ndarray]:
    """(float64 buffer, int64 buffer) of the arm, M obstacles with centres (1, M, 3) [m],
    ``margin`` [m] and the hierarchy flag, for ``query_flat``."""
    n_caps, n_obs = arm.cap_link.shape[0], obs.kind.shape[0]
    n_arm_nodes, n_obs_nodes = arm.tree_child.shape[0], obs.tree_child.shape[0]
    header = np.array([n_caps, arm.floor_caps.shape[0], arm.self_pairs.shape[0], n_obs,
                       arm.dh.shape[0], int(use_tree), 0, 0], dtype=np.int64)
    floats = (arm.dh, arm.cap_local, arm.cap_r, arm.walls, obs.rot, obs.half, obs.ext, centers,
              np.array([margin]),  # then the working arrays, the answer and the configuration
              np.empty(scratch_size(n_caps, n_arm_nodes, n_obs_nodes, n_obs) + 7))
    ints = (header, arm.cap_link, arm.floor_caps, arm.self_pairs, arm.tree_child, arm.tree_prim,
            obs.kind, obs.tree_child, obs.tree_prim,
            np.empty(2 * (n_arm_nodes + n_obs_nodes + 8), dtype=np.int64))
    return (np.concatenate([np.ravel(a).astype(np.float64) for a in floats]),
            np.concatenate([np.ravel(a).astype(np.int64) for a in ints]))


@_njit(_nrt=False)
def query_flat(floats: np.ndarray, ints: np.ndarray, mode: int, counters: np.ndarray,
               q: np.ndarray) -> float:
    """``kernel.query_kernel`` of one configuration q (6,) (any strides) among the buffers of
    ``pack``; NaN if q has a NaN or inf entry (nothing evaluated)."""
    n_caps, n_floor, n_pairs, n_obs, n_dh = ints[0], ints[1], ints[2], ints[3], ints[4]
    use_tree = ints[5] != 0
    n_arm_nodes = max(2 * n_caps - 1, 1)
    n_obs_nodes = max(2 * n_obs - 1, 1)
    dh, at = cut(floats, 0, n_dh, 9)
    cap_local, at = cut(floats, at, n_caps, 6)
    cap_r, at = cut1(floats, at, n_caps)
    walls, at = cut(floats, at, 2, 3)
    rot = view(floats, at, (n_obs, 3, 3))
    at += 9 * n_obs
    half, at = cut(floats, at, n_obs, 3)
    ext, at = cut(floats, at, n_obs, 3)
    centers = view(floats, at, (1, n_obs, 3))
    at += 3 * n_obs
    margin = floats[at]
    at += 1
    cap_link, at_int = cut1(ints, _HEADER, n_caps)
    floor_caps, at_int = cut1(ints, at_int, n_floor)
    self_pairs, at_int = cut(ints, at_int, n_pairs, 2)
    a_child, at_int = cut(ints, at_int, n_arm_nodes, 2)
    a_prim, at_int = cut1(ints, at_int, n_arm_nodes)
    kind, at_int = cut1(ints, at_int, n_obs)
    o_child, at_int = cut(ints, at_int, n_obs_nodes, 2)
    o_prim, at_int = cut1(ints, at_int, n_obs_nodes)
    work, at = cut_scratch(floats, at, ints, at_int, n_caps, n_arm_nodes, n_obs_nodes, n_obs)
    out = view(floats, at, (1,))
    q2d = view(floats, at + 1, (1, 6))
    for j in range(6):
        if not math.isfinite(q[j]):
            return math.nan
        q2d[0, j] = q[j]
    arm = ArmArrays(dh, cap_link, cap_local, cap_r, floor_caps, self_pairs, a_child, a_prim,
                    walls)
    obs = ObstacleArrays(kind, rot, half, ext, o_child, o_prim)
    query_core(q2d, arm, obs, centers, margin, mode, use_tree, out, counters, work, out[:0])
    return out[0]
