"""``pso``: particle swarm optimisation over a quintic B-spline joint path (reference [4]).

A particle is the ``n_control`` interior control points of a clamped quintic (degree 5)
B-spline whose first and last control points are the start and goal configurations. Fitness
= path_cost of the spline sampled at ``n_samples`` points + ``penalty`` x the share of those
samples in collision (collision penalised, not forbidden). Standard global-best PSO with
inertia ``w`` and acceleration coefficients ``c1``, ``c2``; velocities are clamped to
``v_max`` x joint range. The returned waypoints are the spline samples, verified segment by
segment with the checker's motion check.
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy.interpolate import BSpline

from planners.base import Clock, Planner, check_positive
from planners.errors import PlannerParameterError
from planners.problem import Problem
from planners.result import path_cost

DEGREE = 5


class BSplinePSO(Planner):
    """PSO over quintic B-spline control points (see module docstring)."""

    name = "pso"

    def __init__(self, n_particles: int = 20, n_control: int = 4, n_samples: int = 30,
                 w: float = 0.7, c1: float = 1.5, c2: float = 1.5, v_max: float = 0.2,
                 penalty: float = 20.0, init_spread: float = 0.25) -> None:
        self.n_particles = int(check_positive("n_particles", n_particles, integer=True))
        self.n_control = int(check_positive("n_control", n_control, integer=True))
        if self.n_control < DEGREE - 1:
            # n_control + 2 control points must be at least DEGREE + 1 for a quintic basis.
            raise PlannerParameterError(
                f"n_control must be >= {DEGREE - 1} (a quintic B-spline needs {DEGREE + 1} "
                f"control points, start and goal included), got {n_control!r}")
        self.n_samples = int(check_positive("n_samples", n_samples, integer=True))
        if self.n_samples < 2:
            raise PlannerParameterError(f"n_samples must be >= 2, got {n_samples!r}")
        self.w = check_positive("w", w)
        self.c1 = check_positive("c1", c1)
        self.c2 = check_positive("c2", c2)
        self.v_max = check_positive("v_max", v_max)
        self.penalty = check_positive("penalty", penalty)
        self.init_spread = check_positive("init_spread", init_spread)
        n_ctrl = self.n_control + 2
        inner = np.linspace(0.0, 1.0, n_ctrl - DEGREE + 1)[1:-1]
        knots = np.concatenate([np.zeros(DEGREE + 1), inner, np.ones(DEGREE + 1)])
        u = np.linspace(0.0, 1.0, self.n_samples)
        # Basis matrix (n_samples, n_ctrl): spline samples = basis @ control points.
        self._basis = BSpline.design_matrix(u, knots, DEGREE).toarray()

    def curve(self, control: np.ndarray) -> np.ndarray:
        """Spline samples (..., n_samples, 6) of control points (..., n_control + 2, 6)."""
        return np.einsum("sc,...cj->...sj", self._basis, control)

    def _solve(self, problem: Problem, clock: Clock, rng: np.random.Generator
               ) -> np.ndarray | None:
        checker, obstacles = problem.checker, problem.obstacles
        n, k = self.n_particles, self.n_control
        span = problem.upper - problem.lower
        frac = (np.arange(1, k + 1) / (k + 1))[:, None]
        line = problem.start + frac * (problem.goal - problem.start)  # (k, 6)
        low, high = problem.lower, problem.upper
        x = np.clip(line + rng.normal(0, self.init_spread, (n, k, 6)) * span, low, high)
        v = np.zeros_like(x)
        vmax = self.v_max * span

        def fitness(particles: np.ndarray) -> np.ndarray:
            m = len(particles)
            ctrl = np.concatenate([np.broadcast_to(problem.start, (m, 1, 6)), particles,
                                   np.broadcast_to(problem.goal, (m, 1, 6))], axis=1)
            pts = self.curve(ctrl)
            length = path_cost(pts)
            hit = checker.in_collision(pts.reshape(-1, 6), obstacles).reshape(m, -1)
            return length + self.penalty * hit.mean(axis=1), ~hit.any(axis=1)

        f, free = fitness(x)
        p_best, p_f = x.copy(), f.copy()
        g = int(np.argmin(f))
        iteration = 0
        best_free: tuple[float, np.ndarray] | None = None
        while True:
            for i in np.flatnonzero(free):
                if best_free is None or f[i] < best_free[0]:
                    best_free = (float(f[i]), x[i].copy())
            if best_free is not None:
                path = self._verified(problem, best_free[1])
                if path is not None:
                    clock.record(best_free[0])
                    return path
                best_free = None  # the spline passed the samples but not the motion check
            if clock.done(iteration):
                return None
            iteration += 1
            r1, r2 = rng.random((2, n, k, 6))
            v = self.w * v + self.c1 * r1 * (p_best - x) + self.c2 * r2 * (p_best[g] - x)
            v = np.clip(v, -vmax, vmax)
            x = np.clip(x + v, low, high)
            f, free = fitness(x)
            better = f < p_f
            p_best[better], p_f[better] = x[better], f[better]
            g = int(np.argmin(p_f))

    def _verified(self, problem: Problem, particle: np.ndarray) -> np.ndarray | None:
        ctrl = np.vstack([problem.start, particle, problem.goal])
        pts = self.curve(ctrl)
        for a, b in itertools.pairwise(pts):
            if problem.checker.edge_in_collision(a, b, problem.obstacles):
                return None
        return pts
