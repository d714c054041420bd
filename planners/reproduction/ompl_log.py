"""A benchmark result as OMPL benchmark logs, the input of ``ompl_benchmark_statistics`` and
Planner Arena (the log format of OMPL's ``doc/markdown/benchmark.md``).

One log per experiment: ``static.log`` (every planner, ours and OMPL's, on the static
scenarios: one run per scenario) and ``dynamic_<tier>_<mode>.log`` per cell of the dynamic
matrix (every policy: one run per episode). Each run has OMPL's ``time`` [s], ``solved`` and
``length`` (our joint-space path cost for the static runs, the env's ``path_length`` for
episodes) and our own properties: collision checks, clearance [m], motion time [s] and, for
episodes, execution collision and timeout (PyBullet ground truth) and step-time percentiles
[ms]. ``time`` includes any path simplification (the OMPL planners simplify within their
budget), so no separate ``simplification time`` column is written. Static runs also carry
OMPL-style progress data: (time, best cost) at every improvement.
"""

from __future__ import annotations

import datetime
import math
import platform
import socket
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

import redarm_gym

Property = tuple[str, str, Callable[[dict], Any]]  # (name, OMPL type, value of a record)


def _num(value: Any) -> float:
    return math.nan if value is None else float(value)


STATIC_PROPERTIES: tuple[Property, ...] = (
    ("time", "REAL", lambda r: r["planning_time"]),
    ("solved", "BOOLEAN", lambda r: r["success"]),
    ("length", "REAL", lambda r: r["cost"]),
    ("first solution time", "REAL", lambda r: r["first_solution_time"]),
    ("collision checks", "INTEGER", lambda r: r["n_collision_checks"]),
    ("clearance", "REAL", lambda r: r.get("min_clearance")),
    ("motion time", "REAL", lambda r: r["trajectory_duration"]),
    ("scenario seed", "INTEGER", lambda r: r["scenario_seed"]),
)

EPISODE_PROPERTIES: tuple[Property, ...] = (
    ("time", "REAL", lambda e: float(np.sum(e["step_times_ms"])) / 1e3),
    ("solved", "BOOLEAN", lambda e: e["success"]),
    ("length", "REAL", lambda e: e["path_length"]),
    ("execution collision", "BOOLEAN", lambda e: e["collision"]),
    ("timeout", "BOOLEAN", lambda e: e["timeout"]),
    ("clearance", "REAL", lambda e: e["min_clearance"]),
    ("motion time", "REAL", lambda e: e["sim_time"] if e["success"] else math.nan),
    ("simulated time", "REAL", lambda e: e["sim_time"]),
    ("held steps", "INTEGER", lambda e: e["held_steps"]),
    ("step time median ms", "REAL", lambda e: _percentile(e["step_times_ms"], 50)),
    ("step time p99 ms", "REAL", lambda e: _percentile(e["step_times_ms"], 99)),
    ("step time max ms", "REAL", lambda e: _percentile(e["step_times_ms"], 100)),
    ("episode seed", "INTEGER", lambda e: e["seed"]),
)


def _percentile(values: Sequence[float], q: float) -> float:
    return float(np.percentile(values, q)) if len(values) else math.nan


def _value(value: Any, kind: str) -> str:
    """One value as OMPL writes it (booleans 0/1; missing, NaN and inf as ``nan``, which
    ``ompl_benchmark_statistics`` stores as NULL)."""
    if kind == "BOOLEAN":
        return str(int(bool(value)))
    if value is None:
        return "nan"
    if kind == "INTEGER":
        return str(int(value))
    v = float(value)
    return repr(v) if math.isfinite(v) else "nan"


def _label(entry: str) -> str:
    if entry.startswith("sb3:"):
        return f"sb3:{Path(entry[4:]).name}"
    return entry.replace("privileged:", "privileged_")


def _log(name: str, setup: str, properties: dict[str, str], seed: int, time_limit: float,
         total_time: float, planners: dict[str, list[dict]], props: Sequence[Property],
         progress: Callable[[dict], list] | None = None) -> str:
    """The text of one experiment's log."""
    lines = [f"redarm-gym version {redarm_gym.__version__}", f"Experiment {name}",
             f"{len(properties)} experiment properties",
             *[f"{k} STRING = {v}" for k, v in properties.items()],
             f"Running on {socket.gethostname()}",
             f"Starting at {datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M:%S}",
             "<<<|", setup, "|>>>", "<<<|", f"{platform.platform()} {platform.processor()}",
             "|>>>", f"{seed} is the random seed", f"{time_limit!r} seconds per run",
             "0 MB per run", f"{max(map(len, planners.values()), default=0)} runs per planner",
             f"{total_time!r} seconds spent to collect the data", f"{len(planners)} planners"]
    for planner, records in planners.items():
        lines += [planner, "0 common properties", f"{len(props)} properties for each run",
                  *[f"{p} {kind}" for p, kind, _ in props], f"{len(records)} runs"]
        lines += ["".join(f"{_value(get(r), kind)}; " for _, kind, get in props)
                  for r in records]
        if progress is not None:
            lines += ["2 progress properties", "time REAL", "best cost REAL",
                      f"{len(records)} runs"]
            lines += ["".join(f"{t!r},{c!r},;" for t, c in progress(r)) for r in records]
        lines.append(".")
    return "\n".join(lines) + "\n"


def write_ompl_logs(results: dict, out_dir: Path) -> list[Path]:
    """The logs of a ``run_benchmark`` result in ``out_dir``; returns their paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    cfg = results["config"]
    by_planner: dict[str, list[dict]] = {}
    for r in results["runs"]:
        by_planner.setdefault(r["planner"], []).append(r)
    paths = [out_dir / "static.log"]
    paths[0].write_text(_log(
        "redarm_static", f"{cfg['static_env']}, obstacles frozen at reset; "
        f"scenario seeds {cfg['seed']}..{cfg['seed'] + cfg['n_scenarios'] - 1}, one run "
        "per scenario at the largest budget; length = joint-space path cost; motion time = "
        "TOPP-RA duration [s]", {"env_id": cfg["static_env"]}, cfg["seed"],
        float(max(cfg["budgets"])), float(sum(_num(r["planning_time"]) for r in results["runs"])),
        by_planner, STATIC_PROPERTIES,
        progress=lambda r: [(float(t), float(c)) for t, c in r["cost_history"]]))
    for row in results["dynamic_matrix"]:
        env_id, mode = row["env_id"], row["mode"]
        cell = [e for e in results["episodes"] if (e["env_id"], e["mode"]) == (env_id, mode)]
        planners: dict[str, list[dict]] = {}
        for e in cell:
            planners.setdefault(_label(e["policy"]), []).append(e)
        tier = env_id.removeprefix("redarm_gym/")
        path = out_dir / f"dynamic_{tier}_{mode}.log"
        if path in paths:
            continue
        path.write_text(_log(
            f"redarm_dynamic_{tier}_{mode}", f"{env_id}, {mode} mode, episode seeds "
            f"{cfg['episode_seed']}..{cfg['episode_seed'] + cfg['n_episodes'] - 1}; time = "
            "policy compute time of the episode [s]; length = info['path_length']; time limit "
            "= the longest simulated episode [s]", {"env_id": env_id, "mode": mode},
            cfg["episode_seed"], max((_num(e["sim_time"]) for e in cell), default=0.0),
            float(sum(_num(e["wall_time"]) for e in cell)), planners, EPISODE_PROPERTIES))
        paths.append(path)
    return paths
