"""Joint-space path utilities shared by the planners: checks, dense sampling, shortcutting."""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence

import numpy as np

from redarm_gym.robot.motion_bound import MOTION_BOUND

# Upper bound of the displacement [m] of any point of the arm (the tool included) per unit of
# joint motion [rad or m], derived from the spec (``redarm_gym.robot.motion_bound``). Used only
# to choose how densely a segment is sampled for the planners' objective; feasibility is always
# decided by the checker's own ``edge_in_collision``.
SWEEP_WEIGHTS = MOTION_BOUND


def segment_samples(q_a: np.ndarray, q_b: np.ndarray, resolution: float) -> int:
    """Number of intervals so that no joint step moves the tool more than ``resolution`` [m]."""
    sweep = float(np.sum(SWEEP_WEIGHTS * np.abs(np.asarray(q_b) - np.asarray(q_a))))
    return max(1, int(np.ceil(sweep / resolution)))


def densify(path: np.ndarray, resolution: float) -> np.ndarray:
    """Points along a (K, 6) polyline, at most ``resolution`` [m] of tool sweep apart."""
    path = np.asarray(path, dtype=np.float64)
    parts = [path[:1]]
    for a, b in itertools.pairwise(path):
        n = segment_samples(a, b, resolution)
        s = np.arange(1, n + 1)[:, None] / n
        parts.append(a + s * (b - a))
    return np.concatenate(parts, axis=0)


def path_is_free(checker: object, path: np.ndarray, obstacles: Sequence[object]) -> bool:
    """True when every waypoint and every straight segment is free by the checker.

    A segment passes ``edge_in_collision`` only if it is free end to end, so the waypoints of
    a path of two or more are checked by its segments; a single waypoint by ``in_collision``.
    """
    path = np.asarray(path, dtype=np.float64)
    if path.ndim != 2 or len(path) == 0:
        return False
    if len(path) == 1:
        return not np.any(checker.in_collision(path, obstacles))
    return not any(checker.edge_in_collision(a, b, obstacles)
                   for a, b in itertools.pairwise(path))


def shortcut(
    path: np.ndarray,
    edge_free: Callable[[np.ndarray, np.ndarray], bool],
    rng: np.random.Generator,
    n_random: int = 20,
    out_of_time: Callable[[], bool] = lambda: False,
) -> np.ndarray:
    """Shorten a free path: greedy vertex skipping, then random shortcuts between segments.

    ``edge_free(q_a, q_b)`` decides whether a straight segment may replace the path between
    q_a and q_b. Never returns a longer path; the ends are kept. The random numbers of the
    ``n_random`` attempts are drawn at once (one ``rng.random((n_random, 4))``).
    """
    path = np.asarray(path, dtype=np.float64)
    # Greedy: from each kept vertex jump to the farthest vertex reachable directly.
    out = [path[0]]
    i = 0
    while i < len(path) - 1 and not out_of_time():
        j = len(path) - 1
        while j > i + 1 and not edge_free(path[i], path[j]):
            j -= 1
        out.append(path[j])
        i = j
    if i < len(path) - 1:  # out of time: keep the rest as it is
        out.extend(path[i + 1:])
    path = np.asarray(out)
    # Random shortcuts between points inside two segments (as OMPL's shortcutPath); the
    # pieces kept on either side are parts of segments already known to be free (the
    # checker, being conservative, may still fail to prove such a piece: see ``hs``).
    # Attempt r draws two distinct segments i < j (uniformly) and a point in each.
    draws = rng.random((n_random, 4)).tolist()
    step, lengths, along = _segments(path)
    for u_i, u_j, si, sj in draws:
        if len(path) < 3 or out_of_time():
            break
        n = len(path) - 1
        i, j = int(u_i * n), int(u_j * (n - 1))
        i, j = (i, j + 1) if j >= i else (j, i)
        a = path[i] + si * step[i]
        b = path[j] + sj * step[j]
        # the path between a and b: the rest of segment i, segments i+1 .. j-1, part of j
        old = (1.0 - si) * lengths[i] + (along[j] - along[i + 1]) + sj * lengths[j]
        d = b - a
        if math.sqrt(d.dot(d)) >= old - 1e-9 or not edge_free(a, b):
            continue
        path = np.concatenate([path[:i + 1], [a, b], path[j + 1:]])
        step, lengths, along = _segments(path)
        if min(lengths) <= 1e-9:  # a point drawn at a segment's end
            path = _drop_duplicates(path)
            step, lengths, along = _segments(path)
    return path


def _segments(path: np.ndarray) -> tuple[np.ndarray, list[float], list[float]]:
    """Steps (K - 1, 6), their lengths and the arc length at each vertex of a (K, 6) path."""
    step = path[1:] - path[:-1]
    lengths = _norms(step).tolist()
    return step, lengths, [0.0, *itertools.accumulate(lengths)]


def segment_lengths(path: np.ndarray) -> np.ndarray:
    """Euclidean joint-space length of each segment of a (K, 6) path, (K - 1,)."""
    return _norms(path[1:] - path[:-1])


def _norms(v: np.ndarray) -> np.ndarray:
    """Euclidean norms of the rows of ``v`` (N, 6)."""
    return np.sqrt(np.add.reduce(v * v, axis=1))


def _drop_duplicates(path: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    keep = np.ones(len(path), dtype=bool)
    keep[1:] = segment_lengths(path) > tol
    keep[-1] = True
    return path[keep]
