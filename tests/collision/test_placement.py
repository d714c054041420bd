"""Capsule placement by chunks (``kernel.place_chunk``, the batched queries' path) against one
configuration at a time (``place_capsules``): the same bits, so the same verdicts and
clearances, at chunk boundaries and outside the joint ranges."""

import numpy as np
import pytest

from redarm_gym.collision import CollisionChecker, Sphere, kernel
from redarm_gym.robot import RedArm, dh_rows


def configurations(arm: RedArm, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    q = rng.uniform(arm.lower, arm.upper, (n, 6))
    wide = slice(n // 2, n)
    q[wide, [0, 1, 4, 5]] = rng.uniform(-30.0, 30.0, q[wide, [0, 1, 4, 5]].shape)
    return q


@pytest.mark.parametrize("n", [1, dh_rows.CHUNK - 1, dh_rows.CHUNK, 2 * dh_rows.CHUNK + 3])
def test_chunk_placement_equals_one_configuration_at_a_time(arm: RedArm, n: int) -> None:
    a = CollisionChecker(arm).arm_arrays
    q = configurations(arm, n, seed=n)
    one = np.empty((n, a.cap_link.shape[0], 6))
    kernel.place_capsules_batch(q, a.dh, a.cap_link, a.cap_local, one)
    placed = np.empty((6 * a.cap_link.shape[0], dh_rows.CHUNK))
    chunked = np.empty_like(one)
    for k0 in range(0, n, dh_rows.CHUNK):
        k1 = min(k0 + dh_rows.CHUNK, n)
        kernel.place_chunk(q, k0, k1, a.dh, a.cap_link, a.cap_local, dh_rows.scratch(), placed)
        chunked[k0:k1] = placed[:, : k1 - k0].T.reshape(k1 - k0, -1, 6)
    np.testing.assert_array_equal(chunked, one)
    # the capsules ride on the DH frames of the robot model
    frames = arm.link_poses(q)
    for c in np.flatnonzero(a.cap_link > 0):
        f = frames[:, a.cap_link[c] - 1]
        p0 = np.einsum("nij,j->ni", f[:, :3, :3], a.cap_local[c, :3]) + f[:, :3, 3]
        np.testing.assert_allclose(one[:, c, :3], p0, atol=1e-9)


def test_batched_queries_equal_single_queries(arm: RedArm) -> None:
    checker = CollisionChecker(arm)
    obstacles = [Sphere((2.0, 3.0, 2.0), 0.8), Sphere((-1.5, 4.0, 1.0), 0.5)]
    q = np.random.default_rng(11).uniform(arm.lower, arm.upper, (dh_rows.CHUNK + 9, 6))
    clear = checker.clearance(q, obstacles)
    hit = checker.in_collision(q, obstacles)
    assert 0 < hit.sum() < len(q)  # both answers occur
    np.testing.assert_array_equal(clear, [checker.clearance(r, obstacles) for r in q])
    np.testing.assert_array_equal(hit, [checker.in_collision(r, obstacles) for r in q])
