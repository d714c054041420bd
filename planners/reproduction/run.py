"""``run_benchmark``: the paper's section 4 on seeded scenarios, with peers, and the dynamic
matrix (every tier x policy x mode), as journaled work items on a backend.

Static part: every planner on every scenario once at the largest budget (see ``static_runs``),
from which Fig. 7 (success against budget), Fig. 8 (cost against time) and Table 2 (motion
times, planning time) are computed. Dynamic part: each policy on seeded episodes of each tier,
paused (the simulation waits for the policy) and in real time (its compute time passes in
simulation); success, collision and timeout rates from the env's PyBullet ground truth.

Every (scenario, planner) run and every episode is one work item
(``planners.evaluation.runner``), appended to the journal as it finishes; a resumed run reads
the finished ones back and the results are assembled in item order, so they do not depend on
completion order, on interruptions or on the backend.
"""

from __future__ import annotations

import json
import math
import os
import platform
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

import redarm_gym
from planners.evaluation import EpisodeResult, make_env, summarize
from planners.evaluation.records import Journal, json_safe
from planners.evaluation.runner import Backend, LocalBackend, WorkItem, run_items
from planners.reproduction import figures, paper
from planners.reproduction.dynamic_runs import policy_params, run_dynamic_episode
from planners.reproduction.policies import make_any_policy
from planners.reproduction.static_runs import run_static

DEFAULT_PLANNERS = ("hs-paper", "hs", "pso", "rrtstar", "ompl-rrtconnect", "ompl-rrtstar")
DEFAULT_BUDGETS = (0.003, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0)
# Every v1 tier with obstacles (Reach-v1 has none); the CLI adds the shipped agent.
DEFAULT_TIERS: tuple[str, ...] = tuple(
    env_id for env_id, tier in redarm_gym.V1_TIERS.items() if tier != "reach")
DEFAULT_POLICIES: tuple[str, ...] = ("hs", "privileged:hs", "ompl-rrtconnect", "straight-line")
MODES: tuple[str, ...] = ("paused", "realtime")
PRIVILEGED = "privileged:"  # policy prefix: the scripted policy with the obstacles' true motion
REPORT_SEED = 1_000_000  # reported figures use seeds from here up; tuning uses 0-9,999


class BenchConfigError(ValueError):
    """A benchmark configuration that cannot run."""


@dataclass(frozen=True)
class BenchConfig:
    """Every knob of a benchmark run; saved verbatim in the JSON and the journal."""

    n_scenarios: int = 100
    seed: int = REPORT_SEED  # scenario s = env seed (seed + s); planner seed = env seed
    planners: tuple[str, ...] = DEFAULT_PLANNERS
    budgets: tuple[float, ...] = DEFAULT_BUDGETS  # [s]; runs use the largest
    table_budget: float = 1.0  # [s] budget of the planner table
    max_iterations: int | None = None  # iteration limit of each static run (None: budget only)
    static_env: str = redarm_gym.DEFAULT_ENV_ID  # env id of the static scenarios (frozen at reset)
    tiers: tuple[str, ...] = DEFAULT_TIERS  # env ids of the dynamic episodes
    policies: tuple[str, ...] = DEFAULT_POLICIES  # names, "privileged:NAME", "sb3:PATH"
    modes: tuple[str, ...] = MODES
    n_episodes: int = 100  # per tier, policy and mode
    episode_seed: int = REPORT_SEED  # episode i = env seed episode_seed + i
    workers: int = field(default_factory=lambda: os.cpu_count() or 1)

    def __post_init__(self) -> None:
        if self.n_scenarios < 1 or self.n_episodes < 0 or self.workers < 1:
            raise BenchConfigError("n_scenarios and workers must be >= 1, n_episodes >= 0")
        if not self.budgets or min(self.budgets) <= 0:
            raise BenchConfigError(f"budgets must be positive, got {self.budgets}")
        if self.max_iterations is not None and self.max_iterations < 1:
            raise BenchConfigError(f"max_iterations must be >= 1, got {self.max_iterations}")
        bad = sorted(set(self.modes) - set(MODES))
        if bad or not self.modes:
            raise BenchConfigError(f"modes must be some of {', '.join(MODES)}, got {self.modes}")
        unknown = sorted({*self.tiers, self.static_env} - set(redarm_gym.ENV_IDS))
        if unknown:
            raise BenchConfigError(f"unknown env id(s) {', '.join(unknown)}; registered: "
                                   f"{', '.join(redarm_gym.ENV_IDS)}")

    def identity(self) -> dict:
        """What the results depend on (all but ``workers``): a journal resumes only under the
        same identity."""
        return {k: v for k, v in asdict(self).items() if k != "workers"}


