"""Pinocchio on the standard URDF: the same tree, frames and Newton-Euler dynamics as ours."""

from __future__ import annotations

import json

import numpy as np
import pytest

from redarm_gym.robot import RedArm
from redarm_gym.robot.spec import GRAVITY, JOINTS, LINKS

pin = pytest.importorskip("pinocchio", reason="Pinocchio (pip package `pin`, dev extra) missing")

SEED = 1_000_021
N_CONFIGS = 1000
TOLERANCE = 1e-9  # [m], [-] (rotation entries), [N m | N], [kg | kg m | kg m^2]


@pytest.fixture(scope="module")
def pinocchio_model(arm: RedArm) -> pin.Model:
    model = pin.buildModelFromUrdf(str(arm.urdf_path()))
    model.gravity.linear = GRAVITY  # URDF has no gravity; Pinocchio's default is the same
    return model


@pytest.fixture(scope="module")
def states(arm: RedArm) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Seeded random q in range, qd and qdd up to the joint limits."""
    rng = np.random.default_rng(SEED)
    q = rng.uniform(arm.lower, arm.upper, (N_CONFIGS, 6))
    qd = rng.uniform(-1.0, 1.0, (N_CONFIGS, 6)) * arm.max_velocity
    qdd = rng.uniform(-1.0, 1.0, (N_CONFIGS, 6)) * arm.max_acceleration
    return q, qd, qdd


def test_joints_names_types_and_limits(pinocchio_model: pin.Model) -> None:
    model = pinocchio_model
    assert (model.nq, model.nv) == (len(JOINTS), len(JOINTS))
    assert list(model.names)[1:] == [j.name for j in JOINTS]
    kinds = {"revolute": "JointModelRZ", "prismatic": "JointModelPZ"}
    assert [model.joints[i].shortname() for i in range(1, 7)] == [kinds[j.type.value]
                                                                   for j in JOINTS]
    np.testing.assert_array_equal(model.lowerPositionLimit, [j.lower for j in JOINTS])
    np.testing.assert_array_equal(model.upperPositionLimit, [j.upper for j in JOINTS])
    np.testing.assert_array_equal(model.velocityLimit, [j.max_velocity for j in JOINTS])
    np.testing.assert_array_equal(model.effortLimit, [j.max_effort for j in JOINTS])
    np.testing.assert_array_equal([model.inertias[i].mass for i in range(1, 7)],
                                  [link.mass for link in LINKS])


def _deviations(arm: RedArm, model: pin.Model, states: tuple[np.ndarray, ...]) -> dict[str, float]:
    q, qd, qdd = states
    data = model.createData()
    frames, tau, mass = arm.link_poses(q), arm.inverse_dynamics(q, qd, qdd), arm.mass_matrix(q)
    fk = rnea = crba = 0.0
    for k in range(len(q)):
        pin.forwardKinematics(model, data, q[k])
        for i in range(6):
            placement = data.oMi[i + 1]  # joint i's frame = DH frame {i}
            fk = max(fk, np.abs(placement.translation - frames[k, i, :3, 3]).max(),
                     np.abs(placement.rotation - frames[k, i, :3, :3]).max())
        rnea = max(rnea, np.abs(pin.rnea(model, data, q[k], qd[k], qdd[k]) - tau[k]).max())
        m = pin.crba(model, data, q[k])
        m = np.triu(m) + np.triu(m, 1).T  # Pinocchio fills the upper triangle
        crba = max(crba, np.abs(m - mass[k]).max())
    return {"fk": fk, "rnea": rnea, "mass_matrix": crba}


def test_fk_rnea_and_mass_matrix_equal_ours(arm: RedArm, pinocchio_model: pin.Model,
                                            states: tuple[np.ndarray, ...]) -> None:
    deviations = _deviations(arm, pinocchio_model, states)
    print("\nPINOCCHIO_DYNAMICS", json.dumps({"configurations": N_CONFIGS, "seed": SEED,
                                             **{f"max_{k}_deviation": v
                                                for k, v in deviations.items()}}))
    assert max(deviations.values()) <= TOLERANCE, deviations


def test_jacobian_equals_pinocchio_frame_jacobian(arm: RedArm, pinocchio_model: pin.Model,
                                                  states: tuple[np.ndarray, ...]) -> None:
    """The tool frame's Jacobian in LOCAL_WORLD_ALIGNED (base-frame axes at the tool origin)."""
    model, q = pinocchio_model, states[0][:500]
    data, tool = model.createData(), model.getFrameId("tool")
    jac = arm.jacobian(q)
    worst = max(np.abs(pin.computeFrameJacobian(model, data, q[k], tool,
                                                pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
                       - jac[k]).max() for k in range(len(q)))
    assert worst <= TOLERANCE
