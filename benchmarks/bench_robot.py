"""Speed of the robot model, with Pinocchio and PyBullet measured in the same run; prints JSON.

    .venv/bin/python benchmarks/bench_robot.py [--n 100000] [--n-peer 20000] [--seed 1000000]

Figures, one thread. Single configuration [us per call]: ``fk``, ``jacobian``,
``inverse_dynamics``, ``ik`` of a pose and of a position, beside ``pinocchio.forwardKinematics``,
``pinocchio.computeFrameJacobian`` (tool frame, LOCAL_WORLD_ALIGNED: the same quantity as
``jacobian``) and ``pinocchio.rnea`` on the project's URDF. Batched [configurations/s]: FK of all
six DH frames (``link_poses``) and of the tool frame (``fk``), ``jacobian``, closed-form ``ik``,
``inverse_dynamics``, beside a Python loop over ``pinocchio.forwardKinematics`` /
``pinocchio.rnea`` (one call per configuration, the way a Pinocchio user batches) and over
PyBullet's FK / inverse dynamics. Every timed thing runs in turn, round after round
(``--repeats`` rounds; single calls in blocks of ``--calls``), so ours and the peers see the same
load: single-call figures are the median block, batched ones the best round. Times are the
thread's CPU time by default (``--clock cpu``: a block preempted on a shared machine does not
count the other processes' turns), or elapsed time (``--clock wall``). Pinocchio's FK
and RNEA are compared with ours on the first ``--n-check`` configurations.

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
from collections.abc import Callable, Iterator
from contextlib import contextmanager

import numpy as np
import pinocchio as pin
import pybullet

from redarm_gym.robot import RedArm

Timed = dict[str, Callable[[], object]]


def round_robin(single: Timed, batched: Timed, calls: int, repeats: int, clock: Callable[[], float]
                ) -> tuple[dict[str, float], dict[str, float]]:
    """Per round: a block of ``calls`` calls of each single-call function, then one call of each
    batched one, timed by ``clock`` [s]. Returns the median block's time per call [us] and the
    best time of each batched call [s]."""
    for fn in (*single.values(), *batched.values()):
        fn()  # warm-up (compilation, caches)
    blocks: dict[str, list[float]] = {k: [] for k in single}
    best = dict.fromkeys(batched, float("inf"))
    for _ in range(repeats):
        for name, fn in single.items():
            t0 = clock()
            for _ in range(calls):
                fn()
            blocks[name].append((clock() - t0) / calls * 1e6)
        for name, fn in batched.items():
            t0 = clock()
            fn()
            best[name] = min(best[name], clock() - t0)
    return {k: float(np.median(v)) for k, v in blocks.items()}, best


def pinocchio_calls(arm: RedArm, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, n_check: int
                    ) -> tuple[Timed, Timed, dict[str, float]]:
    """Pinocchio on the URDF: single calls, per-call loops over the rows, and the largest
    difference to ours on n_check rows (FK [m], RNEA relative to each joint's largest |tau|)."""
    model = pin.buildModelFromUrdf(str(arm.urdf_path()))
    data = model.createData()
    tool = model.getFrameId("tool")
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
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
    single = {
        "pin_fk": lambda: pin.forwardKinematics(model, data, q0),
        "pin_jacobian": lambda: pin.computeFrameJacobian(model, data, q0, tool, lwa),
        "pin_rnea": lambda: pin.rnea(model, data, q0, qd0, qdd0),
    }
    checks = {"fk_max_abs_diff_m": fk_err,
              "rnea_max_rel_diff": float(np.max(np.abs(ours_tau - tau) / np.abs(tau).max(axis=0)))}
    return single, {"pin_fk_loop": fk_loop, "pin_rnea_loop": rnea_loop}, checks


@contextmanager
def pybullet_loops(arm: RedArm, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray
                   ) -> Iterator[Timed]:
    """PyBullet FK and inverse dynamics loops over the rows, on the URDF, DIRECT mode."""
    cid = pybullet.connect(pybullet.DIRECT)
    try:
        body = pybullet.loadURDF(str(arm.pybullet_urdf_path()), useFixedBase=True,
                                 flags=pybullet.URDF_USE_INERTIA_FROM_FILE, physicsClientId=cid)
        pybullet.setGravity(0.0, 0.0, -9.81, physicsClientId=cid)
        joints = list(range(pybullet.getNumJoints(body, physicsClientId=cid)))
        q_rows = [[[v] for v in row] for row in q.tolist()]
        rows = list(zip(q.tolist(), qd.tolist(), qdd.tolist(), strict=True))

        def fk_all() -> None:
            for row in q_rows:
                pybullet.resetJointStatesMultiDof(body, joints, row, physicsClientId=cid)
                pybullet.getLinkStates(body, joints, computeForwardKinematics=True,
                                       physicsClientId=cid)

        def id_all() -> None:
            for a, b, c in rows:
                pybullet.calculateInverseDynamics(body, a, b, c, physicsClientId=cid)

        yield {"pybullet_fk_loop": fk_all, "pybullet_inverse_dynamics_loop": id_all}
    finally:
        pybullet.disconnect(cid)


def rounded(d: dict[str, float]) -> dict[str, float]:
    """Rates to integers, latencies and ratios to three significant digits."""
    return {k: (round(v) if v >= 1000 else float(f"{v:.3g}")) for k, v in d.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100_000, help="batch size")
    parser.add_argument("--n-peer", type=int, default=20_000,
                        help="configurations of the Pinocchio loops")
    parser.add_argument("--n-pybullet", type=int, default=3_000, help="PyBullet calls per run")
    parser.add_argument("--n-check", type=int, default=1_000,
                        help="configurations compared with Pinocchio")
    parser.add_argument("--calls", type=int, default=2_000, help="calls per latency block")
    parser.add_argument("--repeats", type=int, default=9, help="rounds")
    parser.add_argument("--seed", type=int, default=1_000_000)
    parser.add_argument("--clock", choices=("cpu", "wall"), default="cpu",
                        help="cpu: the thread's CPU time (robust on a shared, loaded machine); "
                             "wall: elapsed time")
    args = parser.parse_args()
    clock = time.thread_time if args.clock == "cpu" else time.perf_counter

    arm = RedArm()
    rng = np.random.default_rng(args.seed)
    q = rng.uniform(arm.lower, arm.upper, (args.n, 6))
    qd = rng.uniform(-1.0, 1.0, (args.n, 6)) * arm.max_velocity
    qdd = rng.uniform(-1.0, 1.0, (args.n, 6)) * arm.max_acceleration
    poses = arm.fk(q)
    positions = poses[:, :3, 3].copy()
    q0, qd0, qdd0, pose0, position0 = q[0], qd[0], qdd[0], poses[0], positions[0]
    m, mb = args.n_peer, args.n_pybullet

    single: Timed = {
        "fk": lambda: arm.fk(q0),
        "jacobian": lambda: arm.jacobian(q0),
        "inverse_dynamics": lambda: arm.inverse_dynamics(q0, qd0, qdd0),
        "ik_pose": lambda: arm.ik(pose0),
        "ik_position": lambda: arm.ik(position0),
    }
    batched: Timed = {
        "fk_all_frames": lambda: arm.link_poses(q),
        "fk": lambda: arm.fk(q),
        "jacobian": lambda: arm.jacobian(q),
        "ik_pose": lambda: arm.ik(poses),
        "ik_position": lambda: arm.ik(positions),
        "inverse_dynamics": lambda: arm.inverse_dynamics(q, qd, qdd),
    }
    counts = dict.fromkeys(batched, args.n)
    pin_single, pin_batched, checks = pinocchio_calls(arm, q[:m], qd[:m], qdd[:m], args.n_check)
    single.update(pin_single)
    batched.update(pin_batched)
    counts.update(dict.fromkeys(pin_batched, m))
    with pybullet_loops(arm, q[:mb], qd[:mb], qdd[:mb]) as pb_batched:
        batched.update(pb_batched)
        counts.update(dict.fromkeys(pb_batched, mb))
        latency, best = round_robin(single, batched, args.calls, args.repeats, clock)
    rate = {k: counts[k] / best[k] for k in batched}

    ours = {f"{k}_single_latency_us": latency[k] for k in single if not k.startswith("pin_")}
    per = {"ik_pose": "targets", "ik_position": "targets", "inverse_dynamics": "evals"}
    ours.update({f"{k}_{per.get(k, 'configs')}_per_s": rate[k] for k in batched
                 if not k.startswith(("pin_", "pybullet_"))})
    print(json.dumps({
        "benchmark": "robot",
        "seed": args.seed,
        "n": args.n,
        "n_peer": m,
        "n_pybullet": mb,
        "calls": args.calls,
        "repeats": args.repeats,
        "clock": {"cpu": "time.thread_time", "wall": "time.perf_counter"}[args.clock],
        "machine": {"cpu_count": os.cpu_count(), "load_average_1min": os.getloadavg()[0],
                    "python": platform.python_version(), "numpy": np.__version__,
                    "pinocchio": pin.__version__},
        "redarm": rounded(ours),
        "pinocchio": rounded({
            "fk_single_latency_us": latency["pin_fk"],
            "jacobian_single_latency_us": latency["pin_jacobian"],
            "rnea_single_latency_us": latency["pin_rnea"],
            "fk_loop_configs_per_s": rate["pin_fk_loop"],
            "rnea_loop_calls_per_s": rate["pin_rnea_loop"],
            **checks,
        }),
        "pybullet": rounded({"fk_configs_per_s": rate["pybullet_fk_loop"],
                             "inverse_dynamics_calls_per_s":
                                 rate["pybullet_inverse_dynamics_loop"]}),
        "ratios": rounded({
            "fk_single_to_pinocchio": latency["fk"] / latency["pin_fk"],
            "jacobian_single_to_pinocchio": latency["jacobian"] / latency["pin_jacobian"],
            "inverse_dynamics_single_to_pinocchio": latency["inverse_dynamics"]
            / latency["pin_rnea"],
            "fk_all_frames_batched_over_pinocchio_loop": rate["fk_all_frames"]
            / rate["pin_fk_loop"],
            "fk_batched_over_pinocchio_loop": rate["fk"] / rate["pin_fk_loop"],
            "inverse_dynamics_batched_over_pinocchio_loop": rate["inverse_dynamics"]
            / rate["pin_rnea_loop"],
            "fk_all_frames_batched_over_pybullet": rate["fk_all_frames"]
            / rate["pybullet_fk_loop"],
            "inverse_dynamics_batched_over_pybullet": rate["inverse_dynamics"]
            / rate["pybullet_inverse_dynamics_loop"],
        }),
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