# A small run CI can afford: the whole matrix of policies and modes, on the first tier only.
QUICK = BenchConfig(n_scenarios=4, budgets=(0.01, 0.1, 0.5), table_budget=0.5,
                    tiers=DEFAULT_TIERS[:1], n_episodes=1)


def split_policy(entry: str) -> tuple[str, bool]:
    """``"privileged:hs"`` -> ``("hs", True)``; ``"hs"`` -> ``("hs", False)``."""
    if entry.startswith(PRIVILEGED):
        return entry[len(PRIVILEGED):], True
    return entry, False


def check_policies(config: BenchConfig) -> dict[str, str]:
    """Build every (tier, policy) of ``config`` once, in this process, before any work: bad
    names or parameters raise (``ValueError``). A learned agent trained on another v1 tier
    runs there through its nearest obstacle slots (``planners.rl.tier_transfer``; listed
    by :func:`transferred_agents`); one trained for other env settings still is not run
    there: returns ``{"tier|policy": reason}`` for those."""
    from planners.rl.errors import EnvMismatchError
    from planners.rl.metadata import ModelMetadata
    from planners.rl.tier_transfer import transfer_slots

    skipped = {}
    for env_id in config.tiers if config.n_episodes else ():
        env = make_env(env_id)
        try:
            for entry in config.policies:
                spec, privileged = split_policy(entry)
                if not spec.startswith("sb3:"):
                    make_any_policy(spec, env, **policy_params(spec, privileged))
                    continue
                if not Path(spec[4:]).is_file():
                    raise BenchConfigError(f"{spec}: model file does not exist")
                meta = ModelMetadata.load(Path(spec[4:]))
                try:
                    meta.check_env(env)
                except EnvMismatchError as err:
                    try:
                        transfer_slots(meta, env)
                    except EnvMismatchError:
                        skipped[f"{env_id}|{entry}"] = str(err)
        finally:
            env.close()
    return skipped


def transferred_agents(config: BenchConfig, skipped: dict[str, str]) -> list[dict]:
    """The (tier, sb3 agent) pairs of ``config`` run on a tier other than the agent's
    training env (not in ``skipped``): tier, policy, training env id, slots the agent sees."""
    from planners.rl.metadata import ModelMetadata
    from redarm_gym.envs.tiers import TIERS

    out = []
    for entry in config.policies:
        spec, _ = split_policy(entry)
        if not spec.startswith("sb3:") or not config.n_episodes:
            continue
        trained = ModelMetadata.load(Path(spec[4:])).env_id
        for env_id in config.tiers:
            if env_id != trained and f"{env_id}|{entry}" not in skipped:
                out.append({"env_id": env_id, "policy": entry, "trained_on": trained,
                            "slots": TIERS[redarm_gym.V1_TIERS[trained]].max_obstacles})
    return out


def work_items(config: BenchConfig, skipped: dict[str, str] | None = None) -> list[WorkItem]:
    """The static runs, then the episodes, of ``config``, each under a unique key; none for
    the ``skipped`` (tier, policy) pairs (see :func:`check_policies`)."""
    budget = max(config.budgets)
    items = [WorkItem(f"static/{name}/{s}", static_record,
                      (s, name, budget, None, None, config.static_env,
                       config.max_iterations))
             for s in scenario_seeds(config) for name in config.planners]
    for env_id in config.tiers:
        for entry in config.policies:
            if f"{env_id}|{entry}" in (skipped or {}):
                continue
            spec, privileged = split_policy(entry)
            params = policy_params(spec, privileged)
            if spec.startswith("sb3:"):
                params = {"other_tiers": True}
            for mode in config.modes:
                items += [WorkItem(f"episode/{env_id}/{entry}/{mode}/{seed}",
                                   run_dynamic_episode,
                                   (env_id, spec, params, seed, mode == "realtime"))
                          for seed in episode_seeds(config)]
    return items


