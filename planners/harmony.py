"""Harmony memory (Eq. (13)) and improvisation (Eqs. (14)-(15)) shared by both HS planners."""

from __future__ import annotations

import math

import numpy as np


class HarmonyMemory:
    """The HMS best feasible harmonies found so far and their objective values (minimised).

    HM = [X^1 f(X^1); ...; X^HMS f(X^HMS)] of Eq. (13). Infeasible harmonies are never stored.
    """

    def __init__(self, hms: int, dim: int) -> None:
        self.hms = int(hms)
        self._x = np.zeros((self.hms, dim))
        self._f = np.zeros(self.hms)
        self._n = 0

    def __len__(self) -> int:
        return self._n

    @property
    def harmonies(self) -> np.ndarray:
        """The stored harmonies (len, dim), a view."""
        return self._x[:self._n]

    @property
    def fitness(self) -> np.ndarray:
        """Their objective values (len,), a view."""
        return self._f[:self._n]

    @property
    def best_index(self) -> int:
        return int(np.argmin(self.fitness))

    @property
    def best(self) -> np.ndarray:
        """The best harmony (lowest objective), a copy."""
        return self.harmonies[self.best_index].copy()

    @property
    def best_fitness(self) -> float:
        return float(self.fitness[self.best_index]) if len(self) else np.inf

    def consider(self, harmony: np.ndarray, fitness: float, feasible: bool = True) -> bool:
        """Step (4): store ``harmony`` if feasible and better than the worst (or memory not full).

        Returns True when the harmony was stored.
        """
        if not feasible:
            return False
        return bool(self.consider_many(np.asarray(harmony)[None], [fitness])[0])

    def consider_many(self, harmonies: np.ndarray, fitness: np.ndarray) -> np.ndarray:
        """``consider`` of each row of ``harmonies`` (n, dim) in turn (all feasible); which
        were stored (n,) bool."""
        stored = np.zeros(len(harmonies), dtype=bool)
        values = self._f[:self._n].tolist()  # the fitness values as floats: no array call each
        for i, f in enumerate(np.asarray(fitness, dtype=np.float64).tolist()):
            if not math.isfinite(f):
                continue
            if len(values) < self.hms:
                values.append(f)
                self._x[len(values) - 1] = harmonies[i]
            else:
                worst = values.index(max(values))  # np.argmax: the first of equal values
                if not f < values[worst]:
                    continue
                values[worst] = f
                self._x[worst] = harmonies[i]
            stored[i] = True
        self._n = len(values)
        self._f[:self._n] = values
        return stored

    def improvise(self, rng: np.random.Generator, low: np.ndarray, high: np.ndarray,
                  hmcr: float, par: float, bw: np.ndarray | float, n: int = 1,
                  global_best: float = 0.0) -> np.ndarray:
        """Step (3): ``n`` new harmonies (n, dim) inside [low, high].

        Each component is learnt from memory with probability HMCR (Eq. (14); with probability
        ``global_best`` from the best harmony instead of a random member, as in global-best HS)
        and then pitch-adjusted by +- rand * bw with probability PAR (Eq. (15)); otherwise it is
        drawn uniformly from [low, high].
        """
        dim = self.harmonies.shape[1]
        low = np.broadcast_to(low, (n, dim))
        high = np.broadcast_to(high, (n, dim))
        members = rng.integers(len(self), size=(n, dim))
        x = self.harmonies[members, np.arange(dim)]
        # The (n, dim) draws in one call, in their order: rng.uniform(a, b) is a + (b - a) u
        # of rng.random's u (the same numbers as separate calls, one call's cost).
        u = iter(rng.random((5 if global_best > 0 else 4, n, dim)))
        if global_best > 0:
            use_best = next(u) < global_best
            x = np.where(use_best, self.best, x)
        adjust = next(u) < par
        x = x + adjust * (-1.0 + 2.0 * next(u)) * bw
        random = next(u) >= hmcr
        x = np.where(random, low + (high - low) * next(u), x)
        return np.clip(x, low, high)
