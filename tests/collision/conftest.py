"""Fixtures of the collision tests: seeded random scenes (arm, checker: tests/conftest.py)."""

import pytest

from redarm_gym.collision.obstacles import random_workspace_shapes
from redarm_gym.robot import RedArm


@pytest.fixture(scope="session")
def make_scene(arm: RedArm):
    """``make_scene(rng, n, size_range=(0.2, 1.5))`` -> static shapes near the arm."""
    return lambda rng, n, size_range=(0.2, 1.5): random_workspace_shapes(rng, arm, n, size_range)
