"""The naive straight-line motion: endpoints, straightness, limits (finite differences)."""

import numpy as np

from redarm_gym.envs.straight_line import StraightLineMotion
from redarm_gym.robot import RedArm

ARM = RedArm()


def test_straight_line_motion_is_straight_and_within_limits():
    rng = np.random.default_rng(1)
    for _ in range(20):
        qa, qb = rng.uniform(ARM.lower, ARM.upper, (2, 6))
        m = StraightLineMotion(qa, qb, ARM.max_velocity, ARM.max_acceleration)
        t = np.linspace(0.0, m.duration, 4001)
        q = m.position(t)
        np.testing.assert_allclose(q[0], qa)
        np.testing.assert_allclose(q[-1], qb, atol=1e-12)
        s = m.s_at(t)
        assert np.all(np.diff(s) >= -1e-15)
        np.testing.assert_allclose(q, qa + s[:, None] * (qb - qa), atol=1e-12)
        dt = t[1] - t[0]
        v = np.diff(q, axis=0) / dt
        a = np.diff(v, axis=0) / dt
        assert np.all(np.abs(v) <= ARM.max_velocity * (1 + 1e-6))
        assert np.all(np.abs(a) <= ARM.max_acceleration * (1 + 1e-3) + 1e-6)
        # time-optimal: some joint reaches its velocity or acceleration limit
        assert np.max(np.abs(v) / ARM.max_velocity) > 0.99 or \
            np.max(np.abs(a) / ARM.max_acceleration) > 0.99


def test_zero_motion_has_zero_duration():
    m = StraightLineMotion(ARM.q_home, ARM.q_home, ARM.max_velocity, ARM.max_acceleration)
    assert m.duration == 0.0
    np.testing.assert_array_equal(m.position(1.0), ARM.q_home)
