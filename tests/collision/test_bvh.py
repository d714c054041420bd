"""The AABB tree: topology (pre-order, every primitive once), refit bounds, box gap."""

import numpy as np

from redarm_gym.collision.bvh import box_gap, build_tree, refit


def test_tree_topology_and_refit() -> None:
    rng = np.random.default_rng(10)
    for p in (1, 2, 3, 7, 50):
        centers = rng.uniform(-5, 5, (p, 3))
        child, prim = build_tree(centers)
        assert child.shape == (2 * p - 1, 2)
        leaves = prim[child[:, 0] < 0]
        assert sorted(leaves.tolist()) == list(range(p))
        inner = np.nonzero(child[:, 0] >= 0)[0]
        assert np.all(child[inner] > inner[:, None])  # pre-order: children after parents
        assert np.all(prim[inner] == -1)
        ext = rng.uniform(0.1, 1.0, (p, 3))
        lo, hi = np.empty((2 * p - 1, 3)), np.empty((2 * p - 1, 3))
        refit(child, prim, centers - ext, centers + ext, lo, hi)
        for n in inner:
            a, b = child[n]
            np.testing.assert_array_equal(lo[n], np.minimum(lo[a], lo[b]))
            np.testing.assert_array_equal(hi[n], np.maximum(hi[a], hi[b]))
        np.testing.assert_allclose(lo[0], (centers - ext).min(axis=0))
        np.testing.assert_allclose(hi[0], (centers + ext).max(axis=0))
        if p >= 7:  # median split: depth is logarithmic
            depth = np.zeros(2 * p - 1, dtype=int)
            for n in inner:
                depth[child[n]] = depth[n] + 1
            assert depth.max() <= int(np.ceil(np.log2(p))) + 1


def test_box_gap() -> None:
    z, one = np.zeros(3), np.ones(3)
    assert box_gap(z, one, z + 0.5, one + 0.5) == 0.0
    assert box_gap(z, one, np.array([2.0, 0, 0]), np.array([3.0, 1, 1])) == 1.0
    assert np.isclose(box_gap(z, one, np.array([4.0, 5, 1]), np.array([6.0, 6, 2])), 5.0)
