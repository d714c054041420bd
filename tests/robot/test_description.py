"""The shared frames of the descriptions: capsule frames, shapes of a capsule, joint origins."""

from __future__ import annotations

import numpy as np
import pytest

from redarm_gym.robot.description import capsule_frame, joint_origin, rpy_from_matrix
from redarm_gym.robot.spec import JOINTS, Capsule
from redarm_gym.robot.urdf import capsule_as_cylinder_and_spheres
from redarm_gym.robot.urdf_pybullet import capsule_as_pybullet_capsule


def _segments() -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(1_000_051)
    rows = [(rng.normal(size=3), rng.normal(size=3)) for _ in range(20)]
    z = np.array([0.0, 0.0, 1.0])
    return [*rows, (np.zeros(3), z), (np.zeros(3), -z), (z, np.zeros(3))]  # along +-z too


@pytest.mark.parametrize(("p0", "p1"), _segments())
def test_capsule_frame_puts_z_on_the_segment(p0: np.ndarray, p1: np.ndarray) -> None:
    centre, rot, length = capsule_frame(Capsule(tuple(p0), tuple(p1), 0.3))
    np.testing.assert_allclose(rot.T @ rot, np.eye(3), atol=1e-15)
    assert np.linalg.det(rot) == pytest.approx(1.0, abs=1e-15)
    for end, sign in ((p0, -1.0), (p1, 1.0)):  # the ends at z = -+length/2 of the frame
        np.testing.assert_allclose(centre + rot @ (0.0, 0.0, sign * length / 2), end, atol=1e-14)


def test_capsule_shapes_of_each_flavour() -> None:
    cap = Capsule((0.0, 0.0, 0.0), (0.0, 2.9, 0.0), 0.32)
    cylinder, sphere0, sphere1 = capsule_as_cylinder_and_spheres(cap)
    assert cylinder.geometry == '<cylinder radius="0.32" length="2.9"/>'
    np.testing.assert_allclose(cylinder.xyz, (0.0, 1.45, 0.0))
    assert [s.geometry for s in (sphere0, sphere1)] == ['<sphere radius="0.32"/>'] * 2
    np.testing.assert_array_equal([sphere0.xyz, sphere1.xyz], [cap.p0, cap.p1])
    (pb,) = capsule_as_pybullet_capsule(cap)
    assert pb.geometry == '<capsule radius="0.32" length="2.9"/>'
    np.testing.assert_array_equal(pb.rot, cylinder.rot)
    point = Capsule((1.0, 2.0, 3.0), (1.0, 2.0, 3.0), 0.2)  # a capsule of no length: a sphere
    (only,) = capsule_as_cylinder_and_spheres(point)
    assert only.geometry == '<sphere radius="0.2"/>'


def test_joint_origins_round_trip_through_rpy() -> None:
    """The URDF's rpy text gives back each joint's rotation (Rz(yaw) Ry(pitch) Rx(roll))."""
    for joint in JOINTS:
        _, rot = joint_origin(joint)
        r, p, y = rpy_from_matrix(rot)
        cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
        rebuilt = (np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
                   @ np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
                   @ np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]]))
        np.testing.assert_allclose(rebuilt, rot, atol=1e-15)
