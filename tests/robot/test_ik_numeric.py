"""Damped-least-squares IK, compared with the closed form."""

import numpy as np
import pytest

from redarm_gym.robot import RedArm, UnreachableError
from redarm_gym.robot.ik_numeric import orientation_error


@pytest.fixture(scope="module")
def q_true(arm: RedArm) -> np.ndarray:
    return np.random.default_rng(7).uniform(arm.lower, arm.upper, (1000, 6))


def test_numeric_pose_ik_agrees_with_closed_form(arm: RedArm, q_true: np.ndarray) -> None:
    """A pose fixes theta1, theta2, theta5, theta6 (mod 2 pi) and d3 + d4: both must agree."""
    poses = arm.fk(q_true)
    qn = arm.ik_numeric(poses)
    qc = arm.ik(poses)
    np.testing.assert_allclose(arm.fk(qn), poses, atol=1e-10)
    np.testing.assert_allclose(qn[:, [0, 1, 4]], qc[:, [0, 1, 4]], atol=1e-8)
    np.testing.assert_allclose(np.cos(qn[:, 5] - qc[:, 5]), 1.0, atol=1e-12)
    np.testing.assert_allclose(qn[:, 2] + qn[:, 3], qc[:, 2] + qc[:, 3], atol=1e-8)
    assert np.all(arm.within_limits(qn))


def test_numeric_position_ik_reaches_the_closed_form_targets(arm: RedArm,
                                                             q_true: np.ndarray) -> None:
    p = arm.fk(q_true)[:, :3, 3]
    qn = arm.ik_numeric(p)
    np.testing.assert_allclose(arm.fk(qn)[:, :3, 3], p, atol=1e-10)
    assert np.all(arm.within_limits(qn))
    # started at the closed-form solution it stays there (zero error, zero step)
    qc = arm.ik(p)
    np.testing.assert_allclose(arm.ik_numeric(p, q0=qc), qc, atol=1e-12)


def test_numeric_ik_fails_loudly_on_unreachable_targets(arm: RedArm) -> None:
    far = np.array([[20.0, 0.0, 0.0], arm.fk(arm.q_home)[:3, 3]])
    with pytest.raises(UnreachableError, match="1 of 2 targets"):
        arm.ik_numeric(far)
    q = arm.ik_numeric(far, errors="nan")
    assert np.all(np.isnan(q[0])) and not np.any(np.isnan(q[1]))


def test_orientation_error_is_the_rotation_vector_for_small_angles() -> None:
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    angle = 1e-4
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    rot = np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
    err = orientation_error(np.eye(3)[None], rot[None])[0]
    np.testing.assert_allclose(err, angle * axis, rtol=1e-7)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"damping": 0.0}, "damping"), ({"tol": np.nan}, "tol"), ({"max_step": -1.0}, "max_step"),
    ({"max_iterations": 0}, "max_iterations"), ({"q0": np.zeros(4)}, "q0"),
    ({"errors": "warn"}, "errors"),
])
def test_numeric_ik_rejects_bad_arguments(arm: RedArm, kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        arm.ik_numeric(arm.fk(arm.q_home), **kwargs)


def test_closed_form_rejects_only_truly_unreachable_positions(arm: RedArm) -> None:
    """Random points around the workspace: where ``ik`` says unreachable, DLS from 3 random
    starts never converges either; where it says reachable, DLS from home converges too."""
    rng = np.random.default_rng(11)
    p = rng.uniform([-2.0, -6.0, -4.0], [10.0, 6.0, 10.0], (600, 3))
    q = arm.ik(p, errors="nan")
    ok = ~np.isnan(q[:, 0])
    assert 0.1 < ok.mean() < 0.5
    np.testing.assert_allclose(arm.fk(q[ok])[:, :3, 3], p[ok], atol=1e-9)
    for _ in range(3):
        start = rng.uniform(arm.lower, arm.upper, (int(np.sum(~ok)), 6))
        qn = arm.ik_numeric(p[~ok], q0=start, errors="nan", max_iterations=200)
        assert np.all(np.isnan(qn[:, 0]))
    assert not np.any(np.isnan(arm.ik_numeric(p[ok], errors="nan")))
