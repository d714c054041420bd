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
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic
from numba.np.arrayobj import make_array, populate_array

from redarm_gym.collision.kernel import ArmArrays, ObstacleArrays, Scratch, _njit, query_core

_HEADER = 8  # ints: capsules, floor capsules, self pairs, obstacles, DH rows, hierarchy, 0, 0


def _scratch_size(n_caps: int, n_arm_nodes: int, n_obs: int, n_obs_nodes: int) -> int:
    """Floats of the working arrays (``kernel.scratch``), the configuration and the answer."""
    return 7 + 16 * n_caps + 6 * (n_arm_nodes + max(n_obs_nodes, 1) + max(n_obs, 1))


def pack(arm: ArmArrays, obs: ObstacleArrays, centers: np.ndarray, margin: float,
         use_tree: bool) -> tuple[np.ndarray, np.ndarray]:
    """(float64 buffer, int64 buffer) of the arm, M obstacles with centres (1, M, 3) [m],
    ``margin`` [m] and the hierarchy flag, for ``query_flat``."""
    n_caps, n_obs = arm.cap_link.shape[0], obs.kind.shape[0]
    n_arm_nodes, n_obs_nodes = arm.tree_child.shape[0], obs.tree_child.shape[0]
    header = np.array([n_caps, arm.floor_caps.shape[0], arm.self_pairs.shape[0], n_obs,
                       arm.dh.shape[0], int(use_tree), 0, 0], dtype=np.int64)
    floats = (arm.dh, arm.cap_local, arm.cap_r, arm.walls, obs.rot, obs.half, obs.ext, centers,
              np.array([margin]), np.empty(_scratch_size(n_caps, n_arm_nodes, n_obs,
                                                         n_obs_nodes)))
    ints = (header, arm.cap_link, arm.floor_caps, arm.self_pairs, arm.tree_child, arm.tree_prim,
            obs.kind, obs.tree_child, obs.tree_prim,
            np.empty(2 * (n_arm_nodes + n_obs_nodes + 8), dtype=np.int64))
    return (np.concatenate([np.ravel(a).astype(np.float64) for a in floats]),
            np.concatenate([np.ravel(a).astype(np.int64) for a in ints]))


@intrinsic
def _view(typingctx: object, buf: types.Type, at: types.Type, shape: types.Type) -> object:
    """The C-contiguous array of ``shape`` (a tuple of ints) on ``buf`` (1-d, C) from element
    ``at``; unchecked (the caller keeps it inside ``buf``). Unlike a slice and ``reshape`` it
    calls no helper."""
    if not (isinstance(buf, types.Array) and buf.ndim == 1 and buf.layout == "C"
            and isinstance(at, types.Integer) and isinstance(shape, types.UniTuple)
            and isinstance(shape.dtype, types.Integer)):
        return None
    out_type = types.Array(buf.dtype, shape.count, "C")

    def codegen(context, builder, signature, args):
        src = make_array(signature.args[0])(context, builder, args[0])
        intp = context.get_value_type(types.intp)
        dims = [builder.sext(d, intp) if d.type.width < intp.width else d
                for d in cgutils.unpack_tuple(builder, args[2])]
        itemsize = context.get_abi_sizeof(context.get_data_type(buf.dtype))
        strides, step = [], intp(itemsize)
        for d in reversed(dims):
            strides.insert(0, step)
            step = builder.mul(step, d)
        offset = context.cast(builder, args[1], signature.args[1], types.intp)
        out = make_array(out_type)(context, builder)
        populate_array(out, data=builder.gep(src.data, [offset]), shape=dims, strides=strides,
                       itemsize=src.itemsize, meminfo=src.meminfo)
        return out._getvalue()

    return out_type(buf, at, shape), codegen


@_njit(inline="always")
def _cut(buf: np.ndarray, at: int, rows: int, cols: int) -> tuple[np.ndarray, int]:
    """The (rows, cols) view of ``buf`` from offset ``at``, and the offset after it."""
    return _view(buf, at, (rows, cols)), at + rows * cols


@_njit(inline="always")
def _cut1(buf: np.ndarray, at: int, size: int) -> tuple[np.ndarray, int]:
    return _view(buf, at, (size,)), at + size


@_njit(_nrt=False)
def query_flat(floats: np.ndarray, ints: np.ndarray, mode: int, counters: np.ndarray,
               q: np.ndarray) -> float:
    """``kernel.query_kernel`` of one configuration q (6,) (any strides) among the buffers of
    ``pack``; NaN if q has a NaN or inf entry (nothing evaluated)."""
    n_caps, n_floor, n_pairs, n_obs, n_dh = ints[0], ints[1], ints[2], ints[3], ints[4]
    use_tree = ints[5] != 0
    n_arm_nodes = max(2 * n_caps - 1, 1)
    n_obs_nodes = max(2 * n_obs - 1, 1)
    dh, at = _cut(floats, 0, n_dh, 9)
    cap_local, at = _cut(floats, at, n_caps, 6)
    cap_r, at = _cut1(floats, at, n_caps)
    walls, at = _cut(floats, at, 2, 3)
    rot = _view(floats, at, (n_obs, 3, 3))
    at += 9 * n_obs
    half, at = _cut(floats, at, n_obs, 3)
    ext, at = _cut(floats, at, n_obs, 3)
    centers = _view(floats, at, (1, n_obs, 3))
    at += 3 * n_obs
    margin = floats[at]
    at += 1
    world, at = _cut(floats, at, n_caps, 6)
    mid, at = _cut(floats, at, n_caps, 3)
    reach, at = _cut1(floats, at, n_caps)
    cap_lo, at = _cut(floats, at, n_caps, 3)
    cap_hi, at = _cut(floats, at, n_caps, 3)
    a_lo, at = _cut(floats, at, n_arm_nodes, 3)
    a_hi, at = _cut(floats, at, n_arm_nodes, 3)
    o_lo, at = _cut(floats, at, n_obs_nodes, 3)
    o_hi, at = _cut(floats, at, n_obs_nodes, 3)
    prim_lo, at = _cut(floats, at, max(n_obs, 1), 3)
    prim_hi, at = _cut(floats, at, max(n_obs, 1), 3)
    out = _view(floats, at, (1,))
    q2d = _view(floats, at + 1, (1, 6))
    for j in range(6):
        if not math.isfinite(q[j]):
            return math.nan
        q2d[0, j] = q[j]
    cap_link, at = _cut1(ints, _HEADER, n_caps)
    floor_caps, at = _cut1(ints, at, n_floor)
    self_pairs, at = _cut(ints, at, n_pairs, 2)
    a_child, at = _cut(ints, at, n_arm_nodes, 2)
    a_prim, at = _cut1(ints, at, n_arm_nodes)
    kind, at = _cut1(ints, at, n_obs)
    o_child, at = _cut(ints, at, n_obs_nodes, 2)
    o_prim, at = _cut1(ints, at, n_obs_nodes)
    stack_a, at = _cut1(ints, at, n_arm_nodes + n_obs_nodes + 8)
    stack_o, at = _cut1(ints, at, n_arm_nodes + n_obs_nodes + 8)
    arm = ArmArrays(dh, cap_link, cap_local, cap_r, floor_caps, self_pairs, a_child, a_prim,
                    walls)
    obs = ObstacleArrays(kind, rot, half, ext, o_child, o_prim)
    work = Scratch(world, mid, reach, cap_lo, cap_hi, a_lo, a_hi, o_lo, o_hi,
                   prim_lo, prim_hi, stack_a, stack_o)
    query_core(q2d, arm, obs, centers, margin, mode, use_tree, out,
               counters, work)
    return out[0]
