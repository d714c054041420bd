"""``redarm bench``: the paper's section 4 (Fig. 7, Fig. 8, Table 2, dynamic runs) with peers."""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

NAME = "bench"
HELP = "reproduce the paper's experiments next to OMPL and the other planners"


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
                        help="a small run CI can afford (4 scenarios, budgets <= 0.5 s)")
    parser.add_argument("--scenarios", type=int, help="number of seeded scenarios (default 100)")
    parser.add_argument("--seed", type=int, help="first scenario seed (default 0)")
    parser.add_argument("--planners", type=_names, help="comma-separated planner names")
    parser.add_argument("--budgets", type=_floats, help="comma-separated budgets [s]")
    parser.add_argument("--table-budget", type=float, help="budget of the planner table [s]")
    parser.add_argument("--policies", type=_names,
                        help="comma-separated policies for the dynamic episodes (sb3:PATH too)")
    parser.add_argument("--episodes", type=int, help="dynamic episodes per policy (default 100)")
    parser.add_argument("--workers", type=int, help="parallel processes (default: all cores)")
    parser.add_argument("--out", default="out/bench", help="output folder")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bars")


def config_from_args(args: argparse.Namespace):
    """The ``BenchConfig`` the arguments describe (``--quick`` first, then explicit options)."""
    from planners.reproduction import QUICK, BenchConfig
    from planners.rl.shipped import shipped_agent_policy

    base = QUICK if args.quick else BenchConfig()
    changes = {k: v for k, v in {
        "n_scenarios": args.scenarios, "seed": args.seed, "planners": args.planners,
        "budgets": args.budgets, "table_budget": args.table_budget, "policies": args.policies,
        "n_episodes": args.episodes, "workers": args.workers}.items() if v is not None}
    if args.policies is None:
        agent = shipped_agent_policy()
        if agent is not None:
            changes["policies"] = (*base.policies, agent)
    return dataclasses.replace(base, **changes)


def run(args: argparse.Namespace) -> int:
    from planners.reproduction import run_benchmark, write_outputs

    try:
        config = config_from_args(args)
    except ValueError as err:
        print(f"redarm bench: {err}")
        return 2
    results = run_benchmark(config, progress=not args.no_progress)
    paths = write_outputs(results, Path(args.out))
    print((Path(args.out) / "results.md").read_text())
    for label, path in paths.items():
        print(f"{label:9s} {path}")
    return 0
