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

import hashlib
import math
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numba
import numpy as np

from redarm_gym.collision.bvh import box_gap, box_size, refit
from redarm_gym.collision.distance import (
    segment_box_signed_distance,
    segment_point_distance,
    segment_segment_distance,
)

# numba's on-disk cache is stamped with the source of the file that defines a kernel only, but
# these kernels compile in functions of ``distance`` and ``bvh``: after an edit there, numba would
# load stale machine code (touching this file does not help: numba 0.68 stamps the content, not
# the mtime). So the kernels are cached in a directory named by a hash of all three sources:
# other sources, other directory. Stale directories of this checkout are removed. Nothing outside
# the cache directory is written; with no writable cache directory the kernels are not cached.
_CACHED_SOURCES = ("kernel.py", "distance.py", "bvh.py")


def _cache_dir(here: Path, sources: tuple[str, ...] = _CACHED_SOURCES) -> str | None:
    """The kernels' numba cache directory (created) for the current ``sources`` in ``here``.

    First writable of ``NUMBA_CACHE_DIR`` (if set), ``here/__pycache__``, ``~/.cache/redarm_gym``;
    None if no source can be read or no directory written.
    """
    try:
        digest = hashlib.sha256(b"".join((here / name).read_bytes() for name in sources))
        bases = [Path(numba.config.CACHE_DIR)] if numba.config.CACHE_DIR else []
        bases += [here / "__pycache__", Path.home() / ".cache" / "redarm_gym"]
    except (OSError, RuntimeError):  # sources not on disk (zip, frozen) or no home directory
        return None
    tag = "kernel-" + hashlib.sha1(str(here.resolve()).encode()).hexdigest()[:8]
    for base in bases:
        path = base / f"{tag}-{digest.hexdigest()[:16]}"
        try:
            path.mkdir(parents=True, exist_ok=True)
            tempfile.TemporaryFile(dir=path).close()
        except OSError:
            continue
        for old in base.glob(f"{tag}-*"):
            if old != path:
                shutil.rmtree(old, ignore_errors=True)
        return str(path)
    return None


_CACHE_DIR = _cache_dir(Path(__file__).parent)


def _njit(**options: Any) -> Callable[[Callable[..., Any]], Any]:
    """``numba.njit(**options)``, cached in ``_CACHE_DIR`` (not cached without one).

    numba places a cache when the function is decorated, in ``config.CACHE_DIR`` if set: it is set
    to ``_CACHE_DIR`` for that moment and restored.
    """
    def decorate(func: Callable[..., Any]) -> Any:
        if _CACHE_DIR is None:
            return numba.njit(**options)(func)
        saved = numba.config.CACHE_DIR
        numba.config.CACHE_DIR = _CACHE_DIR
        try:
            return numba.njit(cache=True, **options)(func)
        finally:
            numba.config.CACHE_DIR = saved

    return decorate


TREE_MIN_OBSTACLES = 8  # below this, a flat loop of per-pair AABB tests beats the traversal
MODE_ANY = 0
MODE_MIN = 1
SPHERE = 0
BOX = 1


