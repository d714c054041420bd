"""Fixtures shared by the test packages: the Table 1 arm and a collision checker for it.

Session-scoped: both are read-only after construction.
"""

import pytest

from redarm_gym.collision import CollisionChecker
from redarm_gym.robot import RedArm


@pytest.fixture(scope="session")
def arm() -> RedArm:
    return RedArm()


@pytest.fixture(scope="session")
def checker(arm: RedArm) -> CollisionChecker:
    return CollisionChecker(arm)
