"""The safety filter, judged by PyBullet's contacts (the env's ``info["collision"]``).

The filter's own prediction is the env's servo law (``hold_then_brake``, checked against the
env step here) and the checker; whether an action really is safe is decided by the env.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import planners
import redarm_gym  # noqa: F401 - registers the env ids
from planners.control import ControlSetup, SafetyConfig, SafetyFilter, privileged_state
from planners.control.safety import hold_then_brake, rollout_clearances
from redarm_gym.collision import Sphere
from redarm_gym.collision.obstacles import ConstantVelocity, MovingObstacle
from redarm_gym.envs import Scenario
from redarm_gym.envs.servo import servo_rollout

ENV_ID = "redarm_gym/Avoid-v0"


def _step_from(u, env, setup, q, qd, action):
    """Put the env's arm in state (q, qd), step it with ``action`` and predict that step."""
    u.q[:], u.qd[:] = q, qd
    dt, arm = u.control_dt, u.arm
    target = np.clip(q + action * arm.max_velocity * dt, arm.lower, arm.upper)
    v_cmd = ((target - q) / dt)[None]
    pred = hold_then_brake(setup, q, qd, v_cmd)[0][0, -1]
    n_sub = setup.physics_substeps
    ramp, _ = servo_rollout(q, qd, np.repeat(v_cmd[:, None], n_sub, axis=1), dt / n_sub,
                            np.full(6, -np.inf), np.full(6, np.inf), arm.max_acceleration)
    ramp = ramp[0, -1]  # the same ramp without joint limits
    _, _, _, _, info = env.step(action.astype(np.float32))
    return pred, ramp, info


def test_hold_then_brake_is_the_env_servo():
    """The filter's prediction of the servo is the env's servo law, with the env's
    ``physics_substeps`` (not the default 4), mid-range and close to the joint limits, where
    the servo brakes (there the prediction differs from an unbounded ramp)."""
    e = gym.make(ENV_ID, physics_substeps=7)
    u = e.unwrapped
    setup = ControlSetup.from_env(e)
    assert setup.physics_substeps == 7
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
        pred, ramp, info = _step_from(u, e, setup, q, qd, action)
        if info["collision"]:  # the env stopped substepping at the contact
            continue
        np.testing.assert_allclose(u.q, pred, atol=1e-9)
        assert np.all(u.q >= arm.lower) and np.all(u.q <= arm.upper)
        if j is not None and abs(ramp[j] - pred[j]) > 1e-6:
            n_braked += 1  # the limit changed the motion: the braking law was exercised
    assert n_braked >= 10
    e.close()


def _incoming(env, speed: float, distance: float, axis: int) -> Scenario:
    """The arm at home, a 0.4 m sphere flying at its tool along ``axis`` at ``speed`` [m/s]."""
    arm = env.unwrapped.arm
    q0 = arm.q_home.copy()
    q_goal = q0 + np.array([0.3, 0.0, 0.0, 0.0, 0.0, 0.0])
    direction = np.zeros(3)
    direction[axis] = 1.0
    start = arm.fk(q0)[:3, 3] + distance * direction
    motion = ConstantVelocity(-speed * direction, start - 20.0, start + 20.0)
    return Scenario(q_start=q0, q_goal=q_goal, goal_position=arm.fk(q_goal)[:3, 3],
                    obstacles=(MovingObstacle(Sphere(center=start, radius=0.4), motion),))


@pytest.mark.parametrize(("speed", "distance", "axis"),
                         [(0.3, 1.5, 0), (0.5, 2.0, 1), (0.4, 2.0, 2)])
def test_fallback_evades_an_obstacle_that_hits_a_still_arm(speed, distance, axis):
    """Holding still collides (PyBullet); the fallback's evasive actions do not, for 5 s."""
    env = gym.make(ENV_ID, n_obstacles=1, max_episode_steps=100)
    env.reset(seed=0)
    scenario = _incoming(env, speed, distance, axis)
    filt = SafetyFilter(ControlSetup.from_env(env), SafetyConfig())
    for evade in (False, True):
        env.reset(options={"scenario": scenario})
        rng, last = np.random.default_rng(0), np.zeros(6)
        collided = False
        for _ in range(100):
            action = filt.fallback(privileged_state(env), last, rng) if evade else np.zeros(6)
            last = action
            _, _, term, trunc, info = env.step(action.astype(np.float32))
            collided |= bool(info["collision"])
            if term or trunc:
                break
        assert collided != evade
    env.close()


