"""The scripted policy: SB3's evaluate_policy runs it; batches; options; reproducible;
observation-only by default, the oracle with ``privileged=True``.

Outcomes are asserted under iteration budgets (``max_iterations`` with a ``plan_budget`` the
planning calls never reach), so they do not depend on the machine's load.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import planners
import redarm_gym  # noqa: F401 - registers the env ids
from planners.control import FollowerConfig, ReplanningConfig, make_policy
from planners.control.config import OBSERVATION_DEFAULTS
from planners.control.policy import POLICY_OPTIONS

ENV_ID = "redarm_gym/Avoid-v0"
DETERMINISTIC = {"plan_budget": 1e6, "max_iterations": 20}
OBSERVED = DETERMINISTIC  # observation-only, the tier's bounds
PRIVILEGED = {**DETERMINISTIC, "privileged": True}


@pytest.fixture(scope="module")
def env():
    e = gym.make(ENV_ID)
    yield e
    e.close()


def test_evaluate_policy_runs_the_scripted_policy(env):
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.monitor import Monitor

    monitored = Monitor(env)
    policy = planners.make_policy("hs", monitored, **OBSERVED)
    rewards, lengths = evaluate_policy(policy, monitored, n_eval_episodes=2,
                                       deterministic=True, return_episode_rewards=True)
    assert len(rewards) == 2 and all(n > 0 for n in lengths)
    assert policy.stats[0].n_replans >= 2  # planned at least once per episode


def test_batch_of_observations_from_a_vec_env():
    from stable_baselines3.common.vec_env import DummyVecEnv

    venv = DummyVecEnv([lambda: gym.make(ENV_ID)] * 2)
    venv.seed(5)
    obs = venv.reset()
    policy = planners.make_policy("hs", venv, **OBSERVED)
    actions, state = policy.predict(obs)
    assert actions.shape == (2, 6) and actions.dtype == np.float32 and state is None
    assert np.all(np.abs(actions) <= 1.0)
    with pytest.raises(planners.PlannerParameterError, match="observations"):
        policy.predict({k: v[:1] for k, v in obs.items()})
    venv.close()


def test_single_observation_gives_a_single_action(env):
    obs, _ = env.reset(seed=3)
    action, _ = planners.make_policy("hs", env, **OBSERVED).predict(obs)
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
                         n_evade=8, max_iterations=5, obstacle_max_speed=0.4)
    follower = policy.followers[0]
    assert follower.safety.config.min_clearance == 0.05
    assert follower.safety.config.escape_steps == 10
    assert follower.config.replanning.delays == (0.0, 1.0)
    assert follower.config.replanning.max_iterations == 5
    assert follower.config.evasion.n_evade == 8
    bounds = policy.observers[0].bounds  # the speed bound overridden, the tier's acceleration
    assert bounds.max_speed == 0.4 and bounds.max_acceleration == math.inf


def test_each_mode_has_its_defaults(env):
    observed = make_policy("hs", env).config.replanning
    oracle = make_policy("hs", env, privileged=True).config.replanning
    assert oracle == ReplanningConfig()
    for name, value in OBSERVATION_DEFAULTS.items():
        assert getattr(observed, name) == value


@pytest.mark.parametrize("options", [OBSERVED, PRIVILEGED], ids=["observed", "privileged"])
def test_same_seed_same_actions_on_another_env_instance(options):
    """Same seed, same episode: bit-identical actions, whatever env instance and machine load
    (iteration budget)."""
    runs = []
    for _ in range(2):
        e = gym.make(ENV_ID)
        obs, _ = e.reset(seed=11)
        policy = planners.make_policy("hs", e, seed=4, **options)
        actions = []
        for _ in range(60):
            a, _ = policy.predict(obs)
            actions.append(a)
            obs, _, terminated, truncated, _ = e.step(a)
            if terminated or truncated:
                break
        runs.append(np.array(actions))
        e.close()
    np.testing.assert_array_equal(runs[0], runs[1])


@pytest.mark.parametrize(("env_id", "seed"), [("redarm_gym/Reach-v1", 1),
                                             ("redarm_gym/Avoid-v1", 17)])
def test_observation_only_policy_drives_another_env_instance(env_id, seed,
                                                             contact_free_episode):
    """Built on one env instance (closed before use), the policy drives a second one, on a
    seed the first never saw, to success without contact: it needs only the observations
    (and the tier's bounds, read at construction)."""
    built_on = gym.make(env_id)
    built_on.reset(seed=1000)
    policy = planners.make_policy("hs", built_on, **OBSERVED)
    built_on.close()
    env = gym.make(env_id)
    assert contact_free_episode(env, policy, seed)["is_success"]
    env.close()


@pytest.mark.parametrize(("env_id", "seed"), [("redarm_gym/Avoid-v1", 0)])
def test_observation_only_policy_makes_no_contact_among_obstacles(env_id, seed,
                                                                 contact_free_episode):
    """Among moving obstacles it knows only by observation and the tier's bounds, the policy
    never touches one (PyBullet's contacts), whether or not it arrives."""
    env = gym.make(env_id)
    policy = planners.make_policy("hs", env, **OBSERVED)
    contact_free_episode(env, policy, seed)
    assert policy.stats[0].n_replans > 0
    env.close()


def test_privileged_reads_the_live_env_and_observed_reads_only_the_observation(env):
    """Fed an observation of another episode, the oracle still acts on its own env, the
    observation-only policy on the observation."""
    other = gym.make(ENV_ID)
    foreign, _ = other.reset(seed=21)
    own, _ = env.reset(seed=22)
    for options in (OBSERVED, PRIVILEGED):
        fresh = [planners.make_policy("hs", env, **options) for _ in range(3)]
        a_own = fresh[0].predict(own)[0]
        a_foreign = fresh[1].predict(foreign)[0]
        if options is PRIVILEGED:
            np.testing.assert_array_equal(a_own, a_foreign)
        else:
            reference = planners.make_policy("hs", other, **options).predict(foreign)[0]
            np.testing.assert_array_equal(a_foreign, reference)
    other.close()
