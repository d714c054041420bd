"""``planners.make``: names, parameter validation, ``plan`` argument validation."""

from __future__ import annotations

import pytest
from fixtures.optional import requires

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


@pytest.mark.parametrize("n_control", [1, 2, 3])
def test_pso_needs_four_interior_control_points(n_control):
    with pytest.raises(PlannerParameterError, match="n_control must be >= 4"):
        planners.make("pso", n_control=n_control)
    assert planners.make("pso", n_control=4).n_control == 4


@pytest.mark.parametrize("params,match", [
    ({"margin": -0.01}, "margin must be non-negative"),
    ({"polish": -1}, "polish must be non-negative"),
    ({"shortcuts": -2}, "shortcuts must be non-negative"),
    ({"shortcuts": 1.5}, "shortcuts must be a non-negative integer"),
    ({"margin": float("nan")}, "margin must be non-negative"),
])
def test_hs_rejects_negative_margin_polish_shortcuts(params, match):
    with pytest.raises(PlannerParameterError, match=match):
        planners.make("hs", **params)


def test_hs_accepts_zero_margin_polish_shortcuts():
    planner = planners.make("hs", margin=0.0, polish=0, shortcuts=0)
    assert (planner.margin, planner.polish, planner.shortcuts) == (0.0, 0, 0)


@pytest.mark.parametrize("name", [n for n in planners.planner_names() if n.startswith("ompl")])
def test_ompl_rejects_max_iterations(name, blocked_problem):
    with pytest.raises(PlannerParameterError, match="time only"):
        planners.make(name).plan(blocked_problem, time_budget=0.1, max_iterations=10)


@requires("ompl")
def test_ompl_result_says_it_is_not_reproducible_per_seed(blocked_problem):
    # a generous budget: a cold numba cache compiles the checker inside the first plan call
    result = planners.make("ompl-rrtconnect").plan(blocked_problem, time_budget=5.0, seed=1)
    assert result.success
    assert "not reproducible per seed" in result.message
