"""Policies for the redarm env: harmony search, the paper's baselines, OMPL, SB3.

``Problem`` is a planning query, ``make(name, **params)`` a planner with
``plan(problem, time_budget, max_iterations, seed) -> PlanResult``, and
``make_policy(name, env, **params)`` the scripted SB3-style policy built on a planner.
"""

from planners.control import make_policy
from planners.errors import (
    PlannerError,
    PlannerParameterError,
    ProblemError,
    UnknownPlannerError,
)
from planners.problem import Problem
from planners.registry import make, planner_names
from planners.result import COST_WEIGHTS, PlanResult, path_cost

__all__ = [
    "COST_WEIGHTS",
    "PlanResult",
    "PlannerError",
    "PlannerParameterError",
    "Problem",
    "ProblemError",
    "UnknownPlannerError",
    "make",
    "make_policy",
    "path_cost",
    "planner_names",
]

