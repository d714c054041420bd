"""Clearance against obstacles grown by a ball, per-configuration slots: the checker's own
answer for the same shapes, minus the growth."""

from __future__ import annotations

import numpy as np
import pytest

from redarm_gym.collision import Box, CollisionChecker, CollisionQueryError, Sphere
from redarm_gym.collision.grown import GrownObstacles, grown_clearance
from redarm_gym.robot import RedArm


@pytest.fixture(scope="module")
def checker():
    return CollisionChecker(RedArm(), margin=0.02)


def _scene(rng, n_slots):
    """Two spheres and an axis-aligned box near the arm, moved and grown per slot."""
    radii = np.array([0.4, 0.6, 0.0])
    half = np.array([[np.nan] * 3, [np.nan] * 3, [0.3, 0.5, 0.4]])
    is_box = np.array([False, False, True])
    base = np.array([[6.0, 0.0, 4.0], [3.0, 2.0, 3.0], [8.0, -1.0, 2.0]])
    centers = base[None] + rng.uniform(-2.0, 2.0, (n_slots, 3, 3))
    growth = rng.uniform(0.0, 1.5, (n_slots, 3))
    return GrownObstacles.of(radii, half, is_box), radii, half, centers, growth


def test_grown_spheres_are_the_checkers_larger_spheres(checker):
    """A sphere grown by a ball is the sphere of radius r + g: the checker's own answer for
    it (floor and self included), configuration by configuration in its slot."""
    rng = np.random.default_rng(0)
    arm = checker.arm
    geometry, radii, _, centers, growth = _scene(rng, 5)
    spheres = GrownObstacles(geometry.kind[:2], geometry.rot[:2], geometry.half[:2])
    q = rng.uniform(arm.lower, arm.upper, (300, 6))
    slot = rng.integers(0, 5, 300)
    got = grown_clearance(checker, q, spheres, centers[:, :2], growth[:, :2], slot)
    for k in range(len(q)):
        c, g = centers[slot[k]], growth[slot[k]]
        want = checker.clearance(q[k], [Sphere(center=c[i], radius=radii[i] + g[i])
                                        for i in range(2)])
        assert got[k] == pytest.approx(float(want), abs=1e-9)
    assert np.any(got < 0.0) and np.any(got > 0.0)  # both verdicts occur


def test_grown_box_lies_between_the_boxes_around_and_inside_it(checker):
    """A box grown by a ball g lies inside the box grown by g on each axis and contains the
    box grown by g / sqrt(3): its clearance lies between the checker's for those two."""
    rng = np.random.default_rng(1)
    arm = checker.arm
    geometry, _, half, centers, growth = _scene(rng, 4)
    box = GrownObstacles(geometry.kind[2:], geometry.rot[2:], geometry.half[2:])
    q = rng.uniform(arm.lower, arm.upper, (300, 6))
    slot = rng.integers(0, 4, 300)
    got = grown_clearance(checker, q, box, centers[:, 2:], growth[:, 2:], slot)
    strict = 0
    for k in range(len(q)):
        c, g = centers[slot[k], 2], growth[slot[k], 2]
        outer = float(checker.clearance(q[k], [Box(center=c, half_extents=half[2] + g)]))
        inner = float(checker.clearance(q[k], [Box(center=c, half_extents=half[2] + g / 3**0.5)]))
        assert outer - 1e-9 <= got[k] <= inner + 1e-9
        strict += outer + 1e-6 < got[k]
    assert strict > 0  # tighter than the grown box somewhere


def test_infinite_growth_covers_everything(checker):
    rng = np.random.default_rng(1)
    geometry, _, _, centers, growth = _scene(rng, 2)
    growth[1, 0] = np.inf
    q = np.stack([checker.arm.q_home] * 2)
    got = grown_clearance(checker, q, geometry, centers, growth, np.array([0, 1]))
    assert np.isfinite(got[0]) and got[1] == -np.inf


