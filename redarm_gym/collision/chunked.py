"""Batched queries by chunks of configurations: each pair test across the whole chunk at once.

``query_chunk`` answers configurations k0..k1-1 (at most ``robot.dh_rows.CHUNK``) as
``kernel.query_core`` answers them one at a time, with the same bits and the same test counts:
for each configuration the same tests run in the same order on the same numbers (floor, walls,
self pairs, then capsule-obstacle pairs), so its best distance so far evolves identically. The
order across configurations changes: the capsules of the chunk are placed as rows
(``placement.place_chunk``), and each cheap test (the floor, a self pair's bounding spheres, a
capsule-obstacle pair's AABBs) runs as one loop over the chunk's configurations with no branch
and no call, which the compiler vectorises; the exact tests then run, one configuration at a
time, where those loops flag them. In ``MODE_ANY`` a configuration drops out (is no longer
flagged) once a pair is closer than ``margin``, as the one-at-a-time query stops there.

The vectorised loops live in functions of their own (not inlined), as in ``robot.dh_rows``.
Obstacles with their own centres per configuration, or enough of them for the hierarchy, are
tested one configuration at a time (``obstacle_tests.obstacles_one``).
"""
from __future__ import annotations

import math

import numpy as np

from redarm_gym.collision.distance import segment_segment_distance
from redarm_gym.collision.kernel_base import (
    MODE_ANY,
    TREE_MIN_OBSTACLES,
    ArmArrays,
    ObstacleArrays,
    Scratch,
)
from redarm_gym.collision.kernel_base import njit as _njit
from redarm_gym.collision.obstacle_tests import exact_pair, obstacles_one, refit_obstacles
from redarm_gym.collision.placement import place_chunk

BEST = 0  # rows of ``Scratch.lanes``: the best distance so far [m] of each configuration
FLAG = 1  # 1.0 where the exact test of the current pair must run
MID = 2  # rows MID + 3 c + axis: capsule c's midpoint [m]


@_njit(inline="always")
def lane_rows(n_caps: int) -> int:
    """Rows of ``Scratch.lanes``: best, flag, the capsule midpoints and AABBs (lo, hi)."""
    return MID + 9 * n_caps


@_njit(inline="always")
def box_row(n_caps: int, c: int) -> int:
    """The first of the 6 rows (lo x, y, z, hi x, y, z) [m] of capsule c's AABB in the lanes."""
    return MID + 3 * n_caps + 6 * c


@_njit(_nrt=False)
def _floor_rows(z0: np.ndarray, z1: np.ndarray, r: float, best: np.ndarray, m: int) -> None:
    """best[k] = min(best[k], lower end height - r) [m] for k < m."""
    for k in range(m):
        d = min(z0[k], z1[k]) - r
        best[k] = d if d < best[k] else best[k]


@_njit(_nrt=False)
def _wall_rows(x0: np.ndarray, x1: np.ndarray, low: float, high: float, r: float,
               best: np.ndarray, m: int) -> None:
    """best[k] = min(best[k], the capsule's distances inside the walls low..high) [m]."""
    for k in range(m):
        best[k] = min(best[k], min(x0[k], x1[k]) - low - r, high - max(x0[k], x1[k]) - r)


@_njit(_nrt=False)
def _midpoint_rows(x0: np.ndarray, x1: np.ndarray, mid: np.ndarray, m: int) -> None:
    """mid[k] = the midpoint coordinate of x0[k], x1[k] (as ``placement.capsule_midpoint``)."""
    for k in range(m):
        h = 0.5 * (x1[k] - x0[k])
        mid[k] = x0[k] + h


@_njit(_nrt=False)
def _box_rows(x0: np.ndarray, x1: np.ndarray, r: float, lo: np.ndarray, hi: np.ndarray,
              m: int) -> None:
    """One axis of the capsule AABBs (as ``obstacle_tests.capsule_boxes``)."""
    for k in range(m):
        lo[k] = min(x0[k], x1[k]) - r
        hi[k] = max(x0[k], x1[k]) + r


