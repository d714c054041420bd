"""``SlicedSearch``: a planning call run a slice at a time gives the call's own result."""

from __future__ import annotations

import threading
import time

import gymnasium as gym
import numpy as np
import pytest

import redarm_gym  # noqa: F401 - registers the env ids
from planners import PlannerParameterError, Problem, make_policy
from planners import make as make_planner
from planners.base import Planner, planning_time
from planners.control.sliced_search import SlicedSearch
from planners.evaluation import evaluate


def crowded_problem(seed: int) -> Problem:
    env = gym.make("redarm_gym/AvoidCrowded-v1")
    env.reset(seed=seed)
    problem = Problem.from_env(env, frozen=True)
    env.close()
    return problem


@pytest.mark.parametrize("name", ["hs", "pso"])
def test_a_search_in_tiny_slices_finds_the_calls_own_path(name):
    planner = make_planner(name)
    for seed in (3, 4, 5):
        problem = crowded_problem(seed)
        whole = planner.plan(problem, time_budget=60.0, max_iterations=40, seed=seed)
        search = SlicedSearch(planner, problem, 60.0, seed=seed, max_iterations=40)
        slices = 1
        while not search.run_slice(1e-4):
            slices += 1
        sliced = search.result
        assert sliced.success == whole.success
        assert np.array_equal(sliced.waypoints, whole.waypoints)
        assert sliced.n_collision_checks == whole.n_collision_checks
        assert search.running_time > 0.0


def test_the_searchs_clock_stops_between_slices():
    """The call's planning time is its running time: the caller's pauses between slices do
    not count (and the caller's own clock stays the wall clock)."""
    planner = make_planner("hs")
    search = SlicedSearch(planner, crowded_problem(3), 60.0, seed=3, max_iterations=40)
    pause, slices = 0.1, 1
    while not search.run_slice(1e-4):
        slices += 1
        t0 = time.perf_counter()
        time.sleep(pause)
        assert planning_time() - t0 == pytest.approx(time.perf_counter() - t0, abs=1e-3)
    assert slices >= 2
    assert search.result.planning_time < pause * (slices - 1)
    assert not any(t.name == "sliced-search" for t in threading.enumerate())  # it has ended


def test_cancel_ends_the_worker_and_drops_the_result():
    planner = make_planner("hs")
    search = SlicedSearch(planner, crowded_problem(4), 60.0, seed=4)
    search.run_slice(1e-4)
    search.cancel()
    assert search.done and search.result is None
    assert not any(t.name == "sliced-search" for t in threading.enumerate())
    SlicedSearch(planner, crowded_problem(4), 1.0).cancel()  # never started: nothing to join


class _Failing(Planner):
    name = "failing"

    def _solve(self, problem, clock, rng):
        raise RuntimeError("boom")


def test_an_error_of_the_call_is_raised_to_the_caller():
    search = SlicedSearch(_Failing(), crowded_problem(3), 1.0)
    with pytest.raises(RuntimeError, match="boom"):
        search.run_slice(0.01)


def test_ompl_cannot_be_sliced_and_a_bad_search_budget_is_an_error():
    with pytest.raises(PlannerParameterError, match="cannot be run in slices"):
        SlicedSearch(make_planner("ompl-rrtconnect"), crowded_problem(3), 1.0)
    env = gym.make("redarm_gym/Reach-v1")
    with pytest.raises(PlannerParameterError, match="search_budget"):
        make_policy("hs", env, search_budget=-1.0)


def test_a_sliced_follower_reaches_and_stops():
    """Reach-v1 has no obstacle: the direct edge is the plan whatever the slices."""
    env = gym.make("redarm_gym/Reach-v1")
    policy = make_policy("hs", env, search_budget=0.2)
    episodes = evaluate(env, policy, 3, seed=100)
    assert all(e.success for e in episodes)
