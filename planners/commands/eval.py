"""``redarm eval``: success/collision rate, episode length and time, path length of policies.

``--policy`` takes scripted planner names (``planners.make_policy``) or ``sb3:PATH`` for a
model saved by ``redarm train``; every policy runs on the same seeded episodes.
"""

from __future__ import annotations

import argparse
import json

from planners.commands.train import _json_dict

NAME = "eval"
HELP = "evaluate scripted and learned policies on the same seeded episodes"


def _scripted() -> tuple[str, ...]:
    from planners.registry import planner_names

    return planner_names()


def _policy_name(text: str) -> str:
    if text in _scripted() or (text.startswith("sb3:") and len(text) > 4):
        return text
    raise argparse.ArgumentTypeError(
        f"unknown policy {text!r}; choose one of {', '.join(_scripted())} or sb3:PATH"
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--policy", type=_policy_name, action="append", required=True,
                        help="a planner name (hs, hs-paper, pso, rrtstar, ompl-...) or sb3:PATH "
                        "(repeatable)")
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0, help="episode i uses seed + i")
    parser.add_argument("--env-id", default="redarm_gym/Avoid-v0")
    parser.add_argument("--env-kwargs", type=_json_dict, default={}, help="JSON object")
    parser.add_argument("--policy-params", type=_json_dict, default={},
                        help="JSON keyword arguments for scripted policies")
    parser.add_argument("--json", default="out/eval.json", help="where to write the results")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from planners.evaluation import evaluate, format_table, make_any_policy, summarize
    from planners.rl.envs import make_env

    if args.episodes < 1:
        print("redarm eval: error: --episodes must be >= 1")
        return 2
    report: dict = {"env_id": args.env_id, "env_kwargs": args.env_kwargs,
                    "episodes": args.episodes, "seed": args.seed, "policies": []}
    summaries = []
    for name in args.policy:
        env = None
        try:
            env = make_env(args.env_id, args.env_kwargs)
            params = {} if name.startswith("sb3:") else args.policy_params
            policy = make_any_policy(name, env, **params)
        except ValueError as err:  # RLError, planner and env errors are ValueErrors
            print(f"redarm eval: error: {name}: {err}")
            if env is not None:
                env.close()
            return 2
        try:
            results = evaluate(env, policy, args.episodes, args.seed)  # type: ignore[arg-type]
        finally:
            env.close()
        s = summarize(name, results)
        summaries.append(s)
        report["policies"].append({**s.to_dict(),
                                   "per_episode": [r.__dict__ for r in results]})
    print(format_table(summaries))
    out = Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2, default=repr) + "\n")
    print(f"results written to {out}")
    return 0
