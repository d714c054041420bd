"""yourdfpy reads the standard URDF whole: its tree, its shapes and the same frames as ours."""

from __future__ import annotations

import numpy as np
import pytest

from redarm_gym.collision import CollisionChecker
from redarm_gym.robot import RedArm
from redarm_gym.robot.description import ALL_LINKS
from redarm_gym.robot.spec import JOINTS

yourdfpy = pytest.importorskip("yourdfpy", reason="yourdfpy (dev extra) missing")
# yourdfpy 0.0.60 merges a link's meshes with trimesh's deprecated Scene.dump(concatenate=True)
pytestmark = pytest.mark.filterwarnings("ignore:.*Scene.dump.*:DeprecationWarning")

TOLERANCE = 1e-9  # [m], [-] (rotation entries)
MESH_TOLERANCE = 3e-3  # [m] trimesh's cylinders and spheres are polygons inside the shape


@pytest.fixture(scope="module")
def robot(arm: RedArm) -> yourdfpy.URDF:
    return yourdfpy.URDF.load(str(arm.urdf_path()), build_collision_scene_graph=True)


def test_loads_every_link_joint_and_shape(robot: yourdfpy.URDF) -> None:
    assert robot.validate()
    assert [link.name for link in robot.robot.links] == [li.name for li in ALL_LINKS]
    assert robot.base_link == ALL_LINKS[0].name
    assert robot.actuated_joint_names == [j.name for j in JOINTS]
    for urdf_joint, joint in zip(robot.actuated_joints, JOINTS, strict=True):
        assert urdf_joint.type == joint.type.value
        assert (urdf_joint.limit.lower, urdf_joint.limit.upper) == (joint.lower, joint.upper)
    for urdf_link, link in zip(robot.robot.links, ALL_LINKS, strict=True):
        shapes = [("cylinder" if c.geometry.cylinder else "sphere") for c in urdf_link.collisions]
        assert shapes == ["cylinder", "sphere", "sphere"] * len(link.capsules)
        assert urdf_link.inertial.mass == link.mass
    assert len(robot.collision_scene.geometry) == len(ALL_LINKS)  # one merged mesh per link


def test_collision_meshes_fill_the_capsules(arm: RedArm, robot: yourdfpy.URDF) -> None:
    """The collision scene's bounds are those of the spec capsules, to the mesh resolution."""
    checker = CollisionChecker(arm)
    radius = np.array([c.radius for link in ALL_LINKS for c in link.capsules])[:, None]
    for q in np.random.default_rng(1_000_042).uniform(arm.lower, arm.upper, (5, 6)):
        robot.update_cfg(q)
        segments = checker.capsules_in_world(q)
        low = np.minimum(segments[:, :3], segments[:, 3:]) - radius
        high = np.maximum(segments[:, :3], segments[:, 3:]) + radius
        exact = np.stack([low.min(axis=0), high.max(axis=0)])
        mesh = robot.collision_scene.bounds
        assert np.all(mesh[0] >= exact[0] - 1e-9) and np.all(mesh[1] <= exact[1] + 1e-9)
        np.testing.assert_allclose(mesh, exact, rtol=0.0, atol=MESH_TOLERANCE)


def test_link_frames_equal_ours(arm: RedArm, robot: yourdfpy.URDF) -> None:
    q = np.random.default_rng(1_000_041).uniform(arm.lower, arm.upper, (200, 6))
    frames = arm.link_poses(q)
    for k in range(len(q)):
        robot.update_cfg(q[k])
        for i, link in enumerate(ALL_LINKS[1:]):
            np.testing.assert_allclose(robot.get_transform(link.name, ALL_LINKS[0].name),
                                       frames[k, i], rtol=0.0, atol=TOLERANCE)
