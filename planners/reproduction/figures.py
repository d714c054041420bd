"""The paper's section 4 figures computed from static runs: Fig. 7, Fig. 8, Table 2.

Input: a list of ``StaticRun.to_dict()`` records. Output: plain dicts (JSON-ready).
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np

from planners.reproduction.motion_time import eq16_rows


def _by_planner(runs: list[dict]) -> dict[str, list[dict]]:
    out: dict[str, list[dict]] = defaultdict(list)
    for r in runs:
        out[r["planner"]].append(r)
    return dict(out)


def success_vs_budget(runs: list[dict], budgets: list[float]) -> dict[str, list[float]]:
    """Fig. 7: per planner, the share of scenarios with a collision-free path found before b."""
    curves = {}
    for name, rs in _by_planner(runs).items():
        found = np.array([r["first_solution_time"] if r["success"] else np.inf for r in rs])
        curves[name] = [float(np.mean(found <= b)) for b in budgets]
    return curves


def _best_cost_at(history: list, times: np.ndarray) -> np.ndarray:
    """Best cost so far at each time (inf before the first solution)."""
    out = np.full(len(times), np.inf)
    for t, c in history:
        out[times >= t] = np.minimum(out[times >= t], c)
    return out


def cost_vs_time(runs: list[dict], times: list[float]) -> dict[str, dict[str, list]]:
    """Fig. 8: per planner, quartiles of cost(t) / best cost any planner found for the scenario.

    Quartiles are over the scenarios the planner has solved by t; ``solved`` gives their share.
    """
    grid = np.asarray(times, dtype=np.float64)
    best: dict[int, float] = {}
    for r in runs:
        if r["success"]:
            best[r["scenario_seed"]] = min(best.get(r["scenario_seed"], np.inf), r["cost"])
    out = {}
    for name, rs in _by_planner(runs).items():
        rows = [_best_cost_at(r["cost_history"], grid) / best[r["scenario_seed"]]
                for r in rs if r["success"] and best.get(r["scenario_seed"], 0) > 0]
        mat = np.array(rows) if rows else np.full((0, len(grid)), np.inf)
        q = {"q25": [], "median": [], "q75": [], "solved": []}
        for k in range(len(grid)):
            col = mat[:, k]
            col = col[np.isfinite(col)]
            q["solved"].append(float(len(col) / max(len(rs), 1)))
            for key, p in (("q25", 25), ("median", 50), ("q75", 75)):
                q[key].append(float(np.percentile(col, p)) if len(col) else None)
        out[name] = q
    return out


def motion_time_table(runs: list[dict]) -> dict[str, dict]:
    """Table 2: per planner, mean per-joint motion time, the Eq. (16) rows, TOPP-RA duration and
    wall-clock planning time, over the scenarios the planner solved."""
    table = {}
    for name, rs in _by_planner(runs).items():
        ok = [r for r in rs if r["success"]]
        if not ok:
            table[name] = {"solved": 0}
            continue
        per_joint = np.mean([r["joint_motion_time"] for r in ok], axis=0)
        table[name] = {
            "solved": len(ok),
            "joint_motion_time_s": per_joint.tolist(),
            "eq16_rows_s": eq16_rows(per_joint).tolist(),
            "trajectory_duration_s": float(np.nanmean([r["trajectory_duration"] for r in ok])),
            "planning_time_mean_s": float(np.mean([r["planning_time"] for r in ok])),
        }
    return table


def planner_table(runs: list[dict], budget: float) -> dict[str, dict]:
    """Each planner as if its budget were ``budget`` [s] (read from the runs' histories):
    success, time to the first solution (median, p90), cost of the best path found by then,
    and the collision checks of the whole run."""
    table = {}
    for name, rs in _by_planner(runs).items():
        found = np.array([r["first_solution_time"] if r["success"] else np.inf for r in rs])
        cost = np.array([_best_cost_at(r["cost_history"], np.array([budget]))[0]
                         for r in rs if r["success"]])
        cost = cost[np.isfinite(cost)]
        table[name] = {
            "scenarios": len(rs),
            "success_rate": float(np.mean(found <= budget)),
            "first_solution_median_s": float(np.median(found)),
            "first_solution_p90_s": float(np.percentile(found, 90)),
            "cost_median": float(np.median(cost)) if cost.size else None,
            "run_time_median_s": float(np.median([r["planning_time"] for r in rs])),
            "collision_checks_median": float(np.median([r["n_collision_checks"] for r in rs])),
        }
    return table
