"""``redarm eval``: success, collision and timeout rates and step times of policies.

``--policy`` takes scripted planner names (``planners.make_policy``) or ``sb3:PATH`` for a
model saved by ``redarm train``; every policy runs on the same seeded episodes.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import redarm_gym
from planners.cli.arguments import json_dict
from planners.cli.runs import STOPS, add_run_arguments, backend_from_args, report_stop
from planners.evaluation.runner import run_items

NAME = "eval"
HELP = "evaluate scripted and learned policies on the same seeded episodes"


def _scripted() -> tuple[str, ...]:
    from planners.registry import planner_names
    from planners.reproduction.policies import STRAIGHT_LINE

    return (*planner_names(), STRAIGHT_LINE)


def _policy_name(text: str) -> str:
    if text in _scripted() or (text.startswith("sb3:") and len(text) > 4):
        return text
    raise argparse.ArgumentTypeError(
        f"unknown policy {text!r}; choose one of {', '.join(_scripted())} or sb3:PATH"
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--policy", type=_policy_name, action="append", required=True,
                        help="a planner name (hs, hs-paper, pso, rrtstar, ompl-...), "
                        "straight-line (the naive baseline) or sb3:PATH "
                        "(repeatable). SB3 model files are pickles: loading one runs code in it, "
                        "so load only models you trust")
    parser.add_argument("--env", default=redarm_gym.DEFAULT_ENV_ID, help="a registered env id")
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=1_000_000, help="episode i uses seed + i")
    parser.add_argument("--realtime", action="store_true",
                        help="the policy's wall-clock compute time passes in simulation (the "
                        "previous command holds meanwhile)")
    parser.add_argument("--privileged", action="store_true",
                        help="scripted policies read the obstacles' true motion (an upper bound)")
    parser.add_argument("--env-kwargs", type=json_dict, default={}, help="JSON object")
    parser.add_argument("--policy-params", type=json_dict, default={},
                        help="JSON keyword arguments for scripted policies")
    parser.add_argument("--other-tiers", action="store_true",
                        help="sb3 agents trained on one v1 tier may run on another, seeing the "
                        "obstacles nearest the arm in the slots they were trained with "
                        "(planners.rl.tier_transfer)")
    parser.add_argument("--json", default="out/eval.json",
                        help="where to write the results (the journal of finished episodes "
                        "goes beside it, with the suffix .jsonl)")
    add_run_arguments(parser)


def _identity(args: argparse.Namespace) -> dict:
    """What the results depend on: a journal resumes only under the same identity."""
    return {"env_id": args.env, "env_kwargs": args.env_kwargs, "episodes": args.episodes,
            "seed": args.seed, "realtime": args.realtime, "privileged": args.privileged,
            "policies": list(args.policy), "policy_params": args.policy_params,
            **({"other_tiers": True} if args.other_tiers else {})}


def _params(name: str, args: argparse.Namespace) -> dict:
    """``make_any_policy``'s keywords for policy ``name`` under ``args``."""
    from planners.reproduction.dynamic_runs import policy_params

    if name.startswith("sb3:") and args.other_tiers:
        return {"other_tiers": True}
    return policy_params(name, args.privileged, args.policy_params)


def _check_policies(args: argparse.Namespace) -> None:
    """Build each policy once here, so that bad parameters, a missing model or one trained for
    other env settings fail before any work, with the loader's message (``ValueError``)."""
    from planners.evaluation import make_env
    from planners.reproduction.policies import make_any_policy

    env = make_env(args.env, args.env_kwargs)
    try:
        for name in args.policy:
            make_any_policy(name, env, **_params(name, args))
    finally:
        env.close()


def work_items(args: argparse.Namespace) -> list:
    """One work item per (policy, episode), policy by policy."""
    from planners.evaluation.runner import WorkItem
    from planners.reproduction.dynamic_runs import run_dynamic_episode

    return [WorkItem(f"{name}/{args.seed + i}", run_dynamic_episode,
                     (args.env, name, _params(name, args), args.seed + i, args.realtime,
                      args.env_kwargs))
            for name in args.policy for i in range(args.episodes)]


def run(args: argparse.Namespace) -> int:
    import json

    from planners.evaluation import EpisodeResult, format_table, summarize
    from planners.evaluation.records import Journal

    if args.episodes < 1:
        print("redarm eval: error: --episodes must be >= 1")
        return 2
    out = Path(args.json)
    workers = args.workers or os.cpu_count() or 1
    try:
        backend = backend_from_args(args, workers)
        journal = Journal(out.with_suffix(".jsonl"), _identity(args), resume=args.resume)
        _check_policies(args)
    except (ValueError, OSError) as err:  # RLError, planner, env, backend, journal errors
        print(f"redarm eval: error: {err}")
        return 2
    if args.resume:
        print(f"resuming {journal.path}: {len(journal.done)} episodes already done")
    items = work_items(args)
    try:
        records = run_items(items, journal, backend, desc="eval", progress=not args.no_progress)
    except STOPS as err:
        return report_stop("redarm eval", err, journal.path, args)
    report: dict = {"env_id": args.env, "env_kwargs": args.env_kwargs,
                    "episodes": args.episodes, "seed": args.seed, "realtime": args.realtime,
                    "privileged": args.privileged, "policies": []}
    summaries = []
    for k, name in enumerate(args.policy):
        mine = records[k * args.episodes:(k + 1) * args.episodes]
        s = summarize(name, [EpisodeResult.from_record(r) for r in mine])
        summaries.append(s)
        report["policies"].append({**s.to_dict(), "per_episode": mine})
    print(format_table(summaries))
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2, default=repr) + "\n")
    print(f"results written to {out}")
    return 0
