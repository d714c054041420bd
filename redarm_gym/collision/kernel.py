"""The compiled queries: capsule placement, floor, self, obstacles (BVH), segment bisection.

For each configuration ``query_kernel`` places the arm's capsules (``place_capsules``), checks the
floor, the optional workspace walls and the self-collision pairs (with a bounding-sphere
pre-test), then the obstacles. With the hierarchy (``use_tree``) and at least
``TREE_MIN_OBSTACLES`` obstacles it refits the arm tree (and the obstacle tree when obstacles
move per configuration) and descends both trees together,
skipping node pairs whose boxes are farther apart than what can still matter (preliminary
detection) and running the exact primitive test at leaf pairs (accurate intersection). With
fewer obstacles one AABB test per capsule-obstacle pair replaces the descent; without the
hierarchy every pair gets the exact test (brute force, for comparison).
``edge_kernel`` is the depth-first version of the conservative segment check of ``edge``.

Modes: ``MODE_ANY`` stops at the first pair closer than ``margin`` and writes 1.0/0.0;
``MODE_MIN`` writes the minimum pair distance minus ``margin`` [m].
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import NamedTuple

import numpy as np

from redarm_gym.collision.bvh import box_gap_sq, box_size, gap_at_least, refit
from redarm_gym.collision.distance import (
    segment_box_signed_distance,
    segment_point_distance,
    segment_segment_distance,
)
from redarm_gym.collision.views import cut, cut1
from redarm_gym.robot import dh_rows
from redarm_gym.robot.dh_rows import FRAME, compose_rows, load_chunk
from redarm_gym.robot.dh_step import IDENTITY, compose, first_frame
from redarm_gym.robot.numba_cache import cache_dir, cached_njit

# The kernels compile in functions of these sources (paths relative to this directory): the
# cache directory is named by a hash of all of them (``numba_cache``).
_CACHED_SOURCES = ("kernel.py", "flat.py", "views.py", "distance.py", "bvh.py",
                   "../robot/dh_step.py", "../robot/dh_rows.py", "../robot/trig.py",
                   "../robot/vec3.py", "../robot/kernel_cache.py", "../robot/numba_cache.py")
_CACHE_DIR = cache_dir(Path(__file__).parent, _CACHED_SOURCES)
_njit = cached_njit(_CACHE_DIR)


class ArmArrays(NamedTuple):
    """The arm as the kernels read it (all C-contiguous; C capsules sorted by link)."""

    dh: np.ndarray  # (6, 9) ``robot.kinematics.DH_TABLE``
    cap_link: np.ndarray  # (C,) int64 link of each capsule (0 = base, i = DH frame {i})
    cap_local: np.ndarray  # (C, 6) [m] segment (p0, p1) in the link frame
    cap_r: np.ndarray  # (C,) [m] radius
    floor_caps: np.ndarray  # (F,) int64 capsules checked against the floor z = 0
    self_pairs: np.ndarray  # (P, 2) int64 capsule pairs checked for self-collision
    tree_child: np.ndarray  # (2C - 1, 2) int64 AABB tree over the capsules (``bvh``)
    tree_prim: np.ndarray  # (2C - 1,) int64
    walls: np.ndarray  # (2, 3) [m] workspace (low, high), +-inf where there is no wall


class ObstacleArrays(NamedTuple):
    """The geometry of M obstacles that does not move (their centres are passed apart)."""

    kind: np.ndarray  # (M,) int64 ``SPHERE`` or ``BOX``
    rot: np.ndarray  # (M, 3, 3) box rotation (identity for spheres)
    half: np.ndarray  # (M, 3) [m] box half extents; a sphere's radius in [m, 0]
    ext: np.ndarray  # (M, 3) [m] half extents of the axis-aligned box around the obstacle
    tree_child: np.ndarray  # (2M - 1, 2) int64 AABB tree over the obstacles (``bvh``)
    tree_prim: np.ndarray  # (2M - 1,) int64


REACH_SLACK = 1e-9  # [m] added to the bounding-sphere radii: covers the rounding of placing them
PLACE_CHUNK_MIN = 8  # configurations from which ``query_kernel`` places them by chunks
TREE_MIN_OBSTACLES = 8  # below this, a flat loop of per-pair AABB tests beats the traversal
MODE_ANY = 0
MODE_MIN = 1
SPHERE = 0
BOX = 1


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


@_njit(inline="always")
def _capsule_obstacle(world: np.ndarray, c: int, r: float, kind: int, center: np.ndarray,
                      rot: np.ndarray, half: np.ndarray, stop_below: float,
                      skip_above: float) -> float:
    """Signed distance of capsule c and an obstacle; thresholds as in the capsule-box search."""
    a0 = world[c, 0:3]
    a1 = world[c, 3:6]
    if kind == SPHERE:
        return segment_point_distance(a0, a1, center) - r - half[0]
    return segment_box_signed_distance(a0, a1, center, rot, half, stop_below + r,
                                       skip_above + r) - r


@_njit(inline="always")
def _exact_pair(world: np.ndarray, c: int, r: float, obs: ObstacleArrays, m: int,
                centers: np.ndarray,
                margin: float, any_mode: bool, best: float) -> float:
    """min(best, exact distance of capsule c and obstacle m)."""
    stop = margin if any_mode else -np.inf  # early exit of the capsule-box search
    skip = margin if any_mode else best  # values above this cannot change the answer
    return min(best, _capsule_obstacle(world, c, r, obs.kind[m], centers[m], obs.rot[m],
                                       obs.half[m], stop, skip))


@_njit(inline="always")
def _refit_obstacles(centers: np.ndarray, ext: np.ndarray, child: np.ndarray, prim: np.ndarray,
                     prim_lo: np.ndarray, prim_hi: np.ndarray, lo: np.ndarray,
                     hi: np.ndarray) -> None:
    for m in range(centers.shape[0]):
        for ax in range(3):
            prim_lo[m, ax] = centers[m, ax] - ext[m, ax]
            prim_hi[m, ax] = centers[m, ax] + ext[m, ax]
    refit(child, prim, prim_lo, prim_hi, lo, hi)


@_njit(inline="always")
def _capsule_boxes(world: np.ndarray, cap_r: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> None:
    """AABBs (C, 3) of the placed capsules."""
    for c in range(world.shape[0]):
        for ax in range(3):
            lo[c, ax] = min(world[c, ax], world[c, 3 + ax]) - cap_r[c]
            hi[c, ax] = max(world[c, ax], world[c, 3 + ax]) + cap_r[c]


class Scratch(NamedTuple):
    """Working arrays of ``query_core`` for one arm and M obstacles (``scratch``)."""

    world: np.ndarray  # (C, 6) [m] placed capsules
    mid: np.ndarray  # (C, 3) [m] capsule midpoints
    reach: np.ndarray  # (C,) [m] bounding-sphere radii
    cap_lo: np.ndarray  # (C, 3) [m] capsule AABBs
    cap_hi: np.ndarray
    a_lo: np.ndarray  # (2C - 1, 3) [m] arm tree node boxes
    a_hi: np.ndarray
    o_lo: np.ndarray  # (max(2M - 1, 1), 3) [m] obstacle tree node boxes
    o_hi: np.ndarray
    prim_lo: np.ndarray  # (max(M, 1), 3) [m] obstacle AABBs
    prim_hi: np.ndarray
    stack_a: np.ndarray  # (2C + 2M + 7,) int64 dual-tree traversal stack
    stack_o: np.ndarray
    chain: np.ndarray  # (robot.dh_rows.N_ROWS, P) the DH chain of a chunk of P configurations
    placed: np.ndarray  # (6C, P) [m] their capsules (``place_chunk``); P = 0: one at a time


@_njit(inline="always")
def scratch_size(n_caps: int, n_arm_nodes: int, n_obs_nodes: int, n_obs: int,
                 chunk: int = 0) -> int:
    """Floats of the working arrays of ``query_core`` (``cut_scratch``) placing ``chunk``
    configurations at once (0: one at a time); the int64 stacks take
    2 (n_arm_nodes + n_obs_nodes + 8)."""
    return (16 * n_caps + 6 * (n_arm_nodes + max(n_obs_nodes, 1) + max(n_obs, 1))
            + (dh_rows.N_ROWS + 6 * n_caps) * chunk)


@_njit(inline="always")
def cut_scratch(buf: np.ndarray, at: int, stack: np.ndarray, at_stack: int, n_caps: int,
                n_arm_nodes: int, n_obs_nodes: int, n_obs: int, chunk: int = 0
                ) -> tuple[Scratch, int]:
    """The working arrays of ``query_core`` as views of ``buf`` (float64, from ``at``) and
    ``stack`` (int64, from ``at_stack``), and the offset in ``buf`` after them; ``chunk`` as in
    ``scratch_size``."""
    world, at = cut(buf, at, n_caps, 6)
    mid, at = cut(buf, at, n_caps, 3)
    reach, at = cut1(buf, at, n_caps)
    cap_lo, at = cut(buf, at, n_caps, 3)
    cap_hi, at = cut(buf, at, n_caps, 3)
    a_lo, at = cut(buf, at, n_arm_nodes, 3)
    a_hi, at = cut(buf, at, n_arm_nodes, 3)
    o_lo, at = cut(buf, at, max(n_obs_nodes, 1), 3)
    o_hi, at = cut(buf, at, max(n_obs_nodes, 1), 3)
    prim_lo, at = cut(buf, at, max(n_obs, 1), 3)
    prim_hi, at = cut(buf, at, max(n_obs, 1), 3)
    depth = n_arm_nodes + n_obs_nodes + 8
    stack_a, at_stack = cut1(stack, at_stack, depth)
    stack_o, at_stack = cut1(stack, at_stack, depth)
    chain, at = cut(buf, at, dh_rows.N_ROWS, chunk)
    placed, at = cut(buf, at, 6 * n_caps, chunk)
    return Scratch(world, mid, reach, cap_lo, cap_hi, a_lo, a_hi, o_lo, o_hi, prim_lo, prim_hi,
                   stack_a, stack_o, chain, placed), at


@_njit()
def scratch(arm: ArmArrays, obs: ObstacleArrays, chunk: int = 0) -> Scratch:
    """The working arrays of ``query_core`` (two allocations, cut into views); ``chunk`` as in
    ``scratch_size``."""
    n_caps, n_obs = arm.cap_link.shape[0], obs.kind.shape[0]
    na, no = arm.tree_child.shape[0], obs.tree_child.shape[0]
    buf = np.empty(scratch_size(n_caps, na, no, n_obs, chunk))
    stacks = np.empty(2 * (na + no + 8), dtype=np.int64)
    return cut_scratch(buf, 0, stacks, 0, n_caps, na, no, n_obs, chunk)[0]


@_njit()
def query_kernel(q: np.ndarray, arm: ArmArrays, obs: ObstacleArrays, ob_center: np.ndarray,
                 margin: float, mode: int, use_tree: bool, out: np.ndarray,
                 counters: np.ndarray) -> None:
    """Evaluate configurations q (N, 6) into ``out`` (N,); see the module docstring.

    ob_center is (K, M, 3) [m] with K = 1 (one time for all) or K = N (one time per
    configuration). counters[0] += exact capsule-obstacle tests, counters[1] += box tests
    (counted locally, written once per call).
    """
    chunk = min(dh_rows.CHUNK, q.shape[0]) if q.shape[0] >= PLACE_CHUNK_MIN else 0
    query_core(q, arm, obs, ob_center, margin, mode, use_tree, out, counters,
               scratch(arm, obs, chunk))


@_njit(_nrt=False)
def query_core(q: np.ndarray, arm: ArmArrays, obs: ObstacleArrays, ob_center: np.ndarray,
               margin: float, mode: int, use_tree: bool, out: np.ndarray, counters: np.ndarray,
               work: Scratch) -> None:
    """``query_kernel`` with its working arrays given (``scratch``). Compiled without numba's
    reference counting: it allocates nothing, so its views of the arrays cost no atomic
    counter updates (the bulk of a one-configuration call otherwise)."""
    cap_link, cap_r, floor_caps = arm.cap_link, arm.cap_r, arm.floor_caps
    self_pairs, a_child, a_prim, walls = arm.self_pairs, arm.tree_child, arm.tree_prim, arm.walls
    has_walls = False
    for ax in range(3):
        has_walls = has_walls or math.isfinite(walls[0, ax]) or math.isfinite(walls[1, ax])
    ob_kind, o_child, o_prim = obs.kind, obs.tree_child, obs.tree_prim
    n = q.shape[0]
    n_caps = cap_link.shape[0]
    n_obs = ob_kind.shape[0]
    world, mid, reach = work.world, work.mid, work.reach
    cap_lo, cap_hi, a_lo, a_hi = work.cap_lo, work.cap_hi, work.a_lo, work.a_hi
    o_lo, o_hi, prim_lo, prim_hi = work.o_lo, work.o_hi, work.prim_lo, work.prim_hi
    stack_a, stack_o = work.stack_a, work.stack_o
    n_exact = 0
    n_boxes = 0
    any_mode = mode == MODE_ANY
    if use_tree and n_obs > 0 and ob_center.shape[0] == 1:
        _refit_obstacles(ob_center[0], obs.ext, o_child, o_prim, prim_lo, prim_hi, o_lo, o_hi)
    local = arm.cap_local
    for c in range(n_caps):  # bounding sphere about the midpoint: a rigid motion keeps it
        hx = 0.5 * (local[c, 3] - local[c, 0])
        hy = 0.5 * (local[c, 4] - local[c, 1])
        hz = 0.5 * (local[c, 5] - local[c, 2])
        reach[c] = math.sqrt(hx * hx + hy * hy + hz * hz) + cap_r[c] + REACH_SLACK
    placed = work.placed
    chunk = placed.shape[1]
    for k in range(n):
        if chunk > 0:
            kc = k % chunk
            if kc == 0:
                place_chunk(q, k, min(k + chunk, n), arm.dh, cap_link, arm.cap_local, work.chain,
                            placed)
            for c in range(n_caps):
                for j in range(6):
                    world[c, j] = placed[6 * c + j, kc]
        else:
            place_capsules(q[k], arm.dh, cap_link, arm.cap_local, world)
        best = np.inf
        # floor z = 0
        for i in range(floor_caps.shape[0]):
            c = floor_caps[i]
            d = min(world[c, 2], world[c, 5]) - cap_r[c]
            if d < best:
                best = d
        if has_walls:  # the moving links stay inside the box [walls[0], walls[1]]
            for c in range(n_caps):
                if cap_link[c] > 0:
                    for ax in range(3):
                        best = min(best,
                                   min(world[c, ax], world[c, 3 + ax]) - walls[0, ax] - cap_r[c],
                                   walls[1, ax] - max(world[c, ax], world[c, 3 + ax]) - cap_r[c])
        hit = any_mode and best < margin
        # self-collision, bounding spheres first
        if not hit:
            for c in range(n_caps):
                capsule_midpoint(world, c, mid)
            bound = margin if any_mode else best
            for i in range(self_pairs.shape[0]):
                a = self_pairs[i, 0]
                b = self_pairs[i, 1]
                dx = mid[a, 0] - mid[b, 0]
                dy = mid[a, 1] - mid[b, 1]
                dz = mid[a, 2] - mid[b, 2]
                apart = reach[a] + reach[b] + bound  # centre distance beyond which it cannot matter
                if apart <= 0.0 or dx * dx + dy * dy + dz * dz >= apart * apart:
                    continue
                d = segment_segment_distance(world[a, 0:3], world[a, 3:6], world[b, 0:3],
                                             world[b, 3:6]) - cap_r[a] - cap_r[b]
                if d < best:
                    best = d
                    if any_mode:
                        if d < margin:
                            hit = True
                            break
                    else:
                        bound = best
        # obstacles
        kk = k if ob_center.shape[0] > 1 else 0
        if not hit and n_obs > 0:
            centers = ob_center[kk]
            if use_tree and ob_center.shape[0] > 1:
                _refit_obstacles(centers, obs.ext, o_child, o_prim, prim_lo, prim_hi, o_lo, o_hi)
            if not use_tree or n_obs < TREE_MIN_OBSTACLES:
                flat = use_tree  # few obstacles: one AABB test per pair, then the exact test
                if flat:
                    _capsule_boxes(world, cap_r, cap_lo, cap_hi)
                for c in range(n_caps):
                    for m in range(n_obs):
                        if flat:
                            n_boxes += 1
                            if gap_at_least(box_gap_sq(cap_lo[c], cap_hi[c], prim_lo[m],
                                                       prim_hi[m]), margin if any_mode else best):
                                continue
                        n_exact += 1
                        best = _exact_pair(world, c, cap_r[c], obs, m, centers, margin, any_mode,
                                           best)
                        hit = any_mode and best < margin
                        if hit:
                            break
                    if hit:
                        break
            else:
                _capsule_boxes(world, cap_r, cap_lo, cap_hi)
                refit(a_child, a_prim, cap_lo, cap_hi, a_lo, a_hi)
                top = 0
                stack_a[0] = 0
                stack_o[0] = 0
                while top >= 0:
                    i = stack_a[top]
                    j = stack_o[top]
                    top -= 1
                    n_boxes += 1
                    if gap_at_least(box_gap_sq(a_lo[i], a_hi[i], o_lo[j], o_hi[j]),
                                    margin if any_mode else best):
                        continue
                    leaf_a = a_child[i, 0] < 0
                    leaf_o = o_child[j, 0] < 0
                    if leaf_a and leaf_o:
                        c, m = a_prim[i], o_prim[j]
                        n_exact += 1
                        best = _exact_pair(world, c, cap_r[c], obs, m, centers, margin, any_mode,
                                           best)
                        if any_mode and best < margin:
                            hit = True
                            break
                    elif leaf_o or (not leaf_a and box_size(a_lo[i], a_hi[i])
                                    >= box_size(o_lo[j], o_hi[j])):
                        top += 1
                        stack_a[top] = a_child[i, 1]
                        stack_o[top] = j
                        top += 1
                        stack_a[top] = a_child[i, 0]
                        stack_o[top] = j
                    else:
                        top += 1
                        stack_a[top] = i
                        stack_o[top] = o_child[j, 1]
                        top += 1
                        stack_a[top] = i
                        stack_o[top] = o_child[j, 0]
        if any_mode:
            out[k] = 1.0 if (hit or best < margin) else 0.0
        else:
            out[k] = best - margin
    counters[0] += n_exact
    counters[1] += n_boxes


@_njit()
def edge_kernel(qa: np.ndarray, qb: np.ndarray, weights: np.ndarray, resolution: float,
                max_samples: int, arm: ArmArrays, obs: ObstacleArrays, centers: np.ndarray,
                margin: float, use_tree: bool, counters: np.ndarray) -> tuple[bool, int]:
    """Conservative check of the segment qa -> qb among static obstacles (see ``edge``).

    Depth-first bisection with the Lipschitz constant sum_j weights_j |qb_j - qa_j| [m];
    returns (in collision, configurations evaluated).
    """
    lipschitz = 0.0
    for j in range(6):
        lipschitz += weights[j] * abs(qb[j] - qa[j])
    qs = np.empty((1, 6))
    value = np.empty(1)
    centers3 = centers.reshape((1, centers.shape[0], 3))
    depth = 64
    s0 = np.empty(depth)
    s1 = np.empty(depth)
    c0 = np.empty(depth)
    c1 = np.empty(depth)
    values = np.empty(2)
    work = scratch(arm, obs)
    for e in range(2):
        for j in range(6):
            qs[0, j] = qa[j] + e * (qb[j] - qa[j])
        query_core(qs, arm, obs, centers3, margin, MODE_MIN, use_tree, value, counters, work)
        values[e] = value[0]
        if values[e] < 0.0:
            return True, e + 1
    samples = 2
    top = 0
    s0[0], s1[0], c0[0], c1[0] = 0.0, 1.0, values[0], values[1]
    while top >= 0:
        a, b, ca, cb = s0[top], s1[top], c0[top], c1[top]
        top -= 1
        width = b - a
        if 0.5 * (ca + cb - lipschitz * width) > 0.0:
            continue  # proven free on [a, b]
        if lipschitz * width < resolution or samples >= max_samples or top + 2 >= depth:
            return True, samples
        sm = 0.5 * (a + b)
        for j in range(6):
            qs[0, j] = qa[j] + sm * (qb[j] - qa[j])
        query_core(qs, arm, obs, centers3, margin, MODE_MIN, use_tree, value, counters, work)
        cm = value[0]
        samples += 1
        if cm < 0.0:
            return True, samples
        s0[top + 1], s1[top + 1], c0[top + 1], c1[top + 1] = sm, b, cm, cb
        s0[top + 2], s1[top + 2], c0[top + 2], c1[top + 2] = a, sm, ca, cm
        top += 2
    return False, samples


@_njit()
def edges_kernel(qa: np.ndarray, qb: np.ndarray, weights: np.ndarray, resolution: float,
                 max_samples: int, arm: ArmArrays, obs: ObstacleArrays, centers: np.ndarray,
                 margin: float, use_tree: bool, counters: np.ndarray, out: np.ndarray) -> int:
    """``edge_kernel`` for each row pair of qa, qb (N, 6) into ``out`` (N,); total samples."""
    total = 0
    for i in range(qa.shape[0]):
        hit, samples = edge_kernel(qa[i], qb[i], weights, resolution, max_samples, arm, obs,
                                   centers, margin, use_tree, counters)
        out[i] = hit
        total += samples
    return total


EDGE_FREE = 0
EDGE_HIT = 1
EDGE_NOT_FINITE = 2  # an end has a NaN or inf entry: nothing evaluated
EDGE_BEYOND_LIMITS = 3  # an end leaves [lower, upper]: the weights must widen, nothing evaluated


@_njit()
def edge_one(weights: np.ndarray, lower: np.ndarray, upper: np.ndarray, resolution: float,
             max_samples: int, arm: ArmArrays, obs: ObstacleArrays, centers: np.ndarray,
             margin: float, use_tree: bool, counters: np.ndarray, qa: np.ndarray,
             qb: np.ndarray) -> tuple[int, int]:
    """``edge_kernel`` for ends qa, qb (6,) whose ``weights`` hold inside [lower, upper]:
    (``EDGE_FREE`` | ``EDGE_HIT`` | ``EDGE_NOT_FINITE`` | ``EDGE_BEYOND_LIMITS``, samples).
    The ends come last, so the rest can be bound once (``functools.partial``)."""
    for j in range(qa.shape[0]):
        if not (math.isfinite(qa[j]) and math.isfinite(qb[j])):
            return EDGE_NOT_FINITE, 0
    for j in range(qa.shape[0]):
        if min(qa[j], qb[j]) < lower[j] or max(qa[j], qb[j]) > upper[j]:
            return EDGE_BEYOND_LIMITS, 0
    hit, samples = edge_kernel(qa, qb, weights, resolution, max_samples, arm, obs, centers,
                               margin, use_tree, counters)
    return (EDGE_HIT if hit else EDGE_FREE), samples
