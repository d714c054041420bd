"""Speed of the collision checker, printed as JSON.

1. ``in_collision`` on 100,000 random configurations against 3 obstacles (configs/s), and
   PyBullet's per-configuration check (resetJointStatesMultiDof + performCollisionDetection +
   getContactPoints, same URDF, floor, obstacles and excluded pairs) in the same run: ratio.
2. 50 obstacles: the AABB hierarchy against brute force (time and exact primitive tests), for
   obstacles near the arm (dense, most configurations collide) and spread out (sparse).
3. Single-configuration latency of ``in_collision`` / ``clearance`` (median of per-call times).
4. ``edge_in_collision`` on random short joint-space segments (time per edge).
5. The named peer, Pinocchio + Coal on the same capsules, floor, obstacles and pairs:
   ``computeCollisions`` (stop at the first) and ``computeDistances`` per configuration, their
   batch rate and single-call latency beside ours, verdicts and clearances compared.

Run: ``.venv/bin/python benchmarks/bench_collision.py [--seed 0] [--quick]``. numba kernels run
on one core; the first call of each kernel (compilation / cache load) is excluded.
"""

from __future__ import annotations

import argparse
import json
import platform
import time

import coal
import numpy as np
import pinocchio as pin
import pybullet as pb

from redarm_gym.collision import Box, CollisionChecker, Sphere
from redarm_gym.collision.obstacles import random_workspace_shapes
from redarm_gym.collision.primitives import random_shape
from redarm_gym.envs.world import quaternion_from_matrix
from redarm_gym.robot import RedArm, spec


def best_rate(fn, n: int, repeats: int = 3) -> float:
    """Best of ``repeats`` runs of fn() processing n items: items/s."""
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return n / best


def pybullet_rate(arm: RedArm, obstacles: list, q: np.ndarray,
                  ours: np.ndarray) -> tuple[float, int]:
    """PyBullet configs/s of the contact check, and how many verdicts differ from ``ours``."""
    cid = pb.connect(pb.DIRECT)
    flags = pb.URDF_USE_SELF_COLLISION | pb.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT
    robot = pb.loadURDF(str(arm.pybullet_urdf_path()), useFixedBase=True, flags=flags,
                        physicsClientId=cid)
    floor = pb.createMultiBody(0, pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=cid),
                               physicsClientId=cid)
    for a, b in spec.SELF_COLLISION_EXCLUDED:
        pb.setCollisionFilterPair(robot, robot, a - 1, b - 1, 0, physicsClientId=cid)
    for a in spec.FLOOR_EXCLUDED:
        pb.setCollisionFilterPair(robot, floor, a - 1, -1, 0, physicsClientId=cid)
    for ob in obstacles:
        if isinstance(ob, Sphere):
            shape = pb.createCollisionShape(pb.GEOM_SPHERE, radius=ob.radius, physicsClientId=cid)
            orn = (0.0, 0.0, 0.0, 1.0)
        else:
            shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=ob.half_extents.tolist(),
                                            physicsClientId=cid)
            orn = quaternion_from_matrix(ob.rotation)
        body = pb.createMultiBody(0, shape, basePosition=ob.center.tolist(), baseOrientation=orn,
                                  physicsClientId=cid)
        pb.changeDynamics(body, -1, collisionMargin=0.0, physicsClientId=cid)
        pb.setCollisionFilterPair(floor, body, -1, -1, 0, physicsClientId=cid)
    joints = list(range(6))
    zeros = [[0.0]] * 6
    targets = [[[float(x)] for x in row] for row in q]
    verdict = np.empty(len(q), dtype=bool)
    t0 = time.perf_counter()
    for k, tgt in enumerate(targets):
        pb.resetJointStatesMultiDof(robot, joints, tgt, zeros, physicsClientId=cid)
        pb.performCollisionDetection(physicsClientId=cid)
        verdict[k] = any(c[8] < 0.0 for c in pb.getContactPoints(bodyA=robot,
                                                                 physicsClientId=cid))
    rate = len(q) / (time.perf_counter() - t0)
    pb.disconnect(cid)
    return rate, int((verdict != ours).sum())


