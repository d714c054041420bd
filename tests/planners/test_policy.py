"""The scripted policy: SB3's evaluate_policy runs it; batches; safety filter; reproducible."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import planners
import redarm_gym  # noqa: F401 - registers the env ids
from planners.follower import servo_rollout

ENV_ID = "redarm_gym/Avoid-v0"


@pytest.fixture(scope="module")
def env():
    e = gym.make(ENV_ID)
    yield e
    e.close()


def test_evaluate_policy_runs_the_scripted_policy(env):
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.monitor import Monitor

    monitored = Monitor(env)
    policy = planners.make_policy("hs", monitored)
    rewards, lengths = evaluate_policy(policy, monitored, n_eval_episodes=2,
                                       deterministic=True, return_episode_rewards=True)
    assert len(rewards) == 2 and all(n > 0 for n in lengths)
    assert policy.stats[0].n_replans >= 2  # planned at least once per episode


def test_batch_of_observations_from_a_vec_env():
    from stable_baselines3.common.vec_env import DummyVecEnv

    venv = DummyVecEnv([lambda: gym.make(ENV_ID)] * 2)
    venv.seed(5)
    obs = venv.reset()
    policy = planners.make_policy("hs", venv)
    actions, state = policy.predict(obs)
    assert actions.shape == (2, 6) and actions.dtype == np.float32 and state is None
    assert np.all(np.abs(actions) <= 1.0)
    with pytest.raises(planners.PlannerParameterError, match="observations"):
        policy.predict({k: v[:1] for k, v in obs.items()})
    venv.close()


def test_single_observation_gives_a_single_action(env):
    obs, _ = env.reset(seed=3)
    action, _ = planners.make_policy("hs", env).predict(obs)
    assert action.shape == (6,)


def test_unknown_policy_name(env):
    with pytest.raises(planners.UnknownPlannerError, match="hs-paper"):
        planners.make_policy("nope", env)


def test_never_commands_a_motion_predicted_to_collide(env):
    """Every action's servo rollout over the next period is free by the checker."""
    u = env.unwrapped
    policy = planners.make_policy("hs", env)
    for seed in (7, 8):
        obs, _ = env.reset(seed=seed)
        done = False
        while not done:
            q, qd, t = u.q.copy(), u.qd.copy(), u.sim_time
            action, _ = policy.predict(obs)
            dt = u.control_dt
            target = np.clip(q + action * u.arm.max_velocity * dt, u.arm.lower, u.arm.upper)
            qs = servo_rollout(q, qd, ((target - q) / dt)[None], dt, 4, 0, u.arm.lower,
                               u.arm.upper, u.arm.max_acceleration)[0]
            times = t + dt / 4 * np.arange(1, 5)
            assert not np.any(u.checker.in_collision(qs, u.obstacles, times=times))
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        assert not info["collision"]


def test_servo_rollout_matches_the_env(env):
    """The follower's prediction of the servo is the env's servo law."""
    u = env.unwrapped
    env.reset(seed=2)
    rng = np.random.default_rng(0)
    for _ in range(5):
        q, qd = u.q.copy(), u.qd.copy()
        action = rng.uniform(-1, 1, 6)
        target = np.clip(q + action * u.arm.max_velocity * u.control_dt, u.arm.lower,
                         u.arm.upper)
        pred = servo_rollout(q, qd, ((target - q) / u.control_dt)[None], u.control_dt, 4, 0,
                             u.arm.lower, u.arm.upper, u.arm.max_acceleration)[0, -1]
        _, _, terminated, _, _ = env.step(action.astype(np.float32))
        np.testing.assert_allclose(u.q, pred, atol=1e-9)
        if terminated:
            break


def test_same_seed_same_actions():
    runs = []
    for _ in range(2):
        e = gym.make(ENV_ID)
        obs, _ = e.reset(seed=11)
        policy = planners.make_policy("hs", e, seed=4)
        actions = []
        for _ in range(15):
            a, _ = policy.predict(obs)
            actions.append(a)
            obs, *_ = e.step(a)
        runs.append(np.array(actions))
        e.close()
    np.testing.assert_array_equal(runs[0], runs[1])
