"""The compiled queries: floor, walls, self, obstacles (BVH), segment bisection.

For each configuration ``query_kernel`` places the arm's capsules (``placement``), checks the
floor, the optional workspace walls and the self-collision pairs (with a bounding-sphere
pre-test), then the obstacles (``obstacle_tests``). With the hierarchy (``use_tree``) and at
least ``TREE_MIN_OBSTACLES`` obstacles it refits the arm tree (and the obstacle tree when
obstacles move per configuration) and descends both trees together, skipping node pairs whose
boxes are farther apart than what can still matter (preliminary detection) and running the
exact primitive test at leaf pairs (accurate intersection). With fewer obstacles one AABB test
per capsule-obstacle pair replaces the descent; without the hierarchy every pair gets the exact
test (brute force, for comparison). From ``PLACE_CHUNK_MIN`` configurations on, chunks of them
are answered together (``chunked``: the same answers, each cheap test vectorised over the
chunk). ``edge_kernel`` is the depth-first version of the conservative segment check of
``edge``.

Modes: ``MODE_ANY`` stops at the first pair closer than ``margin`` and writes 1.0/0.0;
``MODE_MIN`` writes the minimum pair distance minus ``margin`` [m].
"""
from __future__ import annotations

import math

import numpy as np

from redarm_gym.collision.chunked import lane_rows, query_chunk
from redarm_gym.collision.distance import segment_segment_distance
from redarm_gym.collision.kernel_base import BOX as BOX
from redarm_gym.collision.kernel_base import CACHE_DIR, CACHED_SOURCES
from redarm_gym.collision.kernel_base import MODE_ANY as MODE_ANY
from redarm_gym.collision.kernel_base import MODE_MIN as MODE_MIN
from redarm_gym.collision.kernel_base import PLACE_CHUNK_MIN as PLACE_CHUNK_MIN
from redarm_gym.collision.kernel_base import REACH_SLACK as REACH_SLACK
from redarm_gym.collision.kernel_base import SPHERE as SPHERE
from redarm_gym.collision.kernel_base import ArmArrays as ArmArrays
from redarm_gym.collision.kernel_base import ObstacleArrays as ObstacleArrays
from redarm_gym.collision.kernel_base import Scratch as Scratch
from redarm_gym.collision.kernel_base import njit as _njit
from redarm_gym.collision.obstacle_tests import _capsule_obstacle as _capsule_obstacle
from redarm_gym.collision.obstacle_tests import obstacles_one, refit_obstacles
from redarm_gym.collision.placement import capsule_midpoint as capsule_midpoint
from redarm_gym.collision.placement import place_capsules as place_capsules
from redarm_gym.collision.placement import place_capsules_batch as place_capsules_batch
from redarm_gym.collision.placement import place_chunk as place_chunk
from redarm_gym.collision.views import cut, cut1
from redarm_gym.robot import dh_rows

_CACHED_SOURCES = CACHED_SOURCES  # read by ``grown`` and ``planners.hs_kernels``
_CACHE_DIR = CACHE_DIR


@_njit(inline="always")
def scratch_size(n_caps: int, n_arm_nodes: int, n_obs_nodes: int, n_obs: int,
                 chunk: int = 0) -> int:
    """Floats of the working arrays of ``query_core`` (``cut_scratch``) placing ``chunk``
    configurations at once (0: one at a time); the int64 stacks take
    2 (n_arm_nodes + n_obs_nodes + 8)."""
    return (16 * n_caps + 6 * (n_arm_nodes + max(n_obs_nodes, 1) + max(n_obs, 1))
            + (dh_rows.N_ROWS + 6 * n_caps + lane_rows(n_caps)) * chunk)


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
    lanes, at = cut(buf, at, lane_rows(n_caps), chunk)
    return Scratch(world, mid, reach, cap_lo, cap_hi, a_lo, a_hi, o_lo, o_hi, prim_lo, prim_hi,
                   stack_a, stack_o, chain, placed, lanes), at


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
               scratch(arm, obs, chunk), out[:0])


