"""Fixtures of the robot tests: a PyBullet client with the URDF (``arm``: tests/conftest.py)."""

from collections.abc import Iterator

import pybullet
import pytest

from redarm_gym.robot import RedArm
from redarm_gym.robot.spec import GRAVITY


@pytest.fixture(scope="module")
def sim(arm: RedArm) -> Iterator[tuple[int, int]]:
    """(client id, body id) of a DIRECT client with the URDF (fixed base, inertias from file)."""
    cid = pybullet.connect(pybullet.DIRECT)
    body = pybullet.loadURDF(str(arm.urdf_path()), useFixedBase=True,
                             flags=pybullet.URDF_USE_INERTIA_FROM_FILE, physicsClientId=cid)
    pybullet.setGravity(*GRAVITY, physicsClientId=cid)
    yield cid, body
    pybullet.disconnect(cid)