@_njit()
def place_capsules(q: np.ndarray, k: int, joints: np.ndarray, cap_link: np.ndarray,
                   cap_local: np.ndarray, world: np.ndarray) -> None:
    """World endpoints (C, 6) = (p0, p1) of the capsules for configuration q[k].

    The modified-DH product of Eq. (1) with the constants precomputed (``arm_geometry`` joint
    table: a, cos alpha, sin alpha, d, cos theta, sin theta, prismatic); only the revolute
    joints cost a cos/sin. Kept here rather than calling the robot's FK kernel because numba's
    on-disk cache does not notice changes in functions of other modules. Tested against
    ``RedArm.link_poses``. Capsules must be sorted by link.
    """
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    px, py, pz = 0.0, 0.0, 0.0
    n_caps = cap_link.shape[0]
    c = 0
    for link in range(joints.shape[0] + 1):
        if link > 0:
            i = link - 1
            a, ca, sa = joints[i, 0], joints[i, 1], joints[i, 2]
            if joints[i, 6] > 0.5:
                d, ct, st = q[k, i], joints[i, 4], joints[i, 5]
            else:
                d, ct, st = joints[i, 3], math.cos(q[k, i]), math.sin(q[k, i])
            l10, l11 = st * ca, ct * ca
            l20, l21 = st * sa, ct * sa
            ly, lz = -sa * d, ca * d
            px, py, pz = (px + r00 * a + r01 * ly + r02 * lz,
                          py + r10 * a + r11 * ly + r12 * lz,
                          pz + r20 * a + r21 * ly + r22 * lz)
            r00, r01, r02 = (r00 * ct + r01 * l10 + r02 * l20, -r00 * st + r01 * l11 + r02 * l21,
                             -r01 * sa + r02 * ca)
            r10, r11, r12 = (r10 * ct + r11 * l10 + r12 * l20, -r10 * st + r11 * l11 + r12 * l21,
                             -r11 * sa + r12 * ca)
            r20, r21, r22 = (r20 * ct + r21 * l10 + r22 * l20, -r20 * st + r21 * l11 + r22 * l21,
                             -r21 * sa + r22 * ca)
        while c < n_caps and cap_link[c] == link:
            for e in range(2):
                x, y, z = cap_local[c, 3 * e], cap_local[c, 3 * e + 1], cap_local[c, 3 * e + 2]
                world[c, 3 * e] = r00 * x + r01 * y + r02 * z + px
                world[c, 3 * e + 1] = r10 * x + r11 * y + r12 * z + py
                world[c, 3 * e + 2] = r20 * x + r21 * y + r22 * z + pz
            c += 1


@_njit()
def place_capsules_batch(q: np.ndarray, joints: np.ndarray, cap_link: np.ndarray,
                         cap_local: np.ndarray, world: np.ndarray) -> None:
    """``place_capsules`` for every configuration of q (N, 6) into world (N, C, 6)."""
    for k in range(q.shape[0]):
        place_capsules(q, k, joints, cap_link, cap_local, world[k])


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
def _exact_pair(world: np.ndarray, c: int, r: float, obs: tuple, m: int, centers: np.ndarray,
                margin: float, any_mode: bool, best: float) -> float:
    """min(best, exact distance of capsule c and obstacle m)."""
    stop = margin if any_mode else -np.inf  # early exit of the capsule-box search
    skip = margin if any_mode else best  # values above this cannot change the answer
    return min(best, _capsule_obstacle(world, c, r, obs[0][m], centers[m], obs[1][m], obs[2][m],
                                       stop, skip))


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


