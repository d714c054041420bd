"""The chunked (structure-of-arrays) DH chain behind the batched ``fk`` / ``link_poses``: the
general product of Eq. (1) in numpy, and the one-configuration chain, bit for bit, at chunk
boundaries and for angles outside the joint ranges."""

import numpy as np
import pytest

from redarm_gym.robot import RedArm
from redarm_gym.robot.dh_rows import CHUNK
from redarm_gym.robot.dh_step import ALPHA_OTHER, ALPHA_RIGHT, ALPHA_ZERO, alpha_kind, compose_kind
from redarm_gym.robot.kinematics import DH_TABLE, exact_cos_sin
from redarm_gym.robot.spec import JOINTS, JointType


def numpy_dh_frames(q: np.ndarray) -> np.ndarray:
    """^0_iT (N, 6, 4, 4) as the plain product of RotX(alpha) TransX(a) RotZ(theta) TransZ(d)."""
    n = len(q)
    f = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
    frames = []
    for i, j in enumerate(JOINTS):
        theta = np.full(n, j.theta) if j.type is JointType.PRISMATIC else q[:, i]
        d = q[:, i] if j.type is JointType.PRISMATIC else np.full(n, j.d)
        ca, sa = np.cos(j.alpha_prev), np.sin(j.alpha_prev)
        rot_x = np.array([[1, 0, 0, j.a_prev], [0, ca, -sa, 0], [0, sa, ca, 0], [0, 0, 0, 1]])
        ct, st = np.cos(theta), np.sin(theta)
        rz = np.zeros((n, 4, 4))
        rz[:, 0, 0], rz[:, 0, 1], rz[:, 1, 0], rz[:, 1, 1] = ct, -st, st, ct
        rz[:, 2, 2], rz[:, 2, 3], rz[:, 3, 3] = 1.0, d, 1.0
        f = f @ rot_x @ rz
        frames.append(f)
    return np.stack(frames, axis=1)


def configurations(n: int, seed: int) -> np.ndarray:
    """In-range rows, then rows far outside the ranges (|angles| up to 1e7 rad, beyond the
    polynomial sine's range), then exact zeros and multiples of pi / 2."""
    arm = RedArm()
    rng = np.random.default_rng(seed)
    q = rng.uniform(arm.lower, arm.upper, (n, 6))
    wide = slice(n // 3, 2 * n // 3)
    q[wide] = rng.uniform(-20.0, 20.0, q[wide].shape)
    if n >= 4:
        q[-1] = 0.0
        q[-2] = np.pi / 2 * np.arange(6)
        q[-3, [0, 4]] = 1e7, -3e6
    return q


@pytest.mark.parametrize("n", [1, 2, CHUNK - 1, CHUNK, CHUNK + 1, 3 * CHUNK + 7])
def test_batched_frames_equal_the_plain_dh_product(arm: RedArm, n: int) -> None:
    q = configurations(n, seed=n)
    frames = arm.link_poses(q)
    scale = np.maximum(1.0, np.abs(q[:, None, None, None]).max(axis=-1, keepdims=True))
    np.testing.assert_allclose(frames / scale, numpy_dh_frames(q) / scale, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(arm.fk(q), frames[:, -1])


@pytest.mark.parametrize("n", [CHUNK + 1, 2 * CHUNK + 3])
def test_batched_frames_equal_one_configuration_at_a_time(arm: RedArm, n: int) -> None:
    q = configurations(n, seed=100 + n)
    np.testing.assert_array_equal(arm.link_poses(q), np.array([arm.link_poses(r) for r in q]))
    np.testing.assert_array_equal(arm.fk(q), np.array([arm.fk(r) for r in q]))


def test_the_specialised_dh_steps_equal_the_general_product() -> None:
    """alpha = 0 and +-90 deg skip the exact-zero terms of Eq. (1): the same values (edge cases
    included: zero angles, a zero frame entry, negative d)."""
    rng = np.random.default_rng(21)
    arm = RedArm()
    frames = arm.link_poses(rng.uniform(arm.lower, arm.upper, (200, 6)))[:, 2]
    theta = np.concatenate([rng.uniform(-7.0, 7.0, 197), [0.0, np.pi / 2, -np.pi]])
    d = np.concatenate([rng.uniform(-6.0, 6.0, 199), [0.0]])
    a = rng.uniform(-1.0, 1.0, 200)
    frames[0, 0, 1] = 0.0
    for kind, (ca, sa) in ((ALPHA_ZERO, (1.0, 0.0)), (ALPHA_RIGHT, (0.0, 1.0)),
                           (ALPHA_RIGHT, (0.0, -1.0))):
        for f, t, dk, ak in zip(frames, theta, d, a, strict=True):
            frame = (*f[:3, :3].ravel(), *f[:3, 3])
            ct, st = np.cos(t), np.sin(t)
            special = compose_kind(frame, kind, ak, ca, sa, dk, ct, st)
            general = compose_kind(frame, ALPHA_OTHER, ak, ca, sa, dk, ct, st)
            np.testing.assert_array_equal(special, general)
            assert alpha_kind(ca, sa) == kind


def test_right_angles_of_the_table_are_exact() -> None:
    assert exact_cos_sin(np.pi / 2) == (0.0, 1.0) and exact_cos_sin(-np.pi / 2) == (0.0, -1.0)
    assert exact_cos_sin(np.pi) == (-1.0, 0.0) and exact_cos_sin(0.0) == (1.0, 0.0)
    assert exact_cos_sin(0.3) == (np.cos(0.3), np.sin(0.3))
    table_angles = np.array([[j.alpha_prev, j.theta] for j in JOINTS])
    np.testing.assert_allclose(DH_TABLE[:, [5, 7]], np.cos(table_angles), atol=1e-16)
    np.testing.assert_allclose(DH_TABLE[:, [6, 8]], np.sin(table_angles), atol=1e-16)
