"""The compiled inner loops of ``hs`` among static obstacles (numba, cached).

They call the collision package's own compiled query (``kernel.query_kernel`` in
``MODE_MIN``) with the arrays a ``CollisionChecker`` packs (``planners.static_world``), so each
answer is the one ``checker.clearance`` or ``checker.edge_in_collision`` would give; what they
save is the Python around each call and, for segments, one query call per sample (``_edge``:
the checker's bisection level by level).

- ``batch_kernel``, ``score_kernel``: ``hs._Batch``'s paths, costs and sample counts, and the
  objective of harmonies (their samples in one query).
- ``first_verified``: the best feasible harmony of a new memory that passes the edge check.
- ``path_first_blocked``: the first segment of a path that is not proven free.
- ``shortcut_kernel``: ``paths.shortcut`` (greedy vertex skipping, then random shortcuts from
  pre-drawn numbers), with which of the result's segments it proved free.
- ``first_plan``: ``hs``'s common plan in one call (the ends, the direct edge, the first run up
  to its first verified path, its shortcutting and the check of the result).

An edge whose ends leave the joint limits (``EDGE_BEYOND_LIMITS``) is not decided here: the
caller asks the checker (it widens the motion bound).
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from redarm_gym.collision import kernel
from redarm_gym.collision.views import cut, cut1
from redarm_gym.robot import dh_rows
from redarm_gym.robot.numba_cache import cache_dir, cached_njit

_HERE = Path(__file__).parent
_COLLISION = Path(kernel.__file__).parent
_CACHED_SOURCES = ("hs_kernels.py", *(  # the collision kernels' own sources, whatever they are
    os.path.relpath(_COLLISION / name, _HERE) for name in kernel._CACHED_SOURCES))
_njit = cached_njit(cache_dir(_HERE, _CACHED_SOURCES, tag="hs"))

EDGE_FREE = kernel.EDGE_FREE
EDGE_HIT = kernel.EDGE_HIT
EDGE_BEYOND_LIMITS = kernel.EDGE_BEYOND_LIMITS
_EDGE_CHUNK = 32  # configurations per chunk of the edge checks' queries (levels are small)
_EDGE_ROOM_SEGMENTS = 16  # segments and open intervals ``_edges_in`` finds room for in the
_EDGE_ROOM_INTERVALS = 256  # buffers of ``_scratches`` (it allocates more when it needs more)
_CEILING_SLACK = 1e-9  # [m] above the clearance that still decides anything (``query_below``)
_SETTLED_SLACK = 1e-9  # [m] below a proven clearance bound: the rounding of a piece's points


@_njit(inline="always")
def _query_below(q: np.ndarray, arm: kernel.ArmArrays, obs: kernel.ObstacleArrays,
                 centers: np.ndarray, margin: float, use_tree: bool, ceiling: np.ndarray,
                 out: np.ndarray, counters: np.ndarray, work: kernel.Scratch,
                 work_one: kernel.Scratch) -> None:
    """``kernel.query_below`` inlined into the bisection: its many small queries call
    ``kernel.query_core`` directly."""
    if q.shape[0] >= kernel.PLACE_CHUNK_MIN:
        kernel.query_core(q, arm, obs, centers, margin, kernel.MODE_MIN, use_tree, out,
                          counters, work, ceiling)
    else:
        kernel.query_core(q, arm, obs, centers, margin, kernel.MODE_MIN, use_tree, out,
                          counters, work_one, ceiling)


@_njit()
def score_kernel(paths: np.ndarray, seg: np.ndarray, m: np.ndarray, idx: np.ndarray,
                 cost: np.ndarray, penalty: float, margin: float, clearance_objective: bool,
                 query: tuple, f: np.ndarray, free: np.ndarray) -> int:
    """``hs._Batch`` scoring of the harmonies ``idx``: f[idx] and free[idx]; configurations
    evaluated.

    paths (n, K + 2, 6), seg = their steps (n, K + 1, 6), m (n, K + 1) samples per segment;
    sample t of a segment lies at s = (t + 0.5) / m, a via point counts as a sample of the
    segment before it. ``query`` = (arm, obstacles, centres (1, M, 3), checker margin [m],
    use_tree, counters) of ``kernel.query_kernel``. Sums run in the order of the numpy
    version (``np.bincount``, row reductions), so the values are the same.
    """
    arm, obs = query[0], query[1]
    n_pts = 0
    for r in range(idx.shape[0]):
        for j in range(m.shape[1]):
            n_pts += m[idx[r], j] + (1 if j > 0 else 0)
    return _score_in(paths, seg, m, idx, cost, penalty, margin, clearance_objective, query,
                     f, free, kernel.scratch(arm, obs, min(n_pts, dh_rows.CHUNK)),
                     kernel.scratch(arm, obs, 0))


@_njit(inline="always")
def _score_in(paths: np.ndarray, seg: np.ndarray, m: np.ndarray, idx: np.ndarray,
              cost: np.ndarray, penalty: float, margin: float, clearance_objective: bool,
              query: tuple, f: np.ndarray, free: np.ndarray, work: kernel.Scratch,
              work_one: kernel.Scratch) -> int:
    """``score_kernel`` with the working arrays of ``kernel.query_below`` given (``work`` by
    chunks of its size: the same values whatever the size)."""
    arm, obs, centers, ck_margin, use_tree, counters = query
    n = idx.shape[0]
    n_seg = m.shape[1]
    n_pts = 0
    for r in range(n):
        for j in range(n_seg):
            n_pts += m[idx[r], j]
    n_samples = n_pts
    n_pts += n * (n_seg - 1)
    pts = np.empty((n_pts, 6))
    k = 0
    for r in range(n):
        h = idx[r]
        for j in range(n_seg):
            mj = m[h, j]
            for t in range(mj):
                s = (t + 0.5) / mj
                for c in range(6):
                    pts[k, c] = paths[h, j, c] + s * seg[h, j, c]
                k += 1
    for r in range(n):
        h = idx[r]
        for v in range(n_seg - 1):
            for c in range(6):
                pts[k, c] = paths[h, v + 1, c]
            k += 1
    clear = np.empty(n_pts)
    # a clearance above the objective's margin counts as margin: capped just above it
    ceiling = np.full(n_pts, max(margin, 0.0) + _CEILING_SLACK)
    kernel.query_below(pts, arm, obs, centers, ck_margin, use_tree, ceiling, clear, counters,
                       work, work_one)
    k = 0
    kv = n_samples
    for r in range(n):
        h = idx[r]
        hit_seg = 0.0
        violation_seg = 0.0
        n_m = 0
        for j in range(n_seg):
            mj = m[h, j]
            n_m += mj
            for _ in range(mj):
                c = clear[k]
                k += 1
                if c <= 0.0:
                    hit_seg += 1.0
                violation_seg += max(0.0, margin - c) / mj
        hit_via = 0
        violation_via = 0.0
        for v in range(n_seg - 1):
            c = clear[kv]
            kv += 1
            if c <= 0.0:
                hit_via += 1
            term = max(0.0, margin - c) / m[h, v]
            violation_via = term if v == 0 else violation_via + term
        if clearance_objective:
            violation = violation_seg + violation_via
        else:
            violation = (hit_seg + hit_via) / (n_m + n_seg - 1)
        f[h] = cost[h] + penalty * violation
        free[h] = hit_seg == 0.0 and hit_via == 0
    return n_pts


@_njit()
def batch_kernel(start: np.ndarray, goal: np.ndarray, harmonies: np.ndarray, n_via: int,
                 cost_weights: np.ndarray, sweep_weights: np.ndarray, resolution: float
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``hs._Batch``'s arrays of harmonies (n, 6 K): paths (n, K + 2, 6), their steps
    (n, K + 1, 6), path costs (n,) and samples per segment (n, K + 1) (its tool sweep over
    ``resolution``, clipped to 2..64); sums in numpy's order, so the values are the same."""
    n = harmonies.shape[0]
    n_seg = n_via + 1
    paths = np.empty((n, n_via + 2, 6))
    seg = np.empty((n, n_seg, 6))
    cost = np.empty(n)
    m = np.empty((n, n_seg), dtype=np.int64)
    for h in range(n):
        for c in range(6):
            paths[h, 0, c] = start[c]
            paths[h, n_via + 1, c] = goal[c]
        for v in range(n_via):
            for c in range(6):
                paths[h, v + 1, c] = harmonies[h, 6 * v + c]
        total = 0.0
        for j in range(n_seg):
            for c in range(6):
                seg[h, j, c] = paths[h, j + 1, c] - paths[h, j, c]
            w = seg[h, j, 0] * cost_weights[0]
            sq = w * w
            sweep = abs(seg[h, j, 0]) * sweep_weights[0]
            for c in range(1, 6):
                w = seg[h, j, c] * cost_weights[c]
                sq += w * w
                sweep += abs(seg[h, j, c]) * sweep_weights[c]
            length = math.sqrt(sq)
            total = length if j == 0 else total + length
            m[h, j] = int(min(max(np.ceil(sweep / resolution), 2.0), 64.0))
        cost[h] = total
    return paths, seg, cost, m


