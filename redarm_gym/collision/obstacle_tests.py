"""Capsule-obstacle tests of one placed configuration: the exact pair test, the flat loop of
per-pair AABB tests and the descent of the arm and obstacle AABB trees (``kernel``).

Thresholds as in ``kernel``: in ``MODE_ANY`` a test may stop at the first pair closer than
``margin``; in ``MODE_MIN`` values above the best so far cannot change the answer.
"""
from __future__ import annotations

import numpy as np

from redarm_gym.collision.bvh import box_gap_sq, box_size, gap_at_least, refit
from redarm_gym.collision.distance import segment_box_signed_distance, segment_point_distance
from redarm_gym.collision.kernel_base import SPHERE, TREE_MIN_OBSTACLES, ObstacleArrays
from redarm_gym.collision.kernel_base import njit as _njit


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
def exact_pair(world: np.ndarray, c: int, r: float, obs: ObstacleArrays, m: int,
               centers: np.ndarray, margin: float, any_mode: bool, best: float) -> float:
    """min(best, exact distance of capsule c and obstacle m)."""
    stop = margin if any_mode else -np.inf  # early exit of the capsule-box search
    skip = margin if any_mode else best  # values above this cannot change the answer
    return min(best, _capsule_obstacle(world, c, r, obs.kind[m], centers[m], obs.rot[m],
                                       obs.half[m], stop, skip))


@_njit(inline="always")
def refit_obstacles(centers: np.ndarray, ext: np.ndarray, child: np.ndarray, prim: np.ndarray,
                    prim_lo: np.ndarray, prim_hi: np.ndarray, lo: np.ndarray,
                    hi: np.ndarray) -> None:
    """The obstacles' AABBs (M, 3) about ``centers`` (M, 3) [m], and their tree's node boxes."""
    for m in range(centers.shape[0]):
        for ax in range(3):
            prim_lo[m, ax] = centers[m, ax] - ext[m, ax]
            prim_hi[m, ax] = centers[m, ax] + ext[m, ax]
    refit(child, prim, prim_lo, prim_hi, lo, hi)


@_njit(inline="always")
def capsule_boxes(world: np.ndarray, cap_r: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> None:
    """AABBs (C, 3) of the placed capsules."""
    for c in range(world.shape[0]):
        for ax in range(3):
            lo[c, ax] = min(world[c, ax], world[c, 3 + ax]) - cap_r[c]
            hi[c, ax] = max(world[c, ax], world[c, 3 + ax]) + cap_r[c]


@_njit(inline="always")
def obstacles_one(world: np.ndarray, cap_r: np.ndarray, a_child: np.ndarray,
                  a_prim: np.ndarray, obs: ObstacleArrays, centers: np.ndarray,
                  margin: float, any_mode: bool, use_tree: bool, best: float, work: tuple
                  ) -> tuple[float, int, int]:
    """The obstacles against the placed capsules world (C, 6) of one configuration, from the
    best distance so far: (best, exact tests, box tests).

    ``work`` = (cap_lo, cap_hi, a_lo, a_hi, o_lo, o_hi, prim_lo, prim_hi, stack_a, stack_o) of
    ``kernel.Scratch``, with the obstacle boxes already fitted about ``centers``.
    """
    cap_lo, cap_hi, a_lo, a_hi, o_lo, o_hi, prim_lo, prim_hi, stack_a, stack_o = work
    o_child, o_prim = obs.tree_child, obs.tree_prim
    n_caps = world.shape[0]
    n_obs = obs.kind.shape[0]
    n_exact = 0
    n_boxes = 0
    if not use_tree or n_obs < TREE_MIN_OBSTACLES:
        flat = use_tree  # few obstacles: one AABB test per pair, then the exact test
        if flat:
            capsule_boxes(world, cap_r, cap_lo, cap_hi)
        for c in range(n_caps):
            for m in range(n_obs):
                if flat:
                    n_boxes += 1
                    if gap_at_least(box_gap_sq(cap_lo[c], cap_hi[c], prim_lo[m], prim_hi[m]),
                                    margin if any_mode else best):
                        continue
                n_exact += 1
                best = exact_pair(world, c, cap_r[c], obs, m, centers, margin, any_mode, best)
                if any_mode and best < margin:
                    return best, n_exact, n_boxes
        return best, n_exact, n_boxes
    capsule_boxes(world, cap_r, cap_lo, cap_hi)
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
            best = exact_pair(world, c, cap_r[c], obs, m, centers, margin, any_mode, best)
            if any_mode and best < margin:
                return best, n_exact, n_boxes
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
    return best, n_exact, n_boxes
