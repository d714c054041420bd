"""The URDFs written from the spec in PyBullet: both load with the spec's joints, masses and
frames; the PyBullet URDF's capsules follow PyBullet's convention (up to date: test_generated)."""


import numpy as np
import pybullet
import pytest

from redarm_gym.robot import RedArm
from redarm_gym.robot.description import principal_inertial, rpy_from_matrix
from redarm_gym.robot.spec import BASE, JOINTS, LINKS, JointType


def _set(cid: int, body: int, q: np.ndarray) -> None:
    for j, v in enumerate(q):
        pybullet.resetJointState(body, j, float(v), physicsClientId=cid)


def _matrix(quat: tuple[float, ...]) -> np.ndarray:
    return np.array(pybullet.getMatrixFromQuaternion(quat)).reshape(3, 3)


def test_pybullet_loads_joint_types_names_and_limits(sim: tuple[int, int]) -> None:
    cid, body = sim
    assert pybullet.getNumJoints(body, physicsClientId=cid) == len(JOINTS)
    assert pybullet.getBodyInfo(body, physicsClientId=cid)[0].decode() == BASE.name
    types = {JointType.REVOLUTE: pybullet.JOINT_REVOLUTE,
             JointType.PRISMATIC: pybullet.JOINT_PRISMATIC}
    for j, (joint, link) in enumerate(zip(JOINTS, LINKS, strict=True)):
        info = pybullet.getJointInfo(body, j, physicsClientId=cid)
        assert info[1].decode() == joint.name
        assert info[2] == types[joint.type]
        assert info[12].decode() == link.name
        assert info[8:12] == (joint.lower, joint.upper, joint.max_effort, joint.max_velocity)
        # PyBullet reports the axis in the child's inertial frame; it is z of the DH frame
        rot_inertial = principal_inertial(link)[1]
        np.testing.assert_allclose(rot_inertial @ np.asarray(info[13]), (0, 0, 1), atol=1e-15)


def test_pybullet_masses_and_inertias_are_the_spec(sim: tuple[int, int]) -> None:
    cid, body = sim
    for j, link in enumerate(LINKS):
        mass, _, moments, com = pybullet.getDynamicsInfo(body, j, physicsClientId=cid)[:4]
        ref_com, _, ref_moments = principal_inertial(link)
        assert mass == link.mass
        np.testing.assert_allclose(moments, ref_moments, rtol=1e-15)
        np.testing.assert_allclose(com, ref_com, atol=1e-15)


def test_fk_equals_pybullet_link_frames(arm: RedArm, sim: tuple[int, int]) -> None:
    """Two PyBullet paths: the centre-of-mass frame and the link frame.

    PyBullet keeps the link state in double precision (the CoM frame agrees to ~1e-15), but
    ``worldLinkFramePosition/Orientation`` are recomputed through single-precision transforms
    inside pybullet (1.63 m comes back as 1.6300001144 m): those agree only to ~1e-6, so that
    comparison uses 2e-6 m / 2e-6 and the double path is held to 1e-12 m / 1e-12.
    """
    cid, body = sim
    q = np.random.default_rng(0).uniform(arm.lower, arm.upper, (300, 6))
    frames = arm.link_poses(q)
    inertials = [principal_inertial(link) for link in LINKS]
    for k in range(len(q)):
        _set(cid, body, q[k])
        states = pybullet.getLinkStates(body, list(range(len(LINKS))),
                                        computeForwardKinematics=True, physicsClientId=cid)
        for j, s in enumerate(states):
            rot, pos = frames[k, j, :3, :3], frames[k, j, :3, 3]
            com, rot_inertial, _ = inertials[j]
            np.testing.assert_allclose(s[0], pos + rot @ com, atol=1e-12)
            np.testing.assert_allclose(_matrix(s[1]) @ rot_inertial.T, rot, atol=1e-12)
            np.testing.assert_allclose(s[4], pos, atol=2e-6)
            np.testing.assert_allclose(_matrix(s[5]), rot, atol=2e-6)


@pytest.mark.parametrize("link_index", range(len(LINKS) + 1))
def test_capsule_convention_length_is_cylinder_part(
    arm: RedArm, pybullet_sim: tuple[int, int], link_index: int
) -> None:
    """A probe sphere 0.1 m beyond each capsule's end cap: PyBullet measures 0.1 m."""
    cid, body = pybullet_sim
    _set(cid, body, arm.q_home)
    link = (BASE, *LINKS)[link_index]
    frame = np.eye(4) if link_index == 0 else arm.link_poses(arm.q_home)[link_index - 1]
    probe_r = 0.05
    shape = pybullet.createCollisionShape(pybullet.GEOM_SPHERE, radius=probe_r,
                                          physicsClientId=cid)
    for cap in link.capsules:
        p0, p1 = np.asarray(cap.p0), np.asarray(cap.p1)
        u = (p1 - p0) / np.linalg.norm(p1 - p0)
        tip = frame[:3, :3] @ (p1 + u * (cap.radius + 0.1 + probe_r)) + frame[:3, 3]
        probe = pybullet.createMultiBody(0.0, shape, basePosition=tip.tolist(),
                                         physicsClientId=cid)
        pts = pybullet.getClosestPoints(body, probe, 1.0, linkIndexA=link_index - 1,
                                        physicsClientId=cid)
        pybullet.removeBody(probe, physicsClientId=cid)
        assert min(p[8] for p in pts) == pytest.approx(0.1, abs=1e-5)


def test_rpy_from_matrix_round_trips() -> None:
    rng = np.random.default_rng(3)
    for rpy in rng.uniform(-3.0, 3.0, (50, 3)) * np.array([1.0, 0.5, 1.0]):
        quat = pybullet.getQuaternionFromEuler(rpy.tolist())
        np.testing.assert_allclose(rpy_from_matrix(_matrix(quat)), rpy, atol=1e-12)