@_njit()
def first_verified(paths: np.ndarray, seg: np.ndarray, m: np.ndarray, cost: np.ndarray,
                   penalty: float, margin: float, clearance_objective: bool, chunk: int,
                   query: tuple, edge: tuple, f: np.ndarray, free: np.ndarray,
                   scored: np.ndarray) -> tuple[int, int, int, np.ndarray]:
    """``hs``'s start of a run, compiled: the feasible harmonies in increasing f (ties: lower
    index first), scored lazily in increasing path cost ``chunk`` at a time (f >= path cost),
    are verified (``path_first_blocked``) until one is free.

    Returns (its index or -1 when none is, status, configurations evaluated, the clearance
    bounds [m] of its path's segments (K + 1,), ``_edges_in``'s lowest); status
    ``EDGE_BEYOND_LIMITS``: a segment left the limits (the caller takes over). f, free, scored
    (n,) are ``hs._Batch``'s and are updated in place.
    """
    lowest = np.full(paths.shape[1] - 1, -np.inf)
    x, status, evaluated = _first_verified_in(paths, seg, m, cost, penalty, margin,
                                              clearance_objective, chunk, query, edge, f, free,
                                              scored, _scratches(edge), lowest)
    return x, status, evaluated, lowest


@_njit(inline="always")
def _first_verified_in(paths: np.ndarray, seg: np.ndarray, m: np.ndarray, cost: np.ndarray,
                       penalty: float, margin: float, clearance_objective: bool, chunk: int,
                       query: tuple, edge: tuple, f: np.ndarray, free: np.ndarray,
                       scored: np.ndarray, works: tuple, lowest: np.ndarray
                       ) -> tuple[int, int, int]:
    """``first_verified`` with the working arrays ``works`` (``_scratches``); lowest (K + 1,)
    or empty: the clearance bounds of the segments of the path it returns (``_edges_in``)."""
    n = cost.shape[0]
    order = np.argsort(cost, kind="mergesort")
    left = np.ones(n, dtype=np.bool_)
    no_skip = np.zeros(paths.shape[1] - 1, dtype=np.bool_)
    done = 0
    evaluated = 0
    while True:
        best = -1
        for i in range(n):
            if scored[i] and free[i] and left[i] and (best < 0 or f[i] < f[best]):
                best = i
        if best >= 0:
            bound = cost[order[done]] if done < n else np.inf
            if f[best] < bound:
                left[best] = False
                _, status, samples = _first_blocked_in(paths[best], no_skip, 0, edge, works,
                                                       lowest)
                evaluated += samples
                if status == EDGE_FREE:
                    return best, status, evaluated
                if status == EDGE_BEYOND_LIMITS:
                    return -1, status, evaluated
                continue
        if done >= n:
            return -1, EDGE_FREE, evaluated
        idx = order[done:min(n, done + chunk)]
        idx = idx[~scored[idx]]
        if idx.shape[0]:
            # (the edge checks' working arrays: chunks of ``_EDGE_CHUNK`` configurations)
            evaluated += _score_in(paths, seg, m, idx, cost, penalty, margin,
                                   clearance_objective, query, f, free, works[0], works[1])
            scored[idx] = True
        done = min(n, done + chunk)


