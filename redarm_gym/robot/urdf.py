"""The standard URDF of the arm (``assets/redarm.urdf``, ``RedArm.urdf_path()``), from the spec.

Only elements that urdfdom (Pinocchio, ROS), yourdfpy and PyBullet all know: each spec capsule
is a ``<cylinder>`` (its segment, centred on the origin along local z) plus a ``<sphere>`` on
each end, whose union is exactly the capsule. Frames, inertials and joints: ``urdf_tree``.
The link pairs the checker never tests for self-collision (``spec.SELF_COLLISION_EXCLUDED``)
cannot be said in URDF: ``assets/redarm.srdf`` (``srdf``) says them.

Regenerate every committed description with ``python -m redarm_gym.robot.generated``.
"""

from __future__ import annotations

import numpy as np

from redarm_gym.robot.description import capsule_frame, number
from redarm_gym.robot.spec import Capsule
from redarm_gym.robot.urdf_tree import Shape, urdf_text

FILE_NAME = "redarm.urdf"


def capsule_as_cylinder_and_spheres(capsule: Capsule) -> list[Shape]:
    """The cylinder of the segment and a sphere on each end (one sphere if the segment is 0)."""
    centre, rot, length = capsule_frame(capsule)
    r = number(capsule.radius)
    ends = [Shape(f"_sphere{e}", np.asarray(p, float), np.eye(3), f'<sphere radius="{r}"/>')
            for e, p in enumerate((capsule.p0, capsule.p1))]
    if length == 0.0:
        return ends[:1]
    geometry = f'<cylinder radius="{r}" length="{number(length)}"/>'
    return [Shape("_cylinder", centre, rot, geometry), *ends]


def urdf_string() -> str:
    """The text of ``assets/redarm.urdf`` (deterministic, full double precision)."""
    return urdf_text(capsule_as_cylinder_and_spheres, "redarm_gym/robot/urdf.py",
                     "Standard URDF: each capsule is a cylinder and two spheres.")
