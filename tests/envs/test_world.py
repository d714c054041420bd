"""The PyBullet world: its contacts agree with the independent CollisionChecker."""

import numpy as np
import pytest

from redarm_gym.collision import Box, CollisionChecker, Sphere
from redarm_gym.envs.world import World, quaternion_from_matrix
from redarm_gym.robot import RedArm

ARM = RedArm()


@pytest.fixture(scope="module")
def world():
    w = World(ARM.pybullet_urdf_path())
    yield w
    w.close()


def test_link_frames_match_fk(world):
    q = np.random.default_rng(0).uniform(ARM.lower, ARM.upper)
    world.set_robot_state(q)
    np.testing.assert_allclose(world.link_positions(), ARM.link_poses(q)[:, :3, 3], atol=1e-5)


def test_contacts_agree_with_checker(world):
    """Random configurations among random spheres and boxes: PyBullet contacts (obstacles,
    floor, self, with the spec's excluded pairs) against the checker, away from touching."""
    rng = np.random.default_rng(1)
    checker = CollisionChecker(ARM)
    agree = disagree = 0
    for _ in range(6):
        shapes = []
        for _k in range(4):
            c = rng.uniform((0, -5, 0.5), (8, 5, 7))
            if rng.random() < 0.5:
                shapes.append(Sphere(center=c, radius=rng.uniform(0.3, 0.9)))
            else:
                yaw = rng.uniform(-np.pi, np.pi)
                rot = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0],
                                [0, 0, 1]])
                shapes.append(Box(center=c, half_extents=rng.uniform(0.2, 0.8, 3), rotation=rot))
        world.set_obstacles(shapes)
        q = rng.uniform(ARM.lower, ARM.upper, (150, 6))
        clearance = checker.clearance(q, shapes)
        for qi, ci in zip(q, clearance, strict=True):
            if abs(ci) < 1e-3:
                continue
            world.set_robot_state(qi)
            hit = bool(world.contacts())
            agree += hit == (ci < 0)
            disagree += hit != (ci < 0)
    assert disagree == 0 and agree > 800
    world.set_obstacles([])


def test_contact_kinds(world):
    world.set_obstacles([])
    q = ARM.q_home.copy()
    world.set_robot_state(q)
    assert world.contacts() == []
    tool = ARM.fk(q)[:3, 3]
    world.set_obstacles([Sphere(center=tool, radius=0.3)])
    kinds = {(c.kind, c.link, c.other) for c in world.contacts()}
    assert ("obstacle", 6, 0) in kinds
    assert world.obstacle_distance(5.0) < 0
    world.move_obstacles((tool + np.array([0.0, 0.0, 3.0]))[None])
    assert world.contacts() == []
    assert 1.0 < world.obstacle_distance(5.0) < 5.0
    world.set_obstacles([])


def test_pool_reuses_bodies(world):
    s = Sphere(center=(20, 0, 1), radius=0.37)
    world.set_obstacles([s, s])
    first = list(world._obstacle_bodies)
    world.set_obstacles([s, s])
    assert sorted(world._obstacle_bodies) == sorted(first)
    world.set_obstacles([])


def test_quaternion_from_matrix():
    rng = np.random.default_rng(3)
    import pybullet as pb

    for _ in range(50):
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        rot = np.array(pb.getMatrixFromQuaternion(quat)).reshape(3, 3)
        got = np.array(quaternion_from_matrix(rot))
        assert min(np.abs(got - quat).max(), np.abs(got + quat).max()) < 1e-9


def test_render_frame(tmp_path):
    w = World(ARM.pybullet_urdf_path(), visual=True)
    w.set_robot_state(ARM.q_home)
    w.set_obstacles([Sphere(center=(4, 0, 3), radius=0.5)])
    img = w.render(160, 120)
    w.close()
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8
    assert img.std() > 5  # not a blank frame
    assert not w.connected


def test_parked_bodies_are_bounded(world):
    import pybullet as pb

    from redarm_gym.envs.world import _MAX_PARKED

    for k in range(120):  # 120 distinct sizes, 2 at a time
        world.set_obstacles([Sphere(center=(20, 0, 1), radius=0.2 + 0.001 * k),
                             Sphere(center=(22, 0, 1), radius=0.5 + 0.001 * k)])
    world.set_obstacles([])
    n_bodies = pb.getNumBodies(physicsClientId=world._cid)
    assert n_bodies <= _MAX_PARKED + 2  # + robot and floor
    world.set_robot_state(ARM.q_home)
    assert world.contacts() == []  # parked bodies never touch the arm
