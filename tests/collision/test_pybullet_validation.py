"""The checker against PyBullet's closest-point query on the same geometry (the URDF's capsules,
PyBullet spheres and boxes, a floor plane), as the ground truth of the project.

PyBullet boxes get ``collisionMargin=0``: with Bullet's default margin the box's edges and corners
are rounded (0.7 mm off at a corner here), so the box would not be the box the checker models.
"""

from __future__ import annotations

import json

import numpy as np
import pybullet
import pytest

from redarm_gym.collision import Box, CollisionChecker, Sphere
from redarm_gym.collision.obstacles import ConstantVelocity, MovingObstacle, Patrol
from redarm_gym.envs.world import quaternion_from_matrix
from redarm_gym.robot import RedArm, spec

N_SCENES = 40
CONFIGS_PER_SCENE = 500  # 20,000 configurations in all
FAR = 50.0  # [m] closest-point query radius: every pair reports a distance
TOLERANCE = 1e-3  # [m] clearance agreement required by the issue


class BulletWorld:
    """The arm's URDF, a floor plane and obstacle bodies in one DIRECT client."""

    def __init__(self, arm: RedArm) -> None:
        self.client = pybullet.connect(pybullet.DIRECT)
        self.robot = pybullet.loadURDF(str(arm.pybullet_urdf_path()), useFixedBase=True,
                                       physicsClientId=self.client)
        plane = pybullet.createCollisionShape(pybullet.GEOM_PLANE, physicsClientId=self.client)
        self.floor = pybullet.createMultiBody(0, plane, physicsClientId=self.client)
        self.obstacles: list[int] = []
        # PyBullet link index j = collision link j + 1 (base = -1 = collision link 0)
        self.floor_links = [li - 1 for li in range(7) if li not in spec.FLOOR_EXCLUDED]
        self.self_pairs = {(a - 1, b - 1) for a in range(7) for b in range(a + 1, 7)
                           if (a, b) not in spec.SELF_COLLISION_EXCLUDED}

    def close(self) -> None:
        pybullet.disconnect(self.client)

    def set_obstacles(self, obstacles: list[Sphere | Box]) -> None:
        for body in self.obstacles:
            pybullet.removeBody(body, physicsClientId=self.client)
        self.obstacles = []
        for ob in obstacles:
            if isinstance(ob, Sphere):
                shape = pybullet.createCollisionShape(pybullet.GEOM_SPHERE, radius=ob.radius,
                                                      physicsClientId=self.client)
                orn = [0.0, 0.0, 0.0, 1.0]
            else:
                shape = pybullet.createCollisionShape(
                    pybullet.GEOM_BOX, halfExtents=ob.half_extents.tolist(),
                    physicsClientId=self.client)
                orn = list(quaternion_from_matrix(ob.rotation))
            body = pybullet.createMultiBody(0, shape, basePosition=ob.center.tolist(),
                                            baseOrientation=orn, physicsClientId=self.client)
            pybullet.changeDynamics(body, -1, collisionMargin=0.0, physicsClientId=self.client)
            self.obstacles.append(body)
        self.orientations = [pybullet.getBasePositionAndOrientation(
            b, physicsClientId=self.client)[1] for b in self.obstacles]

    def move_obstacles(self, centers: np.ndarray) -> None:
        """Place obstacle k's centre at centers[k] [m] (orientation unchanged)."""
        for body, c, orn in zip(self.obstacles, centers.tolist(), self.orientations, strict=True):
            pybullet.resetBasePositionAndOrientation(body, c, orn, physicsClientId=self.client)

    def distances(self, q: np.ndarray) -> tuple[float, float]:
        """(min distance to the obstacles, min distance of floor and self pairs) [m]."""
        for j in range(6):
            pybullet.resetJointState(self.robot, j, q[j], physicsClientId=self.client)
        d_obs = np.inf
        for body in self.obstacles:
            for pt in pybullet.getClosestPoints(self.robot, body, FAR,
                                                physicsClientId=self.client):
                d_obs = min(d_obs, pt[8])
        d_self = np.inf
        for pt in pybullet.getClosestPoints(self.robot, self.floor, FAR,
                                            physicsClientId=self.client):
            if pt[3] in self.floor_links:
                d_self = min(d_self, pt[8])
        for pt in pybullet.getClosestPoints(self.robot, self.robot, FAR,
                                            physicsClientId=self.client):
            if (pt[3], pt[4]) in self.self_pairs:
                d_self = min(d_self, pt[8])
        return d_obs, d_self