def pinocchio_model(arm: RedArm, checker: CollisionChecker, obstacles: list
                    ) -> tuple[pin.Model, pin.GeometryModel]:
    """Pinocchio model of the URDF (its joint frames are the DH frames) and a Coal geometry
    model with the checker's capsules, the floor half-space, the obstacles and the checker's
    pairs: self pairs, floor pairs, every capsule against every obstacle."""
    model = pin.buildModelFromUrdf(str(arm.urdf_path()))
    geom = pin.GeometryModel()
    g = checker.geometry
    for c in range(g.n_capsules):
        p0, p1 = g.p0[c], g.p1[c]
        axis = p1 - p0
        length = float(np.linalg.norm(axis))
        z = axis / length
        x = np.cross(z, (1.0, 0.0, 0.0) if abs(z[0]) < 0.9 else (0.0, 1.0, 0.0))
        x /= np.linalg.norm(x)
        rot = np.column_stack([x, np.cross(z, x), z])
        joint = int(g.link[c])  # pinocchio joint i moves DH frame {i}; 0 = the fixed base
        geom.addGeometryObject(pin.GeometryObject(
            f"capsule{c}", joint, pin.SE3(rot, 0.5 * (p0 + p1)),
            coal.Capsule(float(g.radius[c]), length)))
    floor = geom.addGeometryObject(pin.GeometryObject(
        "floor", 0, pin.SE3.Identity(), coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0)))
    first = geom.ngeoms
    for ob in obstacles:
        if isinstance(ob, Sphere):
            shape, rot = coal.Sphere(ob.radius), np.eye(3)
        else:
            shape, rot = coal.Box(*(2.0 * ob.half_extents)), ob.rotation
        geom.addGeometryObject(pin.GeometryObject(f"obstacle{geom.ngeoms}", 0,
                                                  pin.SE3(rot, ob.center.copy()), shape))
    for a, b in g.self_pairs:
        geom.addCollisionPair(pin.CollisionPair(int(a), int(b)))
    for c in g.floor_capsules:
        geom.addCollisionPair(pin.CollisionPair(int(c), floor))
    for c in range(g.n_capsules):
        for o in range(first, geom.ngeoms):
            geom.addCollisionPair(pin.CollisionPair(c, o))
    return model, geom


def pinocchio_peer(arm: RedArm, checker: CollisionChecker, obstacles: list, q: np.ndarray,
                   n_single: int) -> dict:
    """Pinocchio + Coal against ``checker`` on the same configurations ``q`` (N, 6)."""
    model, geom = pinocchio_model(arm, checker, obstacles)
    data, gdata = model.createData(), geom.createData()
    n = len(q)
    hit = np.empty(n, dtype=bool)
    t0 = time.perf_counter()
    for k in range(n):
        hit[k] = pin.computeCollisions(model, data, geom, gdata, q[k], True)
    collide_rate = n / (time.perf_counter() - t0)
    dist = np.empty(n)
    t0 = time.perf_counter()
    for k in range(n):
        pin.computeDistances(model, data, geom, gdata, q[k])
        dist[k] = min(r.min_distance for r in gdata.distanceResults)
    distance_rate = n / (time.perf_counter() - t0)
    ours_hit = checker.in_collision(q, obstacles)
    ours_clear = checker.clearance(q, obstacles)
    free = (dist > 0) & (ours_clear > 0)
    lat: dict = {}
    for name, call in (("computeCollisions", lambda qk: pin.computeCollisions(
            model, data, geom, gdata, qk, True)),
            ("computeDistances", lambda qk: pin.computeDistances(model, data, geom, gdata, qk))):
        times = np.empty(n_single)
        for k in range(n_single):
            qk = q[k]
            t1 = time.perf_counter()
            call(qk)
            times[k] = time.perf_counter() - t1
        lat[name] = {"median_us": float(np.median(times) * 1e6),
                     "p90_us": float(np.percentile(times, 90) * 1e6)}
    return {
        "configurations": n, "collision_pairs": len(geom.collisionPairs),
        "computeCollisions_configs_per_s": collide_rate,
        "computeDistances_configs_per_s": distance_rate,
        "single_configuration": lat,
        "verdicts_differing": int((hit != ours_hit).sum()),
        "max_clearance_difference_m_where_both_free": float(
            np.abs(dist[free] - ours_clear[free]).max()) if free.any() else None,
    }


def sparse_scene(rng: np.random.Generator, n: int) -> list[Sphere | Box]:
    """``n`` spheres/boxes of size 0.2-0.6 m spread uniformly over [-9, 9] x [-9, 9] x [0, 9] m."""
    centers = rng.uniform((-9.0, -9.0, 0.0), (9.0, 9.0, 9.0), (n, 3))
    return [random_shape(rng, c, rng.uniform(0.2, 0.6)) for c in centers]


