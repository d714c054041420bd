"""Speed of the robot model, with PyBullet measured in the same run; prints JSON to stdout.

    .venv/bin/python benchmarks/bench_robot.py [--n 100000] [--n-pybullet 3000] [--seed 0]

Figures (best of ``--repeats`` runs, one thread): batched FK of all six DH frames [configs/s]
and PyBullet FK (resetJointStatesMultiDof + getLinkStates with computeForwardKinematics) on the
same URDF; single-configuration ``fk`` latency [us]; batched closed-form ``ik`` (poses and
positions) [targets/s]; batched ``inverse_dynamics`` [evaluations/s] and
``pybullet.calculateInverseDynamics`` [calls/s]. Targets of issue 2: FK >= 2 M/s, single FK
<= 10 us, IK >= 100 k/s, inverse dynamics >= 500 k/s.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core: before numpy loads its BLAS
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import argparse
import json
import platform
import time
from collections.abc import Callable

import numpy as np
import pybullet

from redarm_gym.robot import RedArm


def best_time(fn: Callable[[], object], repeats: int) -> float:
    """Smallest wall time [s] of ``repeats`` calls of fn (after one warm-up call)."""
    fn()
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def single_latency_us(fn: Callable[[], object], calls: int, repeats: int) -> float:
    """Median over ``repeats`` blocks of the mean time per call [us]."""
    fn()
    blocks = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        blocks.append((time.perf_counter() - t0) / calls * 1e6)
    return float(np.median(blocks))


def pybullet_rates(arm: RedArm, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, repeats: int
                   ) -> tuple[float, float]:
    """PyBullet FK [configs/s] and inverse dynamics [calls/s] on the URDF, DIRECT mode."""
    cid = pybullet.connect(pybullet.DIRECT)
    try:
        body = pybullet.loadURDF(str(arm.pybullet_urdf_path()), useFixedBase=True,
                                 flags=pybullet.URDF_USE_INERTIA_FROM_FILE, physicsClientId=cid)
        pybullet.setGravity(0.0, 0.0, -9.81, physicsClientId=cid)
        joints = list(range(pybullet.getNumJoints(body, physicsClientId=cid)))
        q_rows = [[[v] for v in row] for row in q.tolist()]

        def fk_all() -> None:
            for row in q_rows:
                pybullet.resetJointStatesMultiDof(body, joints, row, physicsClientId=cid)
                pybullet.getLinkStates(body, joints, computeForwardKinematics=True,
                                       physicsClientId=cid)

        rows = list(zip(q.tolist(), qd.tolist(), qdd.tolist(), strict=True))

        def id_all() -> None:
            for a, b, c in rows:
                pybullet.calculateInverseDynamics(body, a, b, c, physicsClientId=cid)

        return len(q) / best_time(fk_all, repeats), len(q) / best_time(id_all, repeats)
    finally:
        pybullet.disconnect(cid)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100_000, help="batch size")
    parser.add_argument("--n-pybullet", type=int, default=3_000, help="PyBullet calls per run")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    arm = RedArm()
    rng = np.random.default_rng(args.seed)
    q = rng.uniform(arm.lower, arm.upper, (args.n, 6))
    qd = rng.uniform(-1.0, 1.0, (args.n, 6)) * arm.max_velocity
    qdd = rng.uniform(-1.0, 1.0, (args.n, 6)) * arm.max_acceleration
    poses = arm.fk(q)
    positions = poses[:, :3, 3].copy()

    fk_rate = args.n / best_time(lambda: arm.link_poses(q), args.repeats)
    fk_single = single_latency_us(lambda: arm.fk(q[0]), 20_000, args.repeats)
    ik_pose_rate = args.n / best_time(lambda: arm.ik(poses), args.repeats)
    ik_pos_rate = args.n / best_time(lambda: arm.ik(positions), args.repeats)
    ik_single = single_latency_us(lambda: arm.ik(poses[0]), 2_000, args.repeats)
    id_rate = args.n / best_time(lambda: arm.inverse_dynamics(q, qd, qdd), args.repeats)
    m = args.n_pybullet
    pb_fk_rate, pb_id_rate = pybullet_rates(arm, q[:m], qd[:m], qdd[:m], args.repeats)

    print(json.dumps({
        "benchmark": "robot",
        "seed": args.seed,
        "n": args.n,
        "n_pybullet": m,
        "repeats": args.repeats,
        "machine": {"cpu_count": os.cpu_count(), "load_average_1min": os.getloadavg()[0],
                    "python": platform.python_version(), "numpy": np.__version__},
        "fk_all_frames_configs_per_s": round(fk_rate),
        "pybullet_fk_configs_per_s": round(pb_fk_rate),
        "fk_ratio_to_pybullet": round(fk_rate / pb_fk_rate, 1),
        "fk_single_latency_us": round(fk_single, 2),
        "ik_pose_targets_per_s": round(ik_pose_rate),
        "ik_position_targets_per_s": round(ik_pos_rate),
        "ik_single_latency_us": round(ik_single, 1),
        "inverse_dynamics_evals_per_s": round(id_rate),
        "pybullet_inverse_dynamics_calls_per_s": round(pb_id_rate),
        "inverse_dynamics_ratio_to_pybullet": round(id_rate / pb_id_rate, 1),
        "targets": {"fk_all_frames_configs_per_s": 2_000_000, "fk_single_latency_us": 10,
                    "ik_targets_per_s": 100_000, "inverse_dynamics_evals_per_s": 500_000},
    }, indent=2))


if __name__ == "__main__":
    main()
