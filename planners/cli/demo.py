"""``redarm demo``: plan, time-parameterise and execute one episode, and write what happened.

On a seeded scenario of ``--env`` (moving obstacles) the scripted policy plans with the chosen
planner, times each plan with TOPP-RA then Ruckig, follows it in PyBullet and replans when its
prediction of the obstacles invalidates the plan (observation-only by default, the oracle with
``--privileged``). Written to ``--out``: an animation (GIF and MP4, rendered headless by
PyBullet's TinyRenderer, with the tool's path traced, the target ringed and the policy's belief
about each obstacle drawn: the set it can reach within ``BELIEF_HORIZON``), the first plan's
trajectory plot against the limits, the arm's clearance to each obstacle over time, the
trajectory as CSV, and a JSON summary. Exit code 0 once the files are written, whatever the
episode's outcome (it is in the summary and the printed verdict); 2 for bad arguments.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import redarm_gym

BELIEF_HORIZON = 1.0  # [s] the drawn reachable sets: where each obstacle can be within this

NAME = "demo"
HELP = ("plan, time-parameterise and execute one scenario; write GIF, MP4, plots and a JSON "
        "summary")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--env", default=redarm_gym.DEFAULT_ENV_ID, help="a registered env id")
    parser.add_argument("--seed", type=int, default=0, help="scenario seed (default 0)")
    parser.add_argument("--privileged", action="store_true",
                        help="the policy reads the obstacles' true motion (an upper bound)")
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


def _writable_dir(path: Path) -> str | None:
    """None if ``path`` is (or can be made) a writable folder, else the reason it is not."""
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / ".redarm-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as err:
        return err.strerror or str(err)
    return None


def _write_animation(frames: list, out: Path, fps: float) -> dict[str, Path]:
    import imageio.v2 as imageio

    paths = {"animation_gif": out / "demo.gif", "animation_mp4": out / "demo.mp4"}
    imageio.mimsave(paths["animation_gif"], frames, duration=1.0 / fps, loop=0)
    # yuv420p needs even sizes; macro_block_size=1 keeps the frames' size as rendered
    imageio.mimsave(paths["animation_mp4"], frames, fps=fps, codec="libx264", quality=7,
                    macro_block_size=1, pixelformat="yuv420p")
    return paths


def run(args: argparse.Namespace) -> int:
    import numpy as np

    import planners
    from planners.cli.recording import EpisodeRecorder, plot_clearances
    from planners.evaluation import make_env, run_episode
    from trajectory import Limits, export_csv, plot_trajectory, validate

    if args.frame_every < 1:
        print("redarm demo: error: --frame-every must be >= 1")
        return 2
    out = Path(args.out)
    reason = _writable_dir(out)
    if reason is not None:
        print(f"redarm demo: error: cannot write to {out}: {reason}")
        return 2
    try:
        env = make_env(args.env, {"render_mode": "human" if args.gui else "rgb_array"})
        params = {"privileged": True} if args.privileged else {}
        policy = planners.make_policy(args.planner, env, **params)
    except ValueError as err:  # unknown env, planner or option
        print(f"redarm demo: error: {err}")
        return 2
    u = env.unwrapped
    plans: list = []

    class _PlanWatcher(EpisodeRecorder):
        def __call__(self, env, info) -> None:
            super().__call__(env, info)
            _planned_trajectories(policy, u.sim_time, plans)

    recorder = _PlanWatcher(frame_every=args.frame_every, render=not args.gui,
                            beliefs=lambda: policy.beliefs(BELIEF_HORIZON))
    t_wall = time.perf_counter()
    result = run_episode(env, policy, args.seed, observe=recorder)
    wall = time.perf_counter() - t_wall
    env.close()

    paths: dict[str, Path] = {}
    if recorder.frames:
        paths |= _write_animation(recorder.frames, out, 1.0 / (args.frame_every * u.control_dt))
    clearances = recorder.clearance_table()
    paths["clearance_plot"] = out / "clearance.png"
    plot_clearances(recorder.times, clearances,
                    title=f"{args.planner} on {args.env}, seed {args.seed}: arm-obstacle "
                    "clearance (PyBullet)").savefig(paths["clearance_plot"], dpi=110)
    stats = policy.stats[0]
    arm = u.arm
    limits = Limits(arm.max_velocity, arm.max_acceleration, arm.max_jerk)
    first = plans[0][1] if plans else None
    report = None
    if first is not None:
        paths["trajectory_plot"] = out / "trajectory.png"
        plot_trajectory(first, limits, path=paths["trajectory_plot"],
                        joint_names=list(arm.joint_names),
                        title=f"first plan ({args.planner}, seed {args.seed}): TOPP-RA + Ruckig"
                        + ("" if args.privileged else " (run at checked speeds)"))
        paths["trajectory_csv"] = export_csv(first, out / "trajectory.csv", rate=100.0)
        report = validate(first, limits)
    min_clearance = float(np.nanmin(clearances)) if clearances.size else float("inf")
    summary = {
        "scenario": {"env_id": args.env, "seed": args.seed, "n_obstacles": len(u.obstacles)},
        "planner": args.planner,
        "privileged": bool(args.privileged),
        "success": result.success,
        "collision": result.collision,
        "control_steps": result.length,
        "motion_time_s": result.sim_time,
        "first_plan_duration_s": None if first is None else float(first.duration),
        "planning_time_s": {"first": stats.replan_times[0] if stats.replan_times else None,
                            "total": float(np.sum(stats.replan_times)),
                            "replans": stats.n_replans, "failed_replans": stats.n_failed_replans},
        "step_time_ms": {"median": float(np.median(result.step_times_ms)),
                         "max": float(np.max(result.step_times_ms))},
        "safety_overrides": stats.n_safety_overrides,
        "min_clearance_m": min_clearance,
        "final_tool_error_m": result.final_ee_error,
        "tracking_error_tool_max_m": float(max(stats.tool_errors, default=0.0)),
        "first_plan_limit_ratios": None if report is None else _ratios(report),
        "wall_time_s": wall,
    }
    paths["summary"] = out / "summary.json"
    paths["summary"].write_text(json.dumps(summary, indent=1, default=float))
    verdict = "reached the target" if summary["success"] else "did NOT reach the target"
    print(f"{args.planner} on {args.env} seed {args.seed}: {verdict}, "
          f"collision={summary['collision']}, motion {summary['motion_time_s']:.1f} s, "
          f"{stats.n_replans} plan(s), min clearance {min_clearance:.3f} m, wall {wall:.1f} s")
    for label, path in paths.items():
        print(f"  {label:16s} {path}")
    return 0  # the demo ran and wrote its files; the episode's outcome is in the summary