def hierarchy_vs_brute(checker: CollisionChecker, brute: CollisionChecker, obstacles: list,
                       q: np.ndarray) -> dict:
    """Rates, exact-test counts and agreement of the hierarchy and brute force on ``q``."""
    n = len(q)
    out: dict = {"configurations": n, "obstacles": len(obstacles),
                 "collision_fraction": float(checker.in_collision(q, obstacles).mean())}
    for query in ("in_collision", "clearance"):
        a, b = getattr(checker, query), getattr(brute, query)
        b(q[:10], obstacles)
        t_prim, b_prim = checker.n_primitive_tests, brute.n_primitive_tests
        same = bool(np.array_equal(a(q, obstacles), b(q, obstacles)))
        tests_tree = checker.n_primitive_tests - t_prim
        tests_brute = brute.n_primitive_tests - b_prim
        r_tree = best_rate(lambda a=a: a(q, obstacles), n)
        r_brute = best_rate(lambda b=b: b(q, obstacles), n)
        out[query] = {
            "hierarchy_configs_per_s": r_tree, "brute_force_configs_per_s": r_brute,
            "speed_up": r_tree / r_brute, "primitive_tests_hierarchy": tests_tree,
            "primitive_tests_brute_force": tests_brute,
            "pruning_ratio": tests_tree / tests_brute, "identical_answers": same,
        }
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--quick", action="store_true", help="10x fewer configurations")
    args = parser.parse_args()
    scale = 10 if args.quick else 1
    rng = np.random.default_rng(args.seed)
    arm = RedArm()
    checker = CollisionChecker(arm)
    brute = CollisionChecker(arm, use_hierarchy=False)
    report: dict = {"seed": args.seed, "machine": platform.processor() or platform.machine(),
                    "note": "numba kernels single-threaded; PyBullet in the same process"}

    # 1. batch against 3 obstacles, and PyBullet
    obs3 = random_workspace_shapes(rng, arm, 3)
    n = 100_000 // scale
    q = rng.uniform(arm.lower, arm.upper, (n, 6))
    checker.in_collision(q[:10], obs3)  # compile / load cache
    checker.clearance(q[:10], obs3)
    hits = checker.in_collision(q, obs3)
    rate = best_rate(lambda: checker.in_collision(q, obs3), n)
    t_cpu = time.process_time()
    checker.in_collision(q, obs3)
    cpu_rate = n / (time.process_time() - t_cpu)  # less sensitive to a busy machine
    n_pb = 20_000 // scale
    pb_rate, pb_disagree = pybullet_rate(arm, obs3, q[:n_pb], hits[:n_pb])
    report["batch_3_obstacles"] = {
        "configurations": n, "collision_fraction": float(hits.mean()),
        "in_collision_configs_per_s": rate, "in_collision_configs_per_cpu_s": cpu_rate,
        "clearance_configs_per_s": best_rate(lambda: checker.clearance(q, obs3), n),
        "pybullet_configs_per_s": pb_rate, "pybullet_configurations": n_pb,
        "ratio_to_pybullet": rate / pb_rate, "verdicts_differing_from_pybullet": pb_disagree,
    }

    # 2. 50 obstacles: hierarchy vs brute force, near the arm (dense) and spread out (sparse)
    n50 = 20_000 // scale
    q50 = rng.uniform(arm.lower, arm.upper, (n50, 6))
    dense = random_workspace_shapes(rng, arm, 50)
    report["hierarchy_50_obstacles"] = hierarchy_vs_brute(checker, brute, dense, q50)
    report["hierarchy_50_obstacles_sparse"] = hierarchy_vs_brute(
        checker, brute, sparse_scene(rng, 50), q50)

    # 3. single-configuration latency
    lat: dict = {}
    m = 20_000 // scale
    for query in ("in_collision", "clearance"):
        fn = getattr(checker, query)
        times = np.empty(m)
        for k in range(m):
            qk = q[k]
            t0 = time.perf_counter()
            fn(qk, obs3)
            times[k] = time.perf_counter() - t0
        lat[query] = {"median_us": float(np.median(times) * 1e6),
                      "p90_us": float(np.percentile(times, 90) * 1e6)}
    report["single_configuration_3_obstacles"] = lat

    # 4. conservative edge checks (random joint steps of 5 % of the range)
    n_edges = 500 // scale
    steps = rng.normal(scale=0.05, size=(n_edges, 6)) * (arm.upper - arm.lower)
    starts = q[:n_edges]
    ends = np.clip(starts + steps, arm.lower, arm.upper)
    checker.edge_in_collision(starts[0], ends[0], obs3)  # compile / load cache
    checks0 = checker.n_checks
    per_edge = np.empty(n_edges)
    blocked = []
    for k, (a, b) in enumerate(zip(starts, ends, strict=True)):
        t0 = time.perf_counter()
        blocked.append(checker.edge_in_collision(a, b, obs3))
        per_edge[k] = time.perf_counter() - t0
    report["edge_check_3_obstacles"] = {
        "edges": n_edges, "us_per_edge": float(per_edge.mean() * 1e6),
        "median_us_per_edge": float(np.median(per_edge) * 1e6),
        "configurations_per_edge": (checker.n_checks - checks0) / n_edges,
        "blocked_fraction": float(np.mean(blocked)),
    }

    # 5. Pinocchio + Coal on the same geometry, and the ratios of ours to theirs
    n_pin = 20_000 // scale
    peer = pinocchio_peer(arm, checker, obs3, q[:n_pin], m)
    peer["ratio_in_collision_batch_to_computeCollisions"] = (
        rate / peer["computeCollisions_configs_per_s"])
    peer["ratio_computeCollisions_to_in_collision_single"] = (
        peer["single_configuration"]["computeCollisions"]["median_us"]
        / lat["in_collision"]["median_us"])
    peer["ratio_computeDistances_to_clearance_single"] = (
        peer["single_configuration"]["computeDistances"]["median_us"]
        / lat["clearance"]["median_us"])
    report["pinocchio_coal_3_obstacles"] = peer
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
