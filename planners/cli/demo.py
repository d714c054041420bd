"""``redarm demo``: plan, time-parameterise and execute one episode, and write what happened.

On the default scenario of ``redarm_gym/Avoid-v0`` (moving obstacles) the scripted policy plans
with the chosen planner, times each plan with TOPP-RA then Ruckig, follows it in PyBullet and
replans when the obstacles' predicted motion invalidates it. Written to ``--out``: an animation
(GIF, rendered headless by PyBullet's TinyRenderer), the first plan's trajectory plot against
the limits, the trajectory as CSV, and a JSON summary.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

NAME = "demo"
HELP = "plan, time-parameterise and execute the default scenario; write GIF, plot and JSON"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seed", type=int, default=0, help="scenario seed (default 0)")
    parser.add_argument("--planner", default="hs", help="planner name (default hs)")
    parser.add_argument("--out", default="out/demo", help="output folder (default out/demo)")
    parser.add_argument("--gui", action="store_true",
                        help="open the PyBullet GUI instead of rendering headless")
    parser.add_argument("--frame-every", type=int, default=2,
                        help="render every k-th control step into the GIF (default 2)")


def _planned_trajectories(policy, sim_time: float, seen: list) -> None:
    """Record each new plan the follower adopts: (start time [s], trajectory)."""
    traj = policy.followers[0].trajectory
    if traj is not None and (not seen or seen[-1][1] is not traj):
        seen.append((sim_time, traj))


def _ratios(report) -> dict[str, list[float]]:
    """Per-joint max |value| / limit of a ``trajectory.ValidationReport`` (own derivatives and
    finite differences)."""
    names = ("velocity_ratio", "acceleration_ratio", "jerk_ratio", "fd_velocity_ratio",
             "fd_acceleration_ratio", "fd_jerk_ratio")
    return {n: [float(x) for x in getattr(report, n)] for n in names
            if getattr(report, n) is not None}


def run(args: argparse.Namespace) -> int:
    import gymnasium as gym
    import numpy as np

    import planners
    import redarm_gym
    from trajectory import Limits, export_csv, plot_trajectory, validate

    if args.frame_every < 1:
        print("redarm demo: --frame-every must be >= 1")
        return 2
    try:
        planners.make(args.planner)
    except planners.PlannerError as err:
        print(f"redarm demo: {err}")
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    env = gym.make(redarm_gym.DEFAULT_ENV_ID, render_mode="human" if args.gui else "rgb_array")
    t_wall = time.perf_counter()
    obs, info = env.reset(seed=args.seed)
    u = env.unwrapped
    policy = planners.make_policy(args.planner, env)
    frames = [] if args.gui else [env.render()]
    plans: list = []
    min_clearance, done, steps = np.inf, False, 0
    while not done:
        action, _ = policy.predict(obs, deterministic=True)
        _planned_trajectories(policy, u.sim_time, plans)
        obs, _, terminated, truncated, info = env.step(action)
        steps += 1
        min_clearance = min(min_clearance, float(info["min_clearance"]))
        done = terminated or truncated
        if not args.gui and (steps % args.frame_every == 0 or done):
            frames.append(env.render())
    wall = time.perf_counter() - t_wall
    env.close()

    paths: dict[str, Path] = {}
    if frames:
        import imageio.v2 as imageio

        paths["animation"] = out / "demo.gif"
        imageio.mimsave(paths["animation"], frames,
                        duration=args.frame_every * u.control_dt, loop=0)
    stats = policy.stats[0]
    arm = u.arm
    limits = Limits(arm.max_velocity, arm.max_acceleration, arm.max_jerk)
    first = plans[0][1] if plans else None
    report = None
    if first is not None:
        paths["trajectory_plot"] = out / "trajectory.png"
        plot_trajectory(first, limits, path=paths["trajectory_plot"],
                        joint_names=list(arm.joint_names),
                        title=f"first plan ({args.planner}, seed {args.seed}): TOPP-RA + Ruckig")
        paths["trajectory_csv"] = export_csv(first, out / "trajectory.csv", rate=100.0)
        report = validate(first, limits)
    summary = {
        "scenario": {"env_id": redarm_gym.DEFAULT_ENV_ID, "seed": args.seed,
                     "n_obstacles": len(u.obstacles)},
        "planner": args.planner,
        "success": bool(info["is_success"]),
        "collision": bool(info["collision"]),
        "control_steps": steps,
        "motion_time_s": float(u.sim_time),
        "first_plan_duration_s": None if first is None else float(first.duration),
        "planning_time_s": {"first": stats.replan_times[0] if stats.replan_times else None,
                            "total": float(np.sum(stats.replan_times)),
                            "replans": stats.n_replans, "failed_replans": stats.n_failed_replans},
        "safety_overrides": stats.n_safety_overrides,
        "min_clearance_m": min_clearance,
        "final_tool_error_m": float(info["ee_error"]),
        "tracking_error_tool_max_m": float(max(stats.tool_errors, default=0.0)),
        "first_plan_limit_ratios": None if report is None else _ratios(report),
        "wall_time_s": wall,
    }
    paths["summary"] = out / "summary.json"
    paths["summary"].write_text(json.dumps(summary, indent=1, default=float))
    verdict = "reached the target" if summary["success"] else "did NOT reach the target"
    print(f"{args.planner} on seed {args.seed}: {verdict}, collision={summary['collision']}, "
          f"motion {summary['motion_time_s']:.1f} s, {stats.n_replans} plan(s), "
          f"min clearance {min_clearance:.3f} m, wall {wall:.1f} s")
    for label, path in paths.items():
        print(f"  {label:16s} {path}")
    return 0 if summary["success"] and not summary["collision"] else 1
