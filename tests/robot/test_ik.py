"""Closed-form IK (paper 2.2, corrected): round trips, redundancy rules, unreachable targets."""

import numpy as np
import pytest

from redarm_gym.robot import RedArm, UnreachableError
from redarm_gym.robot.ik import S_MAX, S_MIN, split_eq9, split_min_change
from redarm_gym.robot.spec import S_RULE_MAX, S_RULE_MIN


@pytest.fixture(scope="module")
def q_random(arm: RedArm) -> np.ndarray:
    return np.random.default_rng(0).uniform(arm.lower, arm.upper, (10_000, 6))


def test_pose_round_trip_10000(arm: RedArm, q_random: np.ndarray) -> None:
    poses = arm.fk(q_random)
    q = arm.ik(poses)
    assert np.all(arm.within_limits(q))
    np.testing.assert_allclose(arm.fk(q)[:, :3, 3], poses[:, :3, 3], rtol=0, atol=1e-9)
    np.testing.assert_allclose(arm.fk(q)[:, :3, :3], poses[:, :3, :3], rtol=0, atol=1e-9)
    # a pose fixes everything but the d3/d4 split: the other joints come back exactly
    for j in (0, 1, 4):
        np.testing.assert_allclose(q[:, j], q_random[:, j], atol=1e-9)
    np.testing.assert_allclose(q[:, 2] + q[:, 3], q_random[:, 2] + q_random[:, 3], atol=1e-9)


def test_pose_theta6_takes_the_branch_nearest_q_prev(arm: RedArm, q_random: np.ndarray) -> None:
    q = arm.ik(arm.fk(q_random), q_prev=q_random)
    np.testing.assert_allclose(q[:, 5], q_random[:, 5], atol=1e-9)
    q0 = arm.ik(arm.fk(q_random))  # q_prev = home, theta6 = 0: the principal branch
    assert np.all(np.abs(q0[:, 5]) <= np.pi + 1e-12)


