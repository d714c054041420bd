"""``redarm eval``: success, collision and timeout rates and step times of policies.

``--policy`` takes scripted planner names (``planners.make_policy``) or ``sb3:PATH`` for a
model saved by ``redarm train``; every policy runs on the same seeded episodes.
"""

from __future__ import annotations

import argparse

import redarm_gym
from planners.cli.arguments import json_dict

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
    parser.add_argument("--json", default="out/eval.json", help="where to write the results")


def run(args: argparse.Namespace) -> int:
    import json
    from pathlib import Path

    from planners.evaluation import evaluate, format_table, make_env, summarize
    from planners.reproduction.policies import make_any_policy

    if args.episodes < 1:
        print("redarm eval: error: --episodes must be >= 1")
        return 2
    report: dict = {"env_id": args.env, "env_kwargs": args.env_kwargs,
                    "episodes": args.episodes, "seed": args.seed, "realtime": args.realtime,
                    "privileged": args.privileged, "policies": []}
    summaries = []
    for name in args.policy:
        env = None
        try:
            env = make_env(args.env, args.env_kwargs)
            params = {} if name.startswith("sb3:") else dict(args.policy_params)
            if args.privileged and not name.startswith("sb3:"):
                params["privileged"] = True
            policy = make_any_policy(name, env, **params)
        except ValueError as err:  # RLError, planner and env errors are ValueErrors
            print(f"redarm eval: error: {name}: {err}")
            if env is not None:
                env.close()
            return 2
        try:
            results = evaluate(env, policy, args.episodes, args.seed, args.realtime)
        finally:
            env.close()
        s = summarize(name, results)
        summaries.append(s)
        report["policies"].append({**s.to_dict(),
                                   "per_episode": [r.to_record() for r in results]})
    print(format_table(summaries))
    out = Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2, default=repr) + "\n")
    print(f"results written to {out}")
    return 0
