"""Speed of trajectory post-processing on a 30-waypoint path with the arm's limits (JSON).

Measures the median wall and process-CPU time of ``time_parameterize`` with
velocity/acceleration limits, with effort limits (the arm's Newton-Euler ``inverse_dynamics``),
and with jerk limits too; the median ``OnlineTracker.update`` per control cycle; and, as peers in
the same run, toppra's stock pipeline (cubic spline path, default gridpoints, spline output),
timed in alternation with the velocity/acceleration case so both see the same load, and a bare
Ruckig ``update``. Usage:
``.venv/bin/python benchmarks/bench_trajectory.py [--repeats N] [--seed S] [--cycles C]``.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import platform
import statistics
import time

import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint
from ruckig import InputParameter, OutputParameter, Ruckig

import trajectory as trj
from redarm_gym.robot import RedArm

N_WAYPOINTS = 30
STEP = 0.05  # random-walk step as a fraction of each joint's range


def waypoints(arm: RedArm, seed: int) -> np.ndarray:
    """The benchmark path: a seeded random walk from q_home, clipped to the joint limits."""
    rng = np.random.default_rng(seed)
    steps = rng.normal(size=(N_WAYPOINTS - 1, 6)) * STEP * (arm.upper - arm.lower)
    walk = arm.q_home + np.concatenate([np.zeros((1, 6)), np.cumsum(steps, axis=0)])
    return np.clip(walk, arm.lower, arm.upper)


def median_ms(fn, repeats: int, clock=time.perf_counter) -> float:
    """Median of ``repeats`` calls [ms] by ``clock`` (wall by default; process CPU time is
    less sensitive to other jobs on a shared machine)."""
    fn()  # warm-up (numba / caches)
    times = []
    for _ in range(repeats):
        t0 = clock()
        fn()
        times.append(clock() - t0)
    return 1e3 * statistics.median(times)


def paired_medians_ms(fns: dict, repeats: int) -> dict:
    """{name: (wall median, CPU median)} [ms] of the callables, called in turn ``repeats`` times
    (alternating, so a change of load on the machine hits all of them alike)."""
    for fn in fns.values():
        fn()  # warm-up
    wall: dict = {name: [] for name in fns}
    cpu: dict = {name: [] for name in fns}
    for _ in range(repeats):
        for name, fn in fns.items():
            t0, c0 = time.perf_counter(), time.process_time()
            fn()
            cpu[name].append(time.process_time() - c0)
            wall[name].append(time.perf_counter() - t0)
    return {name: (1e3 * statistics.median(wall[name]), 1e3 * statistics.median(cpu[name]))
            for name in fns}


def toppra_stock(arm: RedArm, w: np.ndarray):
    path = toppra.SplineInterpolator(np.linspace(0.0, 1.0, len(w)), w)
    vlim = np.stack([-arm.max_velocity, arm.max_velocity], axis=1)
    alim = np.stack([-arm.max_acceleration, arm.max_acceleration], axis=1)
    algo = toppra.algorithm.TOPPRA([toppra.constraint.JointVelocityConstraint(vlim),
                                    toppra.constraint.JointAccelerationConstraint(alim)], path,
                                   solver_wrapper="seidel")
    return algo.compute_trajectory()


def tracker_update_us(arm: RedArm, traj, cycles: int) -> dict:
    tracker = trj.OnlineTracker(arm.max_velocity, arm.max_acceleration, arm.max_jerk, 0.05)
    out = {}
    for mode in ("trajectory", "target"):
        samples = []
        while len(samples) < cycles:
            tracker.reset(traj.start)
            if mode == "trajectory":
                tracker.set_trajectory(traj)
            else:
                tracker.set_target(traj.end)
            while not tracker.done and len(samples) < cycles:
                t0 = time.perf_counter()
                tracker.update()
                samples.append(time.perf_counter() - t0)
        out[mode] = 1e6 * statistics.median(samples)
    return out


def ruckig_update_us(arm: RedArm, traj, cycles: int) -> float:
    otg, inp, out = Ruckig(6, 0.05), InputParameter(6), OutputParameter(6)
    inp.max_velocity, inp.max_acceleration = arm.max_velocity, arm.max_acceleration
    inp.max_jerk = arm.max_jerk
    samples = []
    while len(samples) < cycles:
        inp.current_position, inp.target_position = traj.start, traj.end
        inp.current_velocity = inp.current_acceleration = np.zeros(6)
        while len(samples) < cycles:
            t0 = time.perf_counter()
            res = otg.update(inp, out)
            out.pass_to_input(inp)
            samples.append(time.perf_counter() - t0)
            if res.name == "Finished":
                break
    return 1e6 * statistics.median(samples)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--seed", type=int, default=1_000_000)  # reported figures: seeds >= 1e6
    parser.add_argument("--cycles", type=int, default=20_000)
    args = parser.parse_args()
    logging.getLogger("toppra").setLevel(logging.ERROR)
    arm = RedArm()
    w = waypoints(arm, args.seed)
    v, a, j, e = arm.max_velocity, arm.max_acceleration, arm.max_jerk, arm.max_effort
    dyn = arm.inverse_dynamics
    runs = {
        "vel_acc": lambda: trj.time_parameterize(w, v, a),
        "vel_acc_effort": lambda: trj.time_parameterize(w, v, a, max_effort=e,
                                                        inverse_dynamics=dyn),
        "vel_acc_jerk": lambda: trj.time_parameterize(w, v, a, j),
        "vel_acc_effort_jerk": lambda: trj.time_parameterize(w, v, a, j, e, dyn),
    }
    result: dict = {"benchmark": "trajectory", "seed": args.seed, "n_waypoints": N_WAYPOINTS,
                    "random_walk_step": STEP, "repeats": args.repeats,
                    "machine": {"python": platform.python_version(), "cpus": os.cpu_count(),
                                "load_avg_1min": os.getloadavg()[0]},
                    "time_parameterize_median_ms": {}, "time_parameterize_cpu_median_ms": {},
                    "durations_s": {}, "validation": {}}
    for name, fn in runs.items():
        result["time_parameterize_median_ms"][name] = round(median_ms(fn, args.repeats), 3)
        result["time_parameterize_cpu_median_ms"][name] = round(
            median_ms(fn, args.repeats, time.process_time), 3)
        traj = fn()
        result["durations_s"][name] = round(traj.duration, 4)
        lim = trj.Limits(v, a, j if "jerk" in name else None, e if "effort" in name else None)
        rep = trj.validate(traj, lim, inverse_dynamics=dyn)
        result["validation"][name] = {"max_ratio": round(rep.max_ratio(), 9),
                                      "max_path_deviation": rep.max_path_deviation}
    result["durations_s"]["topp_ra_reference"] = round(runs["vel_acc_jerk"]().topp_duration, 4)
    paired = paired_medians_ms({"ours": runs["vel_acc"], "stock": lambda: toppra_stock(arm, w)},
                               args.repeats)
    (ours_ms, ours_cpu_ms), (stock_ms, stock_cpu_ms) = paired["ours"], paired["stock"]
    stock = toppra_stock(arm, w)
    t = np.linspace(0.0, stock.duration, int(stock.duration * 1000) + 1)
    result["peer_toppra_stock"] = {
        "median_ms": round(stock_ms, 3), "cpu_median_ms": round(stock_cpu_ms, 3),
        "duration_s": round(float(stock.duration), 4),
        "max_acceleration_ratio_1khz": round(float(np.max(np.abs(stock(t, 2)) / a)), 4),
        "note": "cubic spline through the waypoints (not within a path tolerance), "
                "toppra default gridpoints and spline output",
        "alternated_with_ours_vel_acc": {"median_ms": round(ours_ms, 3),
                                         "cpu_median_ms": round(ours_cpu_ms, 3)},
        "ratio_ours_vel_acc_to_stock": round(ours_ms / stock_ms, 3),
        "cpu_ratio_ours_vel_acc_to_stock": round(ours_cpu_ms / stock_cpu_ms, 3)}
    traj = runs["vel_acc_jerk"]()
    tracker = tracker_update_us(arm, traj, args.cycles)
    ruckig_us = ruckig_update_us(arm, traj, args.cycles)
    result["online_tracker_update_median_us"] = {k: round(x, 3) for k, x in tracker.items()}
    result["peer_ruckig_update_median_us"] = round(ruckig_us, 3)
    result["machine"]["load_avg_1min_at_end"] = os.getloadavg()[0]
    result["targets"] = {"vel_acc_ms": 10, "ratio_ours_vel_acc_to_stock_max": round(1 / 3, 3),
                         "vel_acc_effort_ms": 25, "with_jerk_ms": 40, "tracker_update_us": 20}
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