def test_bad_shapes_and_slots_are_clear_errors(checker):
    rng = np.random.default_rng(2)
    geometry, _, _, centers, growth = _scene(rng, 2)
    q = np.stack([checker.arm.q_home] * 3)
    with pytest.raises(CollisionQueryError, match="slot"):
        grown_clearance(checker, q, geometry, centers, growth, np.array([0, 1]))
    with pytest.raises(CollisionQueryError, match="slot indices"):
        grown_clearance(checker, q, geometry, centers, growth, np.array([0, 1, 2]))
    with pytest.raises(CollisionQueryError, match="NaN"):
        grown_clearance(checker, np.full((3, 6), np.nan), geometry, centers, growth,
                        np.zeros(3, dtype=int))


def test_two_covers_per_obstacle_take_the_farther(checker):
    """Two covers per obstacle (it lies in both): each obstacle counts with the larger of its
    two single-cover clearances, the nearest obstacle decides; a cover grown without bound
    says nothing, so the other one decides."""
    rng = np.random.default_rng(3)
    arm = checker.arm
    geometry, _, _, centers_a, growth_a = _scene(rng, 4)
    _, _, _, centers_b, growth_b = _scene(rng, 4)
    growth_b[2, 1] = np.inf
    centers = np.stack([centers_a, centers_b], axis=2)  # (S, M, 2, 3)
    growth = np.stack([growth_a, growth_b], axis=2)
    q = rng.uniform(arm.lower, arm.upper, (200, 6))
    slot = rng.integers(0, 4, 200)
    got = grown_clearance(checker, q, geometry, centers, growth, slot)

    def alone(i, c, g):  # obstacle i alone, one cover
        one = GrownObstacles(geometry.kind[i:i + 1], geometry.rot[i:i + 1], geometry.half[i:i + 1])
        return grown_clearance(checker, q, one, c[:, i:i + 1], g[:, i:i + 1], slot)

    a = np.stack([alone(i, centers_a, growth_a) for i in range(3)])
    b = np.stack([alone(i, centers_b, growth_b) for i in range(3)])
    want = np.max([a, np.where(np.isinf(b), a, b)], axis=0).min(axis=0)
    np.testing.assert_allclose(got, want, atol=1e-9)
    for single in (a, b):  # tighter than either set of covers alone, somewhere
        assert np.any(got > single.min(axis=0) + 1e-6)


def test_a_ceiling_keeps_the_values_below_it_and_the_verdicts(checker):
    """With ``ceiling``, a clearance below it is the same bit for bit, one above it comes back
    at least the ceiling (and never above the clearance): comparisons with any threshold
    below the ceiling give the same verdicts; two covers per obstacle, some infinite."""
    rng = np.random.default_rng(5)
    arm = checker.arm
    geometry, _, _, centers, growth = _scene(rng, 6)
    centers = np.stack([centers, centers + 0.3], axis=2)
    growth = np.stack([growth, growth + 0.2], axis=2)
    growth[1, 0, 0] = np.inf
    q = rng.uniform(arm.lower, arm.upper, (400, 6))
    slot = rng.integers(0, 6, 400)
    exact = grown_clearance(checker, q, geometry, centers, growth, slot)
    ceiling = rng.uniform(-0.5, 1.5, 400)
    got = grown_clearance(checker, q, geometry, centers, growth, slot, ceiling)
    below = exact < ceiling
    np.testing.assert_array_equal(got[below], exact[below])
    assert np.all(got[~below] >= ceiling[~below] - 1e-12)
    assert np.all(got[~below] <= exact[~below])
    assert below.any() and (~below).any() and np.any(got[~below] < exact[~below])
    assert np.array_equal(grown_clearance(checker, q, geometry, centers, growth, slot, 0.0) < 0.0,
                          exact < 0.0)


def test_a_ceiling_of_another_length_is_refused(checker):
    geometry, _, _, centers, growth = _scene(np.random.default_rng(6), 2)
    q = np.tile(checker.arm.q_home, (3, 1))
    with pytest.raises(CollisionQueryError, match="ceiling"):
        grown_clearance(checker, q, geometry, centers, growth, np.zeros(3, int), np.ones(2))
