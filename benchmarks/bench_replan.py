"""Duration of each replanning event of the observation-only ``hs`` policy: prints JSON.

Episodes ``--seed .. --seed + --episodes - 1`` of ``--env`` (default the crowded tier,
``redarm_gym/AvoidCrowded-v1``) run through ``planners.evaluation.run_episode`` with
``planners.make_policy("hs", env)`` (observation-only, its speed follower and defaults).
Measured from outside the policy:

- ``replan_events``: the follower's own wall-clock time of each replanning event
  (``StepStats.replan_times``: obstacle sets, every planning call and the new path track).
  With a ``search_budget`` (``--options``), a search runs sliced over steps and each step's
  slice is an event; ``search_steps`` gives how many steps each search spanned, and a
  ``plan_calls`` wall-clock time spans those steps (its ``planning_time``: the running time).
- ``plan_calls``: each ``planner.plan`` call inside them, timed by wrapping the planner
  instance's ``plan`` (the same planner object every follower calls), with its success share
  and its own ``PlanResult.planning_time``.
- ``steps``: the policy's compute time per control step (the episode loop's timing).

Each as count, median, p90, p99 and max [ms]; ``load`` is ``os.getloadavg()`` before and after
(the machine is shared: read the figures together with it). The first episode of a process
also loads the compiled kernels: ``--warmup`` episodes (seeds below ``--seed``) run first,
unmeasured.

Tune on seeds 0-9,999; report on seeds from 1,000,000 up:

    .venv/bin/python benchmarks/bench_replan.py [--env redarm_gym/AvoidCrowded-v1]
        [--episodes 10] [--seed 1000000] [--warmup 1] [--realtime]
        [--options '{"search_budget": 0.2}']
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

import planners
import redarm_gym  # noqa: F401 - registers the env ids
from planners.evaluation.episodes import run_episode

ENV_ID = "redarm_gym/AvoidCrowded-v1"


def spread(times_s: list[float]) -> dict:
    """Count, median, p90, p99 and max [ms] of durations [s]."""
    ms = np.asarray(times_s, dtype=np.float64) * 1e3
    if ms.size == 0:
        return {"count": 0}
    return {"count": int(ms.size), "median_ms": float(np.median(ms)),
            "p90_ms": float(np.percentile(ms, 90)), "p99_ms": float(np.percentile(ms, 99)),
            "max_ms": float(ms.max())}


class TimedPlanner:
    """Wraps ``planner.plan`` of one planner instance: the wall-clock time [s], success and
    ``planning_time`` of every call, while it is ``recording``."""

    def __init__(self, planner: Any) -> None:
        self.calls: list[float] = []
        self.planning_times: list[float] = []
        self.successes: list[bool] = []
        self.recording = False
        inner: Callable[..., Any] = planner.plan

        def plan(*args: Any, **kwargs: Any) -> Any:
            t0 = time.perf_counter()
            result = inner(*args, **kwargs)
            if self.recording:
                self.calls.append(time.perf_counter() - t0)
                self.planning_times.append(float(result.planning_time))
                self.successes.append(bool(result.success))
            return result

        planner.plan = plan  # an instance attribute: the class and other instances unchanged


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default=ENV_ID, help="env id")
    ap.add_argument("--episodes", type=int, default=10, help="measured episodes")
    ap.add_argument("--seed", type=int, default=1_000_000, help="first env seed")
    ap.add_argument("--warmup", type=int, default=1, help="unmeasured episodes before")
    ap.add_argument("--options", default="{}", help="make_policy keywords (JSON)")
    ap.add_argument("--realtime", action="store_true",
                    help="the policy's compute time passes in the simulation (default: paused)")
    args = ap.parse_args(argv)
    if args.episodes < 1 or args.warmup < 0:
        ap.error("--episodes must be >= 1 and --warmup >= 0")
    options = json.loads(args.options)
    env = gym.make(args.env)
    policy = planners.make_policy("hs", env, **options)
    (follower,) = policy.followers
    timed = TimedPlanner(follower.planner)
    load_before = os.getloadavg()
    for i in range(args.warmup):
        run_episode(env, policy, args.seed - args.warmup + i, realtime=args.realtime)
    events: list[float] = []
    search_steps: list[int] = []
    steps: list[float] = []
    outcomes = {"success": 0, "collision": 0}
    timed.recording = True
    for i in range(args.episodes):
        n0 = len(follower.stats.replan_times)
        s0 = len(follower.stats.search_steps)
        result = run_episode(env, policy, args.seed + i, realtime=args.realtime)
        events += follower.stats.replan_times[n0:]
        search_steps += follower.stats.search_steps[s0:]
        steps += [t * 1e-3 for t in result.step_times_ms]
        outcomes["success"] += bool(result.success)
        outcomes["collision"] += bool(result.collision)
    env.close()
    report = {
        "env": args.env, "seeds": [args.seed, args.seed + args.episodes - 1],
        "episodes": args.episodes, "policy": "hs (observation-only, speed follower)",
        "options": options, "realtime": args.realtime,
        "machine": platform.processor() or platform.machine(),
        "load_before": list(load_before), "load_after": list(os.getloadavg()),
        "outcomes": outcomes,
        "replan_events": spread(events),
        "replan_events_per_episode": len(events) / args.episodes,
        "search_steps": ({"count": len(search_steps), "median": float(np.median(search_steps)),
                          "max": int(max(search_steps))} if search_steps else {"count": 0}),
        "plan_calls": {**spread(timed.calls),
                       "success_share": float(np.mean(timed.successes)) if timed.calls else None,
                       "planning_time": spread(timed.planning_times)},
        "steps": spread(steps),
    }
    print(json.dumps(report, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