def test_position_round_trip_keeps_theta5_and_theta6(arm: RedArm, q_random: np.ndarray) -> None:
    p = arm.fk(q_random)[:, :3, 3]
    q = arm.ik(p, q_prev=q_random)
    np.testing.assert_allclose(arm.fk(q)[:, :3, 3], p, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(q[:, 4], q_random[:, 4])  # joint 5 motionless
    np.testing.assert_array_equal(q[:, 5], q_random[:, 5])
    np.testing.assert_allclose(q[:, 2] + q[:, 3], q_random[:, 2] + q_random[:, 3], atol=1e-9)


def test_position_theta5_moves_the_least_when_it_must(arm: RedArm) -> None:
    """Brute force over theta5: no feasible theta5 is closer to the preferred one."""
    rng = np.random.default_rng(5)
    q_true = rng.uniform(arm.lower, arm.upper, (300, 6))
    p = arm.fk(q_true)[:, :3, 3]
    prefs = rng.uniform(0.0, np.pi / 2, 300)
    q_prev = np.tile(arm.q_home, (300, 1))
    q_prev[:, 4] = prefs
    q = arm.ik(p, q_prev=q_prev)
    np.testing.assert_allclose(arm.fk(q)[:, :3, 3], p, atol=1e-9)
    grid = np.linspace(0.0, np.pi / 2, 2001)
    moved = 0
    for k in range(300):
        cand = np.tile(q[k], (grid.size, 1))
        cand[:, 4] = grid
        # the other joints follow from the closed form for each theta5 candidate
        sol = arm.ik(np.tile(p[k], (grid.size, 1)), q_prev=cand, errors="nan")
        feasible = grid[~np.isnan(sol[:, 0]) & (np.abs(sol[:, 4] - grid) < 1e-12)]
        best = np.min(np.abs(feasible - prefs[k]))
        assert abs(q[k, 4] - prefs[k]) <= best + 1e-12
        moved += abs(q[k, 4] - prefs[k]) > 1e-9
    assert moved > 10  # the test exercises the constrained case


def test_eq9_split_and_the_rule_above_7325(arm: RedArm) -> None:
    s = np.linspace(S_MIN, S_MAX, 501)
    d3, d4 = split_eq9(s)
    np.testing.assert_allclose(d3 + d4, s, atol=1e-15)
    inside = s <= S_RULE_MAX
    # Eq. (9) literally, in mm
    np.testing.assert_allclose(d3[inside] * 1e3, 1475 + (s[inside] * 1e3 - 5300) / 4050 * 2300)
    np.testing.assert_allclose(d4[inside] * 1e3, 3825 + (s[inside] * 1e3 - 5300) / 4050 * 1750)
    np.testing.assert_allclose(split_eq9(np.array([S_RULE_MIN, S_RULE_MAX])),
                               [[0.325, 2.625], [2.95, 4.70]], atol=1e-15)
    np.testing.assert_allclose(d3[~inside], 2.625)
    assert np.all((d3 >= arm.lower[2] - 1e-12) & (d3 <= arm.upper[2] + 1e-12))
    assert np.all((d4 >= arm.lower[3] - 1e-12) & (d4 <= arm.upper[3] + 1e-12))


def test_min_change_split_moves_d3_d4_in_eq9_ratio(arm: RedArm) -> None:
    rng = np.random.default_rng(2)
    d3p = rng.uniform(arm.lower[2], arm.upper[2], 1000)
    d4p = rng.uniform(arm.lower[3], arm.upper[3], 1000)
    s = rng.uniform(S_MIN, S_MAX, 1000)
    d3, d4 = split_min_change(s, d3p, d4p)
    np.testing.assert_allclose(d3 + d4, s, atol=1e-12)
    assert np.all((d3 >= arm.lower[2] - 1e-12) & (d3 <= arm.upper[2] + 1e-12))
    assert np.all((d4 >= arm.lower[3] - 1e-12) & (d4 <= arm.upper[3] + 1e-12))
    free = (d3 > arm.lower[2] + 1e-9) & (d3 < arm.upper[2] - 1e-9) & \
           (d4 > arm.lower[3] + 1e-9) & (d4 < arm.upper[3] - 1e-9)
    np.testing.assert_allclose((d3 - d3p)[free] * 1750, (d4 - d4p)[free] * 2300, atol=1e-9)
    q_prev = arm.q_home.copy()
    q_prev[2:4] = (2.0, 4.0)
    q = arm.ik(arm.fk(arm.q_home), q_prev=q_prev, split="min_change")
    np.testing.assert_allclose(arm.fk(q), arm.fk(arm.q_home), atol=1e-12)


def test_batch_shapes_and_single_target(arm: RedArm, q_random: np.ndarray) -> None:
    poses = arm.fk(q_random[:12]).reshape(3, 4, 4, 4)
    q = arm.ik(poses)
    assert q.shape == (3, 4, 6)
    np.testing.assert_allclose(arm.ik(poses[1, 2]), q[1, 2])
    assert arm.ik(poses[0, 0, :3, 3]).shape == (6,)


@pytest.mark.parametrize(("target", "match"), [
    ((20.0, 0.0, 0.0), "d3 \\+ d4 outside"),
    ((0.0, 0.0, 0.0), "closer than d2"),
    ((-5.0, -5.0, 1.0), "theta1 outside"),
    ((0.3, 0.9, 9.5), "theta2 outside"),
])
def test_unreachable_positions_name_the_range(arm: RedArm, target: tuple, match: str) -> None:
    with pytest.raises(UnreachableError, match=match):
        arm.ik(np.array(target))


@pytest.mark.parametrize(("joint", "value", "match"), [
    (0, 1.0, "theta1 outside"), (1, -0.9, "theta2 outside"), (1, -2.6, "theta2 outside"),
    (4, -0.3, "theta5 outside"), (4, 1.8, "theta5 outside"),
])
def test_unreachable_poses_name_the_joint(arm: RedArm, joint: int, value: float,
                                          match: str) -> None:
    q = arm.q_home.copy()
    q[joint] = value
    with pytest.raises(UnreachableError, match=match):
        arm.ik(arm.fk(q))


def test_unreachable_orientation_and_nan_mode(arm: RedArm) -> None:
    pose = arm.fk(arm.q_home)
    twisted = pose.copy()
    c, s = np.cos(0.3), np.sin(0.3)
    twisted[:3, :3] = pose[:3, :3] @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    with pytest.raises(UnreachableError, match="orientation"):
        arm.ik(twisted)
    q = arm.ik(np.stack([pose, twisted]), errors="nan")
    assert not np.any(np.isnan(q[0])) and np.all(np.isnan(q[1]))
    with pytest.raises(UnreachableError, match=r"target \(1,\)"):
        arm.ik(np.stack([pose, twisted]))


@pytest.mark.parametrize(("bad", "match"), [
    (np.zeros(5), "pose_or_position must be"),
    (np.zeros((2, 4, 3, 2)), "pose_or_position must be"),
    (np.array([np.nan, 1.0, 1.0]), "pose_or_position contains NaN"),
    (np.diag([1.0, 1.0, -1.0, 1.0]), "rigid transform"),
    (2 * np.eye(4), "rigid transform"),
])
def test_ik_rejects_bad_targets(arm: RedArm, bad: np.ndarray, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        arm.ik(bad)


def test_ik_rejects_bad_q_prev_and_options(arm: RedArm) -> None:
    p = arm.fk(arm.q_home)[:3, 3]
    with pytest.raises(ValueError, match="q_prev"):
        arm.ik(p, q_prev=np.zeros(5))
    with pytest.raises(ValueError, match="q_prev"):
        arm.ik(np.stack([p, p, p]), q_prev=np.zeros((2, 6)))
    with pytest.raises(ValueError, match="q_prev contains NaN"):
        arm.ik(p, q_prev=np.full(6, np.inf))
    with pytest.raises(ValueError, match="split"):
        arm.ik(p, split="even")
    with pytest.raises(ValueError, match="errors"):
        arm.ik(p, errors="ignore")
