"""The joint servo: limits of velocity, acceleration and position hold; it tracks commands."""

import numpy as np
import pytest

from redarm_gym.envs.servo import (
    action_for_target,
    command_velocity,
    servo_rollout,
    servo_substep,
)
from redarm_gym.robot import RedArm

ARM = RedArm()


def test_servo_respects_velocity_acceleration_and_position_limits():
    rng = np.random.default_rng(0)
    dt = 0.0125
    q = ARM.q_home.copy()
    qd = np.zeros(6)
    for _ in range(2000):
        v_cmd = rng.uniform(-1, 1, 6) * ARM.max_velocity
        q_prev, qd_prev = q.copy(), qd.copy()
        servo_substep(q, qd, v_cmd, dt, ARM.lower, ARM.upper, ARM.max_acceleration)
        assert np.all(np.abs(qd - qd_prev) <= ARM.max_acceleration * dt + 1e-12)
        assert np.all(np.abs(qd) <= ARM.max_velocity + 1e-12)
        assert np.all((q >= ARM.lower) & (q <= ARM.upper))
        # trapezoidal integration of the velocity, except where a limit stopped the joint
        free = (q > ARM.lower) & (q < ARM.upper)
        np.testing.assert_allclose((q - q_prev)[free], (0.5 * (qd + qd_prev) * dt)[free],
                                   atol=1e-12)


def test_servo_reaches_commanded_velocity_and_stops_at_limit():
    q = ARM.q_home.copy()
    qd = np.zeros(6)
    v_cmd = ARM.max_velocity.copy()
    n_ramp = int(np.ceil(np.max(ARM.max_velocity / ARM.max_acceleration) / 0.01)) + 1
    for _ in range(n_ramp):
        servo_substep(q, qd, v_cmd, 0.01, ARM.lower, ARM.upper, ARM.max_acceleration)
    moving = q < ARM.upper
    np.testing.assert_allclose(qd[moving], v_cmd[moving])
    for _ in range(3000):
        servo_substep(q, qd, v_cmd, 0.01, ARM.lower, ARM.upper, ARM.max_acceleration)
    np.testing.assert_array_equal(q, ARM.upper)
    np.testing.assert_array_equal(qd, 0.0)


def test_command_velocity_modes():
    q = ARM.q_home.copy()
    a = np.array([1.0, -1.0, 0.5, 0.0, -0.25, 1.0])
    np.testing.assert_allclose(command_velocity(a, q, True, 0.05, ARM.lower, ARM.upper,
                                                ARM.max_velocity), a * ARM.max_velocity)
    np.testing.assert_allclose(command_velocity(a, q, False, 0.05, ARM.lower, ARM.upper,
                                                ARM.max_velocity), a * ARM.max_velocity)
    # at the upper limit a positive increment is clipped to zero
    v = command_velocity(np.ones(6), ARM.upper.copy(), False, 0.05, ARM.lower, ARM.upper,
                         ARM.max_velocity)
    np.testing.assert_array_equal(v, 0.0)


def test_servo_motion_stays_within_effort_limits():
    """Velocity + acceleration limits imply the effort limits: inverse dynamics along random
    servo motions (bang-bang commands, the worst case) never exceeds ``max_effort``."""
    rng = np.random.default_rng(4)
    dt = 0.0125
    q = rng.uniform(ARM.lower, ARM.upper)
    qd = np.zeros(6)
    Q, QD, QDD = [], [], []
    for k in range(4000):
        if k % 40 == 0:
            v_cmd = rng.choice([-1.0, 1.0], 6) * ARM.max_velocity
        qd_prev = qd.copy()
        servo_substep(q, qd, v_cmd, dt, ARM.lower, ARM.upper, ARM.max_acceleration)
        Q.append(q.copy())
        QD.append(0.5 * (qd + qd_prev))
        QDD.append((qd - qd_prev) / dt)
    tau = ARM.inverse_dynamics(np.array(Q), np.array(QD), np.array(QDD))
    ratio = np.abs(tau) / ARM.max_effort
    assert ratio.max() < 1.0
    assert ratio.max() > 0.2  # the test exercises real loads


def test_rollout_matches_the_env_step():
    """servo_rollout predicts exactly the joint states the env reaches."""
    import gymnasium as gym

    import redarm_gym  # noqa: F401  (registers the env)

    env = gym.make("redarm_gym/Avoid-v0", n_obstacles=0).unwrapped
    env.reset(seed=1)
    rng = np.random.default_rng(5)
    actions = rng.uniform(-1, 1, (30, 6))
    n_sub, dt = env.physics_substeps, env.control_dt / env.physics_substeps
    q0, qd0 = env.q.copy(), env.qd.copy()
    commands = []
    for a in actions:
        v = command_velocity(a, env.q, False, env.control_dt, ARM.lower, ARM.upper,
                             ARM.max_velocity)
        commands.append(np.repeat(v[None], n_sub, axis=0))
        env.step(a)
    # position-increment commands depend on q; replaying the recorded ones must match
    q_pred, qd_pred = servo_rollout(q0, qd0, np.concatenate(commands)[None], dt, ARM.lower,
                                    ARM.upper, ARM.max_acceleration)
    np.testing.assert_array_equal(q_pred[0, -1], env.q)
    np.testing.assert_array_equal(qd_pred[0, -1], env.qd)
    env.close()


@pytest.mark.parametrize("velocity_mode", [False, True])
def test_action_for_target_inverts_the_action_law(velocity_mode):
    """The action for a reachable target commands exactly the velocity that reaches it in one
    control period, in either mode; unreachable targets give the saturated action."""
    rng = np.random.default_rng(6)
    dt = 0.05
    for _ in range(50):
        q = rng.uniform(ARM.lower, ARM.upper)
        step = rng.uniform(-1, 1, 6) * ARM.max_velocity * dt
        target = np.clip(q + step, ARM.lower, ARM.upper)
        action = action_for_target(target, q, dt, ARM.max_velocity)
        assert np.all(np.abs(action) <= 1.0)
        v = command_velocity(action, q, velocity_mode, dt, ARM.lower, ARM.upper,
                             ARM.max_velocity)
        np.testing.assert_allclose(v, (target - q) / dt, rtol=1e-12, atol=1e-12)
    q = ARM.q_home
    far = action_for_target(q + 3 * ARM.max_velocity * dt, q, dt, ARM.max_velocity)
    np.testing.assert_array_equal(far, 1.0)