@_njit()
def query_kernel(q: np.ndarray, arm: tuple, obs: tuple, ob_center: np.ndarray, margin: float,
                 mode: int, use_tree: bool, out: np.ndarray, counters: np.ndarray) -> None:
    """Evaluate configurations q (N, 6) into ``out`` (N,); see the module docstring.

    arm = (joints, cap_link, cap_local, cap_r, floor_caps, self_pairs, a_child, a_prim, walls)
    with walls (2, 3) = workspace (low, high) [m], +-inf where there is no wall;
    obs = (kind, rot, half, ext, o_child, o_prim). ob_center is (K, M, 3) with K = 1 (one time
    for all) or K = N (one time per configuration). counters[0] += exact capsule-obstacle
    tests, counters[1] += box tests. One function with local counters on purpose: measured
    ~1.4x faster than the same body in a called function writing to ``counters``.
    """
    joints, cap_link, cap_local, cap_r, floor_caps, self_pairs, a_child, a_prim, walls = arm
    has_walls = np.isfinite(walls).any()
    ob_kind, o_child, o_prim = obs[0], obs[4], obs[5]
    n = q.shape[0]
    n_caps = cap_link.shape[0]
    n_obs = ob_kind.shape[0]
    world = np.empty((n_caps, 6))
    mid = np.empty((n_caps, 3))
    reach = np.empty(n_caps)
    cap_lo = np.empty((n_caps, 3))
    cap_hi = np.empty((n_caps, 3))
    na = a_child.shape[0]
    a_lo = np.empty((na, 3))
    a_hi = np.empty((na, 3))
    no = o_child.shape[0]
    o_lo = np.empty((max(no, 1), 3))
    o_hi = np.empty((max(no, 1), 3))
    prim_lo = np.empty((max(n_obs, 1), 3))
    prim_hi = np.empty((max(n_obs, 1), 3))
    stack_a = np.empty(na + no + 8, dtype=np.int64)
    stack_o = np.empty(na + no + 8, dtype=np.int64)
    n_exact = 0
    n_boxes = 0
    any_mode = mode == MODE_ANY
    if use_tree and n_obs > 0 and ob_center.shape[0] == 1:
        _refit_obstacles(ob_center[0], obs[3], o_child, o_prim, prim_lo, prim_hi, o_lo, o_hi)
    for k in range(n):
        place_capsules(q, k, joints, cap_link, cap_local, world)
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
                hx = 0.5 * (world[c, 3] - world[c, 0])
                hy = 0.5 * (world[c, 4] - world[c, 1])
                hz = 0.5 * (world[c, 5] - world[c, 2])
                mid[c, 0] = world[c, 0] + hx
                mid[c, 1] = world[c, 1] + hy
                mid[c, 2] = world[c, 2] + hz
                reach[c] = math.sqrt(hx * hx + hy * hy + hz * hz) + cap_r[c]
            bound = margin if any_mode else best
            for i in range(self_pairs.shape[0]):
                a = self_pairs[i, 0]
                b = self_pairs[i, 1]
                dx = mid[a, 0] - mid[b, 0]
                dy = mid[a, 1] - mid[b, 1]
                dz = mid[a, 2] - mid[b, 2]
                if math.sqrt(dx * dx + dy * dy + dz * dz) - reach[a] - reach[b] >= bound:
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
                _refit_obstacles(centers, obs[3], o_child, o_prim, prim_lo, prim_hi, o_lo, o_hi)
            if not use_tree or n_obs < TREE_MIN_OBSTACLES:
                flat = use_tree  # few obstacles: one AABB test per pair, then the exact test
                if flat:
                    _capsule_boxes(world, cap_r, cap_lo, cap_hi)
                for c in range(n_caps):
                    for m in range(n_obs):
                        if flat:
                            n_boxes += 1
                            gap = box_gap(cap_lo[c], cap_hi[c], prim_lo[m], prim_hi[m])
                            if gap > 0.0 and gap >= (margin if any_mode else best):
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
                    gap = box_gap(a_lo[i], a_hi[i], o_lo[j], o_hi[j])
                    if any_mode:
                        if gap > 0.0 and gap >= margin:
                            continue
                    elif gap > 0.0 and gap >= best:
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
                max_samples: int, arm: tuple, obs: tuple, centers: np.ndarray, margin: float,
                use_tree: bool, counters: np.ndarray) -> tuple[bool, int]:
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
    for e in range(2):
        for j in range(6):
            qs[0, j] = qa[j] + e * (qb[j] - qa[j])
        query_kernel(qs, arm, obs, centers3, margin, MODE_MIN, use_tree, value, counters)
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
        query_kernel(qs, arm, obs, centers3, margin, MODE_MIN, use_tree, value, counters)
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
                 max_samples: int, arm: tuple, obs: tuple, centers: np.ndarray, margin: float,
                 use_tree: bool, counters: np.ndarray, out: np.ndarray) -> int:
    """``edge_kernel`` for each row pair of qa, qb (N, 6) into ``out`` (N,); total samples."""
    total = 0
    for i in range(qa.shape[0]):
        hit, samples = edge_kernel(qa[i], qb[i], weights, resolution, max_samples, arm, obs,
                                   centers, margin, use_tree, counters)
        out[i] = hit
        total += samples
    return total
