"""What every robot description written from the spec shares: frames, inertias, number text.

The generators (``urdf``, ``urdf_pybullet``, ``mjcf``, ``srdf``) describe the same tree, so the
derivations live here once and nothing restates a number of ``spec``:

- every link frame *is* its DH frame: joint i's origin in its parent is RotX(alpha_{i-1})
  TransX(a_{i-1}) TransZ(d_i) for a revolute joint and RotX(alpha_{i-1}) TransX(a_{i-1})
  RotZ(theta_i) for a prismatic one, both with axis z through the origin, so the joint variable
  adds RotZ(theta_i) or TransZ(d_i) (``joint_origin``);
- a capsule is described in a frame centred on its segment with z along it (``capsule_frame``);
- the inertia is written in principal axes (``principal_inertial``): PyBullet keeps only a
  diagonal inertia, and the other formats accept the same form.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from redarm_gym.robot.spec import (
    BASE,
    LINKS,
    SELF_COLLISION_EXCLUDED,
    Capsule,
    JointSpec,
    JointType,
    LinkSpec,
    inertial,
)

ALL_LINKS: tuple[LinkSpec, ...] = (BASE, *LINKS)  # spec link index order: 0 = base, 1..6
PARENTS: tuple[LinkSpec, ...] = (BASE, *LINKS[:-1])  # parent of LINKS[i] is PARENTS[i]


def number(x: float) -> str:
    """Shortest round-trip text of a float (so a file keeps full double precision)."""
    x = float(x)
    return "0" if x == 0.0 else repr(x)


def numbers(values: Iterable[float]) -> str:
    """Space-separated ``number`` texts."""
    return " ".join(number(x) for x in values)


def _rot_x(angle: float) -> np.ndarray:
    """Rotation (3, 3) by ``angle`` [rad] about x."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rot_z(angle: float) -> np.ndarray:
    """Rotation (3, 3) by ``angle`` [rad] about z."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rpy_from_matrix(r: np.ndarray) -> np.ndarray:
    """URDF roll-pitch-yaw [rad] of a rotation matrix R = Rz(yaw) Ry(pitch) Rx(roll)."""
    pitch = math.atan2(-r[2, 0], math.hypot(r[2, 1], r[2, 2]))
    if math.hypot(r[2, 1], r[2, 2]) < 1e-12:  # gimbal lock: put everything into yaw
        return np.array([0.0, pitch, math.atan2(-r[0, 1], r[1, 1])])
    return np.array([math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0])])


def joint_origin(joint: JointSpec) -> tuple[np.ndarray, np.ndarray]:
    """Position [m] and rotation (3, 3) of joint ``joint``'s frame in its parent's DH frame."""
    rot = _rot_x(joint.alpha_prev)
    if joint.type is JointType.PRISMATIC:
        return rot @ np.array([joint.a_prev, 0.0, 0.0]), rot @ _rot_z(joint.theta)
    return rot @ np.array([joint.a_prev, 0.0, joint.d]), rot


def capsule_frame(capsule: Capsule) -> tuple[np.ndarray, np.ndarray, float]:
    """Centre [m], rotation (3, 3) turning z onto the segment, and segment length [m].

    In that frame the capsule is the cylinder of the segment's length along z, centred on the
    origin, with a hemisphere (a sphere) on each end.
    """
    p0, p1 = np.asarray(capsule.p0, float), np.asarray(capsule.p1, float)
    axis = p1 - p0
    length = float(np.linalg.norm(axis))
    if length == 0.0:
        return p0, np.eye(3), 0.0
    u = axis / length
    z = np.array([0.0, 0.0, 1.0])
    w = np.cross(z, u)
    s, cth = float(np.linalg.norm(w)), float(np.dot(z, u))
    if s < 1e-15:
        return 0.5 * (p0 + p1), (np.eye(3) if cth > 0 else np.diag([1.0, -1.0, -1.0])), length
    k = w / s
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return 0.5 * (p0 + p1), np.eye(3) + s * kx + (1 - cth) * kx @ kx, length  # Rodrigues


def principal_inertial(link: LinkSpec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centre of mass [m], principal-axes rotation (3, 3) and principal moments [kg m^2].

    The description's inertial frame: ``inertia = rot @ diag(moments) @ rot.T`` in the link
    frame. A massless link (the fixed base) gets zeros.
    """
    if link.mass <= 0.0:
        return np.zeros(3), np.eye(3), np.zeros(3)
    com, inertia = inertial(link)
    if np.allclose(inertia, np.diag(np.diag(inertia)), rtol=0.0, atol=1e-12):
        return com, np.eye(3), np.diag(inertia).copy()  # already principal: exact text
    moments, rot = np.linalg.eigh(inertia)
    if np.linalg.det(rot) < 0:
        rot[:, 0] = -rot[:, 0]
    return com, rot, moments


def excluded_link_pairs() -> list[tuple[str, str]]:
    """Names of the link pairs never checked for self-collision (``spec``), sorted."""
    return [(ALL_LINKS[a].name, ALL_LINKS[b].name) for a, b in sorted(SELF_COLLISION_EXCLUDED)]