@pytest.fixture(scope="module")
def comparison(arm: RedArm, make_scene) -> dict[str, np.ndarray]:
    """Checker and PyBullet distances on 20,000 random configurations in 40 random scenes."""
    rng = np.random.default_rng(2026)
    checker = CollisionChecker(arm)
    world = BulletWorld(arm)
    rows: dict[str, list] = {k: [] for k in ("pb_obs", "pb_self", "ours", "ours_self", "hit")}
    try:
        for _ in range(N_SCENES):
            obstacles = make_scene(rng, 3)
            world.set_obstacles(obstacles)
            q = rng.uniform(arm.lower, arm.upper, (CONFIGS_PER_SCENE, 6))
            rows["ours"].append(checker.clearance(q, obstacles))
            rows["ours_self"].append(checker.clearance(q, []))
            rows["hit"].append(checker.in_collision(q, obstacles))
            pb = np.array([world.distances(qi) for qi in q])
            rows["pb_obs"].append(pb[:, 0])
            rows["pb_self"].append(pb[:, 1])
    finally:
        world.close()
    return {k: np.concatenate(v) for k, v in rows.items()}


def test_scenes_are_balanced(comparison) -> None:
    pb = np.minimum(comparison["pb_obs"], comparison["pb_self"])
    assert pb.size == 20_000
    assert 0.3 < (pb < 0).mean() < 0.7


def test_no_false_negatives_few_false_positives(comparison) -> None:
    pb = np.minimum(comparison["pb_obs"], comparison["pb_self"])
    hit = comparison["hit"]
    false_neg = hit == False  # noqa: E712
    false_neg &= pb < 0
    assert false_neg.sum() == 0
    false_pos = hit & (pb >= 0)
    assert false_pos.mean() <= 0.01
    assert np.all(pb[false_pos] < TOLERANCE)  # only within the documented margin


def test_clearance_matches_closest_points(comparison) -> None:
    pb = np.minimum(comparison["pb_obs"], comparison["pb_self"])
    ours = comparison["ours"]
    both = (pb > 0) & (ours > 0)
    assert both.sum() > 5000
    np.testing.assert_allclose(ours[both], pb[both], atol=TOLERANCE)


def test_self_and_floor_collision_match(comparison) -> None:
    pb, ours = comparison["pb_self"], comparison["ours_self"]
    # Random in-range postures rarely fold onto themselves (~0.1 %: the wrist against the boom):
    # the comparison needs some, and these seeded scenes have 30.
    assert (pb < 0).sum() >= 20
    assert np.all((ours < 0) | (pb >= 0))  # no false negatives
    assert np.mean((ours < 0) & (pb >= 0)) <= 0.01
    both = (pb > 0) & (ours > 0)
    np.testing.assert_allclose(ours[both], pb[both], atol=TOLERANCE)


def test_moving_obstacles_match_pybullet(arm: RedArm, make_scene) -> None:
    """Obstacles on their motion models, one time per configuration: same verdicts, same
    clearance as PyBullet with the bodies moved to ``position_at(t)``."""
    rng = np.random.default_rng(81)
    lo, hi = np.array([-9.0, -9.0, 0.0]), np.array([9.0, 9.0, 9.0])
    shapes = make_scene(rng, 3)
    moving = [
        MovingObstacle(shapes[0], ConstantVelocity(rng.normal(0, 0.5, 3), lo, hi)),
        MovingObstacle(shapes[1], Patrol(np.stack([shapes[1].center, rng.uniform(lo, hi)]), 0.4)),
        MovingObstacle(shapes[2]),
    ]
    checker = CollisionChecker(arm)
    world = BulletWorld(arm)
    try:
        world.set_obstacles(shapes)
        q = rng.uniform(arm.lower, arm.upper, (2000, 6))
        t = rng.uniform(0.0, 5.0, 2000)  # [s] the obstacles stay near the arm
        ours = checker.clearance(q, moving, times=t)
        hit = checker.in_collision(q, moving, times=t)
        pb = np.empty(len(q))
        for k in range(len(q)):
            world.move_obstacles(np.stack([o.position_at(t[k]) for o in moving]))
            pb[k] = min(world.distances(q[k]))
    finally:
        world.close()
    assert 0.05 < (pb < 0).mean() < 0.9  # ~9 %: enough collisions to compare verdicts
    np.testing.assert_array_equal(hit, pb < 0)
    both = (pb > 0) & (ours > 0)
    np.testing.assert_allclose(ours[both], pb[both], atol=TOLERANCE)


def test_report(comparison) -> None:
    """Prints the validation figures (run with -s)."""
    pb = np.minimum(comparison["pb_obs"], comparison["pb_self"])
    ours, hit = comparison["ours"], comparison["hit"]
    both = (pb > 0) & (ours > 0)
    report = {
        "configurations": int(pb.size), "seed": 2026, "pybullet_collisions": int((pb < 0).sum()),
        "false_negatives": int((~hit & (pb < 0)).sum()),
        "false_positives": int((hit & (pb >= 0)).sum()),
        "max_clearance_error_m": float(np.abs(ours[both] - pb[both]).max()),
        "self_floor_collisions": int((comparison["pb_self"] < 0).sum()),
        "self_floor_false_negatives": int(((comparison["ours_self"] >= 0)
                                           & (comparison["pb_self"] < 0)).sum()),
    }
    print("\nVALIDATION", json.dumps(report))
    assert report["false_negatives"] == 0
