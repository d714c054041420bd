"""The URDF of the arm, written from the spec (``spec.py``); nothing here restates a number.

Conventions (the contract others build on):

- links ``base`` (fixed) and ``spec.LINKS`` names; PyBullet link index j = DH frame {j+1};
- every URDF link frame *is* the DH frame: joint i's origin is RotX(alpha_{i-1}) TransX(a_{i-1})
  TransZ(d_i) for a revolute joint and RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) for a
  prismatic one, both with axis z, so the joint variable adds RotZ(theta_i) or TransZ(d_i);
- one ``<capsule radius length>`` collision element (and the same visual) per spec capsule:
  PyBullet's capsule is centred on its origin along local z, ``length`` is the cylinder part;
- ``<inertial>`` from ``spec.inertial``, written in principal axes (PyBullet keeps only a
  diagonal inertia), so load with ``flags=pybullet.URDF_USE_INERTIA_FROM_FILE``.

Regenerate the committed file with ``python -m redarm_gym.robot.urdf``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from redarm_gym.robot.spec import BASE, JOINTS, LINKS, Capsule, JointType, LinkSpec, inertial

_COLOURS = ("0.55 0.55 0.58 1", "0.90 0.45 0.10 1", "0.95 0.60 0.15 1", "0.95 0.75 0.25 1",
            "0.30 0.30 0.35 1", "0.20 0.45 0.80 1", "0.80 0.15 0.15 1")


def _f(x: float) -> str:
    """Shortest round-trip text of a float (so the file keeps full double precision)."""
    x = float(x)
    return "0" if x == 0.0 else repr(x)


def _v(v: np.ndarray | tuple[float, ...]) -> str:
    return " ".join(_f(x) for x in v)


def _rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rpy_from_matrix(r: np.ndarray) -> np.ndarray:
    """URDF roll-pitch-yaw [rad] of a rotation matrix R = Rz(yaw) Ry(pitch) Rx(roll)."""
    pitch = math.atan2(-r[2, 0], math.hypot(r[2, 1], r[2, 2]))
    if math.hypot(r[2, 1], r[2, 2]) < 1e-12:  # gimbal lock: put everything into yaw
        return np.array([0.0, pitch, math.atan2(-r[0, 1], r[1, 1])])
    return np.array([math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0])])


def _capsule_origin(c: Capsule) -> tuple[np.ndarray, np.ndarray, float]:
    """Centre [m], rpy [rad] turning z onto the capsule axis, and cylinder length [m]."""
    p0, p1 = np.asarray(c.p0, float), np.asarray(c.p1, float)
    axis = p1 - p0
    length = float(np.linalg.norm(axis))
    if length == 0.0:
        return p0, np.zeros(3), 0.0
    u = axis / length
    z = np.array([0.0, 0.0, 1.0])
    w = np.cross(z, u)
    s, cth = float(np.linalg.norm(w)), float(np.dot(z, u))
    if s < 1e-15:
        rot = np.eye(3) if cth > 0 else np.diag([1.0, -1.0, -1.0])
    else:
        k = w / s
        kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        rot = np.eye(3) + s * kx + (1 - cth) * kx @ kx  # Rodrigues
    return 0.5 * (p0 + p1), rpy_from_matrix(rot), length


def principal_inertial(link: LinkSpec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centre of mass [m], principal-axes rotation (3, 3) and principal moments [kg m^2].

    The URDF's ``<inertial>`` frame: ``inertia = rot @ diag(moments) @ rot.T`` in the link frame.
    """
    com, inertia = inertial(link)
    if np.allclose(inertia, np.diag(np.diag(inertia)), rtol=0.0, atol=1e-12):
        return com, np.eye(3), np.diag(inertia).copy()  # already principal: exact text
    moments, rot = np.linalg.eigh(inertia)
    if np.linalg.det(rot) < 0:
        rot[:, 0] = -rot[:, 0]
    return com, rot, moments


def _link_xml(link: LinkSpec, colour: str) -> list[str]:
    lines = [f'  <link name="{link.name}">']
    com, rot, moments = (principal_inertial(link) if link.mass > 0.0
                         else (np.zeros(3), np.eye(3), np.zeros(3)))
    lines += [
        "    <inertial>",
        f'      <origin xyz="{_v(com)}" rpy="{_v(rpy_from_matrix(rot))}"/>',
        f'      <mass value="{_f(link.mass)}"/>',
        f'      <inertia ixx="{_f(moments[0])}" ixy="0" ixz="0" iyy="{_f(moments[1])}" iyz="0"'
        f' izz="{_f(moments[2])}"/>',
        "    </inertial>",
    ]
    for k, cap in enumerate(link.capsules):
        centre, rpy, length = _capsule_origin(cap)
        geom = f'<capsule radius="{_f(cap.radius)}" length="{_f(length)}"/>'
        origin = f'<origin xyz="{_v(centre)}" rpy="{_v(rpy)}"/>'
        lines += [
            f'    <visual name="{link.name}_{k}">',
            f"      {origin}",
            f"      <geometry>{geom}</geometry>",
            f'      <material name="{link.name}_colour"><color rgba="{colour}"/></material>',
            "    </visual>",
            f'    <collision name="{link.name}_{k}">',
            f"      {origin}",
            f"      <geometry>{geom}</geometry>",
            "    </collision>",
        ]
    lines.append("  </link>")
    return lines


def urdf_string() -> str:
    """The URDF text of the arm, derived from ``spec`` (deterministic, full double precision)."""
    lines = ['<?xml version="1.0"?>',
             "<!-- Generated by redarm_gym/robot/urdf.py from spec.py; do not edit by hand. -->",
             '<robot name="redarm">']
    lines += _link_xml(BASE, _COLOURS[0])
    parents = (BASE, *LINKS[:-1])
    for i, (joint, parent, child) in enumerate(zip(JOINTS, parents, LINKS, strict=True)):
        lines += _link_xml(child, _COLOURS[i + 1])
        rot = _rot_x(joint.alpha_prev)
        if joint.type is JointType.PRISMATIC:
            xyz = rot @ np.array([joint.a_prev, 0.0, 0.0])
            rot = rot @ _rot_z(joint.theta)
        else:
            xyz = rot @ np.array([joint.a_prev, 0.0, joint.d])
        lines += [
            f'  <joint name="{joint.name}" type="{joint.type.value}">',
            f'    <parent link="{parent.name}"/>',
            f'    <child link="{child.name}"/>',
            f'    <origin xyz="{_v(xyz)}" rpy="{_v(rpy_from_matrix(rot))}"/>',
            '    <axis xyz="0 0 1"/>',
            f'    <limit lower="{_f(joint.lower)}" upper="{_f(joint.upper)}"'
            f' velocity="{_f(joint.max_velocity)}" effort="{_f(joint.max_effort)}"/>',
            "  </joint>",
        ]
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def write_urdf(path: str | Path) -> Path:
    """Write ``urdf_string()`` to ``path`` and return it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(urdf_string())
    return path


if __name__ == "__main__":  # pragma: no cover
    from redarm_gym.robot.arm import RedArm

    print(write_urdf(RedArm.urdf_path()))
