"""The observation layout: building and decoding agree; bounds hold."""

import numpy as np

from redarm_gym.collision import Box, Sphere
from redarm_gym.envs import observation as ol
from redarm_gym.robot import RedArm

ARM = RedArm()


def test_build_and_decode_round_trip():
    rng = np.random.default_rng(2)
    b = ol.ObservationBuilder(ARM.lower, ARM.upper, ARM.max_velocity, n_obstacles=3)
    shapes = [Sphere(center=(1, 2, 3), radius=0.4),
              Box(center=(4, 0, 1), half_extents=(0.3, 0.2, 0.5))]
    b.set_obstacle_shapes(shapes)
    q = rng.uniform(ARM.lower, ARM.upper)
    qd = rng.uniform(-1, 1, 6) * ARM.max_velocity
    tool = ARM.fk(q)[:3, 3]
    pos = np.array([[1.0, 2.0, 3.5], [4.0, 0.5, 1.0]])
    vel = np.array([[0.1, 0.0, -0.2], [0.0, 0.3, 0.0]])
    obs = b.build(q, qd, tool, pos, vel, np.array([5.0, 1.0, 2.0]))
    space = ol.make_space(3)
    assert space.contains(obs)
    assert obs["observation"].shape == (ol.observation_size(3),) == (48,)
    q2, qd2, tool2 = ol.decode_robot(obs["observation"], ARM.lower, ARM.upper,
                                     ARM.max_velocity)
    np.testing.assert_allclose(q2, q, rtol=1e-6, atol=1e-5)
    np.testing.assert_allclose(qd2, qd, atol=1e-6)
    np.testing.assert_allclose(tool2, tool, atol=1e-5)
    np.testing.assert_allclose(obs["achieved_goal"], tool, atol=1e-5)
    slots = ol.decode_obstacles(obs["observation"])
    assert [s.present for s in slots] == [True, True, False]
    assert [s.is_box for s in slots[:2]] == [False, True]
    np.testing.assert_allclose(slots[0].half_extents, 0.4, atol=1e-6)
    np.testing.assert_allclose(slots[1].half_extents, (0.3, 0.2, 0.5), atol=1e-6)
    np.testing.assert_allclose(slots[1].position, pos[1], atol=1e-5)
    np.testing.assert_allclose(slots[0].velocity, vel[0], atol=1e-6)
    np.testing.assert_array_equal(obs["observation"][ol.slot_slice(2)], 0.0)