@_njit(_nrt=False)
def _sphere_flags(ax: np.ndarray, ay: np.ndarray, az: np.ndarray, bx: np.ndarray,
                  by: np.ndarray, bz: np.ndarray, reach: float, bound: float, bound_is_best: bool,
                  live_from: float, best: np.ndarray, flag: np.ndarray, m: int) -> int:
    """flag[k] = 1.0 where configuration k is live (best[k] >= live_from) and the bounding
    spheres about the midpoints a, b (radii summing to ``reach``) [m] are closer than
    reach + bound (bound = best[k] if ``bound_is_best``); the number flagged."""
    n = 0
    for k in range(m):
        b = best[k] if bound_is_best else bound
        apart = reach + b
        dx = ax[k] - bx[k]
        dy = ay[k] - by[k]
        dz = az[k] - bz[k]
        need = best[k] >= live_from and apart > 0.0 and dx * dx + dy * dy + dz * dz < apart * apart
        flag[k] = 1.0 if need else 0.0
        n += 1 if need else 0
    return n


@_njit(_nrt=False)
def _box_flags(lx: np.ndarray, ly: np.ndarray, lz: np.ndarray, hx: np.ndarray, hy: np.ndarray,
               hz: np.ndarray, o_lo: np.ndarray, o_hi: np.ndarray, bound: float,
               bound_is_best: bool, live_from: float, best: np.ndarray, flag: np.ndarray,
               m: int) -> tuple[int, int]:
    """flag[k] = 1.0 where configuration k is live and the capsule AABB (lx..hx, ...) is not
    farther than the bound (``bvh.gap_at_least``) from the obstacle AABB o_lo..o_hi (3,) [m];
    (configurations live, flagged)."""
    olx, oly, olz, ohx, ohy, ohz = o_lo[0], o_lo[1], o_lo[2], o_hi[0], o_hi[1], o_hi[2]
    n_live = 0
    n = 0
    for k in range(m):
        t = best[k] if bound_is_best else bound
        gx = max(lx[k] - ohx, olx - hx[k])
        gy = max(ly[k] - ohy, oly - hy[k])
        gz = max(lz[k] - ohz, olz - hz[k])
        s = 0.0
        s += gx * gx if gx > 0.0 else 0.0
        s += gy * gy if gy > 0.0 else 0.0
        s += gz * gz if gz > 0.0 else 0.0
        far = s > 0.0 and (t <= 0.0 or s >= t * t * (1.0 + 1e-12))
        live = best[k] >= live_from
        need = live and not far
        flag[k] = 1.0 if need else 0.0
        n_live += 1 if live else 0
        n += 1 if need else 0
    return n_live, n


@_njit(inline="always")
def _load_capsule(placed: np.ndarray, c: int, k: int, world: np.ndarray) -> None:
    """Capsule c of the chunk's configuration k from the rows into world[c] (6,)."""
    for j in range(6):
        world[c, j] = placed[6 * c + j, k]


