"""Static planning speed of ``hs`` against OMPL RRTConnect + simplification: prints JSON.

Scenarios: frozen ``--env`` problems (``Problem.from_env(env, frozen=True)``; default
``redarm_gym/Avoid-v0``, the planners' tuning scene; ``redarm_gym/Avoid-v1`` is the v1 standard
scene) of the env seeds ``--seed0 .. --seed0 + --n - 1``. Both planners get the same checker,
the same ``--budget`` [s] and the planner seed = env seed; each scenario is planned
``--repeats`` times by each planner, alternately (hs, ompl, hs, ompl, ...) so that both see the
same machine load, and a scenario's planning time is the median of its repeats. Reported per
planner: median and p90 of the whole planning time [ms] (``PlanResult.planning_time``,
verification included), the median of each scenario's best repeat, the median CPU time of the
process per plan (``time.process_time``; less sensitive to other processes on a shared
machine), success rate, median path cost, median collision checks; ``ratio`` = OMPL median / hs
median (wall and CPU); ``hs_direct_share``: scenarios that hs solved with the direct edge start
-> goal. The first plan call of each planner (numba compilation / cache load, OMPL import) runs
on a scenario outside the set and is not counted. ``load`` is ``os.getloadavg()`` before and
after (the machine is shared: read the figures together with it).

Run (report seeds): ``.venv/bin/python benchmarks/bench_static_planning.py --seed0 1000000
--n 100``; ``--profile`` adds the top functions of a cProfile run of hs over the set.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import os
import platform
import pstats
import time

import gymnasium as gym
import numpy as np

import planners
import redarm_gym  # noqa: F401 - registers the env ids

ENV_ID = "redarm_gym/Avoid-v0"
PLANNERS = ("hs", "ompl-rrtconnect")


def frozen_problems(seeds: range, env_id: str = ENV_ID) -> list[planners.Problem]:
    """One frozen problem of ``env_id`` per env seed."""
    env = gym.make(env_id)
    out = []
    for s in seeds:
        env.reset(seed=s)
        out.append(planners.Problem.from_env(env, frozen=True))
    env.close()
    return out


def summary(times: np.ndarray, cpu: np.ndarray, ok: np.ndarray, cost: np.ndarray,
            checks: np.ndarray) -> dict:
    """Median / p90 planning time [ms] (wall, and CPU time of the process), success rate,
    median cost and checks of one planner; times are per scenario (n, repeats)."""
    wall = np.median(times, axis=1)
    return {
        "time_median_ms": float(np.median(wall) * 1e3),
        "time_p90_ms": float(np.percentile(wall, 90) * 1e3),
        "time_best_of_repeats_median_ms": float(np.median(times.min(axis=1)) * 1e3),
        "cpu_median_ms": float(np.median(np.median(cpu, axis=1)) * 1e3),
        "success_rate": float(ok.mean()),
        "cost_median": float(np.median(cost[ok])) if ok.any() else None,
        "checks_median": float(np.median(checks)),
    }


def run(problems: list[planners.Problem], seeds: range, budget: float, repeats: int,
        env_id: str = ENV_ID) -> dict:
    """Alternate the planners over every scenario; the summary of each and the ratio."""
    made = {name: planners.make(name) for name in PLANNERS}
    warm = frozen_problems(range(seeds.stop, seeds.stop + 1), env_id)[0]
    for planner in made.values():
        planner.plan(warm, time_budget=budget, seed=0)
    times = {name: np.empty((len(problems), repeats)) for name in PLANNERS}
    cpu = {name: np.empty((len(problems), repeats)) for name in PLANNERS}
    ok = {name: np.ones(len(problems), dtype=bool) for name in PLANNERS}
    cost = {name: np.empty(len(problems)) for name in PLANNERS}
    checks = {name: np.empty(len(problems)) for name in PLANNERS}
    direct = np.zeros(len(problems), dtype=bool)  # hs returned start -> goal directly
    for i, (seed, problem) in enumerate(zip(seeds, problems, strict=True)):
        for r in range(repeats):
            for name, planner in made.items():
                c0 = time.process_time()
                res = planner.plan(problem, time_budget=budget, seed=seed)
                cpu[name][i, r] = time.process_time() - c0
                times[name][i, r] = res.planning_time
                ok[name][i] &= res.success
                cost[name][i] = res.cost  # hs: the same every repeat (seeded)
                checks[name][i] = res.n_collision_checks
                if name == "hs":
                    direct[i] = len(res.waypoints) == 2
    rows = {name: summary(times[name], cpu[name], ok[name], cost[name], checks[name])
            for name in PLANNERS}
    hs, ompl = rows["hs"], rows["ompl-rrtconnect"]
    rows["ratio_ompl_over_hs"] = ompl["time_median_ms"] / hs["time_median_ms"]
    rows["ratio_cpu_ompl_over_hs"] = ompl["cpu_median_ms"] / hs["cpu_median_ms"]
    rows["hs_direct_share"] = float(np.mean(direct))
    return rows


def profile_hs(problems: list[planners.Problem], seeds: range, budget: float,
               top: int = 25) -> str:
    """cProfile text of hs over the set (cumulative time, ``top`` entries)."""
    planner = planners.make("hs")
    prof = cProfile.Profile()
    prof.enable()
    for seed, problem in zip(seeds, problems, strict=True):
        planner.plan(problem, time_budget=budget, seed=seed)
    prof.disable()
    text = io.StringIO()
    pstats.Stats(prof, stream=text).sort_stats("tottime").print_stats(top)
    return text.getvalue()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default=ENV_ID, help="env id (redarm_gym/Avoid-v1: the v1 scene)")
    ap.add_argument("--seed0", type=int, default=1_000_000, help="first env seed")
    ap.add_argument("--n", type=int, default=100, help="scenarios")
    ap.add_argument("--budget", type=float, default=1.0, help="planning budget [s]")
    ap.add_argument("--repeats", type=int, default=3, help="plans per scenario and planner")
    ap.add_argument("--profile", action="store_true", help="print a cProfile of hs to stderr")
    args = ap.parse_args(argv)
    seeds = range(args.seed0, args.seed0 + args.n)
    problems = frozen_problems(seeds, args.env)
    load_before = os.getloadavg()
    rows = run(problems, seeds, args.budget, args.repeats, args.env)
    load_after = os.getloadavg()
    report = {
        "env": args.env, "seeds": [seeds.start, seeds.stop - 1], "n": args.n,
        "budget_s": args.budget, "repeats": args.repeats,
        "load_before": list(load_before), "load_after": list(load_after),
        "python": platform.python_version(), **rows,
    }
    print(json.dumps(report, indent=2))
    if args.profile:
        import sys
        print(profile_hs(problems, seeds, args.budget), file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
