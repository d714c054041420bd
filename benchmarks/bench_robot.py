"""Speed of the robot model, with Pinocchio and PyBullet measured in the same run; prints JSON.

    .venv/bin/python benchmarks/bench_robot.py [--n 100000] [--n-peer 20000] [--seed 1000000]

Figures, one thread. Single configuration (median over ``--repeats`` blocks of ``--calls``
calls, mean per call [us]): ``fk``, ``jacobian``, ``inverse_dynamics``, ``ik`` of a pose and of
a position, beside ``pinocchio.forwardKinematics``, ``pinocchio.computeFrameJacobian`` (tool
frame, LOCAL_WORLD_ALIGNED: the same quantity as ``jacobian``) and ``pinocchio.rnea`` on the
project's URDF. Batched (best of ``--repeats`` runs): FK of all six DH frames [configs/s],
``jacobian`` [configs/s], closed-form ``ik`` [targets/s], ``inverse_dynamics`` [evaluations/s],
beside a Python loop over ``pinocchio.forwardKinematics`` / ``pinocchio.rnea`` (one call per
configuration, the way a Pinocchio user batches) and over PyBullet's FK / inverse dynamics.
Pinocchio's FK and RNEA are compared with ours on the first ``--n-check`` configurations.

Targets: issue 15 (single ``fk`` <= 1 us, ``jacobian`` <= 2 us, ``inverse_dynamics`` <= 2 us and
<= 2x ``pinocchio.rnea``, ``ik`` <= 5 us; batched FK >= 5x and RNEA >= 8x Pinocchio's loop) and
issue 2 (FK >= 2 M/s, IK >= 100 k/s, inverse dynamics >= 500 k/s).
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
import pinocchio as pin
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


def pinocchio_figures(arm: RedArm, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, *,
                      n_check: int, calls: int, repeats: int) -> dict[str, float]:
    """Pinocchio on the URDF: single-call latencies [us], per-call loop rates [1/s], and the
    largest difference to ours (FK [m], RNEA relative to each joint's largest |tau|)."""
    model = pin.buildModelFromUrdf(str(arm.urdf_path()))
    data = model.createData()
    tool = model.getFrameId("tool")
    rows = list(zip(q, qd, qdd, strict=True))
    q0, qd0, qdd0 = rows[0]

    def fk_loop() -> None:
        for a, _, _ in rows:
            pin.forwardKinematics(model, data, a)

    def rnea_loop() -> None:
        for a, b, c in rows:
            pin.rnea(model, data, a, b, c)

    fk_err, tau = 0.0, []
    for a, b, c in rows[:n_check]:
        pin.forwardKinematics(model, data, a)
        ours = arm.link_poses(a)
        fk_err = max(fk_err, max(float(np.abs(data.oMi[i + 1].homogeneous - ours[i]).max())
                                 for i in range(6)))
        tau.append(pin.rnea(model, data, a, b, c).copy())
    tau = np.asarray(tau)
    ours_tau = arm.inverse_dynamics(q[:n_check], qd[:n_check], qdd[:n_check])
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    return {
        "fk_single_latency_us": single_latency_us(
            lambda: pin.forwardKinematics(model, data, q0), calls, repeats),
        "jacobian_single_latency_us": single_latency_us(
            lambda: pin.computeFrameJacobian(model, data, q0, tool, lwa), calls, repeats),
        "rnea_single_latency_us": single_latency_us(
            lambda: pin.rnea(model, data, q0, qd0, qdd0), calls, repeats),
        "fk_loop_configs_per_s": len(rows) / best_time(fk_loop, repeats),
        "rnea_loop_calls_per_s": len(rows) / best_time(rnea_loop, repeats),
        "fk_max_abs_diff_m": fk_err,
        "rnea_max_rel_diff": float(np.max(np.abs(ours_tau - tau) / np.abs(tau).max(axis=0))),
    }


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
    parser.add_argument("--n-peer", type=int, default=20_000,
                        help="configurations of the Pinocchio loops")
    parser.add_argument("--n-pybullet", type=int, default=3_000, help="PyBullet calls per run")
    parser.add_argument("--n-check", type=int, default=1_000,
                        help="configurations compared with Pinocchio")
    parser.add_argument("--calls", type=int, default=5_000, help="calls per latency block")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seed", type=int, default=1_000_000)
    args = parser.parse_args()

    arm = RedArm()
    rng = np.random.default_rng(args.seed)
    q = rng.uniform(arm.lower, arm.upper, (args.n, 6))
    qd = rng.uniform(-1.0, 1.0, (args.n, 6)) * arm.max_velocity
    qdd = rng.uniform(-1.0, 1.0, (args.n, 6)) * arm.max_acceleration
    poses = arm.fk(q)
    positions = poses[:, :3, 3].copy()
    q0, qd0, qdd0, pose0, position0 = q[0], qd[0], qdd[0], poses[0], positions[0]
    calls, repeats = args.calls, args.repeats

    ours = {
        "fk_single_latency_us": single_latency_us(lambda: arm.fk(q0), calls, repeats),
        "jacobian_single_latency_us": single_latency_us(lambda: arm.jacobian(q0), calls,
                                                        repeats),
        "inverse_dynamics_single_latency_us": single_latency_us(
            lambda: arm.inverse_dynamics(q0, qd0, qdd0), calls, repeats),
        "ik_pose_single_latency_us": single_latency_us(lambda: arm.ik(pose0), calls, repeats),
        "ik_position_single_latency_us": single_latency_us(lambda: arm.ik(position0), calls,
                                                           repeats),
        "fk_all_frames_configs_per_s": args.n / best_time(lambda: arm.link_poses(q), repeats),
        "jacobian_configs_per_s": args.n / best_time(lambda: arm.jacobian(q), repeats),
        "ik_pose_targets_per_s": args.n / best_time(lambda: arm.ik(poses), repeats),
        "ik_position_targets_per_s": args.n / best_time(lambda: arm.ik(positions), repeats),
        "inverse_dynamics_evals_per_s": args.n / best_time(
            lambda: arm.inverse_dynamics(q, qd, qdd), repeats),
    }
    m = args.n_peer
    peer = pinocchio_figures(arm, q[:m], qd[:m], qdd[:m], n_check=args.n_check, calls=calls,
                             repeats=repeats)
    pb_fk_rate, pb_id_rate = pybullet_rates(arm, q[:args.n_pybullet], qd[:args.n_pybullet],
                                            qdd[:args.n_pybullet], repeats)

    def rounded(d: dict[str, float]) -> dict[str, float]:
        return {k: (round(v) if v >= 1000 else float(f"{v:.3g}")) for k, v in d.items()}

    print(json.dumps({
        "benchmark": "robot",
        "seed": args.seed,
        "n": args.n,
        "n_peer": m,
        "n_pybullet": args.n_pybullet,
        "calls": calls,
        "repeats": repeats,
        "machine": {"cpu_count": os.cpu_count(), "load_average_1min": os.getloadavg()[0],
                    "python": platform.python_version(), "numpy": np.__version__,
                    "pinocchio": pin.__version__},
        "redarm": rounded(ours),
        "pinocchio": rounded(peer),
        "pybullet": rounded({"fk_configs_per_s": pb_fk_rate,
                             "inverse_dynamics_calls_per_s": pb_id_rate}),
        "ratios": {
            "fk_single_to_pinocchio": round(ours["fk_single_latency_us"]
                                            / peer["fk_single_latency_us"], 2),
            "jacobian_single_to_pinocchio": round(ours["jacobian_single_latency_us"]
                                                  / peer["jacobian_single_latency_us"], 2),
            "inverse_dynamics_single_to_pinocchio": round(
                ours["inverse_dynamics_single_latency_us"] / peer["rnea_single_latency_us"], 2),
            "fk_batched_over_pinocchio_loop": round(ours["fk_all_frames_configs_per_s"]
                                                    / peer["fk_loop_configs_per_s"], 1),
            "inverse_dynamics_batched_over_pinocchio_loop": round(
                ours["inverse_dynamics_evals_per_s"] / peer["rnea_loop_calls_per_s"], 1),
            "fk_batched_over_pybullet": round(ours["fk_all_frames_configs_per_s"] / pb_fk_rate, 1),
            "inverse_dynamics_batched_over_pybullet": round(
                ours["inverse_dynamics_evals_per_s"] / pb_id_rate, 1),
        },
        "targets": {
            "fk_single_latency_us": 1.0, "jacobian_single_latency_us": 2.0,
            "inverse_dynamics_single_latency_us": 2.0, "inverse_dynamics_single_to_pinocchio": 2.0,
            "ik_single_latency_us": 5.0, "fk_batched_over_pinocchio_loop": 5.0,
            "inverse_dynamics_batched_over_pinocchio_loop": 8.0,
            "fk_all_frames_configs_per_s": 2_000_000, "ik_targets_per_s": 100_000,
            "inverse_dynamics_evals_per_s": 500_000,
        },
    }, indent=2))


if __name__ == "__main__":
    main()