@_njit(_nrt=False)
def query_chunk(q: np.ndarray, k0: int, k1: int, arm: ArmArrays, obs: ObstacleArrays,
                ob_center: np.ndarray, margin: float, mode: int, use_tree: bool,
                out: np.ndarray, work: Scratch, ceiling: np.ndarray) -> tuple[int, int]:
    """``kernel.query_core`` of configurations k0..k1-1 of q (N, 6) into out[k0:k1], with the
    obstacle boxes of ``work`` fitted when centres are shared (K = 1); (exact tests, box
    tests). ``work`` holds chunk rows (``kernel.scratch`` with chunk >= k1 - k0); ``ceiling``
    as in ``kernel.query_core``."""
    cap_link, cap_r, floor_caps, self_pairs = arm.cap_link, arm.cap_r, arm.floor_caps, \
        arm.self_pairs
    walls = arm.walls
    world, reach, placed, lanes = work.world, work.reach, work.placed, work.lanes
    m = k1 - k0
    n_caps = cap_link.shape[0]
    n_obs = obs.kind.shape[0]
    any_mode = mode == MODE_ANY
    live_from = margin if any_mode else -np.inf  # MODE_ANY: a configuration below is decided
    best, flag = lanes[BEST], lanes[FLAG]
    n_exact = 0
    n_boxes = 0
    place_chunk(q, k0, k1, arm.dh, cap_link, arm.cap_local, work.chain, placed)
    if ceiling.shape[0] > 0 and not any_mode:
        for k in range(m):
            best[k] = ceiling[k0 + k] + margin
    else:
        for k in range(m):
            best[k] = np.inf
    for i in range(floor_caps.shape[0]):
        c = floor_caps[i]
        _floor_rows(placed[6 * c + 2], placed[6 * c + 5], cap_r[c], best, m)
    for ax in range(3):
        if math.isfinite(walls[0, ax]) or math.isfinite(walls[1, ax]):
            for c in range(n_caps):  # the moving links stay inside the box [walls[0], walls[1]]
                if cap_link[c] > 0:
                    _wall_rows(placed[6 * c + ax], placed[6 * c + 3 + ax], walls[0, ax],
                               walls[1, ax], cap_r[c], best, m)
    # self-collision, bounding spheres first
    if self_pairs.shape[0] > 0:
        for c in range(n_caps):
            for ax in range(3):
                _midpoint_rows(placed[6 * c + ax], placed[6 * c + 3 + ax],
                               lanes[MID + 3 * c + ax], m)
    for i in range(self_pairs.shape[0]):
        a = self_pairs[i, 0]
        b = self_pairs[i, 1]
        ra, rb = MID + 3 * a, MID + 3 * b
        if _sphere_flags(lanes[ra], lanes[ra + 1], lanes[ra + 2], lanes[rb], lanes[rb + 1],
                         lanes[rb + 2], reach[a] + reach[b], margin, not any_mode, live_from,
                         best, flag, m) == 0:
            continue
        for k in range(m):
            if flag[k] != 0.0:
                _load_capsule(placed, a, k, world)
                _load_capsule(placed, b, k, world)
                d = segment_segment_distance(world[a, 0:3], world[a, 3:6], world[b, 0:3],
                                             world[b, 3:6]) - cap_r[a] - cap_r[b]
                if d < best[k]:
                    best[k] = d
    # obstacles
    if n_obs > 0 and ob_center.shape[0] == 1 and (not use_tree or n_obs < TREE_MIN_OBSTACLES):
        centers = ob_center[0]
        if use_tree:  # few obstacles: one AABB test per pair, then the exact test
            for c in range(n_caps):
                rc = box_row(n_caps, c)
                for ax in range(3):
                    _box_rows(placed[6 * c + ax], placed[6 * c + 3 + ax], cap_r[c],
                              lanes[rc + ax], lanes[rc + 3 + ax], m)
        for c in range(n_caps):
            rc = box_row(n_caps, c)
            for mo in range(n_obs):
                if use_tree:
                    n_live, n_flag = _box_flags(
                        lanes[rc], lanes[rc + 1], lanes[rc + 2], lanes[rc + 3], lanes[rc + 4],
                        lanes[rc + 5], work.prim_lo[mo], work.prim_hi[mo], margin,
                        not any_mode, live_from, best, flag, m)
                    n_boxes += n_live
                    if n_flag == 0:
                        continue
                for k in range(m):
                    if (flag[k] != 0.0) if use_tree else best[k] >= live_from:
                        _load_capsule(placed, c, k, world)
                        n_exact += 1
                        best[k] = exact_pair(world, c, cap_r[c], obs, mo, centers, margin,
                                             any_mode, best[k])
    elif n_obs > 0:  # per-configuration centres or the hierarchy: one configuration at a time
        tests = (work.cap_lo, work.cap_hi, work.a_lo, work.a_hi, work.o_lo, work.o_hi,
                 work.prim_lo, work.prim_hi, work.stack_a, work.stack_o)
        for k in range(m):
            if best[k] < live_from:
                continue
            kk = k0 + k if ob_center.shape[0] > 1 else 0
            if use_tree and ob_center.shape[0] > 1:
                refit_obstacles(ob_center[kk], obs.ext, obs.tree_child, obs.tree_prim,
                                work.prim_lo, work.prim_hi, work.o_lo, work.o_hi)
            for c in range(n_caps):
                _load_capsule(placed, c, k, world)
            best[k], n_e, n_b = obstacles_one(world, cap_r, arm.tree_child, arm.tree_prim, obs,
                                              ob_center[kk], margin, any_mode, use_tree, best[k],
                                              tests)
            n_exact += n_e
            n_boxes += n_b
    for k in range(m):
        if any_mode:
            out[k0 + k] = 1.0 if best[k] < margin else 0.0
        else:
            out[k0 + k] = best[k] - margin
    return n_exact, n_boxes
