"""Primitive signed distances against dense sampling (an independent, brute-force reference)."""

import numpy as np

from redarm_gym.collision import distance
from redarm_gym.collision.primitives import random_rotation

S = np.linspace(0.0, 1.0, 4001)


def box_sdf_world(p: np.ndarray, c: np.ndarray, rot: np.ndarray, h: np.ndarray) -> np.ndarray:
    local = (p - c) @ rot
    qv = np.abs(local) - h
    outside = np.linalg.norm(np.maximum(qv, 0.0), axis=-1)
    return outside + np.minimum(qv.max(axis=-1), 0.0)


def test_capsule_sphere_and_capsule_box_match_sampling() -> None:
    rng = np.random.default_rng(1)
    n = 300
    a0, a1 = rng.uniform(-2, 2, (n, 3)), rng.uniform(-2, 2, (n, 3))
    r = rng.uniform(0.05, 0.4, n)
    c = rng.uniform(-1, 1, (n, 3))
    rs = rng.uniform(0.1, 1.0, n)
    h = rng.uniform(0.1, 1.0, (n, 3))
    rot = np.stack([random_rotation(rng) for _ in range(n)])
    pts = a0[:, None] + S[None, :, None] * (a1 - a0)[:, None]  # (n, 4001, 3)
    ref_sphere = np.linalg.norm(pts - c[:, None], axis=-1).min(axis=1) - r - rs
    ref_box = np.array([box_sdf_world(pts[i], c[i], rot[i], h[i]).min() for i in range(n)]) - r
    got_sphere = distance.capsule_sphere(a0, a1, r, c, rs)
    got_box = distance.capsule_box(a0, a1, r, c, rot, h)
    step = np.linalg.norm(a1 - a0, axis=1) / (len(S) - 1)
    # the sampled minimum is above the exact one by at most one sampling step
    assert np.all(got_sphere <= ref_sphere + 1e-12)
    assert np.all(ref_sphere - got_sphere <= step)
    assert np.all(got_box <= ref_box + 1e-9)
    assert np.all(ref_box - got_box <= step)
    assert (got_box < 0).any() and (got_box > 0).any()


def test_capsule_capsule_matches_sampling() -> None:
    rng = np.random.default_rng(2)
    n = 120
    a0, a1 = rng.uniform(-2, 2, (n, 3)), rng.uniform(-2, 2, (n, 3))
    b0, b1 = rng.uniform(-2, 2, (n, 3)), rng.uniform(-2, 2, (n, 3))
    b1[:10] = b0[:10] + 1e-3 * (a1[:10] - a0[:10])  # near-parallel, short
    b0[10:20], b1[10:20] = a0[10:20] + 0.3, a1[10:20] + 0.3  # exactly parallel
    ra, rb = rng.uniform(0.05, 0.3, n), rng.uniform(0.05, 0.3, n)
    s = np.linspace(0, 1, 401)
    got = distance.capsule_capsule(a0, a1, ra, b0, b1, rb)
    for i in range(n):
        pa = a0[i] + s[:, None] * (a1[i] - a0[i])
        pb = b0[i] + s[:, None] * (b1[i] - b0[i])
        ref = np.sqrt(((pa[:, None] - pb[None]) ** 2).sum(-1)).min() - ra[i] - rb[i]
        tol = (np.linalg.norm(a1[i] - a0[i]) + np.linalg.norm(b1[i] - b0[i])) / 400
        assert got[i] <= ref + 1e-12
        assert ref - got[i] <= tol


def test_broadcasting_and_known_values() -> None:
    d = distance.capsule_sphere([0, 0, 0], [1, 0, 0], 0.1, [[0.5, 1, 0], [2, 0, 0]], 0.2)
    np.testing.assert_allclose(d, [0.7, 0.7])
    box = distance.capsule_box([0, 0, 2], [0, 0, 3], 0.1, [0, 0, 0], np.eye(3), [1, 1, 1])
    np.testing.assert_allclose(box, 0.9)
    inside = distance.capsule_box([-2, 0, 0], [2, 0, 0], 0.1, [0, 0, 0], np.eye(3), [1, 1, 0.5])
    np.testing.assert_allclose(inside, -0.6)
