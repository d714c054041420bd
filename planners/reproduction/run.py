"""``run_benchmark``: the paper's section 4 on seeded scenarios, in parallel, with peers.

Static part: every planner on every scenario once at the largest budget (see ``static_runs``),
from which Fig. 7 (success against budget), Fig. 8 (cost against time) and Table 2 (motion
times, planning time) are computed. Dynamic part: each policy on seeded episodes of the env with
moving obstacles (success and collision rates from the env's PyBullet ground truth).
"""

from __future__ import annotations

import json
import os
import platform
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from planners.evaluation import EpisodeResult, json_safe, summarize
from planners.reproduction import figures, paper
from planners.reproduction.dynamic_runs import run_episodes
from planners.reproduction.static_runs import run_static

DEFAULT_PLANNERS = ("hs-paper", "hs", "pso", "rrtstar", "ompl-rrtconnect", "ompl-rrtstar")
DEFAULT_BUDGETS = (0.003, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0)


@dataclass(frozen=True)
class BenchConfig:
    """Every knob of a benchmark run; saved verbatim in the JSON."""

    n_scenarios: int = 100
    seed: int = 0  # scenario s = env seed (seed + s); planner seed = env seed
    planners: tuple[str, ...] = DEFAULT_PLANNERS
    budgets: tuple[float, ...] = DEFAULT_BUDGETS  # [s]; runs use the largest
    table_budget: float = 1.0  # [s] budget of the planner table
    policies: tuple[str, ...] = ("hs", "hs-paper")  # add "sb3:PATH" for the learned agent
    n_episodes: int = 100
    episode_seed: int = 10_000
    workers: int = field(default_factory=lambda: os.cpu_count() or 1)

    def __post_init__(self) -> None:
        if self.n_scenarios < 1 or self.n_episodes < 0 or self.workers < 1:
            raise ValueError("n_scenarios and workers must be >= 1, n_episodes >= 0")
        if not self.budgets or min(self.budgets) <= 0:
            raise ValueError(f"budgets must be positive, got {self.budgets}")


QUICK = BenchConfig(n_scenarios=4, budgets=(0.01, 0.1, 0.5), table_budget=0.5, n_episodes=2)


def _parallel(fn, jobs: list[tuple], workers: int, desc: str, progress: bool) -> list:
    from tqdm.auto import tqdm

    out = []
    bar = tqdm(total=len(jobs), desc=desc, disable=not progress, unit="run")
    if workers == 1:
        for job in jobs:
            out.append(fn(*job))
            bar.update()
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            for fut in as_completed([pool.submit(fn, *job) for job in jobs]):
                out.append(fut.result())
                bar.update()
    bar.close()
    return out


def run_benchmark(config: BenchConfig, progress: bool = True) -> dict:
    """Run the static and dynamic experiments; returns the JSON-ready results."""
    t0 = time.perf_counter()
    seeds = [config.seed + s for s in range(config.n_scenarios)]
    budget = max(config.budgets)
    jobs = [(s, name, budget) for s in seeds for name in config.planners]
    runs = [r.to_dict() for r in
            _parallel(run_static, jobs, config.workers, "static planning", progress)]
    runs.sort(key=lambda r: (r["planner"], r["scenario_seed"]))
    t_static = time.perf_counter() - t0

    episodes: list[dict] = []
    if config.n_episodes:
        ep_seeds = [config.episode_seed + i for i in range(config.n_episodes)]
        chunks = [ep_seeds[i::config.workers] for i in range(config.workers)]
        jobs = [(p, c) for p in config.policies for c in chunks if c]
        for chunk in _parallel(run_episodes, jobs, config.workers, "dynamic episodes", progress):
            episodes.extend(chunk)
    times = np.geomspace(min(config.budgets), budget, 40).tolist()
    return {
        "config": asdict(config),
        "machine": {"platform": platform.platform(), "processor": platform.processor(),
                    "cpu_count": os.cpu_count(), "python": platform.python_version()},
        "wall_time_s": {"static": t_static, "total": time.perf_counter() - t0},
        "scenario_seeds": seeds,
        "fig7_success_vs_budget": {"budgets_s": list(config.budgets),
                                   "success_rate": figures.success_vs_budget(runs,
                                                                             config.budgets)},
        "fig8_cost_vs_time": {"times_s": times, "normalised_cost": figures.cost_vs_time(runs,
                                                                                     times)},
        "table2_motion_time": figures.motion_time_table(runs),
        "planner_table": {"budget_s": config.table_budget,
                          "rows": figures.planner_table(runs, config.table_budget)},
        "dynamic_episodes": _summarise_episodes(episodes),
        "paper": {"success_at_30s": paper.PAPER_SUCCESS_AT_30S, "table2_s": paper.PAPER_TABLE2,
                  "counterparts": paper.PAPER_COUNTERPART},
        "runs": runs,
        "episodes": episodes,
    }


def _summarise_episodes(episodes: list[dict]) -> dict[str, dict]:
    """``summarize`` of each policy's episode records, by policy name."""
    return {name: summarize(name, [EpisodeResult.from_record(
                {k: v for k, v in e.items() if k != "policy"})
                for e in episodes if e["policy"] == name]).to_dict()
            for name in sorted({e["policy"] for e in episodes})}


def write_outputs(results: dict, out_dir: Path) -> dict[str, Path]:
    """results.json, fig7_success.png, fig8_cost.png and results.md in ``out_dir``."""
    from planners.reproduction.plots import plot_cost, plot_success
    from planners.reproduction.report import markdown_report

    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {"json": out_dir / "results.json", "fig7": out_dir / "fig7_success.png",
             "fig8": out_dir / "fig8_cost.png", "markdown": out_dir / "results.md"}
    paths["json"].write_text(json.dumps(json_safe(results), indent=1))
    f7 = results["fig7_success_vs_budget"]
    plot_success(f7["success_rate"], f7["budgets_s"], paths["fig7"],
                 paper=results["paper"]["success_at_30s"])
    f8 = results["fig8_cost_vs_time"]
    plot_cost(f8["normalised_cost"], f8["times_s"], paths["fig8"])
    paths["markdown"].write_text(markdown_report(results))
    return paths
