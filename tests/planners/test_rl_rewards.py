"""The training-only progress reward: step rewards, HER's batched ``compute_reward``, collisions."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from fixtures.point_env import ENV_ID

from planners.rl.errors import RLError
from planners.rl.rewards import ProgressReward


def test_step_reward_is_progress_plus_bonus() -> None:
    env = ProgressReward(gym.make(ENV_ID), collision_penalty=10.0, success_bonus=5.0)
    obs, _ = env.reset(seed=0)
    total, d0 = 0.0, float(np.linalg.norm(obs["desired_goal"] - obs["achieved_goal"]))
    done = False
    while not done:
        delta = obs["desired_goal"] - obs["achieved_goal"]
        action = np.concatenate([np.clip(delta / 0.05, -1, 1), np.zeros(3)])
        obs, r, term, trunc, info = env.step(action)
        total += r
        done = term or trunc
    assert info["is_success"]
    d_end = float(np.linalg.norm(obs["desired_goal"] - obs["achieved_goal"]))
    # progress terms telescope to d0 - d_end; the success step adds the bonus once
    assert total == pytest.approx(d0 - d_end + 5.0, abs=1e-5)


def test_batched_compute_reward_matches_per_transition() -> None:
    env = ProgressReward(gym.make(ENV_ID), collision_penalty=10.0, success_bonus=5.0)
    rng = np.random.default_rng(1)
    ag, dg, prev = (rng.uniform(-1, 1, (6, 3)) for _ in range(3))
    dg[0] = ag[0] + 0.01  # a success
    collisions = [False, True, False, False, True, False]
    infos = np.array([{"prev_achieved_goal": p, "collision": c} for p, c in zip(prev, collisions,
                                                                              strict=True)])
    batch = env.compute_reward(ag, dg, infos)
    for i in range(6):
        d, d_prev = np.linalg.norm(ag[i] - dg[i]), np.linalg.norm(prev[i] - dg[i])
        want = d_prev - d - 10.0 * collisions[i] + 5.0 * (d <= 0.05 and not collisions[i])
        assert batch[i] == pytest.approx(want, abs=1e-5)


def test_bad_parameters() -> None:
    with pytest.raises(RLError, match="collision_penalty must be a finite number >= 0"):
        ProgressReward(gym.make(ENV_ID), collision_penalty=-1.0)
