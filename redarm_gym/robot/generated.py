"""The generated robot descriptions: every file in ``assets/`` and the generator module of each.

Every file in ``assets/`` is written from ``spec`` by exactly one generator: ``redarm.urdf``
(``urdf``: standard URDF), ``redarm_pybullet.urdf`` (``urdf_pybullet``: PyBullet capsules, for
the env's world), ``redarm.xml`` (``mjcf``: MuJoCo) and ``redarm.srdf`` (``srdf``: the
self-collision exclusions and home state that URDF cannot say).
``python -m redarm_gym.robot.generated`` rewrites them all; the tests compare each committed
file with its regenerated text.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from redarm_gym.robot import mjcf, srdf, urdf, urdf_pybullet

ASSETS_DIR = Path(__file__).parent / "assets"
GENERATORS: dict[str, Callable[[], str]] = {
    urdf.FILE_NAME: urdf.urdf_string,
    urdf_pybullet.FILE_NAME: urdf_pybullet.urdf_string,
    mjcf.FILE_NAME: mjcf.mjcf_string,
    srdf.FILE_NAME: srdf.srdf_string,
}


def write_all(directory: Path = ASSETS_DIR) -> list[Path]:
    """Write every description into ``directory`` and return the paths written."""
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, text in GENERATORS.items():
        path = directory / name
        path.write_text(text())
        paths.append(path)
    return paths


if __name__ == "__main__":  # pragma: no cover
    for written in write_all():
        print(written)
