"""``StaticWorld``: a ``CollisionChecker`` among static obstacles as ``hs_kernels`` take it.

The packed arrays are the checker's own (its cache of packed obstacle sequences), so the
compiled loops ask exactly the queries ``clearance`` and ``edge_in_collision`` run; the
configurations they evaluate are added to ``checker.n_checks``. Only a plain
``CollisionChecker`` qualifies (a subclass may answer differently): anything else keeps the
planners' Python path.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from planners import hs_kernels
from redarm_gym.collision import CollisionChecker, kernel


class StaticWorld:
    """The arguments of the compiled queries for one checker and one static obstacle set."""

    def __init__(self, checker: CollisionChecker, obstacles: Sequence[object]) -> None:
        # The checker's packed arrays and counters (``_packed`` is its cache of them).
        packed = checker._packed(obstacles)
        bound = checker.edge_bound
        counters = checker._counters
        self.checker = checker
        self.query = (checker.arm_arrays, packed.arrays, packed.center0, checker.margin,
                      checker.use_hierarchy, counters)
        self.edge = (bound.weights, bound.lower, bound.upper, bound.resolution,
                     bound.max_samples, checker.arm_arrays, packed.arrays, packed.center0[0],
                     checker.margin, checker.use_hierarchy, counters)

    @classmethod
    def of(cls, checker: object, obstacles: Sequence[object]) -> StaticWorld | None:
        """The world of ``checker`` (a plain ``CollisionChecker``) among static ``obstacles``;
        None for another checker or moving obstacles."""
        if type(checker) is not CollisionChecker:
            return None
        if checker._packed(obstacles).moving:
            return None
        return cls(checker, obstacles)

    def any_in_collision(self, q: np.ndarray) -> bool:
        """True when a configuration of q (N, 6) (C-contiguous float64, finite) collides: the
        compiled query of ``checker.in_collision`` without its argument checks."""
        arm, obstacles, centers, margin, use_tree, counters = self.query
        out = np.empty(len(q))
        kernel.query_kernel(q, arm, obstacles, centers, margin, kernel.MODE_ANY, use_tree, out,
                            counters)
        self.count(len(q))
        return bool(np.any(out > 0.5))

    def count(self, n: int) -> None:
        """Add ``n`` evaluated configurations to the checker's ``n_checks``."""
        self.checker.n_checks += int(n)

    def first_blocked(self, path: np.ndarray, skip: np.ndarray | None,
                      edge_free: Callable[[np.ndarray, np.ndarray], bool],
                      first: int = 0) -> int:
        """Index of the first segment k >= ``first`` of ``path`` (K, 6) not proven free
        (skipping those with ``skip`` True), or -1 when all are; ``edge_free`` decides
        segments that leave the joint limits (the checker's own path)."""
        if skip is None:
            skip = np.zeros(len(path) - 1, dtype=np.bool_)
        while True:
            k, status, samples = hs_kernels.path_first_blocked(path, skip, first, self.edge)
            self.count(samples)
            if status == hs_kernels.EDGE_FREE:
                return -1
            if status != hs_kernels.EDGE_BEYOND_LIMITS or not edge_free(path[k], path[k + 1]):
                return k
            first = k + 1
