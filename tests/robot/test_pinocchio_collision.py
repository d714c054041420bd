"""Pinocchio + Coal on the standard URDF give the checker's collision verdicts.

The URDF's cylinder and two spheres per capsule are exactly the spec capsule, so on random
seeded configurations among random spheres and boxes (the floor and self-collision included,
with the spec's excluded pairs removed in code: URDF cannot say them) the verdicts must be the
same, and the clearances agree to Coal's distance tolerance.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from redarm_gym.collision import Box, CollisionChecker, Sphere
from redarm_gym.collision.obstacles import random_workspace_shapes
from redarm_gym.robot import RedArm, srdf
from redarm_gym.robot.description import ALL_LINKS
from redarm_gym.robot.generated import ASSETS_DIR
from redarm_gym.robot.spec import FLOOR_EXCLUDED, SELF_COLLISION_EXCLUDED

pin = pytest.importorskip("pinocchio", reason="Pinocchio (pip package `pin`, dev extra) missing")
coal = pytest.importorskip("coal", reason="Coal (pip package `coal`, dev extra) missing")

N_SCENES = 25
CONFIGS_PER_SCENE = 240  # 6,000 configurations in all
SEED = 1_000_014  # reported figures use seeds >= 1,000,000
GJK_TOLERANCE = 1e-10  # [m] Coal's default (1e-6) leaves GJK distances ~1e-6 m off
DISTANCE_TOLERANCE = 1e-8  # [m]
SRDF_PATH = ASSETS_DIR / srdf.FILE_NAME


def _arm_pairs(geom_model: pin.GeometryModel) -> set[tuple[int, int]]:
    return {(p.first, p.second) for p in geom_model.collisionPairs}


class PinocchioScene:
    """The standard URDF's kinematics and collision model with obstacles and the floor z = 0.

    Collision pairs: arm geometries of different links whose link pair is not in
    ``spec.SELF_COLLISION_EXCLUDED`` (the spec link index is the geometry's parent joint),
    every arm geometry against every obstacle, and links not in ``spec.FLOOR_EXCLUDED``
    against the floor.
    """

    def __init__(self, arm: RedArm, obstacles: list[Sphere | Box]) -> None:
        self.model, self.geom_model, _ = pin.buildModelsFromUrdf(str(arm.urdf_path()))
        gm = self.geom_model
        gm.addAllCollisionPairs()
        for k in reversed(range(len(gm.collisionPairs))):
            pair = gm.collisionPairs[k]
            a, b = sorted((gm.geometryObjects[pair.first].parentJoint,
                           gm.geometryObjects[pair.second].parentJoint))
            if a == b or (a, b) in SELF_COLLISION_EXCLUDED:
                gm.removeCollisionPair(pair)
        self.self_pairs = _arm_pairs(gm)  # (geometry, geometry) indices, self-collision only
        n_arm = gm.ngeoms
        for i, ob in enumerate(obstacles):
            if isinstance(ob, Sphere):
                geometry, placement = coal.Sphere(ob.radius), pin.SE3(np.eye(3), ob.center)
            else:
                geometry = coal.Box(*(2.0 * ob.half_extents))
                placement = pin.SE3(np.asarray(ob.rotation), ob.center)
            new = gm.addGeometryObject(pin.GeometryObject(f"obstacle_{i}", 0, placement, geometry))
            for g in range(n_arm):
                gm.addCollisionPair(pin.CollisionPair(g, new))
        floor = gm.addGeometryObject(pin.GeometryObject(
            "floor", 0, pin.SE3.Identity(), coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0)))
        for g in range(n_arm):
            if gm.geometryObjects[g].parentJoint not in FLOOR_EXCLUDED:
                gm.addCollisionPair(pin.CollisionPair(g, floor))
        self.data = self.model.createData()
        self.geom_data = pin.GeometryData(gm)
        for request in (*self.geom_data.collisionRequests, *self.geom_data.distanceRequests):
            request.gjk_tolerance = GJK_TOLERANCE

    def in_collision(self, q: np.ndarray) -> bool:
        return bool(pin.computeCollisions(self.model, self.data, self.geom_model,
                                          self.geom_data, q, False))

    def clearance(self, q: np.ndarray) -> float:
        """Smallest distance of the collision pairs [m] (meaningful when none collide)."""
        pin.computeDistances(self.model, self.data, self.geom_model, self.geom_data, q)
        return min(r.min_distance for r in self.geom_data.distanceResults)


def test_every_collision_geometry_loads(arm: RedArm, capfd: pytest.CaptureFixture) -> None:
    """Three geometries per spec capsule, each on the joint of its link; urdfdom says nothing
    (it prints its parse errors, e.g. of an unknown ``<capsule>``, and carries on)."""
    _, geom_model, _ = pin.buildModelsFromUrdf(str(arm.urdf_path()))
    assert capfd.readouterr() == ("", "")
    expected = [i for i, link in enumerate(ALL_LINKS) for _ in link.capsules for _ in range(3)]
    assert [g.parentJoint for g in geom_model.geometryObjects] == expected
    kinds = sorted({type(g.geometry).__name__ for g in geom_model.geometryObjects})
    assert kinds == ["Cylinder", "Sphere"]


def test_srdf_removes_the_pairs_the_spec_excludes(arm: RedArm) -> None:
    """``assets/redarm.srdf`` read by Pinocchio leaves the self-collision pairs checked here."""
    model, geom_model, _ = pin.buildModelsFromUrdf(str(arm.urdf_path()))
    geom_model.addAllCollisionPairs()
    pin.removeCollisionPairs(model, geom_model, str(SRDF_PATH))
    assert _arm_pairs(geom_model) == PinocchioScene(arm, []).self_pairs
    pin.loadReferenceConfigurations(model, str(SRDF_PATH))
    np.testing.assert_array_equal(model.referenceConfigurations["home"], arm.q_home)


@pytest.fixture(scope="module")
def comparison(arm: RedArm) -> dict[str, np.ndarray]:
    """Checker and Pinocchio verdicts and clearances in seeded random scenes."""
    rng = np.random.default_rng(SEED)
    checker = CollisionChecker(arm)
    rows: dict[str, list[np.ndarray]] = {k: [] for k in ("ours", "ours_hit", "pin", "pin_hit")}
    for _ in range(N_SCENES):
        obstacles = random_workspace_shapes(rng, arm, 3)
        scene = PinocchioScene(arm, obstacles)
        q = rng.uniform(arm.lower, arm.upper, (CONFIGS_PER_SCENE, 6))
        rows["ours"].append(checker.clearance(q, obstacles))
        rows["ours_hit"].append(checker.in_collision(q, obstacles))
        hits = np.array([scene.in_collision(qi) for qi in q])
        rows["pin_hit"].append(hits)
        rows["pin"].append(np.array([math.nan if h else scene.clearance(qi)
                                     for qi, h in zip(q, hits, strict=True)]))
    return {k: np.concatenate(v) for k, v in rows.items()}


def test_verdicts_equal_the_checker(comparison: dict[str, np.ndarray]) -> None:
    hit, ours = comparison["pin_hit"], comparison["ours_hit"]
    assert hit.size >= 5000
    assert 0.2 < hit.mean() < 0.8  # both verdicts are well represented
    np.testing.assert_array_equal(hit, ours)


def test_clearances_equal_the_checker(comparison: dict[str, np.ndarray]) -> None:
    free = ~comparison["pin_hit"]
    np.testing.assert_allclose(comparison["pin"][free], comparison["ours"][free],
                               rtol=0.0, atol=DISTANCE_TOLERANCE)


def test_self_and_floor_verdicts_equal_the_checker(arm: RedArm) -> None:
    """No obstacles: only the rare self and floor collisions, on many more configurations."""
    q = np.random.default_rng(SEED + 1).uniform(arm.lower, arm.upper, (20_000, 6))
    scene = PinocchioScene(arm, [])
    hit = np.array([scene.in_collision(qi) for qi in q])
    assert hit.sum() >= 10
    np.testing.assert_array_equal(hit, CollisionChecker(arm).in_collision(q, []))


def test_report(comparison: dict[str, np.ndarray]) -> None:
    """Prints the agreement figures (run with -s)."""
    free = ~comparison["pin_hit"]
    report = {
        "configurations": int(free.size), "seed": SEED,
        "collisions": int(comparison["pin_hit"].sum()),
        "disagreements": int((comparison["pin_hit"] != comparison["ours_hit"]).sum()),
        "max_clearance_deviation_m": float(np.abs(comparison["pin"][free]
                                                  - comparison["ours"][free]).max()),
    }
    print("\nPINOCCHIO_COAL", json.dumps(report))
    assert report["disagreements"] == 0
