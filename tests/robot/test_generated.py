"""Every committed robot description equals what its generator writes from the spec today."""

from __future__ import annotations

from pathlib import Path

import pytest

from redarm_gym.robot import RedArm
from redarm_gym.robot.generated import ASSETS_DIR, GENERATORS, write_all

STALE = "is stale: run `python -m redarm_gym.robot.generated` and commit the result"


@pytest.mark.parametrize("file_name", sorted(GENERATORS))
def test_committed_file_equals_regenerated(file_name: str) -> None:
    assert (ASSETS_DIR / file_name).read_text() == GENERATORS[file_name](), f"{file_name} {STALE}"


def test_assets_hold_exactly_the_generated_files() -> None:
    """No hand-written or orphaned file of an old generator lies beside the generated ones."""
    assert sorted(p.name for p in ASSETS_DIR.iterdir()) == sorted(GENERATORS)


def test_accessors_name_generated_files(arm: RedArm) -> None:
    for path in (arm.urdf_path(), arm.pybullet_urdf_path(), arm.mjcf_path()):
        assert path.parent == ASSETS_DIR and path.name in GENERATORS


def test_write_all_writes_the_committed_files(tmp_path: Path) -> None:
    written = write_all(tmp_path)
    assert sorted(p.name for p in written) == sorted(GENERATORS)
    for path in written:
        assert path.read_text() == (ASSETS_DIR / path.name).read_text()
