"""Planner and scripted-policy benchmark: prints one JSON document (tables on stderr).

Static planning: ``--static N`` seeded scenarios of ``redarm_gym/Avoid-v0`` (env seeds
``seed0 .. seed0 + N - 1``), obstacles frozen at reset (``Problem.from_env(env, frozen=True)``);
``--hard N``: the same scenarios with every obstacle frozen at four times of its crossing of
the naive straight-line motion (12 obstacles on the way; scenarios whose start or goal then
collide are skipped); ``--dense N``: as hard, with 6 obstacles of 0.5-0.9 m (24 on the way).
In every set every planner has the same ``--budget`` and planner seed = scenario index; paths
are re-checked against PyBullet's contacts (the env's ground truth) densely along each
segment. Ratios are to OMPL RRTConnect + simplification measured in the same run.

Episodes: ``--episodes M`` seeded episodes (env seeds ``episode_seed0 ..``) of each policy in
``--policies``; success and collision come from the env's ``info`` (PyBullet contacts).
Per-step policy time, replanning time and tracking error (max over joints of
|q - q_reference| and the tool position error [m]) are reported.

Example (the numbers in the issue note):
    .venv/bin/python benchmarks/bench_planners.py --static 100 --hard 100 --dense 50 \
        --ablations --episodes 200 --paper-episodes 20
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time

import gymnasium as gym
import numpy as np

import planners
import redarm_gym
from planners.evaluation import evaluate, summarize
from planners.paths import densify

ENV_ID = redarm_gym.DEFAULT_ENV_ID
ABLATIONS: dict[str, dict] = {
    "hs": {},
    "hs no direct edge": {"direct_edge": False},
    "hs no clearance objective": {"clearance_objective": False},
    "hs no IHS (fixed PAR 0.6, bw 0.05)": {"par_min": 0.6, "par_max": 0.6, "bw_max": 0.05,
                                            "bw_min": 0.05},
    "hs no global-best": {"global_best": 0.0},
    "hs no restarts (1 via point)": {"max_via": 1},
    "hs no shortcut": {"shortcut": False},
}


DENSE_ENV = {"n_obstacles": 6, "obstacle_size_range": (0.5, 0.9)}


def static_problems(n: int, seed0: int, hard: bool = False, env_kwargs: dict | None = None
                    ) -> tuple[list, object]:
    """``n`` frozen problems of the env seeds seed0.. (``hard``: see ``hard_problem``)."""
    env = gym.make(ENV_ID, **(env_kwargs or {}))
    problems = []
    s = seed0
    while len(problems) < n:
        env.reset(seed=s)
        s += 1
        problem = planners.Problem.from_env(env, frozen=True)
        if hard:
            problem = hard_problem(env, problem)
            if problem is None:
                continue
        problems.append(problem)
    return problems, env


def hard_problem(env: object, problem: planners.Problem) -> planners.Problem | None:
    """The obstacles frozen at four times in the middle 60 % of the naive straight-line motion
    (where the generator timed them to cross it) all at once; None if start or goal collide."""
    u = env.unwrapped
    duration = u.scenario.naive_motion.duration
    times = np.linspace(0.2, 0.8, 4) * duration
    shapes = tuple(o.state_at(float(t)) for t in times for o in u.obstacles)
    hard = planners.Problem(problem.lower, problem.upper, problem.start, problem.goal,
                            problem.checker, shapes)
    ends = np.stack([hard.start, hard.goal])
    return None if np.any(hard.checker.in_collision(ends, shapes)) else hard


def pybullet_free(env: object, problem: planners.Problem, path: np.ndarray) -> bool:
    """Ground truth: PyBullet contacts along the path (dense: 2 cm of tool sweep per sample),
    with the env's PyBullet world holding the problem's static obstacles."""
    world = env.unwrapped._world  # the env's PyBullet wrapper (benchmark-only access)
    world.set_obstacles(list(problem.obstacles))
    for q in densify(path, 0.02):
        world.set_robot_state(q, np.zeros(6))
        if world.contacts():
            return False
    return True


def run_static(problems: list, env: object, names: list[str], budget: float,
               params: dict[str, dict] | None = None) -> dict:
    rows = {}
    for label in names:
        name, kw = (label, {}) if params is None else ("hs", params[label])
        planner = planners.make(name, **kw)
        out = []
        for i, p in enumerate(problems):
            r = planner.plan(p, time_budget=budget, seed=i)
            gt = pybullet_free(env, p, r.waypoints) if r.success else None
            out.append((r.success and r.planning_time <= budget * 1.05, r.planning_time,
                        r.cost, r.n_collision_checks, r.first_solution_time, gt))
        ok = np.array([o[0] for o in out])
        t = np.array([o[1] for o in out])
        c = np.array([o[2] for o in out])
        rows[label] = {
            "success_rate": float(ok.mean()),
            "time_median_s": float(np.median(t)),
            "time_p90_s": float(np.percentile(t, 90)),
            "first_solution_median_s": float(np.median([o[4] for o in out])),
            "cost_median": float(np.median(c[ok])) if ok.any() else None,
            "cost_mean": float(np.mean(c[ok])) if ok.any() else None,
            "checks_median": float(np.median([o[3] for o in out])),
            "pybullet_collisions": int(sum(1 for o in out if o[5] is False)),
            "_costs": c.tolist(), "_ok": ok.tolist(),
        }
        print(f"  {label:36s} done", file=sys.stderr, flush=True)
    return rows


def add_ratios(rows: dict, ref_row: dict) -> None:
    ref_c = np.array(ref_row["_costs"])
    ref_ok = np.array(ref_row["_ok"])
    for row in rows.values():
        c, ok = np.array(row["_costs"]), np.array(row["_ok"])
        both = ok & ref_ok
        row["time_ratio_to_ompl_rrtconnect"] = row["time_median_s"] / ref_row["time_median_s"]
        row["cost_ratio_to_ompl_rrtconnect"] = (float(np.median(c[both] / ref_c[both]))
                                                if both.any() else None)


def run_episodes(name: str, n: int, seed0: int, plan_budget: float) -> dict:
    env = gym.make(ENV_ID)
    policy = planners.make_policy(name, env, plan_budget=plan_budget)
    t0 = time.perf_counter()
    results = evaluate(env, policy, n, seed0)
    summary = summarize(name, results)
    st = policy.stats[0]
    return {
        "episodes": n, "episode_seeds": [seed0, seed0 + n - 1],
        "success_rate": summary.success_rate,
        "collisions": sum(r.collision for r in results),
        "steps_median": float(np.median([r.length for r in results])),
        "min_clearance_median_m": float(np.median([r.min_clearance for r in results])),
        "step_time_ms": summary.to_dict()["step_time_ms"],
        "replan_time_median_s": float(np.median(st.replan_times)) if st.replan_times else None,
        "replans_per_episode": st.n_replans / n,
        "failed_replans_per_episode": st.n_failed_replans / n,
        "safety_overrides_per_episode": st.n_safety_overrides / n,
        "tracking_error_joint_median": float(np.median(st.tracking_errors)),
        "tracking_error_joint_p95": float(np.percentile(st.tracking_errors, 95)),
        "tracking_error_tool_median_m": float(np.median(st.tool_errors)),
        "tracking_error_tool_p95_m": float(np.percentile(st.tool_errors, 95)),
        "failures": [{"seed": r.seed, "collision": r.collision, "ee_error": r.final_ee_error}
                     for r in results if not r.success][:20],
        "wall_time_s": time.perf_counter() - t0,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--static", type=int, default=100, help="static scenarios (0 = skip)")
    ap.add_argument("--hard", type=int, default=100,
                    help="hard static scenarios: obstacles frozen on the naive path (0 = skip)")
    ap.add_argument("--dense", type=int, default=50,
                    help="dense hard scenarios: 6 obstacles of 0.5-0.9 m (env seeds seed0+5000..)")
    ap.add_argument("--seed0", type=int, default=0, help="first env seed of the static sets")
    ap.add_argument("--budget", type=float, default=1.0, help="planning budget [s]")
    ap.add_argument("--planners", default=",".join(planners.planner_names()))
    ap.add_argument("--ablations", action="store_true", help="also run the hs ablations")
    ap.add_argument("--episodes", type=int, default=200, help="policy episodes (0 = skip)")
    ap.add_argument("--episode-seed0", type=int, default=1000)
    ap.add_argument("--policies", default="hs,hs-paper")
    ap.add_argument("--paper-episodes", type=int, default=None,
                    help="episodes for hs-paper (default --episodes; it replans ~0.5 s a step)")
    ap.add_argument("--plan-budget", type=float, default=0.1, help="policy replan budget [s]")
    args = ap.parse_args(argv)
    report: dict = {"benchmark": "planners", "python": platform.python_version(),
                    "machine": platform.machine(), "note": "timings on a shared machine"}
    names = args.planners.split(",")
    if "ompl-rrtconnect" not in names:
        names.append("ompl-rrtconnect")
    sets = (("static", args.static, False, None, args.seed0),
            ("static_hard", args.hard, True, None, args.seed0),
            ("static_dense", args.dense, True, DENSE_ENV, args.seed0 + 5000))
    for key, n, hard, env_kwargs, seed0 in sets:
        if not n:
            continue
        problems, env = static_problems(n, seed0, hard, env_kwargs)
        rows = run_static(problems, env, names, args.budget)
        add_ratios(rows, rows["ompl-rrtconnect"])
        static = {"scenarios": n, "first_env_seed": seed0, "hard": hard,
                  "env_kwargs": {k: list(v) if isinstance(v, tuple) else v
                                 for k, v in (env_kwargs or {}).items()},
                  "planner_seed": "scenario index", "budget_s": args.budget, "table": rows}
        if args.ablations:
            abl = run_static(problems, env, list(ABLATIONS), args.budget, ABLATIONS)
            add_ratios(abl, rows["ompl-rrtconnect"])
            static["hs_ablations"] = abl
        for table in (static["table"], static.get("hs_ablations", {})):
            for row in table.values():
                row.pop("_costs")
                row.pop("_ok")
        report[key] = static
        env.close()
    if args.episodes:
        report["episodes"] = {}
        for name in args.policies.split(","):
            n = args.episodes
            if name == "hs-paper" and args.paper_episodes is not None:
                n = args.paper_episodes
            if n < 1:
                continue
            report["episodes"][name] = run_episodes(name, n, args.episode_seed0,
                                                    args.plan_budget)
    print(json.dumps(report, indent=1))
    _print_tables(report)
    return 0


def fmt(v: object, spec: str) -> str:
    """``v`` formatted, or "-" for None."""
    return "-" if v is None else format(v, spec)


def _print_tables(report: dict) -> None:
    for key in ("static", "static_hard", "static_dense"):
        _print_static(report.get(key), key)
    for name, r in report.get("episodes", {}).items():
        print(f"\npolicy {name}: success {r['success_rate']:.3f}, collisions {r['collisions']}, "
              f"step median {r['step_time_ms']['median']:.2f} ms, replan median "
              f"{fmt(r['replan_time_median_s'] and r['replan_time_median_s'] * 1e3, '.1f')} ms",
              file=sys.stderr)


def _print_static(static: dict | None, key: str) -> None:
    if static:
        print(f"\n{key}:", file=sys.stderr)
        print("\n| planner | success | median ms | p90 ms | cost | checks | time / OMPL | "
              "cost / OMPL | PyBullet hits |\n|---|---|---|---|---|---|---|---|---|",
              file=sys.stderr)
        for table in (static["table"], static.get("hs_ablations", {})):
            for name, r in table.items():
                print(f"| {name} | {r['success_rate']:.2f} | {r['time_median_s'] * 1e3:.1f} | "
                      f"{r['time_p90_s'] * 1e3:.1f} | {fmt(r['cost_median'], '.3f')} | "
                      f"{r['checks_median']:.0f} | {r['time_ratio_to_ompl_rrtconnect']:.2f} | "
                      f"{fmt(r['cost_ratio_to_ompl_rrtconnect'], '.2f')} | "
                      f"{r['pybullet_collisions']} |", file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