@_njit(_nrt=False)
def query_below(q: np.ndarray, arm: ArmArrays, obs: ObstacleArrays, ob_center: np.ndarray,
                margin: float, use_tree: bool, ceiling: np.ndarray, out: np.ndarray,
                counters: np.ndarray, work: Scratch, work_one: Scratch) -> None:
    """``query_kernel`` in ``MODE_MIN`` answering min(clearance, ceiling[k]) [m] for q (N, 6)
    into ``out`` (N,): a caller that cannot tell values above ceiling[k] > 0 apart lets the
    pair tests skip every pair farther than that (the same values below it). ``work`` is a
    ``scratch`` with room for chunks (used from ``PLACE_CHUNK_MIN`` configurations on, by
    chunks of its size), ``work_one`` one without. Compiled without reference counting, as
    ``query_core``: its many array arguments cost no counter updates per call."""
    use = work if q.shape[0] >= PLACE_CHUNK_MIN else work_one
    query_core(q, arm, obs, ob_center, margin, MODE_MIN, use_tree, out, counters, use, ceiling)



@_njit(_nrt=False)
def query_core(q: np.ndarray, arm: ArmArrays, obs: ObstacleArrays, ob_center: np.ndarray,
               margin: float, mode: int, use_tree: bool, out: np.ndarray, counters: np.ndarray,
               work: Scratch, ceiling: np.ndarray) -> None:
    """``query_kernel`` with its working arrays given (``scratch``); by chunks
    (``chunked.query_chunk``) when they have room for chunks of configurations. ``ceiling``:
    empty, or (N,) [m] for ``MODE_MIN`` answers min(clearance, ceiling[k]) (``query_below``).
    Compiled
    without numba's reference counting: it allocates nothing, so its views of the arrays cost
    no atomic counter updates (the bulk of a one-configuration call otherwise)."""
    cap_link, cap_r, floor_caps = arm.cap_link, arm.cap_r, arm.floor_caps
    self_pairs, walls = arm.self_pairs, arm.walls
    has_walls = False
    for ax in range(3):
        has_walls = has_walls or math.isfinite(walls[0, ax]) or math.isfinite(walls[1, ax])
    n = q.shape[0]
    n_caps = cap_link.shape[0]
    n_obs = obs.kind.shape[0]
    world, mid, reach = work.world, work.mid, work.reach
    tests = (work.cap_lo, work.cap_hi, work.a_lo, work.a_hi, work.o_lo, work.o_hi, work.prim_lo,
             work.prim_hi, work.stack_a, work.stack_o)
    n_exact = 0
    n_boxes = 0
    any_mode = mode == MODE_ANY
    if use_tree and n_obs > 0 and ob_center.shape[0] == 1:
        refit_obstacles(ob_center[0], obs.ext, obs.tree_child, obs.tree_prim, work.prim_lo,
                        work.prim_hi, work.o_lo, work.o_hi)
    local = arm.cap_local
    for c in range(n_caps):  # bounding sphere about the midpoint: a rigid motion keeps it
        hx = 0.5 * (local[c, 3] - local[c, 0])
        hy = 0.5 * (local[c, 4] - local[c, 1])
        hz = 0.5 * (local[c, 5] - local[c, 2])
        reach[c] = math.sqrt(hx * hx + hy * hy + hz * hz) + cap_r[c] + REACH_SLACK
    chunk = work.placed.shape[1]
    if chunk > 0:
        for k0 in range(0, n, chunk):
            n_e, n_b = query_chunk(q, k0, min(k0 + chunk, n), arm, obs, ob_center, margin, mode,
                                   use_tree, out, work, ceiling)
            n_exact += n_e
            n_boxes += n_b
        counters[0] += n_exact
        counters[1] += n_boxes
        return
    for k in range(n):
        place_capsules(q[k], arm.dh, cap_link, arm.cap_local, world)
        best = ceiling[k] + margin if ceiling.shape[0] > 0 and not any_mode else np.inf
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
        if not hit and n_obs > 0:
            kk = k if ob_center.shape[0] > 1 else 0
            if use_tree and ob_center.shape[0] > 1:
                refit_obstacles(ob_center[kk], obs.ext, obs.tree_child, obs.tree_prim,
                                work.prim_lo, work.prim_hi, work.o_lo, work.o_hi)
            best, n_e, n_b = obstacles_one(world, cap_r, arm.tree_child, arm.tree_prim, obs,
                                           ob_center[kk], margin, any_mode, use_tree, best, tests)
            n_exact += n_e
            n_boxes += n_b
        if any_mode:
            out[k] = 1.0 if best < margin else 0.0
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
        query_core(qs, arm, obs, centers3, margin, MODE_MIN, use_tree, value, counters, work,
                   value[:0])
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
        query_core(qs, arm, obs, centers3, margin, MODE_MIN, use_tree, value, counters, work,
                   value[:0])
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