def static_record(*args: object) -> dict:
    """``run_static(*args)`` as a JSON-ready dict (the static work item)."""
    return run_static(*args).to_dict()


def scenario_seeds(config: BenchConfig) -> list[int]:
    return [config.seed + s for s in range(config.n_scenarios)]


def episode_seeds(config: BenchConfig) -> list[int]:
    return [config.episode_seed + i for i in range(config.n_episodes)]


def run_benchmark(config: BenchConfig, journal: Journal | None = None,
                  backend: Backend | None = None, progress: bool = True) -> dict:
    """Run (or finish, from ``journal``) the static and dynamic experiments on ``backend``
    (default: ``config.workers`` local processes, results kept in memory only); returns the
    JSON-ready results (raises ``RunInterrupted`` on SIGINT / SIGTERM)."""
    t0 = time.perf_counter()
    journal = journal if journal is not None else Journal(None, config.identity())
    backend = backend if backend is not None else LocalBackend(config.workers)
    skipped = check_policies(config)
    items = work_items(config, skipped)
    done = run_items(items, journal, backend, desc="bench", progress=progress)
    runs, episodes = [], []
    for item, result in zip(items, done, strict=True):
        if item.key.startswith("static/"):
            runs.append(_static_record(result))
        else:
            env_id, spec, params, _, realtime = item.args
            entry = PRIVILEGED + spec if params.get("privileged") else spec
            episodes.append({"env_id": env_id, "policy": entry,
                             "mode": "realtime" if realtime else "paused", **result})
    runs.sort(key=lambda r: (r["planner"], r["scenario_seed"]))
    budget = max(config.budgets)
    times = np.geomspace(min(config.budgets), budget, 40).tolist()
    return {
        "config": asdict(config),
        "machine": {"platform": platform.platform(), "processor": platform.processor(),
                    "cpu_count": os.cpu_count(), "python": platform.python_version()},
        "wall_time_s": {"total": time.perf_counter() - t0},
        "scenario_seeds": scenario_seeds(config),
        "fig7_success_vs_budget": {"budgets_s": list(config.budgets),
                                   "success_rate": figures.success_vs_budget(runs,
                                                                             config.budgets)},
        "fig8_cost_vs_time": {"times_s": times, "normalised_cost": figures.cost_vs_time(runs,
                                                                                     times)},
        "table2_motion_time": figures.motion_time_table(runs),
        "planner_table": {"budget_s": config.table_budget,
                          "rows": figures.planner_table(runs, config.table_budget)},
        "dynamic_matrix": dynamic_matrix(config, episodes),
        "dynamic_skipped": [{"env_id": k.split("|")[0], "policy": k.split("|", 1)[1],
                             "reason": why} for k, why in skipped.items()],
        "dynamic_transferred": transferred_agents(config, skipped),
        "paper": {"success_at_30s": paper.PAPER_SUCCESS_AT_30S, "table2_s": paper.PAPER_TABLE2,
                  "counterparts": paper.PAPER_COUNTERPART},
        "runs": runs,
        "episodes": episodes,
    }


def _static_record(record: dict) -> dict:
    """A journaled ``StaticRun`` record with its JSON nulls back as numbers: inf for the time
    and cost of a run without a solution, NaN for the other fields."""
    out = dict(record)
    for key, value in record.items():
        if value is None:
            out[key] = math.inf if key in ("first_solution_time", "cost") else math.nan
    out["joint_motion_time"] = [math.nan if v is None else v
                                for v in record["joint_motion_time"]]
    return out


def dynamic_matrix(config: BenchConfig, episodes: list[dict]) -> list[dict]:
    """One ``summarize`` row per (tier, policy, mode) of ``config``, in its order."""
    rows = []
    for env_id in config.tiers:
        for entry in config.policies:
            for mode in config.modes:
                cell = [EpisodeResult.from_record(
                    {k: v for k, v in e.items() if k not in ("env_id", "policy", "mode")})
                        for e in episodes
                        if (e["env_id"], e["policy"], e["mode"]) == (env_id, entry, mode)]
                if cell:
                    rows.append({"env_id": env_id, "mode": mode,
                                 **summarize(entry, cell).to_dict()})
    return rows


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
