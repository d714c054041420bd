"""``rrtstar``: RRT* in joint space, the sampling core of the paper's reference [5].

Reference [5] wraps RRT* in a feedback layer built on positive invariant sets of the
spacecraft's closed-loop dynamics; that part is specific to spacecraft and is left out. What
remains is Karaman & Frazzoli's RRT*: goal-biased sampling, steering by at most ``step``
(weighted joint-space distance, ``COST_WEIGHTS``), choose-parent and rewiring in a ball of
radius min(step, gamma (log n / n)^(1/6)). It is anytime: it keeps improving until the time
budget or ``max_iterations`` unless ``stop_at_first`` is set.
"""

from __future__ import annotations

import numpy as np

from planners.base import Clock, Planner, check_positive, check_unit_interval
from planners.problem import Problem
from planners.result import COST_WEIGHTS


class RRTStar(Planner):
    """Joint-space RRT* (see module docstring)."""

    name = "rrtstar"

    def __init__(self, step: float = 0.5, goal_bias: float = 0.05, gamma: float = 3.0,
                 stop_at_first: bool = False, max_nodes: int = 20000) -> None:
        self.step = check_positive("step", step)
        self.goal_bias = check_unit_interval("goal_bias", goal_bias)
        self.gamma = check_positive("gamma", gamma)
        self.stop_at_first = bool(stop_at_first)
        self.max_nodes = int(check_positive("max_nodes", max_nodes, integer=True))

    def _solve(self, problem: Problem, clock: Clock, rng: np.random.Generator
               ) -> np.ndarray | None:
        checker, obstacles = problem.checker, problem.obstacles
        w = COST_WEIGHTS
        nodes = np.empty((self.max_nodes, 6))
        parent = np.full(self.max_nodes, -1)
        cost = np.full(self.max_nodes, np.inf)
        nodes[0], cost[0], n = problem.start, 0.0, 1
        goal_parent, goal_cost = -1, np.inf

        def free(a: np.ndarray, b: np.ndarray) -> bool:
            return not checker.edge_in_collision(a, b, obstacles)

        iteration = 0
        while not clock.done(iteration) and n < self.max_nodes:
            iteration += 1
            x = problem.goal if rng.random() < self.goal_bias else rng.uniform(
                problem.lower, problem.upper)
            d = np.linalg.norm((nodes[:n] - x) * w, axis=1)
            near_i = int(np.argmin(d))
            if d[near_i] > self.step:
                x = nodes[near_i] + (x - nodes[near_i]) * (self.step / d[near_i])
            if checker.in_collision(x, obstacles):
                continue
            dx = np.linalg.norm((nodes[:n] - x) * w, axis=1)
            radius = min(self.step, self.gamma * (np.log(n + 1) / (n + 1)) ** (1.0 / 6.0))
            near = np.flatnonzero(dx <= max(radius, dx[near_i] + 1e-12))
            order = near[np.argsort(cost[near] + dx[near])]
            best = -1
            for j in order:  # choose parent: cheapest collision-free connection
                if free(nodes[j], x):
                    best = j
                    break
            if best < 0:
                continue
            nodes[n], parent[n], cost[n] = x, best, cost[best] + dx[best]
            new = n
            n += 1
            for j in near:  # rewire
                if j == best:
                    continue
                c = cost[new] + dx[j]
                if c < cost[j] - 1e-12 and free(x, nodes[j]):
                    self._reparent(j, new, c, parent, cost, n)
            dg = float(np.linalg.norm((problem.goal - x) * w))
            if dg <= self.step and cost[new] + dg < goal_cost and free(x, problem.goal):
                goal_parent, goal_cost = new, cost[new] + dg
            if goal_parent >= 0:
                goal_cost = cost[goal_parent] + float(
                    np.linalg.norm((problem.goal - nodes[goal_parent]) * w))
                clock.record(goal_cost)
                if self.stop_at_first:
                    break
        if goal_parent < 0:
            return None
        chain = [problem.goal]
        k = goal_parent
        while k >= 0:
            chain.append(nodes[k])
            k = parent[k]
        return np.asarray(chain[::-1])

    @staticmethod
    def _reparent(j: int, new_parent: int, new_cost: float, parent: np.ndarray,
                  cost: np.ndarray, n: int) -> None:
        """Give node j a cheaper parent and propagate the cost change to its subtree."""
        delta = new_cost - cost[j]
        parent[j] = new_parent
        stack = [j]
        while stack:
            k = stack.pop()
            cost[k] += delta
            stack.extend(np.flatnonzero(parent[:n] == k).tolist())
