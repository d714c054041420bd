"""OMPL planners (``ompl`` 2.0 nanobind bindings) on the same Problem, checker and budget.

Our ``CollisionChecker`` is both OMPL's state validity checker (``in_collision``) and its
motion validator (``edge_in_collision``), so OMPL sees exactly the collision model the other
planners see and every returned segment is certified by the same motion check. The state
space is ``RealVectorStateSpace(6)`` with the joint limits as bounds; its Euclidean metric is
our path cost (``COST_WEIGHTS`` = 1). RRTConnect is followed by OMPL's ``PathSimplifier``
(``SimpleSetup.simplifySolution``: vertex reduction, shortcutting, B-spline smoothing), as a
practitioner would; RRT* and Informed RRT* optimise path length until the budget is spent and
are then simplified as well. The simplification time counts in the planning time and in the
budget; OMPL stops on time only, so ``plan(..., max_iterations=...)`` raises
``PlannerParameterError``. OMPL's RNG is process-global: ``seed`` is applied with
``RNG.setSeed`` only on the first call in a process (OMPL allows no re-seeding), so OMPL runs
are NOT reproducible per seed; every ``PlanResult.message`` says so (``NOT_REPRODUCIBLE``).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from planners.base import Clock, Planner, check_unit_interval
from planners.errors import PlannerParameterError
from planners.problem import Problem
from planners.result import PlanResult

_SEEDED = False
NOT_REPRODUCIBLE = ("OMPL's process-global RNG is seeded once per process (first call): "
                    "OMPL runs are not reproducible per seed")


def _ompl():
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_WARN)
    return ob, og, ou


def _values(state: object) -> np.ndarray:
    return np.fromiter((state[i] for i in range(6)), dtype=np.float64, count=6)


class _OMPLPlanner(Planner):
    """Shared OMPL set-up; subclasses name the OMPL planner class."""

    sliceable = False  # OMPL's own C++ timer bounds the call

    ompl_class = ""
    optimizing = False

    def __init__(self, range: float = 0.0, simplify: bool = True,
                 simplify_fraction: float = 0.5) -> None:
        """``range``: OMPL's steering range (0 = its default); ``simplify_fraction``: share of
        0.2 x budget reserved for simplifying the anytime planners' paths."""
        if not float(range) >= 0:
            raise PlannerParameterError(f"range must be >= 0 (0 = OMPL's default), got {range!r}")
        self.range = float(range)
        self.simplify = bool(simplify)
        self.simplify_fraction = check_unit_interval("simplify_fraction", simplify_fraction)

    def plan(self, problem: Problem, time_budget: float = 1.0,
             max_iterations: int | None = None, seed: int | None = None) -> PlanResult:
        """``Planner.plan`` on time only: OMPL's planners have no iteration limit, so a
        ``max_iterations`` raises ``PlannerParameterError``. ``seed`` seeds OMPL's global RNG
        on the first call in the process only; the result's ``message`` says that the run is
        not reproducible per seed."""
        if max_iterations is not None:
            raise PlannerParameterError(
                f"{self.name} stops on time only: max_iterations is not supported by the OMPL "
                f"planners (got {max_iterations!r}); pass time_budget alone")
        result = super().plan(problem, time_budget=time_budget, seed=seed)
        message = f"{result.message}; {NOT_REPRODUCIBLE}" if result.message else NOT_REPRODUCIBLE
        return replace(result, message=message)

    def _solve(self, problem: Problem, clock: Clock, rng: np.random.Generator
               ) -> np.ndarray | None:
        global _SEEDED
        ob, og, ou = _ompl()
        if not _SEEDED:
            ou.RNG.setSeed(int(rng.integers(1, 2**31 - 1)))
            _SEEDED = True
        checker, obstacles = problem.checker, problem.obstacles
        space = ob.RealVectorStateSpace(6)
        bounds = ob.RealVectorBounds(6)
        for i in range(6):
            bounds.setLow(i, float(problem.lower[i]))
            bounds.setHigh(i, float(problem.upper[i]))
        space.setBounds(bounds)
        si = ob.SpaceInformation(space)

        class Validity(ob.StateValidityChecker):
            def isValid(self, state: object) -> bool:
                return not bool(checker.in_collision(_values(state), obstacles))

        class Motion(ob.MotionValidator):
            def checkMotion(self, s1: object, s2: object) -> bool:
                return not checker.edge_in_collision(_values(s1), _values(s2), obstacles)

        validity, motion = Validity(si), Motion(si)
        si.setStateValidityChecker(validity)
        si.setMotionValidator(motion)
        si.setup()
        ss = og.SimpleSetup(si)
        start, goal = space.allocState(), space.allocState()
        for i in range(6):
            start[i] = float(problem.start[i])
            goal[i] = float(problem.goal[i])
        ss.setStartAndGoalStates(start, goal)
        planner = getattr(og, self.ompl_class)(si)
        if self.range > 0:
            planner.setRange(self.range)
        ss.setPlanner(planner)
        if self.optimizing:
            ss.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
        # Anytime planners keep a share of the budget for the simplification.
        reserve = self.simplify_fraction * 0.2 if self.optimizing and self.simplify else 0.0
        deadline = clock.budget * (1.0 - reserve)  # [s] since plan() started
        if self.optimizing:
            # Solve in growing slices (OMPL's planners continue their tree across solve calls)
            # so that cost_history says when each better path appeared: the nanobind bindings
            # accept no intermediate-solution callback. Time resolution: 25 % of elapsed time.
            while (left := deadline - clock.elapsed()) > 0:
                ss.solve(min(left, max(2e-3, 0.25 * clock.elapsed())))
                if ss.haveExactSolutionPath():
                    clock.record(float(ss.getSolutionPath().length()))
        else:
            ss.solve(max(deadline - clock.elapsed(), 1e-3))
        if not ss.haveExactSolutionPath():
            return None
        clock.record(float(ss.getSolutionPath().length()))
        left = clock.budget - clock.elapsed()
        if self.simplify and left > 0:
            # Runs until the simplifier converges or the rest of the budget is spent.
            ss.simplifySolution(left)
        path = ss.getSolutionPath()
        return np.array([_values(path.getState(k)) for k in range(path.getStateCount())])


class OMPLRRTConnect(_OMPLPlanner):
    """OMPL RRTConnect (stops at the first solution) + path simplification."""

    name = "ompl-rrtconnect"
    ompl_class = "RRTConnect"


class OMPLRRTStar(_OMPLPlanner):
    """OMPL RRT* (path length objective, anytime until the budget) + simplification."""

    name = "ompl-rrtstar"
    ompl_class = "RRTstar"
    optimizing = True


class OMPLInformedRRTStar(_OMPLPlanner):
    """OMPL Informed RRT* (path length objective, anytime until the budget) + simplification."""

    name = "ompl-informedrrtstar"
    ompl_class = "InformedRRTstar"
    optimizing = True
