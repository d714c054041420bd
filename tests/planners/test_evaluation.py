"""Episode metrics of ``planners.evaluation`` against hand-computed values on PointGoal."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from fixtures.point_env import ENV_ID

from planners.evaluation import evaluate, format_table, summarize


class GreedyPolicy:
    """Moves the point straight at the goal at full speed (reads only the observation)."""

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        delta = observation["desired_goal"] - observation["achieved_goal"]
        step = np.clip(delta / 0.05, -1.0, 1.0)
        return np.concatenate([step, np.zeros(3)]).astype(np.float32), state


class StillPolicy:
    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return np.zeros(6, np.float32), state


def test_greedy_policy_succeeds_with_straight_path() -> None:
    env = gym.make(ENV_ID)
    results = evaluate(env, GreedyPolicy(), episodes=5, seed=3)
    s = summarize("greedy", results)
    assert s.success_rate == 1.0 and s.collision_rate == 0.0
    for r in results:
        env.reset(seed=r.seed)
        start, goal = env.unwrapped.position.copy(), env.unwrapped.goal_position.copy()
        straight = float(np.linalg.norm(goal - start))
        # per-axis clipping bends the path, but it can never be shorter than the straight line
        # nor longer than the L1 path; the episode stops within tolerance of the goal.
        assert straight - 0.05 <= r.path_length <= np.abs(goal - start).sum() + 1e-9
        assert r.final_ee_error < 0.05
        assert r.sim_time == pytest.approx(r.length * 0.05)
    assert s.mean_path_length == pytest.approx(np.mean([r.path_length for r in results]))


def test_still_policy_fails_and_times_out() -> None:
    env = gym.make(ENV_ID)
    s = summarize("still", evaluate(env, StillPolicy(), episodes=3, seed=0))
    assert s.success_rate == 0.0
    assert s.mean_length == env.spec.max_episode_steps
    assert s.mean_return == -env.spec.max_episode_steps  # sparse reward -1 per step
    assert math.isnan(s.mean_path_length)
    assert s.to_dict()["mean_path_length"] is None


def test_same_seed_same_episodes() -> None:
    env = gym.make(ENV_ID)
    a = evaluate(env, GreedyPolicy(), episodes=3, seed=7)
    b = evaluate(env, GreedyPolicy(), episodes=3, seed=7)
    assert [(r.length, r.path_length) for r in a] == [(r.length, r.path_length) for r in b]


def test_table_has_one_row_per_policy() -> None:
    env = gym.make(ENV_ID)
    rows = [summarize(n, evaluate(env, p, 2, 0))
            for n, p in (("greedy", GreedyPolicy()), ("still", StillPolicy()))]
    table = format_table(rows).splitlines()
    assert len(table) == 4 and "greedy" in table[2] and "100.0%" in table[2]
    assert "n/a" in table[3]


def test_bad_episode_count() -> None:
    with pytest.raises(ValueError, match="episodes must be >= 1"):
        evaluate(gym.make(ENV_ID), StillPolicy(), episodes=0)
