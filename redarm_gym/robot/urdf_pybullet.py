"""The PyBullet URDF of the arm (``assets/redarm_pybullet.urdf``), from the spec.

The same tree as the standard URDF (``urdf_tree``), but each spec capsule is one PyBullet
``<capsule radius length>`` element (a PyBullet extension: centred on its origin along local z,
``length`` is the cylinder part). PyBullet's capsule is exact and cheap to query, so the env's
PyBullet world (the ground truth of "collided") loads this file.

Regenerate every committed description with ``python -m redarm_gym.robot.generated``.
"""

from __future__ import annotations

from redarm_gym.robot.description import capsule_frame, number
from redarm_gym.robot.spec import Capsule
from redarm_gym.robot.urdf_tree import Shape, urdf_text

FILE_NAME = "redarm_pybullet.urdf"


def capsule_as_pybullet_capsule(capsule: Capsule) -> list[Shape]:
    """One PyBullet ``<capsule>`` centred on the segment, its z along it."""
    centre, rot, length = capsule_frame(capsule)
    geometry = f'<capsule radius="{number(capsule.radius)}" length="{number(length)}"/>'
    return [Shape("", centre, rot, geometry)]


def urdf_string() -> str:
    """The text of ``assets/redarm_pybullet.urdf`` (deterministic, full double precision)."""
    return urdf_text(capsule_as_pybullet_capsule, "redarm_gym/robot/urdf_pybullet.py",
                     "PyBullet only (<capsule> is PyBullet's extension): the env's world.")
