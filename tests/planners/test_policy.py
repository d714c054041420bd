"""The scripted policy: SB3's evaluate_policy runs it; batches; safety filter; reproducible."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import planners
import redarm_gym  # noqa: F401 - registers the env ids
from planners.policy import FOLLOWER_OPTIONS, make_policy
from planners.safety import servo_rollout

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
            dt, n_sub = u.control_dt, u.physics_substeps
            target = np.clip(q + action * u.arm.max_velocity * dt, u.arm.lower, u.arm.upper)
            qs = servo_rollout(q, qd, ((target - q) / dt)[None], dt, n_sub, 0, u.arm.lower,
                               u.arm.upper, u.arm.max_acceleration)[0]
            times = t + dt / n_sub * np.arange(1, n_sub + 1)
            assert not np.any(u.checker.in_collision(qs, u.obstacles, times=times))
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        assert not info["collision"]


def _step_from(u, env, q, qd, action):
    """Put the env's arm in state (q, qd), step it with ``action`` and predict that step."""
    u.q[:], u.qd[:] = q, qd
    dt, arm = u.control_dt, u.arm
    target = np.clip(q + action * arm.max_velocity * dt, arm.lower, arm.upper)
    v_cmd = ((target - q) / dt)[None]
    pred = servo_rollout(q, qd, v_cmd, dt, u.physics_substeps, 0, arm.lower, arm.upper,
                         arm.max_acceleration)[0, -1]
    unbounded = servo_rollout(q, qd, v_cmd, dt, u.physics_substeps, 0, np.full(6, -np.inf),
                              np.full(6, np.inf), arm.max_acceleration)[0, -1]
    _, _, _, _, info = env.step(action.astype(np.float32))
    return pred, unbounded, info


def test_servo_rollout_matches_the_env():
    """The follower's prediction of the servo is the env's servo law, with the env's
    ``physics_substeps`` (not the default 4), mid-range and close to the joint limits, where
    the servo brakes (there the prediction differs from an unbounded ramp)."""
    e = gym.make(ENV_ID, physics_substeps=7)
    u = e.unwrapped
    assert u.physics_substeps == 7
    arm = u.arm
    rng = np.random.default_rng(0)
    cases = []
    e.reset(seed=2)
    home = u.q.copy()
    for _ in range(5):  # mid-range states, random velocities and actions
        q = home + rng.uniform(-0.05, 0.05, 6) * (arm.upper - arm.lower)
        cases.append((q, rng.uniform(-0.5, 0.5, 6) * arm.max_velocity, rng.uniform(-1, 1, 6),
                      None))
    for j in range(6):  # one joint moving fast towards a limit a few centimetres/mrad away
        for side in (-1.0, 1.0):
            q, qd = home.copy(), rng.uniform(-0.2, 0.2, 6) * arm.max_velocity
            action = rng.uniform(-1, 1, 6)
            limit = arm.upper[j] if side > 0 else arm.lower[j]
            q[j] = limit - side * 0.02 * arm.max_velocity[j]
            qd[j], action[j] = side * arm.max_velocity[j], side
            cases.append((q, qd, action, j))
    n_braked = 0
    for q, qd, action, j in cases:
        e.reset(seed=2)
        pred, unbounded, info = _step_from(u, e, q, qd, action)
        if info["collision"]:  # the env stopped substepping at the contact
            continue
        np.testing.assert_allclose(u.q, pred, atol=1e-9)
        assert np.all(u.q >= arm.lower) and np.all(u.q <= arm.upper)
        if j is not None and abs(unbounded[j] - pred[j]) > 1e-6:
            n_braked += 1  # the limit changed the motion: the braking law was exercised
    assert n_braked >= 10
    e.close()


def test_unknown_policy_option_lists_the_valid_ones(env):
    with pytest.raises(planners.PlannerParameterError, match="attempts") as info:
        make_policy("hs", env, attempts=3)
    for name in ("plan_budget", "seed", "planner_params", *FOLLOWER_OPTIONS):
        assert name in str(info.value)


def test_make_policy_documents_every_follower_option():
    for name in FOLLOWER_OPTIONS:
        assert f"``{name}``" in make_policy.__doc__
    assert "attempts" not in make_policy.__doc__


def test_follower_options_are_accepted(env):
    policy = make_policy("hs", env, min_clearance=0.05, escape_steps=10)
    assert policy.followers[0].safety.min_clearance == 0.05
    assert policy.followers[0].safety.escape_steps == 10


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
