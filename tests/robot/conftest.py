"""Fixtures of the robot tests: PyBullet clients with the URDFs (``arm``: tests/conftest.py)."""

from collections.abc import Iterator
from pathlib import Path

import pybullet
import pytest

from redarm_gym.robot import RedArm
from redarm_gym.robot.spec import GRAVITY


def _connect(urdf_path: Path) -> tuple[int, int]:
    """(client id, body id) of a DIRECT client with ``urdf_path`` (fixed base, file inertias)."""
    cid = pybullet.connect(pybullet.DIRECT)
    body = pybullet.loadURDF(str(urdf_path), useFixedBase=True,
                             flags=pybullet.URDF_USE_INERTIA_FROM_FILE, physicsClientId=cid)
    pybullet.setGravity(*GRAVITY, physicsClientId=cid)
    return cid, body


@pytest.fixture(scope="module")
def pybullet_sim(arm: RedArm) -> Iterator[tuple[int, int]]:
    """PyBullet with the PyBullet URDF (exact capsules), as the env's world loads it."""
    cid, body = _connect(arm.pybullet_urdf_path())
    yield cid, body
    pybullet.disconnect(cid)


@pytest.fixture(scope="module", params=["pybullet", "standard"])
def sim(request: pytest.FixtureRequest, arm: RedArm) -> Iterator[tuple[int, int]]:
    """PyBullet with each URDF in turn: the PyBullet one and the standard ``urdf_path()``."""
    path = arm.pybullet_urdf_path() if request.param == "pybullet" else arm.urdf_path()
    cid, body = _connect(path)
    yield cid, body
    pybullet.disconnect(cid)
