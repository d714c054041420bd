"""The scripted policy: SB3's evaluate_policy runs it; batches; options; reproducible.

Outcomes are asserted under iteration budgets (``max_iterations`` with a ``plan_budget`` the
planning calls never reach), so they do not depend on the machine's load.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import planners
import redarm_gym  # noqa: F401 - registers the env ids
from planners.control import FollowerConfig, make_policy
from planners.control.policy import POLICY_OPTIONS

ENV_ID = "redarm_gym/Avoid-v0"
DETERMINISTIC = {"plan_budget": 1e6, "max_iterations": 20}


@pytest.fixture(scope="module")
def env():
    e = gym.make(ENV_ID)
    yield e
    e.close()


def test_evaluate_policy_runs_the_scripted_policy(env):
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.monitor import Monitor

    monitored = Monitor(env)
    policy = planners.make_policy("hs", monitored, **DETERMINISTIC)
    rewards, lengths = evaluate_policy(policy, monitored, n_eval_episodes=2,
                                       deterministic=True, return_episode_rewards=True)
    assert len(rewards) == 2 and all(n > 0 for n in lengths)
    assert policy.stats[0].n_replans >= 2  # planned at least once per episode


def test_batch_of_observations_from_a_vec_env():
    from stable_baselines3.common.vec_env import DummyVecEnv

    venv = DummyVecEnv([lambda: gym.make(ENV_ID)] * 2)
    venv.seed(5)
    obs = venv.reset()
    policy = planners.make_policy("hs", venv, **DETERMINISTIC)
    actions, state = policy.predict(obs)
    assert actions.shape == (2, 6) and actions.dtype == np.float32 and state is None
    assert np.all(np.abs(actions) <= 1.0)
    with pytest.raises(planners.PlannerParameterError, match="observations"):
        policy.predict({k: v[:1] for k, v in obs.items()})
    venv.close()


def test_single_observation_gives_a_single_action(env):
    obs, _ = env.reset(seed=3)
    action, _ = planners.make_policy("hs", env, **DETERMINISTIC).predict(obs)
    assert action.shape == (6,)


def test_unknown_policy_name(env):
    with pytest.raises(planners.UnknownPlannerError, match="hs-paper"):
        planners.make_policy("nope", env)


def test_unknown_policy_option_lists_the_valid_ones(env):
    with pytest.raises(planners.PlannerParameterError, match="attempts") as info:
        make_policy("hs", env, attempts=3)
    for name in (*POLICY_OPTIONS, *FollowerConfig.option_names()):
        assert name in str(info.value)


@pytest.mark.parametrize(("option", "value"), [("plan_budget", -1.0), ("max_iterations", 0),
                                               ("slowdowns", (0.5,)), ("delays", ()),
                                               ("n_evade", 2.5), ("min_clearance", np.nan)])
def test_bad_option_values_are_clear_errors(env, option, value):
    with pytest.raises(planners.PlannerParameterError, match=option):
        make_policy("hs", env, **{option: value})


def test_options_reach_their_config_group(env):
    policy = make_policy("hs", env, min_clearance=0.05, escape_steps=10, delays=[0, 1],
                         n_evade=8, max_iterations=5)
    follower = policy.followers[0]
    assert follower.safety.config.min_clearance == 0.05
    assert follower.safety.config.escape_steps == 10
    assert follower.config.replanning.delays == (0.0, 1.0)
    assert follower.config.replanning.max_iterations == 5
    assert follower.config.evasion.n_evade == 8


def test_same_seed_same_actions_on_another_env_instance():
    """Same seed, same episode: bit-identical actions, whatever env instance and machine load
    (iteration budget)."""
    runs = []
    for _ in range(2):
        e = gym.make(ENV_ID)
        obs, _ = e.reset(seed=11)
        policy = planners.make_policy("hs", e, seed=4, **DETERMINISTIC)
        actions = []
        done = False
        while not done:
            a, _ = policy.predict(obs)
            actions.append(a)
            obs, _, terminated, truncated, _ = e.step(a)
            done = terminated or truncated
        runs.append(np.array(actions))
        e.close()
    np.testing.assert_array_equal(runs[0], runs[1])
