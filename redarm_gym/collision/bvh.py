"""AABB bounding-volume hierarchy (paper section 3.1): top-down build, refit, dual-tree traversal.

A tree over P primitives has 2P - 1 nodes stored in pre-order (a parent before its children), so
a refit is one reverse sweep. ``child[n] = (left, right)``, or (-1, -1) for a leaf whose primitive
is ``prim[n]``. The build splits the primitives at the median centroid along the longest axis of
the centroids' extent, down to one primitive per leaf. Node boxes live in ``lo``/``hi`` (n, 3).
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def build_tree(centroids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Topology of the median-split tree over ``centroids`` (P, 3): (child (2P-1, 2), prim)."""
    p = centroids.shape[0]
    n_nodes = max(2 * p - 1, 1)
    child = -np.ones((n_nodes, 2), dtype=np.int64)
    prim = -np.ones(n_nodes, dtype=np.int64)
    if p == 0:
        return child, prim
    order = np.arange(p)
    # stack of (node, start, end) ranges of ``order``
    st_node = np.empty(n_nodes, dtype=np.int64)
    st_start = np.empty(n_nodes, dtype=np.int64)
    st_end = np.empty(n_nodes, dtype=np.int64)
    top = 0
    st_node[0], st_start[0], st_end[0] = 0, 0, p
    while top >= 0:
        node, start, end = st_node[top], st_start[top], st_end[top]
        top -= 1
        if end - start == 1:
            prim[node] = order[start]
            continue
        sub = centroids[order[start:end]]
        axis = 0
        widest = -1.0
        for d in range(3):
            extent = sub[:, d].max() - sub[:, d].min()
            if extent > widest:
                widest = extent
                axis = d
        local = np.argsort(sub[:, axis], kind="mergesort")
        order[start:end] = order[start:end][local]
        mid = start + (end - start) // 2
        left = node + 1
        right = node + 2 * (mid - start)
        child[node, 0] = left
        child[node, 1] = right
        # pre-order: a subtree of s primitives occupies 2s - 1 consecutive nodes
        top += 1
        st_node[top], st_start[top], st_end[top] = right, mid, end
        top += 1
        st_node[top], st_start[top], st_end[top] = left, start, mid
    return child, prim


@numba.njit(cache=True, inline="always")
def refit(child: np.ndarray, prim: np.ndarray, prim_lo: np.ndarray, prim_hi: np.ndarray,
          lo: np.ndarray, hi: np.ndarray) -> None:
    """Recompute every node box from the primitive boxes (P, 3), bottom-up."""
    for n in range(child.shape[0] - 1, -1, -1):
        a = child[n, 0]
        if a < 0:
            m = prim[n]
            for d in range(3):
                lo[n, d] = prim_lo[m, d]
                hi[n, d] = prim_hi[m, d]
        else:
            b = child[n, 1]
            for d in range(3):
                lo[n, d] = min(lo[a, d], lo[b, d])
                hi[n, d] = max(hi[a, d], hi[b, d])


@numba.njit(cache=True, inline="always")
def box_gap_sq(lo_a: np.ndarray, hi_a: np.ndarray, lo_b: np.ndarray, hi_b: np.ndarray) -> float:
    """Squared Euclidean distance [m^2] between two AABBs (0 if they overlap)."""
    s = 0.0
    for d in range(3):
        g = max(lo_a[d] - hi_b[d], lo_b[d] - hi_a[d])
        if g > 0.0:
            s += g * g
    return s


@numba.njit(cache=True, inline="always")
def box_gap(lo_a: np.ndarray, hi_a: np.ndarray, lo_b: np.ndarray, hi_b: np.ndarray) -> float:
    """Euclidean distance [m] between two AABBs (0 if they overlap): a lower bound of any
    distance between primitives inside them."""
    return np.sqrt(box_gap_sq(lo_a, hi_a, lo_b, hi_b))


@numba.njit(cache=True, inline="always")
def gap_at_least(gap_sq: float, threshold: float) -> bool:
    """True when the gap sqrt(gap_sq) [m] > 0 is at least ``threshold`` [m], decided without
    the square root (with a relative margin of 1e-12, so never where the root would say no)."""
    return gap_sq > 0.0 and (threshold <= 0.0 or gap_sq >= threshold * threshold * (1.0 + 1e-12))


@numba.njit(cache=True, inline="always")
def box_size(lo: np.ndarray, hi: np.ndarray) -> float:
    """Sum of the edge lengths of an AABB [m] (decides which node of a pair to open)."""
    return (hi[0] - lo[0]) + (hi[1] - lo[1]) + (hi[2] - lo[2])