@_njit(inline="always")
def _scratches(edge: tuple) -> tuple:
    """The working arrays for the world of ``edge``, allocated once per compiled call: those
    of ``kernel.query_below`` (by chunks of ``_EDGE_CHUNK``, one configuration at a time) and
    the float64 and int64 buffers ``_edges_in`` cuts its arrays from (``_bisection_room``)."""
    arm, obs = edge[5], edge[6]
    floats, ints = _bisection_room(_EDGE_ROOM_SEGMENTS, _EDGE_ROOM_INTERVALS)
    return (kernel.scratch(arm, obs, _EDGE_CHUNK), kernel.scratch(arm, obs, 0),
            np.empty(floats), np.empty(ints, dtype=np.int64))


@_njit(inline="always")
def _bisection_room(n_edges: int, n_intervals: int) -> tuple[int, int]:
    """(float64, int64) elements of ``_edges_in``'s arrays for ``n_edges`` segments and
    ``n_intervals`` open intervals: per segment its Lipschitz constant and clearance bound;
    status, samples, the midpoints it asks for and its row; per interval two (s0, s1, c0, c1),
    a configuration, its value and ceiling; and two owners."""
    return 2 * n_edges + 16 * n_intervals, 4 * n_edges + 2 * n_intervals


@_njit()
def _edges(qa: np.ndarray, qb: np.ndarray, edge: tuple) -> tuple[np.ndarray, int]:
    """``_edges_in``'s (status, configurations evaluated) with working arrays of its own."""
    status, samples, _ = _edges_in(qa, qb, edge, _scratches(edge))
    return status, samples


@_njit(inline="always")
def _edges_in(qa: np.ndarray, qb: np.ndarray, edge: tuple, works: tuple
              ) -> tuple[np.ndarray, int, np.ndarray]:
    """``kernel.edge_one``'s verdicts on the segments qa[e] -> qb[e] (E, 6) (``edge`` = its
    arguments before the ends): (status (E,), configurations evaluated, lowest (E,)); lowest[e]
    [m] is a lower bound of the clearance all along a free segment e (the least of its proven
    intervals' 0.5 (c0 + c1 - L w)); ``works`` from ``_scratches``.

    The same bisection (``redarm_gym.collision.edge``) for each segment, breadth first and all
    segments together: each level's midpoints in one query instead of one call per sample. An
    interval is split when its end clearances do not prove it free, whatever the order, so
    each segment's intervals and samples are those of the depth-first kernel and so is its
    verdict (the kernel's depth limit of 64 is never reached within the joint limits: 1 mm
    resolution takes < 30 halvings); only a blocked segment may be found after another number
    of samples. A clearance only decides intervals of width <= w below it, where
    clearances above 2 L w (L: the segment's Lipschitz constant) all prove them free: each
    sample's clearance is asked capped just above that (``kernel.query_below``, which then
    skips the pairs farther away), which decides every interval as the exact value would.
    The bisection itself runs in the buffers of ``works`` (``_bisect``); where they are too
    small, in fresh ones (from the start, twice the room each time).
    """
    n_edges = qa.shape[0]
    floats, ints = works[2], works[3]
    size = max(2 * n_edges, 16)
    while True:
        room_f, room_i = _bisection_room(n_edges, size)
        if floats.shape[0] < room_f or ints.shape[0] < room_i:
            floats, ints = np.empty(room_f), np.empty(room_i, dtype=np.int64)
        total = _bisect(qa, qb, edge, works, floats, ints)
        if total >= 0:
            return ints[:n_edges], total, floats[n_edges:2 * n_edges]
        size = 2 * _interval_room(n_edges, floats, ints)


