"""FK against Eq. (3): position rows as printed, rotation as corrected (docs/errata.md, 1)."""

import numpy as np
import pytest

from redarm_gym.robot import RedArm


def eq3_pose(q: np.ndarray) -> np.ndarray:
    """Eq. (3) of the paper in metres, with the corrected rotation columns 2 and 3."""
    t1, t2, d3, d4, t5, t6 = q.T
    c1, s1, c2, s2 = np.cos(t1), np.sin(t1), np.cos(t2), np.sin(t2)
    c6, s6 = np.cos(t6), np.sin(t6)
    c25, s25 = np.cos(t2 + t5), np.sin(t2 + t5)
    s = d3 + d4
    T = np.zeros((len(q), 4, 4))
    T[:, 0, 0] = c1 * c25 * c6 - s1 * s6
    T[:, 0, 1] = -s1 * c6 - c1 * c25 * s6
    T[:, 0, 2] = c1 * s25
    T[:, 1, 0] = s1 * c25 * c6 + c1 * s6
    T[:, 1, 1] = c1 * c6 - s1 * c25 * s6
    T[:, 1, 2] = s1 * s25
    T[:, 2, 0] = -s25 * c6
    T[:, 2, 1] = s25 * s6
    T[:, 2, 2] = c25
    T[:, 0, 3] = -0.825 * s1 - c1 * s2 * s - 1.330 * c1 * s25
    T[:, 1, 3] = 0.825 * c1 - s1 * s2 * s - 1.330 * s1 * s25
    T[:, 2, 3] = -1.330 * c25 - c2 * s + 1.630
    T[:, 3, 3] = 1.0
    return T


def test_fk_equals_eq3_corrected(arm: RedArm) -> None:
    q = np.random.default_rng(0).uniform(arm.lower, arm.upper, (2000, 6))
    np.testing.assert_allclose(arm.fk(q), eq3_pose(q), atol=1e-12)


def test_fk_batches_over_leading_dimensions(arm: RedArm) -> None:
    q = np.random.default_rng(1).uniform(arm.lower, arm.upper, (3, 4, 6))
    poses = arm.link_poses(q)
    assert poses.shape == (3, 4, 6, 4, 4)
    np.testing.assert_allclose(poses[..., -1, :, :], arm.fk(q))
    np.testing.assert_allclose(arm.fk(q[1, 2]), arm.fk(q)[1, 2])


@pytest.mark.parametrize(("bad", "match"), [
    (np.zeros(5), r"q must have shape \(\.\.\., 6\), got \(5,\)"),
    (np.zeros((2, 7)), r"q must have shape \(\.\.\., 6\), got \(2, 7\)"),
    (np.float64(1.0), r"q must have shape \(\.\.\., 6\), got \(\)"),
    (np.full(6, np.nan), "q contains NaN or inf"),
    (np.array([0, 0, 1, 3, 0, -np.inf]), "q contains NaN or inf"),
    ("abc", "q must be a numeric array, got str"),
    ([[1, 2], [3]], "q must be a numeric array, got list"),
])
@pytest.mark.parametrize("method", ["fk", "link_poses", "within_limits"])
def test_kinematics_reject_bad_input(arm: RedArm, method: str, bad: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        getattr(arm, method)(bad)


def test_within_limits(arm: RedArm) -> None:
    q = np.stack([arm.q_home, arm.upper + 1e-9, arm.lower])
    np.testing.assert_array_equal(arm.within_limits(q), [True, False, True])
    np.testing.assert_array_equal(arm.within_limits(q, tol=1e-8), [True, True, True])
    for tol in (-1.0, np.nan):
        with pytest.raises(ValueError, match="tol must be"):
            arm.within_limits(q, tol=tol)


def test_limits_are_read_only(arm: RedArm) -> None:
    with pytest.raises(ValueError, match="read-only"):
        arm.lower[0] = 0.0
