"""Geometric Jacobian against central finite differences of the FK, and against PyBullet."""

import numpy as np
import pybullet
import pytest

from redarm_gym.robot import RedArm


def _fd_jacobian(arm: RedArm, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """(N, 6) -> (N, 6, 6): d p / d q_i and vee(dR/dq_i R^T) by central differences."""
    jac = np.zeros((len(q), 6, 6))
    rot = arm.fk(q)[:, :3, :3]
    for i in range(6):
        dq = np.zeros(6)
        dq[i] = h
        plus, minus = arm.fk(q + dq), arm.fk(q - dq)
        jac[:, :3, i] = (plus[:, :3, 3] - minus[:, :3, 3]) / (2 * h)
        w = (plus[:, :3, :3] - minus[:, :3, :3]) / (2 * h) @ rot.transpose(0, 2, 1)
        jac[:, 3:, i] = np.stack([w[:, 2, 1], w[:, 0, 2], w[:, 1, 0]], axis=1)
    return jac


def test_jacobian_equals_finite_differences(arm: RedArm) -> None:
    q = np.random.default_rng(0).uniform(arm.lower, arm.upper, (500, 6))
    np.testing.assert_allclose(arm.jacobian(q), _fd_jacobian(arm, q), rtol=0, atol=1e-7)


def test_jacobian_structure(arm: RedArm) -> None:
    q = np.random.default_rng(1).uniform(arm.lower, arm.upper, (100, 6))
    jac = arm.jacobian(q)
    # prismatic columns: no angular part; d3 and d4 slide along the same axis
    np.testing.assert_array_equal(jac[:, 3:, 2:4], 0.0)
    np.testing.assert_allclose(jac[:, :, 2], jac[:, :, 3], atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(jac[:, :3, 2], axis=1), 1.0, atol=1e-15)
    assert np.all(np.linalg.matrix_rank(jac) == 5)  # 5 independent DOF
    assert arm.jacobian(q.reshape(10, 10, 6)).shape == (10, 10, 6, 6)
    np.testing.assert_allclose(arm.jacobian(q[3]), jac[3])


def test_jacobian_equals_pybullet(arm: RedArm, sim: tuple[int, int]) -> None:
    cid, body = sim
    q = np.random.default_rng(2).uniform(arm.lower, arm.upper, (50, 6))
    jac = arm.jacobian(q)
    for k in range(len(q)):
        for j in range(6):
            pybullet.resetJointState(body, j, q[k, j], physicsClientId=cid)
        # localPosition is in the URDF link frame (= DH frame {6}): the tool origin is 0
        lin, ang = pybullet.calculateJacobian(body, 5, [0.0, 0.0, 0.0], q[k].tolist(),
                                              [0.0] * 6, [0.0] * 6, physicsClientId=cid)
        np.testing.assert_allclose(np.asarray(lin), jac[k, :3], atol=1e-12)
        np.testing.assert_allclose(np.asarray(ang), jac[k, 3:], atol=1e-12)


@pytest.mark.parametrize("bad", [np.zeros(5), np.zeros((3, 2)), np.array([0, 0, 0, np.inf, 0, 0])])
def test_jacobian_rejects_bad_input(arm: RedArm, bad: np.ndarray) -> None:
    with pytest.raises(ValueError, match="q "):
        arm.jacobian(bad)