def test_fallback_without_a_safe_candidate_escapes_longest():
    """A fast sphere already too close for any candidate to be predicted safe: the fallback
    takes an action whose held rollout stays clear longer than holding still does."""
    env = gym.make(ENV_ID, n_obstacles=1, max_episode_steps=100)
    env.reset(seed=0)
    env.reset(options={"scenario": _incoming(env, 2.0, 1.0, 1)})
    filt = SafetyFilter(ControlSetup.from_env(env), SafetyConfig())
    state = privileged_state(env)
    c = filt.config
    candidates = filt.evasive_candidates(state, np.zeros(6), np.random.default_rng(0))
    assert np.all(filt.worst_clearance(state, candidates) < c.min_clearance)
    action = filt.fallback(state, np.zeros(6), np.random.default_rng(0))

    def clear_for(a):  # substeps the held rollout keeps min_clearance
        along = filt.clearances(state, a[None], n_first=c.escape_steps, per_period=True)[0]
        return int(np.argmax(along < c.min_clearance))

    assert clear_for(action) > clear_for(np.zeros(6))
    env.close()


@pytest.mark.parametrize("seed", [0, 5])
def test_policy_whose_plans_the_filter_overrides_never_collides(seed, contact_free_episode):
    """Fast, large obstacles and a strict filter: the filter overrides the plan's action
    many times, and PyBullet reports no contact over the whole episode."""
    env = gym.make(ENV_ID, n_obstacles=12, obstacle_speed_range=(1.0, 2.0),
                   obstacle_size_range=(0.5, 0.9), obstacle_motion="mixed")
    policy = planners.make_policy("hs", env, privileged=True, plan_budget=1e6, max_iterations=2,
                                  min_clearance=0.2, safety_margin=0.05, n_evade=4,
                                  evade_reach=(0.3,))
    contact_free_episode(env, policy, seed)
    assert policy.stats[0].n_safety_overrides >= 5
    env.close()


def test_held_periods_checks_the_action_held_while_the_policy_computes():
    """An arm holding still before an incoming sphere: the check over 6 held periods rejects
    holding a few steps before the one-period check does (it never accepts what that one
    rejects), and once the one-period check rejects, holding on collides (PyBullet)."""
    env = gym.make(ENV_ID, n_obstacles=1, max_episode_steps=100)
    env.reset(seed=0)
    env.reset(options={"scenario": _incoming(env, 0.5, 2.0, 1)})
    setup = ControlSetup.from_env(env)
    one, six = (SafetyFilter(setup, SafetyConfig(held_periods=k)) for k in (1, 6))
    hold = np.zeros(6)
    first_one = first_six = None
    for step in range(100):
        state = privileged_state(env)
        safe_one, safe_six = one.is_safe(state, hold), six.is_safe(state, hold)
        assert safe_one or not safe_six
        if first_six is None and not safe_six:
            first_six = step
        if first_one is None and not safe_one:
            first_one = step
            break
        env.step(hold.astype(np.float32))
    assert first_six is not None and first_one is not None
    assert first_six < first_one
    collided = False
    for _ in range(20):
        _, _, _, _, info = env.step(hold.astype(np.float32))
        collided |= bool(info["collision"])
    assert collided
    env.close()


def test_per_period_clearances_bound_the_arm_between_their_samples():
    """The per-period score samples the same rollout once a period: without the motion bound
    it equals the per-substep clearances at those substeps, with it never exceeds them; a
    stride that does not divide the rollout is refused."""
    env = gym.make(ENV_ID, n_obstacles=3)
    env.reset(seed=4)
    setup = ControlSetup.from_env(env)
    state = privileged_state(env)
    rng = np.random.default_rng(1)
    v_cmd = rng.uniform(-1.0, 1.0, (8, 6)) * setup.arm.max_velocity
    qs, qds = hold_then_brake(setup, state.q, state.qd, v_cmd, 5, 3)
    k = setup.physics_substeps
    for between in (False, True):
        full = rollout_clearances(setup, state, qs, qds, between)
        strided = rollout_clearances(setup, state, qs, qds, between, stride=k)
        assert strided.shape == (8, 8)
        if between:
            assert np.all(strided <= full[:, k - 1::k] + 1e-12)
            assert np.any(strided < full[:, k - 1::k] - 1e-6)
        else:
            np.testing.assert_allclose(strided, full[:, k - 1::k], atol=1e-12)
    with pytest.raises(ValueError, match="stride"):
        rollout_clearances(setup, state, qs, qds, True, stride=3)
    env.close()
