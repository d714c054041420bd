"""Every planner: a path around an obstacle in the way, failure on an impossible scenario."""

from __future__ import annotations

import numpy as np
import pytest

import planners
from planners import path_cost
from planners.paths import path_is_free

NAMES = planners.planner_names()
SOLVABLE = [n for n in NAMES if n != "hs-paper"]
# Our planners stop at an iteration count (deterministic: the clock never binds here); OMPL's
# take time budgets only: RRTConnect stops at its first solution, which it finds in a small
# fraction of its budget, and the anytime planners (which spend their whole budget) get one
# that is many times what their first solution takes.
ITERATIONS = {"hs": 300, "hs-paper": 2000, "pso": 300, "rrtstar": 1000}
NO_CLOCK = 600.0  # [s] a time budget that never binds when an iteration count is given
OMPL_BUDGET = {"ompl-rrtconnect": 10.0, "ompl-rrtstar": 1.0, "ompl-informedrrtstar": 1.0}


def _budget(name: str) -> dict:
    """plan() keyword arguments: an iteration count for ours, a time budget for OMPL's."""
    if name in ITERATIONS:
        return {"time_budget": NO_CLOCK, "max_iterations": ITERATIONS[name]}
    return {"time_budget": OMPL_BUDGET[name]}


def test_obstacle_really_blocks_the_straight_line(blocked_problem):
    p = blocked_problem
    assert p.checker.edge_in_collision(p.start, p.goal, p.obstacles)
    assert not np.any(p.checker.in_collision(np.stack([p.start, p.goal]), p.obstacles))


@pytest.mark.parametrize("name", SOLVABLE)
def test_finds_a_free_path_around_the_obstacle(name, blocked_problem):
    p = blocked_problem
    result = planners.make(name).plan(p, **_budget(name), seed=3)
    assert result.success, result.message
    w = result.waypoints
    assert w.shape[1] == 6 and len(w) >= 3  # the direct edge is blocked
    np.testing.assert_allclose(w[0], p.start)
    np.testing.assert_allclose(w[-1], p.goal)
    assert path_is_free(p.checker, w, p.obstacles)  # re-checked independently of the planner
    assert result.cost == pytest.approx(path_cost(w))
    assert result.cost > np.linalg.norm(p.goal - p.start)  # detour costs more than the line
    assert result.n_collision_checks > 0
    assert result.cost_history and result.cost_history[-1][1] == pytest.approx(result.cost)
    times = [t for t, _ in result.cost_history]
    assert times == sorted(times) and times[-1] <= result.planning_time + 1e-9


def test_hs_paper_reaches_the_goal_when_nothing_is_in_the_way(arm, checker):
    start, goal = arm.q_home.copy(), arm.q_home.copy()
    start[0], goal[0], goal[2] = -0.3, 0.3, goal[2] + 0.4
    p = planners.Problem(arm.lower, arm.upper, start, goal, checker, ())
    result = planners.make("hs-paper").plan(p, **_budget("hs-paper"), seed=0)
    assert result.success, result.message
    # Greedy steps towards the target: every joint moves monotonically.
    steps = np.diff(result.waypoints, axis=0)
    assert np.all(steps * np.sign(goal - start) >= -1e-12)


def test_hs_paper_goes_around_a_small_obstacle(arm, checker):
    start, goal = arm.q_home.copy(), arm.q_home.copy()
    start[0], goal[0] = -0.5, 0.5
    goal[1] += 0.2
    mid = arm.fk(0.5 * (start + goal))[:3, 3]
    from redarm_gym.collision import Sphere

    p = planners.Problem(arm.lower, arm.upper, start, goal, checker,
                         (Sphere(center=mid + np.array([0.0, 0.0, 0.35]), radius=0.2),))
    assert checker.edge_in_collision(p.start, p.goal, p.obstacles)
    result = planners.make("hs-paper").plan(p, **_budget("hs-paper"), seed=1)
    assert result.success, result.message
    assert path_is_free(checker, result.waypoints, p.obstacles)


def test_impossible_is_impossible(impossible_problem, arm):
    """No configuration with theta1 inside the wall's band is free (dense random sampling)."""
    p = impossible_problem
    rng = np.random.default_rng(0)
    q = rng.uniform(arm.lower, arm.upper, (60000, 6))
    q[:, 0] = rng.uniform(-0.6, 0.42, len(q))
    assert np.all(p.checker.in_collision(q, p.obstacles))
    assert not np.any(p.checker.in_collision(np.stack([p.start, p.goal]), p.obstacles))


@pytest.mark.parametrize("name", NAMES)
def test_reports_failure_not_a_colliding_path(name, impossible_problem):
    # an impossible problem fails whatever the budget: keep it short
    budget = {"time_budget": NO_CLOCK, "max_iterations": 100} if name in ITERATIONS else {
        "time_budget": 0.3}
    result = planners.make(name).plan(impossible_problem, **budget, seed=0)
    assert not result.success
    assert result.waypoints.shape == (0, 6)
    assert result.cost == np.inf
    assert result.message


@pytest.mark.parametrize("name", ["hs", "hs-paper", "pso", "rrtstar"])
def test_same_seed_same_plan(name, blocked_problem, arm, checker):
    p = blocked_problem
    if name == "hs-paper":  # solvable for the greedy search
        start, goal = arm.q_home.copy(), arm.q_home.copy()
        start[0], goal[0] = -0.3, 0.3
        p = planners.Problem(arm.lower, arm.upper, start, goal, checker, ())
    kwargs = {"time_budget": 30.0, "max_iterations": 300, "seed": 11}
    a = planners.make(name).plan(p, **kwargs)
    b = planners.make(name).plan(p, **kwargs)
    assert a.success and b.success
    np.testing.assert_array_equal(a.waypoints, b.waypoints)


def test_start_in_collision_fails_fast(blocked_problem, arm):
    p = blocked_problem
    from redarm_gym.collision import Sphere

    tool = arm.fk(p.start)[:3, 3]
    bad = planners.Problem(p.lower, p.upper, p.start, p.goal, p.checker,
                           (Sphere(center=tool, radius=0.3),))
    result = planners.make("hs").plan(bad, **_budget("hs"), seed=0)
    assert not result.success and "collision" in result.message


def test_path_cost_of_a_batch_of_paths():
    rng = np.random.default_rng(0)
    paths = rng.normal(size=(3, 2, 5, 6))
    costs = path_cost(paths)
    assert costs.shape == (3, 2)
    for i in range(3):
        for j in range(2):
            expected = sum(np.linalg.norm(paths[i, j, k + 1] - paths[i, j, k]) for k in range(4))
            assert costs[i, j] == pytest.approx(expected)
    assert isinstance(path_cost(paths[0, 0]), float)
    assert path_cost(paths[0, 0, :1]) == 0.0
    np.testing.assert_array_equal(path_cost(paths[:, :, :1]), np.zeros((3, 2)))
    with pytest.raises(planners.PlannerParameterError, match=r"\(\.\.\., K, 6\)"):
        path_cost(np.zeros(6))
