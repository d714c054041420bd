"""``redarm bench``: the quick run writes every figure and the JSON; the pieces compute right."""

from __future__ import annotations

import json

import numpy as np
import pytest
from fixtures.optional import requires

from planners.cli import main
from planners.reproduction import figures
from planners.reproduction.motion_time import eq16_rows, joint_motion_times, rest_to_rest_time


def test_rest_to_rest_time_triangle_and_trapezoid() -> None:
    # v = 1, a = 1: a 1 m move never reaches top speed (triangle, 2 s); 3 m cruises (3 + 1 s).
    np.testing.assert_allclose(rest_to_rest_time(np.array([1.0, 3.0, 0.0]), 1.0, 1.0),
                               [2.0, 4.0, 0.0])


def test_joint_motion_times_stop_at_reversals() -> None:
    w = np.zeros((4, 6))
    w[:, 0] = [0.0, 1.0, 3.0, 2.0]  # forward 3 (one run through a waypoint), back 1
    t = joint_motion_times(w, np.ones(6), np.ones(6))
    np.testing.assert_allclose(t, [4.0 + 2.0, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(eq16_rows(np.arange(1.0, 7.0)), np.cumsum(np.arange(1, 7)) /
                               np.arange(1, 7))


def _run(planner: str, seed: int, found: float, cost: float, history: list) -> dict:
    return {"planner": planner, "scenario_seed": seed, "success": np.isfinite(found),
            "first_solution_time": found, "cost": cost, "cost_history": history,
            "planning_time": 1.0, "n_collision_checks": 10,
            "joint_motion_time": [1.0] * 6, "trajectory_duration": 2.0}


def test_figures_from_runs() -> None:
    runs = [_run("a", 0, 0.1, 2.0, [(0.1, 4.0), (0.5, 2.0)]),
            _run("a", 1, np.inf, np.inf, []),
            _run("b", 0, 0.01, 3.0, [(0.01, 3.0)]),
            _run("b", 1, 0.2, 1.0, [(0.2, 1.0)])]
    curves = figures.success_vs_budget(runs, [0.05, 0.15, 1.0])
    assert curves == {"a": [0.0, 0.5, 0.5], "b": [0.5, 0.5, 1.0]}
    q = figures.cost_vs_time(runs, [0.05, 0.3, 1.0])
    # scenario 0's best cost is 2.0 (planner a at 0.5 s): a is at 4/2 = 2 at 0.3 s, 1 at 1 s
    assert q["a"]["median"] == [None, 2.0, 1.0]
    assert q["b"]["solved"] == [0.5, 1.0, 1.0]
    table = figures.planner_table(runs, budget=0.15)
    assert table["a"]["success_rate"] == 0.5 and table["b"]["success_rate"] == 0.5


@pytest.mark.slow
@requires("ompl")
def test_bench_quick_writes_every_output(tmp_path, capsys) -> None:
    out = tmp_path / "bench"
    assert main(["bench", "--quick", "--scenarios", "2", "--episodes", "1", "--workers", "2",
                 "--planners", "hs,ompl-rrtconnect", "--policies", "hs", "--modes", "paused",
                 "--out", str(out), "--no-progress"]) == 0
    results = json.loads((out / "results.json").read_text())
    for key in ("config", "scenario_seeds", "fig7_success_vs_budget", "fig8_cost_vs_time",
                "table2_motion_time", "planner_table", "dynamic_matrix", "paper", "runs"):
        assert key in results
    assert set(results["fig7_success_vs_budget"]["success_rate"]) == {"hs", "ompl-rrtconnect"}
    assert len(results["runs"]) == 4 and results["scenario_seeds"] == [1_000_000, 1_000_001]
    assert [(r["policy"], r["mode"], r["episodes"]) for r in results["dynamic_matrix"]] == [
        ("hs", "paused", 1)] * len(results["config"]["tiers"])
    for name in ("fig7_success.png", "fig8_cost.png", "results.md"):
        assert (out / name).stat().st_size > 1000
    assert "paper: proposed (HS)" in capsys.readouterr().out


def test_bench_skips_an_agent_on_tiers_it_was_not_trained_for(tmp_path) -> None:
    from planners.rl.shipped import SHIPPED_MODEL

    out = tmp_path / "bench"
    agent = f"sb3:{SHIPPED_MODEL}"  # trained on Avoid-v0
    assert main(["bench", "--scenarios", "1", "--planners", "pso", "--max-iterations", "20",
                 "--tiers", "redarm_gym/Reach-v0", "--policies", f"hs,{agent}", "--modes",
                 "paused", "--episodes", "1", "--workers", "1", "--out", str(out),
                 "--no-progress"]) == 0
    results = json.loads((out / "results.json").read_text())
    assert [r["policy"] for r in results["dynamic_matrix"]] == ["hs"]
    (skip,) = results["dynamic_skipped"]
    assert (skip["env_id"], skip["policy"]) == ("redarm_gym/Reach-v0", agent)
    assert "trained on 'redarm_gym/Avoid-v0'" in skip["reason"]
    assert "sb3:avoid_sac_her.zip not run on Reach-v0" in (out / "results.md").read_text()


@pytest.mark.parametrize("name", ["hs", "hs-paper", "pso", "rrtstar"])
def test_search_does_not_depend_on_the_budget(name: str) -> None:
    """Fig. 7 reads success at budget b from one run at the largest budget: valid only if the
    budget changes nothing but when the search stops (here: iteration-limited runs)."""
    import gymnasium as gym

    import planners
    import redarm_gym  # noqa: F401

    env = gym.make("redarm_gym/Avoid-v0")
    env.reset(seed=3)
    problem = planners.Problem.from_env(env, frozen=True)
    env.close()
    planner = planners.make(name)
    a = planner.plan(problem, time_budget=60.0, max_iterations=30, seed=7)
    b = planner.plan(problem, time_budget=600.0, max_iterations=30, seed=7)
    # the same search: same verdict, same path, same number of collision checks
    assert (a.success, a.n_collision_checks) == (b.success, b.n_collision_checks)
    np.testing.assert_array_equal(a.waypoints, b.waypoints)
    assert [c for _, c in a.cost_history] == [c for _, c in b.cost_history]


@pytest.mark.parametrize("name", ["hs", "pso", "rrtstar", "ompl-rrtconnect", "ompl-rrtstar"])
def test_cost_history_is_the_returned_path_cost_over_time(name: str) -> None:
    """Fig. 8 reads cost_history as "cost of the path plan() would return if stopped then":
    non-increasing in cost, increasing in time, ending at the returned cost."""
    import gymnasium as gym

    import planners
    import redarm_gym  # noqa: F401

    env = gym.make("redarm_gym/Avoid-v0")
    for seed in (1, 2):
        env.reset(seed=seed)
        r = planners.make(name).plan(planners.Problem.from_env(env, frozen=True),
                                     time_budget=1.0, seed=seed)
        assert r.success, (name, seed, r.message)
        t, c = np.array(r.cost_history).T
        assert np.all(np.diff(t) >= 0) and np.all(np.diff(c) <= 1e-12), r.cost_history
        assert c[-1] == pytest.approx(r.cost) and t[-1] <= r.planning_time
    env.close()
