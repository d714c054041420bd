"""MuJoCo on the MJCF: the same tree, frames, mass matrix, capsules and contact exclusions."""

from __future__ import annotations

import json

import numpy as np
import pytest

from redarm_gym.collision import CollisionChecker
from redarm_gym.robot import RedArm
from redarm_gym.robot.description import ALL_LINKS
from redarm_gym.robot.spec import GRAVITY, JOINTS, SELF_COLLISION_EXCLUDED, JointType

mujoco = pytest.importorskip("mujoco", reason="MuJoCo (pip package `mujoco`, dev extra) missing")

SEED = 1_000_031
N_CONFIGS = 1000
TOLERANCE = 1e-9  # [m], [-] (rotation entries), [kg | kg m | kg m^2]


@pytest.fixture(scope="module")
def model(arm: RedArm) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(arm.mjcf_path()))


def test_bodies_joints_and_limits(model: mujoco.MjModel) -> None:
    # body 0 is MuJoCo's world; then base (fixed) and one body per joint
    assert [model.body(b).name for b in range(1, model.nbody)] == [li.name for li in ALL_LINKS]
    assert (model.nq, model.nv, model.nu) == (len(JOINTS), len(JOINTS), len(JOINTS))
    kinds = {JointType.REVOLUTE: mujoco.mjtJoint.mjJNT_HINGE,
             JointType.PRISMATIC: mujoco.mjtJoint.mjJNT_SLIDE}
    for i, joint in enumerate(JOINTS):
        assert model.joint(i).name == joint.name
        assert model.jnt_type[i] == kinds[joint.type]
        assert model.jnt_bodyid[i] == i + 2
        assert model.jnt_limited[i]
        np.testing.assert_array_equal(model.jnt_range[i], (joint.lower, joint.upper))
        np.testing.assert_array_equal(model.actuator_ctrlrange[i],
                                      (-joint.max_effort, joint.max_effort))
    np.testing.assert_array_equal(model.dof_armature, 0.0)
    np.testing.assert_array_equal(model.dof_damping, 0.0)
    np.testing.assert_array_equal(model.opt.gravity, GRAVITY)
    np.testing.assert_array_equal(model.body_mass[1:], [li.mass for li in ALL_LINKS])


def test_capsules_are_the_spec_capsules(arm: RedArm, model: mujoco.MjModel) -> None:
    """World end points of every capsule geom equal ``CollisionChecker.capsules_in_world``.

    (A geom's frame fixes its segment only up to the direction of z: MuJoCo's ``fromto``
    frame is free to point either way, so each geom is compared in the better order.)
    """
    data = mujoco.MjData(model)
    q = np.random.default_rng(SEED + 1).uniform(arm.lower, arm.upper, (50, 6))
    segments = CollisionChecker(arm).capsules_in_world(q)  # (N, C, 6), spec order
    capsules = [c for link in ALL_LINKS for c in link.capsules]
    assert model.ngeom == len(capsules)
    np.testing.assert_array_equal(model.geom_type, mujoco.mjtGeom.mjGEOM_CAPSULE)
    np.testing.assert_array_equal(model.geom_size[:, 0], [c.radius for c in capsules])
    half = model.geom_size[:, 1:2]  # half length along the geom's z axis [m]
    for k in range(len(q)):
        data.qpos[:] = q[k]
        mujoco.mj_kinematics(model, data)
        tip = half * data.geom_xmat.reshape(-1, 3, 3)[:, :, 2]
        ends = np.concatenate([data.geom_xpos - tip, data.geom_xpos + tip], axis=1)
        swapped = np.concatenate([ends[:, 3:], ends[:, :3]], axis=1)
        error = np.minimum(np.abs(ends - segments[k]).max(axis=1),
                           np.abs(swapped - segments[k]).max(axis=1))
        assert error.max() <= TOLERANCE


def test_contact_exclusions_are_the_spec_pairs(model: mujoco.MjModel) -> None:
    """MuJoCo's exclude signature is (body1 << 16) + body2; body = spec link index + 1."""
    pairs = {(int(s) >> 16, int(s) & 0xFFFF) for s in model.exclude_signature}
    assert pairs == {(a + 1, b + 1) for a, b in SELF_COLLISION_EXCLUDED}


def test_fk_and_mass_matrix_equal_ours(arm: RedArm, model: mujoco.MjModel) -> None:
    """Body frames = DH frames; ``mj_fullM`` of ``qM`` (armature 0) = M(q)."""
    data = mujoco.MjData(model)
    q = np.random.default_rng(SEED).uniform(arm.lower, arm.upper, (N_CONFIGS, 6))
    frames, mass = arm.link_poses(q), arm.mass_matrix(q)
    dense = np.empty((model.nv, model.nv))
    fk = crba = 0.0
    for k in range(len(q)):
        data.qpos[:] = q[k]
        mujoco.mj_forward(model, data)
        fk = max(fk, np.abs(data.xpos[2:] - frames[k, :, :3, 3]).max(),
                 np.abs(data.xmat[2:].reshape(-1, 3, 3) - frames[k, :, :3, :3]).max())
        mujoco.mj_fullM(model, data, dense)
        crba = max(crba, np.abs(dense - mass[k]).max())
    print("\nMUJOCO", json.dumps({"configurations": N_CONFIGS, "seed": SEED,
                                 "max_fk_deviation": fk, "max_mass_matrix_deviation": crba}))
    assert fk <= TOLERANCE
    assert crba <= TOLERANCE
