"""``planners.make``: names, parameter validation, ``plan`` argument validation."""

from __future__ import annotations

import pytest

import planners
from planners import PlannerParameterError, UnknownPlannerError


def test_unknown_name_lists_the_valid_ones():
    with pytest.raises(UnknownPlannerError) as info:
        planners.make("a-star")
    for name in planners.planner_names():
        assert name in str(info.value)
    assert isinstance(info.value, ValueError)


@pytest.mark.parametrize("name", planners.planner_names())
def test_every_registered_name_builds(name):
    assert planners.make(name).name == name


@pytest.mark.parametrize("name", ["hs", "hs-paper"])
@pytest.mark.parametrize("hmcr", [-0.1, 1.5])
def test_hmcr_outside_unit_interval(name, hmcr):
    with pytest.raises(PlannerParameterError, match=r"hmcr must be in \[0, 1\]"):
        planners.make(name, hmcr=hmcr)


@pytest.mark.parametrize("params", [{"hms": 0}, {"hms": 2.5}, {"par": 2.0}, {"eps": -1.0},
                                    {"bw": 0.0}, {"max_steps": -3}])
def test_bad_paper_parameters(params):
    with pytest.raises(PlannerParameterError):
        planners.make("hs-paper", **params)


@pytest.mark.parametrize("name,params", [("pso", {"n_particles": 0}), ("pso", {"w": -1}),
                                         ("rrtstar", {"goal_bias": 1.2}),
                                         ("rrtstar", {"step": 0}),
                                         ("ompl-rrtconnect", {"range": -1.0})])
def test_bad_baseline_parameters(name, params):
    with pytest.raises(PlannerParameterError):
        planners.make(name, **params)


def test_unknown_keyword_is_a_parameter_error():
    with pytest.raises(PlannerParameterError, match="hs"):
        planners.make("hs", harmony_memory_size=3)


@pytest.mark.parametrize("budget", [-1.0, 0.0, float("nan"), float("inf")])
def test_bad_time_budget(budget, blocked_problem):
    with pytest.raises(PlannerParameterError, match="time_budget"):
        planners.make("hs").plan(blocked_problem, time_budget=budget)


@pytest.mark.parametrize("iterations", [0, -5, 2.5])
def test_bad_max_iterations(iterations, blocked_problem):
    with pytest.raises(PlannerParameterError, match="max_iterations"):
        planners.make("hs").plan(blocked_problem, max_iterations=iterations)


def test_plan_needs_a_problem():
    with pytest.raises(PlannerParameterError, match="Problem"):
        planners.make("hs").plan("not a problem")
