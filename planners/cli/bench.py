"""``redarm bench``: the paper's section 4 (Fig. 7, Fig. 8, Table 2) with peers, and the
dynamic matrix (tier x policy x mode), journaled so that an interrupted run can resume."""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import redarm_gym
from planners.cli.runs import STOPS, add_run_arguments, backend_from_args, report_stop

NAME = "bench"
HELP = "reproduce the paper's experiments next to OMPL and the other planners"
JOURNAL = "journal.jsonl"  # in --out: one line per finished work item


def _floats(text: str) -> tuple[float, ...]:
    try:
        values = tuple(float(x) for x in text.split(","))
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from err
    if not values or min(values) <= 0:
        raise argparse.ArgumentTypeError(f"budgets must be positive, got {text!r}")
    return values


def _names(text: str) -> tuple[str, ...]:
    return tuple(x.strip() for x in text.split(",") if x.strip())


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quick", action="store_true",
                        help="a small run CI can afford (4 scenarios, budgets <= 0.5 s, one "
                        "episode per policy and mode on the first tier)")
    parser.add_argument("--scenarios", type=int, help="number of seeded scenarios (default 100)")
    parser.add_argument("--seed", type=int, help="first scenario seed (default 1000000)")
    parser.add_argument("--planners", type=_names, help="comma-separated planner names")
    parser.add_argument("--budgets", type=_floats, help="comma-separated budgets [s]")
    parser.add_argument("--table-budget", type=float, help="budget of the planner table [s]")
    parser.add_argument("--max-iterations", type=int,
                        help="iteration limit of each static run (makes the non-OMPL runs "
                        "independent of machine speed; default: budget only)")
    parser.add_argument("--tiers", type=_names, help="comma-separated env ids of the dynamic "
                        "episodes")
    parser.add_argument("--policies", type=_names,
                        help="comma-separated policies for the dynamic episodes: planner "
                        "names, privileged:NAME (the oracle), sb3:PATH")
    parser.add_argument("--static-env", help="env id of the static scenarios, frozen at reset "
                        f"(default {redarm_gym.DEFAULT_ENV_ID})")
    parser.add_argument("--modes", type=_names, help="paused,realtime (default both)")
    parser.add_argument("--episodes", type=int,
                        help="dynamic episodes per tier, policy and mode (default 100)")
    parser.add_argument("--episode-seed", type=int, help="first episode seed (default 1000000)")
    parser.add_argument("--out", default="out/bench", help="output folder")
    parser.add_argument("--ompl-log", type=Path, default=None, metavar="DIR",
                        help="also write OMPL benchmark logs (Planner Arena's input) to DIR")
    add_run_arguments(parser)


def config_from_args(args: argparse.Namespace):
    """The ``BenchConfig`` the arguments describe (``--quick`` first, then explicit options)."""
    from planners.reproduction import QUICK, BenchConfig
    from planners.rl.shipped import shipped_agent_policy

    base = QUICK if args.quick else BenchConfig()
    changes = {k: v for k, v in {
        "n_scenarios": args.scenarios, "seed": args.seed, "planners": args.planners,
        "budgets": args.budgets, "table_budget": args.table_budget,
        "max_iterations": args.max_iterations, "tiers": args.tiers,
        "static_env": args.static_env,
        "policies": args.policies, "modes": args.modes, "n_episodes": args.episodes,
        "episode_seed": args.episode_seed, "workers": args.workers}.items() if v is not None}
    if args.policies is None:
        agent = shipped_agent_policy()
        if agent is not None:
            changes["policies"] = (*base.policies, agent)
    return dataclasses.replace(base, **changes)


def run(args: argparse.Namespace) -> int:
    from planners.evaluation.records import Journal
    from planners.reproduction import run_benchmark, write_outputs
    from planners.reproduction.ompl_log import write_ompl_logs

    out = Path(args.out)
    try:
        config = config_from_args(args)
        backend = backend_from_args(args, config.workers)
        journal = Journal(out / JOURNAL, config.identity(), resume=args.resume)
    except (ValueError, OSError) as err:  # config, backend, journal errors; unwritable --out
        print(f"redarm bench: error: {err}")
        return 2
    if args.resume:
        print(f"resuming {journal.path}: {len(journal.done)} work items already done")
    try:
        results = run_benchmark(config, journal, backend, progress=not args.no_progress)
    except STOPS as err:
        return report_stop("redarm bench", err, journal.path, args)
    except ValueError as err:  # a policy that cannot be built (checked before any work)
        print(f"redarm bench: error: {err}")
        return 2
    paths = write_outputs(results, out)
    if args.ompl_log is not None:
        for i, path in enumerate(write_ompl_logs(results, args.ompl_log)):
            paths[f"ompl log {i}" if i else "ompl log"] = path
    print((out / "results.md").read_text())
    for label, path in paths.items():
        print(f"{label:9s} {path}")
    return 0