@_njit(inline="always")
def _interval_room(n_edges: int, floats: np.ndarray, ints: np.ndarray) -> int:
    """Open intervals the buffers hold with ``n_edges`` segments (``_bisection_room``)."""
    return min((floats.shape[0] - 2 * n_edges) // 16, (ints.shape[0] - 4 * n_edges) // 2)


@_njit(_nrt=False)
def _bisect(qa: np.ndarray, qb: np.ndarray, edge: tuple, works: tuple, floats: np.ndarray,
            ints: np.ndarray) -> int:
    """``_edges_in``'s bisection in the buffers floats, ints (room for ``2 E`` open intervals
    at least): configurations evaluated, or -1 when more intervals are open than they hold
    (nothing is valid then). Its arrays are views of the buffers: status (E,) is ints[:E],
    lowest (E,) floats[E:2 E]. Compiled without reference counting (it allocates nothing):
    its many views cost no atomic counter updates."""
    (weights, lower, upper, resolution, max_samples, arm, obs, centers, margin, use_tree,
     counters) = edge
    work, work_one = works[0], works[1]
    n_edges = qa.shape[0]
    size = _interval_room(n_edges, floats, ints)
    lipschitz, at = cut1(floats, 0, n_edges)
    lowest, at = cut1(floats, at, n_edges)  # lower bound of the clearance on the proven part
    iv, at = cut(floats, at, size, 4)  # open intervals: s0, s1, end clearances c0, c1
    nxt, at = cut(floats, at, size, 4)  # the next level's
    qs, at = cut(floats, at, size, 6)
    value, at = cut1(floats, at, size)
    ceiling, at = cut1(floats, at, size)
    status, at_i = cut1(ints, 0, n_edges)
    used, at_i = cut1(ints, at_i, n_edges)  # samples of each segment
    want, at_i = cut1(ints, at_i, n_edges)  # midpoints each segment asks for this level
    rows, at_i = cut1(ints, at_i, n_edges)  # the segments inside the limits
    owner, at_i = cut1(ints, at_i, size)  # each open interval's segment
    nxt_owner, at_i = cut1(ints, at_i, size)
    n_rows = 0
    for e in range(n_edges):
        status[e] = EDGE_FREE
        lipschitz[e] = 0.0
        lowest[e] = np.inf
        used[e] = 0
        finite = True
        inside = True
        for j in range(6):
            finite = finite and math.isfinite(qa[e, j]) and math.isfinite(qb[e, j])
            inside = inside and lower[j] <= min(qa[e, j], qb[e, j]) \
                and max(qa[e, j], qb[e, j]) <= upper[j]
        if not finite:
            status[e] = kernel.EDGE_NOT_FINITE
        elif not inside:
            status[e] = EDGE_BEYOND_LIMITS
        else:
            rows[n_rows] = e
            n_rows += 1
            for j in range(6):
                lipschitz[e] += weights[j] * abs(qb[e, j] - qa[e, j])
    centers3 = centers.reshape((1, centers.shape[0], 3))
    for r in range(n_rows):
        e = rows[r]
        for j in range(6):
            qs[2 * r, j] = qa[e, j]
            qs[2 * r + 1, j] = qa[e, j] + 1.0 * (qb[e, j] - qa[e, j])  # as the kernel's end
        ceiling[2 * r] = ceiling[2 * r + 1] = 2.0 * lipschitz[e] + _CEILING_SLACK
    _query_below(qs[:2 * n_rows], arm, obs, centers3, margin, use_tree, ceiling[:2 * n_rows],
                 value[:2 * n_rows], counters, work, work_one)
    n_open = 0
    for r in range(n_rows):
        e = rows[r]
        if value[2 * r] < 0.0:  # the kernel stops at the first end in collision
            status[e], used[e] = EDGE_HIT, 1
        elif value[2 * r + 1] < 0.0:
            status[e], used[e] = EDGE_HIT, 2
        else:
            used[e] = 2
            owner[n_open] = e
            iv[n_open, 0], iv[n_open, 1] = 0.0, 1.0
            iv[n_open, 2], iv[n_open, 3] = value[2 * r], value[2 * r + 1]
            n_open += 1
    while n_open:
        kept = 0
        want[:] = 0
        for k in range(n_open):
            e = owner[k]
            if status[e] != EDGE_FREE:
                continue
            width = iv[k, 1] - iv[k, 0]
            least = 0.5 * (iv[k, 2] + iv[k, 3] - lipschitz[e] * width)
            if least > 0.0:  # proven free: the clearance on it is at least ``least``
                lowest[e] = min(lowest[e], least)
                continue
            if lipschitz[e] * width < resolution:
                status[e] = EDGE_HIT
                continue
            owner[kept] = e
            for j in range(4):
                iv[kept, j] = iv[k, j]
            want[e] += 1
            kept += 1
        n_mid = 0
        for k in range(kept):
            e = owner[k]
            if status[e] == EDGE_FREE and used[e] + want[e] > max_samples:
                status[e] = EDGE_HIT
        for k in range(kept):
            if status[owner[k]] == EDGE_FREE:
                owner[n_mid] = owner[k]
                for j in range(4):
                    iv[n_mid, j] = iv[k, j]
                n_mid += 1
        if n_mid == 0:
            break
        if 2 * n_mid > size:  # (rare) more intervals than the room
            return -1
        for k in range(n_mid):
            e = owner[k]
            sm = 0.5 * (iv[k, 0] + iv[k, 1])
            for j in range(6):
                qs[k, j] = qa[e, j] + sm * (qb[e, j] - qa[e, j])
            # its clearance decides intervals of half this width and less
            ceiling[k] = lipschitz[e] * (iv[k, 1] - iv[k, 0]) + _CEILING_SLACK
        _query_below(qs[:n_mid], arm, obs, centers3, margin, use_tree, ceiling[:n_mid],
                     value[:n_mid], counters, work, work_one)
        for k in range(n_mid):
            used[owner[k]] += 1
        for k in range(n_mid):
            if value[k] < 0.0:
                status[owner[k]] = EDGE_HIT
        n_next = 0
        for k in range(n_mid):
            e = owner[k]
            if status[e] != EDGE_FREE:
                continue
            sm, cm = 0.5 * (iv[k, 0] + iv[k, 1]), value[k]
            nxt_owner[n_next], nxt_owner[n_next + 1] = e, e
            nxt[n_next, 0], nxt[n_next, 1], nxt[n_next, 2], nxt[n_next, 3] = \
                iv[k, 0], sm, iv[k, 2], cm
            nxt[n_next + 1, 0], nxt[n_next + 1, 1], nxt[n_next + 1, 2], nxt[n_next + 1, 3] = \
                sm, iv[k, 1], cm, iv[k, 3]
            n_next += 2
        owner, nxt_owner, iv, nxt = nxt_owner, owner, nxt, iv
        n_open = n_next
    total = 0
    for e in range(n_edges):
        total += used[e]
    return total


@_njit()
def _edge(qa: np.ndarray, qb: np.ndarray, edge: tuple) -> tuple[int, int]:
    """``_edges`` of the one segment qa -> qb (6,): (status, configurations evaluated)."""
    status, samples, _ = _edge_in(qa, qb, edge, _scratches(edge))
    return status, samples


@_njit(inline="always")
def _edge_in(qa: np.ndarray, qb: np.ndarray, edge: tuple, works: tuple
             ) -> tuple[int, int, float]:
    """``_edge`` with the working arrays ``works`` (``_scratches``), and the segment's
    clearance bound (``_edges_in``'s lowest)."""
    status, samples, lowest = _edges_in(qa.reshape((1, 6)), qb.reshape((1, 6)), edge, works)
    return status[0], samples, lowest[0]


@_njit()
def path_first_blocked(path: np.ndarray, skip: np.ndarray, first: int,
                       edge: tuple) -> tuple[int, int, int]:
    """(index, status, configurations evaluated): the first segment k >= ``first`` of path
    (K, 6) with skip[k] False that is not proven free, and its ``kernel.edge_one`` status
    (``EDGE_HIT`` or ``EDGE_BEYOND_LIMITS``); index K - 1 and ``EDGE_FREE`` if none. The
    segments are checked together (``_edges``): those after a blocked one are checked too."""
    return _first_blocked_in(path, skip, first, edge, _scratches(edge), np.empty(0))


@_njit(inline="always")
def _first_blocked_in(path: np.ndarray, skip: np.ndarray, first: int, edge: tuple,
                      works: tuple, lowest: np.ndarray) -> tuple[int, int, int]:
    """``path_first_blocked`` with the working arrays ``works`` (``_scratches``); lowest
    (K - 1,) or empty: where given, the clearance bound of each segment it checked
    (``_edges_in``) is written to it."""
    n = 0
    for k in range(first, path.shape[0] - 1):
        n += 0 if skip[k] else 1
    todo = np.empty(n, dtype=np.int64)
    n = 0
    for k in range(first, path.shape[0] - 1):
        if not skip[k]:
            todo[n] = k
            n += 1
    status, samples, least = _edges_in(path[todo], path[todo + 1], edge, works)
    if lowest.shape[0]:
        for r in range(todo.shape[0]):
            lowest[todo[r]] = least[r]
    for r in range(todo.shape[0]):
        if status[r] != EDGE_FREE:
            return todo[r], status[r], samples
    return path.shape[0] - 1, EDGE_FREE, samples


@_njit()
def _lengths(path: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Steps (K - 1, 6), their Euclidean lengths and the arc length at each vertex (K,)."""
    n = path.shape[0] - 1
    step = path[1:] - path[:-1]
    lengths = np.empty(n)
    along = np.empty(n + 1)
    along[0] = 0.0
    for k in range(n):
        acc = step[k, 0] * step[k, 0]
        for c in range(1, 6):
            acc += step[k, c] * step[k, c]
        lengths[k] = math.sqrt(acc)
        along[k + 1] = along[k] + lengths[k]
    return step, lengths, along


@_njit()
def shortcut_kernel(path: np.ndarray, draws: np.ndarray, ends_blocked: bool, edge: tuple,
                    lowest: np.ndarray) -> tuple[np.ndarray, np.ndarray, int, int]:
    """``paths.shortcut`` of a verified path (K, 6) with the draws (n_random, 4) it would take.

    Returns (shortened path, proven (K' - 1,) bool: which of its segments were proven free,
    status, configurations evaluated); status ``EDGE_BEYOND_LIMITS`` means an edge left the
    limits and nothing is returned (the caller runs ``paths.shortcut``). The segments of the
    input count as proven (it is verified); ``ends_blocked``: path[0] -> path[-1] is known to be
    blocked (not checked again). Not interrupted by a time budget: its work is bounded.
    lowest (K - 1,): the clearance bounds [m] of the input's segments from the checks that
    proved them (``_edges_in``; -inf where not known). A piece of a segment proven free (of
    the input or by a shortcut) counts as proven where that bound settles the checker's
    verdict on the piece (``_settled_free``).
    """
    return _shortcut_in(path, draws, ends_blocked, edge, _scratches(edge), lowest)


@_njit(inline="always")
def _shortcut_in(path: np.ndarray, draws: np.ndarray, ends_blocked: bool, edge: tuple,
                 works: tuple, lowest: np.ndarray) -> tuple[np.ndarray, np.ndarray, int, int]:
    """``shortcut_kernel`` with the working arrays ``works`` (``_scratches``); lowest (K - 1,):
    the clearance bounds [m] of the input's segments (``_edges_in``; -inf: not known)."""
    samples = 0
    n_in = path.shape[0]
    keep = np.empty(n_in, dtype=np.int64)
    keep[0] = 0
    n_keep = 1
    low = np.empty(max(n_in - 1, 0))  # each kept segment's clearance bound
    i = 0
    while i < n_in - 1:
        j = n_in - 1
        least = lowest[i]  # the segment i -> i + 1 when no shortcut from i is free
        while j > i + 1:
            if not (ends_blocked and i == 0 and j == n_in - 1):
                status, n, bound = _edge_in(path[i], path[j], edge, works)
                samples += n
                if status == EDGE_BEYOND_LIMITS:
                    return path, np.zeros(0, dtype=np.bool_), status, samples
                if status == EDGE_FREE:
                    least = bound
                    break
            j -= 1
        low[n_keep - 1] = least
        keep[n_keep] = j
        n_keep += 1
        i = j
    path = path[keep[:n_keep]].copy()
    low = low[:n_keep - 1].copy()
    proven = np.ones(n_keep - 1, dtype=np.bool_)
    step, lengths, along = _lengths(path)
    ends = np.empty((2, 6))  # a shortcut's ends a, b (copied into the path it makes)
    a, b = ends[0], ends[1]
    for r in range(draws.shape[0]):
        if path.shape[0] < 3:
            break
        u_i, u_j, si, sj = draws[r, 0], draws[r, 1], draws[r, 2], draws[r, 3]
        n = path.shape[0] - 1
        i, j = int(u_i * n), int(u_j * (n - 1))
        if j >= i:
            j += 1
        else:
            i, j = j, i
        for c in range(6):
            a[c] = path[i, c] + si * step[i, c]
            b[c] = path[j, c] + sj * step[j, c]
        old = (1.0 - si) * lengths[i] + (along[j] - along[i + 1]) + sj * lengths[j]
        acc = 0.0
        for c in range(6):
            d = b[c] - a[c]
            acc = d * d if c == 0 else acc + d * d
        if math.sqrt(acc) >= old - 1e-9:
            continue
        status, n_eval, bound = _edge_in(a, b, edge, works)
        samples += n_eval
        if status == EDGE_BEYOND_LIMITS:
            return path, proven, status, samples
        if status != EDGE_FREE:
            continue
        new = np.empty((i + 3 + path.shape[0] - j - 1, 6))
        new[:i + 1] = path[:i + 1]
        new[i + 1] = a
        new[i + 2] = b
        new[i + 3:] = path[j + 1:]
        flags = np.empty(new.shape[0] - 1, dtype=np.bool_)
        flags[:i] = proven[:i]
        flags[i] = False  # path[i] -> a, a piece of a free segment
        flags[i + 1] = True  # a -> b, just proven
        flags[i + 2] = False  # b -> path[j + 1]
        flags[i + 3:] = proven[j + 1:]
        bounds = np.empty(new.shape[0] - 1)  # the pieces keep the bound of their segment
        bounds[:i + 1] = low[:i + 1]
        bounds[i + 1] = bound
        bounds[i + 2:] = low[j:]
        path, proven, low = new, flags, bounds
        step, lengths, along = _lengths(path)
        if lengths.min() <= 1e-9:  # a point drawn at a segment's end: drop duplicates
            path, proven, low = _drop_duplicates(path, proven, low, lengths)
            step, lengths, along = _lengths(path)
    for k in range(proven.shape[0]):
        if not proven[k] and _settled_free(path[k], path[k + 1], low[k], edge):
            proven[k] = True
    return path, proven, EDGE_FREE, samples


@_njit(_nrt=False)
def _settled_free(qa: np.ndarray, qb: np.ndarray, lowest: float, edge: tuple) -> bool:
    """True when the checker's verdict on qa -> qb (``_edges_in``) is known to be free: the
    segment lies on one proven free with the clearance bound ``lowest`` [m] (its clearance is
    at least that, less ``_SETTLED_SLACK`` for the rounding of the points), its ends inside
    the limits. Then an interval of the bisection stays open only while L w >= c0 + c1 >=
    2 (lowest - slack), so none is narrower than ``resolution`` (2 (lowest - slack) >=
    resolution), none of its samples collides, and it takes at most 2 + L / (lowest - slack)
    samples (within ``max_samples``)."""
    weights, lower, upper, resolution, max_samples = edge[:5]
    floor = lowest - _SETTLED_SLACK
    if not (floor > 0.0 and 2.0 * floor >= resolution):
        return False
    lipschitz = 0.0
    for j in range(6):
        if not (math.isfinite(qa[j]) and math.isfinite(qb[j])
                and lower[j] <= min(qa[j], qb[j]) and max(qa[j], qb[j]) <= upper[j]):
            return False
        lipschitz += weights[j] * abs(qb[j] - qa[j])
    return 2.0 + lipschitz / floor <= max_samples


@_njit()
def _drop_duplicates(path: np.ndarray, proven: np.ndarray, low: np.ndarray,
                     lengths: np.ndarray, tol: float = 1e-9
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``paths._drop_duplicates`` (a vertex closer than ``tol`` to the one before it goes,
    the last stays); a merged segment counts as not proven, its clearance bound as not known
    (-inf), the others keep theirs (``low``)."""
    n = path.shape[0]
    keep = np.empty(n, dtype=np.bool_)
    keep[0] = True
    for k in range(1, n):
        keep[k] = lengths[k - 1] > tol
    keep[n - 1] = True
    rows = np.flatnonzero(keep)
    flags = np.empty(rows.shape[0] - 1, dtype=np.bool_)
    bounds = np.empty(rows.shape[0] - 1)
    for k in range(rows.shape[0] - 1):
        same = rows[k + 1] == rows[k] + 1
        flags[k] = proven[rows[k]] if same else False
        bounds[k] = low[rows[k]] if same else -np.inf
    return path[rows].copy(), flags, bounds


# ``first_plan`` outcomes
PLAN_ENDS_BLOCKED = 6  # start or goal collides
PLAN_FALLBACK = 0  # an end or the problem's box leaves the checker's limits: only the ends
# were checked
PLAN_DIRECT = 1  # the direct edge start -> goal is free
PLAN_NONE = 2  # the first run's memory holds no harmony whose path passes the edge check
PLAN_FOUND = 3  # the first run's path, shortened and verified (or as found)
PLAN_SHORTCUT_BEYOND = 4  # an edge of the shortcutting left the limits (the caller takes over)
PLAN_VERIFY_BEYOND = 5  # a segment of the shortened path left the limits (the caller decides)


@_njit()
def _path_cost(path: np.ndarray, weights: np.ndarray) -> float:
    """``result.path_cost(path, weights)`` of a path (K, 6), the same bits: numpy sums fewer
    than 8 numbers one after the other (from 8 on it sums pairwise: NaN is returned there)."""
    if path.shape[0] - 1 >= 8:
        return np.nan
    total = 0.0
    for k in range(path.shape[0] - 1):
        sq = 0.0
        for c in range(6):
            d = (path[k + 1, c] - path[k, c]) * weights[c]
            sq = d * d if c == 0 else sq + d * d
        total = math.sqrt(sq) if k == 0 else total + math.sqrt(sq)
    return total


@_njit()
def first_plan(start: np.ndarray, goal: np.ndarray, lower: np.ndarray, upper: np.ndarray,
               normal: np.ndarray, uniform: np.ndarray, n_draws: int, direct_edge: bool,
               do_shortcut: bool, cost_weights: np.ndarray, sweep_weights: np.ndarray,
               resolution: float, penalty: float, margin: float, clearance_objective: bool,
               chunk: int, edge: tuple) -> tuple:
    """``hs``'s common plan in one call: the check of its ends (``Planner.plan``'s), the direct
    edge, the first run (one via point) up to its first verified path, its shortcutting and
    the check of the shortened path, with the values, verdicts and samples of the separate
    kernels; ``edge`` as in ``_edges_in`` (its world is the query's).

    The first run's memory is ``clip(line + normal * span)`` (``normal`` (H1, 6), the
    straight line's midpoint) over ``lower + span * u`` (``rng.uniform``'s values), clipped to
    the problem's box [lower, upper] of span ``upper - lower``; ``uniform`` holds the numbers u
    in [0, 1) of those H2 rows (H2 x 6, row by row) followed by the ``n_draws`` x 4 draws of
    the shortcutting. Returns (outcome ``PLAN_*``, path, k, configurations evaluated, cost,
    extra), extra a float64 array that is empty but for two outcomes (the rare data in one
    array: fewer objects to return): ``PLAN_ENDS_BLOCKED``: start or goal collides (a
    clearance below 0, the verdict of ``kernel.MODE_ANY``); ``PLAN_FOUND``: ``path`` is the
    plan, ``cost`` its ``_path_cost`` (NaN with any other outcome); ``PLAN_NONE``: extra
    holds the memory (H1 + H2, 6) row by row, then ``hs._Batch``'s f, free and scored
    (1.0 / 0.0), for the run to go on; ``PLAN_SHORTCUT_BEYOND``: ``path`` is the run's
    verified path, to be shortened by the caller; ``PLAN_VERIFY_BEYOND``: ``path`` (the
    shortened one) has segment k outside the limits, extra holds the run's verified path (rows
    of 6) and which of ``path``'s segments were proven free (1.0 / 0.0). Nothing but the ends
    is evaluated with ``PLAN_FALLBACK``: an end, or the box the memory is clipped to, is not
    inside the checker's limits (then edges may leave them).
    """
    b_lower, b_upper = edge[1], edge[2]
    arm, obs, centers, ck_margin, use_tree, counters = edge[5:]
    query = (arm, obs, centers.reshape((1, centers.shape[0], 3)), ck_margin, use_tree, counters)
    empty2, empty1 = np.empty((0, 6)), np.empty(0)
    works = _scratches(edge)
    ends = np.empty((2, 6))
    ends[0], ends[1] = start, goal
    # colliding ends: a clearance below 0 (asked capped just above it, as ``MODE_ANY`` stops
    # at the first pair that close; the edge checks' query, whose code is then loaded)
    clear, cap = np.empty(2), np.full(2, _CEILING_SLACK)
    kernel.query_below(ends, arm, obs, query[2], ck_margin, use_tree, cap, clear, counters,
                       works[0], works[1])
    evaluated = 2
    if clear[0] < 0.0 or clear[1] < 0.0:
        return PLAN_ENDS_BLOCKED, empty2, 0, evaluated, np.nan, empty1
    for j in range(6):
        if not (b_lower[j] <= lower[j] and upper[j] <= b_upper[j]
                and lower[j] <= start[j] <= upper[j] and lower[j] <= goal[j] <= upper[j]):
            return PLAN_FALLBACK, empty2, 0, evaluated, np.nan, empty1
    if direct_edge:
        _, status, samples = _first_blocked_in(ends, np.zeros(1, dtype=np.bool_), 0, edge,
                                               works, empty1)
        evaluated += samples
        if status == EDGE_FREE:
            return PLAN_DIRECT, ends, 0, evaluated, np.nan, empty1
    n_line = normal.shape[0]
    n_uniform = (uniform.shape[0] - 4 * n_draws) // 6
    init = np.empty((n_line + n_uniform, 6))
    for j in range(6):
        line = start[j] + 0.5 * (goal[j] - start[j])
        span = upper[j] - lower[j]
        for r in range(n_line):
            init[r, j] = min(max(line + normal[r, j] * span, lower[j]), upper[j])
        for r in range(n_uniform):
            x = lower[j] + span * uniform[6 * r + j]
            init[n_line + r, j] = min(max(x, lower[j]), upper[j])
    draws = uniform[6 * n_uniform:].reshape((n_draws, 4))
    paths, seg, cost, m = batch_kernel(start, goal, init, 1, cost_weights, sweep_weights,
                                       resolution)
    n = init.shape[0]
    f = np.full(n, np.nan)
    free = np.zeros(n, dtype=np.bool_)
    scored = np.zeros(n, dtype=np.bool_)
    lowest = np.full(paths.shape[1] - 1, -np.inf)  # the clearance bounds of the path found
    x, status, samples = _first_verified_in(paths, seg, m, cost, penalty, margin,
                                            clearance_objective, chunk, query, edge, f, free,
                                            scored, works, lowest)
    evaluated += samples
    if x < 0:  # (``EDGE_BEYOND_LIMITS`` cannot occur: every end lies in the box)
        extra = np.empty(9 * n)  # the memory (n, 6), f, free and scored (n,)
        extra[:6 * n] = init.ravel()
        for i in range(n):
            extra[6 * n + i] = f[i]
            extra[7 * n + i] = 1.0 if free[i] else 0.0
            extra[8 * n + i] = 1.0 if scored[i] else 0.0
        return PLAN_NONE, empty2, 0, evaluated, np.nan, extra
    found = paths[x].copy()
    if not do_shortcut:
        return PLAN_FOUND, found, 0, evaluated, _path_cost(found, cost_weights), empty1
    path, proven, status, samples = _shortcut_in(found, draws, direct_edge, edge, works,
                                                 lowest)
    evaluated += samples
    if status == EDGE_BEYOND_LIMITS:
        return PLAN_SHORTCUT_BEYOND, found, 0, evaluated, np.nan, empty1
    k, status, samples = _first_blocked_in(path, proven, 0, edge, works, empty1)
    evaluated += samples
    if status == EDGE_BEYOND_LIMITS:
        extra = np.empty(found.size + proven.shape[0])  # found (rows, 6), proven
        extra[:found.size] = found.ravel()
        for i in range(proven.shape[0]):
            extra[found.size + i] = 1.0 if proven[i] else 0.0
        return PLAN_VERIFY_BEYOND, path, k, evaluated, np.nan, extra
    path = path if status == EDGE_FREE else found
    return PLAN_FOUND, path, 0, evaluated, _path_cost(path, cost_weights), empty1
