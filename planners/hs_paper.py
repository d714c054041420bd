"""``hs-paper``: harmony search path planning exactly as section 3.2 of the seed paper.

Reading of the paper (it gives no parameter values; docs/errata.md, erratum 6):

- Objective f(theta) = sum_i (theta_target,i - theta_i)^2 (Step 1), unweighted as printed;
  collision is a constraint: a harmony whose configuration, or the straight motion to it from
  the current state theta_c, collides is discarded (Step 4).
- The search space of every planning step is the neighbourhood [theta_c, theta_c + eps]
  towards the target: per joint the interval from theta_c,i to theta_c,i + eps_i sign(theta_t,i
  - theta_c,i), clipped at theta_t,i (Steps 2 and 3). eps_i = ``eps`` x joint range.
- Each planning step initialises the memory with HMS random feasible harmonies in that
  neighbourhood (Eq. (13)), improvises ``improvisations`` new harmonies by Eqs. (14)-(15)
  (HMCR, PAR, bw = ``bw`` x eps), and replaces the worst harmony when the new one is better
  (step (4); the printed "worse" of Step 4 is inverted, erratum 6). The best harmony becomes
  the next waypoint theta_c.
- Step 5 (garbled in print) is read as: loop until the target is within one neighbourhood and
  the straight motion to it is free (success), or the iteration limit ``max_steps`` / the time
  budget is reached, or no feasible harmony exists (failure: the greedy search is stuck).
"""

from __future__ import annotations

import numpy as np

from planners.base import Clock, Planner, check_positive, check_unit_interval
from planners.harmony import HarmonyMemory
from planners.problem import Problem


class PaperHarmonySearch(Planner):
    """Section 3.2 harmony search: one HS optimisation per step towards the target.

    Parameters (the paper gives none; these are the project's choices): ``hms`` = 10
    harmonies, ``hmcr`` = 0.9, ``par`` = 0.3, ``bw`` = 0.3 (x eps, per joint), ``eps`` = 0.05
    (x joint range, per joint: e.g. 0.079 rad for theta1, 0.115 m for d3), ``improvisations``
    = 30 new harmonies per step, ``max_steps`` = 400 steps (the iteration limit), ``patience``
    = 15 steps without a decrease of f before declaring the greedy search stuck.
    """

    name = "hs-paper"

    def __init__(self, hms: int = 10, hmcr: float = 0.9, par: float = 0.3, bw: float = 0.3,
                 eps: float = 0.05, improvisations: int = 30, max_steps: int = 400,
                 patience: int = 15) -> None:
        self.hms = int(check_positive("hms", hms, integer=True))
        self.hmcr = check_unit_interval("hmcr", hmcr)
        self.par = check_unit_interval("par", par)
        self.bw = check_positive("bw", bw)
        self.eps = check_positive("eps", eps)
        self.improvisations = int(check_positive("improvisations", improvisations, integer=True))
        self.max_steps = int(check_positive("max_steps", max_steps, integer=True))
        self.patience = int(check_positive("patience", patience, integer=True))

    def _solve(self, problem: Problem, clock: Clock, rng: np.random.Generator
               ) -> np.ndarray | None:
        checker, obstacles = problem.checker, problem.obstacles
        target = problem.goal
        eps = self.eps * (problem.upper - problem.lower)

        def objective(q: np.ndarray) -> np.ndarray:
            return np.sum((target - q) ** 2, axis=-1)

        def feasible(q_from: np.ndarray, q: np.ndarray) -> bool:
            return not checker.edge_in_collision(q_from, q, obstacles)

        current = problem.start
        path = [current]
        f_current = float(objective(current))
        stalled = 0
        for step in range(self.max_steps):
            if clock.done(step):
                return None
            if np.all(np.abs(target - current) <= eps + 1e-12) and feasible(current, target):
                path.append(target)
                return np.asarray(path)
            low, high = self._neighbourhood(current, target, eps)
            memory = HarmonyMemory(self.hms, 6)
            # Step 2: HMS feasible harmonies drawn in the neighbourhood (a bounded number of tries).
            for x in rng.uniform(low, high, (3 * self.hms, 6)):
                if len(memory) == self.hms:
                    break
                if feasible(current, x):
                    memory.consider(x, float(objective(x)))
            if len(memory) == 0:
                return None  # every move towards the target collides: stuck
            # Steps 3-4: improvise, discard colliding harmonies, replace the worst if better.
            for _ in range(self.improvisations):
                x = memory.improvise(rng, low, high, self.hmcr, self.par, self.bw * eps)[0]
                f = float(objective(x))
                if f < memory.fitness.max() or len(memory) < self.hms:
                    memory.consider(x, f, feasible(current, x))
            best, f_best = memory.best, memory.best_fitness
            stalled = stalled + 1 if f_best >= f_current - 1e-12 else 0
            if stalled >= self.patience:
                return None  # local minimum of f among the obstacles
            if f_best < f_current:
                current, f_current = best, f_best
                path.append(current)
        return None

    @staticmethod
    def _neighbourhood(current: np.ndarray, target: np.ndarray, eps: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
        """[theta_c, theta_c + eps] towards the target, per joint, clipped at the target."""
        delta = np.clip(target - current, -eps, eps)
        return np.minimum(current, current + delta), np.maximum(current, current + delta)
