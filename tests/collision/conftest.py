"""Shared fixtures of the collision tests: the arm, a checker and seeded random scenes."""

import numpy as np
import pytest

from redarm_gym.collision import Box, CollisionChecker, Sphere
from redarm_gym.collision.primitives import random_rotation
from redarm_gym.robot import RedArm


def random_scene(rng: np.random.Generator, arm: RedArm, n: int,
                 size_range: tuple[float, float] = (0.2, 1.5)) -> list:
    """``n`` spheres/boxes (sizes = diameter/edge in ``size_range`` [m]) centred on arm points."""
    q = rng.uniform(arm.lower, arm.upper, (n, 6))
    frames = arm.link_poses(q)  # points on the arm's reachable workspace
    link = rng.integers(1, 6, n)
    centers = frames[np.arange(n), link, :3, 3] + rng.normal(scale=0.8, size=(n, 3))
    centers[:, 2] = np.abs(centers[:, 2])
    out = []
    for i in range(n):
        size = rng.uniform(*size_range)
        if rng.random() < 0.5:
            out.append(Sphere(center=centers[i], radius=0.5 * size))
        else:
            out.append(Box(center=centers[i], half_extents=0.5 * size * rng.uniform(0.4, 1, 3),
                           rotation=random_rotation(rng)))
    return out


@pytest.fixture(scope="session")
def arm() -> RedArm:
    return RedArm()


@pytest.fixture(scope="session")
def checker(arm: RedArm) -> CollisionChecker:
    return CollisionChecker(arm)


@pytest.fixture(scope="session")
def make_scene(arm: RedArm):
    """``make_scene(rng, n, size_range=(0.2, 1.5))`` -> list of obstacles (see random_scene)."""
    return lambda rng, n, size_range=(0.2, 1.5): random_scene(rng, arm, n, size_range)
