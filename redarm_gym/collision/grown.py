"""Clearance against obstacles grown by a ball, with centres and growths chosen per configuration.

A set of M obstacles (spheres and axis-aligned or rotated boxes) is given once
(``GrownObstacles``); each configuration k of a batch reads the obstacles' centres and growths
from one row ``slot[k]`` of ``centers`` (S, M, 3) [m] and ``growth`` (S, M) [m]. The clearance of
a capsule and an obstacle grown by g (the Minkowski sum of the obstacle and a ball of radius g)
is exactly the capsule's signed distance to the obstacle minus g; an infinite growth covers
everything (clearance -inf). This is the query of a reachable-set predictor: slot s is a slice
of time, each obstacle's set over it its observed shape grown by how far it can have moved.

The floor, the walls and self-collision are the checker's own (``CollisionChecker.clearance``
without obstacles); the answer is the minimum of both, minus the checker's margin for the
obstacles as in ``clearance``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import NamedTuple

import numpy as np

from redarm_gym.collision import kernel
from redarm_gym.collision.checker import CollisionChecker
from redarm_gym.collision.errors import CollisionQueryError
from redarm_gym.collision.kernel import (
    SPHERE,
    _capsule_obstacle,
    capsule_midpoint,
    place_capsules,
)
from redarm_gym.robot.numba_cache import cache_dir, cached_njit

_njit = cached_njit(cache_dir(Path(__file__).parent, (*kernel._CACHED_SOURCES, "grown.py"),
                              tag="grown"))


class GrownObstacles(NamedTuple):
    """The fixed geometry of M obstacles: ``kind`` (M,) ``kernel.SPHERE`` or ``kernel.BOX``,
    ``rot`` (M, 3, 3) box rotations, ``half`` (M, 3) [m] box half extents (a sphere's radius in
    [m, 0])."""

    kind: np.ndarray
    rot: np.ndarray
    half: np.ndarray

    @classmethod
    def of(cls, radii: np.ndarray, half_extents: np.ndarray, is_box: np.ndarray
           ) -> GrownObstacles:
        """Spheres of ``radii`` (M,) [m] and, where ``is_box``, axis-aligned boxes of
        ``half_extents`` (M, 3) [m]."""
        is_box = np.asarray(is_box, dtype=bool)
        m = len(is_box)
        half = np.zeros((m, 3))
        half[:, 0] = radii
        half[is_box] = np.asarray(half_extents, dtype=np.float64)[is_box]
        kind = np.where(is_box, kernel.BOX, SPHERE).astype(np.int64)
        rot = np.tile(np.eye(3), (m, 1, 1))  # writable: numba types read-only arrays apart
        return cls(kind, rot, np.ascontiguousarray(half))


@_njit()
def _grown_kernel(q: np.ndarray, slot: np.ndarray, centers: np.ndarray, growth: np.ndarray,
                  dh: np.ndarray, cap_link: np.ndarray, cap_local: np.ndarray,
                  cap_r: np.ndarray, kind: np.ndarray, rot: np.ndarray, half: np.ndarray,
                  ceiling: np.ndarray, out: np.ndarray) -> None:
    n_caps = cap_link.shape[0]
    n_obs = kind.shape[0]
    n_covers = growth.shape[2]
    world = np.empty((n_caps, 6))
    mid = np.empty((n_caps, 3))
    reach = np.empty(n_caps)
    bound = np.empty(n_obs)  # radius of a ball around each obstacle
    for m in range(n_obs):
        bound[m] = half[m, 0] if kind[m] == SPHERE else math.sqrt(
            half[m, 0] ** 2 + half[m, 1] ** 2 + half[m, 2] ** 2)
    for k in range(q.shape[0]):
        place_capsules(q[k], dh, cap_link, cap_local, world)
        for c in range(n_caps):  # a bounding ball of each capsule
            reach[c] = math.sqrt(capsule_midpoint(world, c, mid)) + cap_r[c]
        s = slot[k]
        best = ceiling[k]  # min(clearance, ceiling): pairs farther than it are skipped
        for m in range(n_obs):
            # the obstacle lies in every cover: its distance is at least the largest cover's
            far = -np.inf
            for j in range(n_covers):
                g = growth[s, m, j]
                if not math.isfinite(g):
                    continue  # this cover holds everything: it says nothing
                ctr = centers[s, m, j]
                near = best  # only distances below best matter
                for c in range(n_caps):
                    dx = mid[c, 0] - ctr[0]
                    dy = mid[c, 1] - ctr[1]
                    dz = mid[c, 2] - ctr[2]
                    # the balls' gap is a lower bound of the pair's distance
                    if math.sqrt(dx * dx + dy * dy + dz * dz) - reach[c] - bound[m] - g >= near:
                        continue
                    d = _capsule_obstacle(world, c, cap_r[c], kind[m], ctr, rot[m], half[m],
                                          -np.inf, near + g) - g
                    if d < near:
                        near = d
                if near > far:
                    far = near
                if far >= best:
                    break  # this obstacle is no nearer than another one
            if far < best:
                best = far
        out[k] = best


def grown_clearance(checker: CollisionChecker, Q: np.ndarray, obstacles: GrownObstacles,
                    centers: np.ndarray, growth: np.ndarray, slot: np.ndarray,
                    ceiling: np.ndarray | None = None) -> np.ndarray:
    """Signed clearance [m] (N,) of configurations ``Q`` (N, 6): configuration k against the
    obstacles at ``centers[slot[k]]`` grown by ``growth[slot[k]]`` (module docstring).

    ``centers`` (S, M, 3) and ``growth`` (S, M) give one cover per obstacle; (S, M, K, 3) and
    (S, M, K) give K covers, each holding the obstacle (it lies in their intersection), and the
    clearance from the obstacle is the largest of its covers' (an infinite growth: a cover that
    says nothing; all K infinite: clearance -inf). ``ceiling`` (N,) [m], optional, for a
    caller that only compares the values with thresholds below it: a clearance below
    ceiling[k] is the same, one at or above it comes back as some value at least
    ceiling[k] - 1e-12 [m] (no larger than the clearance), and the obstacle pairs farther
    than it are not measured.
    """
    q = np.ascontiguousarray(Q, dtype=np.float64).reshape(-1, 6)
    if not np.all(np.isfinite(q)):
        raise CollisionQueryError("Q contains NaN or inf values")
    slot = np.ascontiguousarray(slot, dtype=np.int64).reshape(-1)
    centers = np.asarray(centers, dtype=np.float64)
    growth = np.asarray(growth, dtype=np.float64)
    if centers.ndim == 3 and growth.ndim == 2:  # one cover per obstacle
        centers, growth = centers[:, :, None], growth[:, :, None]
    centers = np.ascontiguousarray(centers)
    growth = np.ascontiguousarray(growth)
    m = len(obstacles.kind)
    if (slot.shape != (len(q),) or centers.ndim != 4 or centers.shape[1] != m
            or centers.shape[3] != 3 or growth.shape != centers.shape[:3]):
        raise CollisionQueryError(
            f"slot must be ({len(q)},), centers (S, {m}, [K,] 3) and growth (S, {m}[, K]); got "
            f"{slot.shape}, {centers.shape}, {growth.shape}")
    if len(slot) and (slot.min() < 0 or slot.max() >= len(centers)):
        raise CollisionQueryError(f"slot indices must lie in [0, {len(centers)})")
    static = checker.clearance(q, ())
    if m == 0:
        return static
    if ceiling is None:
        top = np.full(len(q), np.inf)
    else:  # the kernel's values before the margin is taken off
        top = np.asarray(ceiling, dtype=np.float64) + checker.margin
        if top.ndim == 0:
            top = np.full(len(q), top)
        elif top.shape != (len(q),):
            raise CollisionQueryError(
                f"ceiling must be one value or ({len(q)},), got shape {top.shape}")
    out = np.empty(len(q))
    a = checker.arm_arrays
    _grown_kernel(q, slot, centers, growth, a.dh, a.cap_link, a.cap_local, a.cap_r,
                  obstacles.kind, obstacles.rot, obstacles.half, top, out)
    return np.minimum(static, out - checker.margin)
