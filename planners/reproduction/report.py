"""Markdown tables of a benchmark result, the paper's numbers beside ours (labelled)."""

from __future__ import annotations

from pathlib import Path

from planners.evaluation.tables import cell, markdown_table


def _policy_label(spec: str) -> str:
    """``sb3:/long/path/model.zip`` -> ``sb3:model.zip``; ``privileged:hs`` -> ``hs
    (privileged)``; planner names unchanged."""
    if spec.startswith("sb3:"):
        return f"sb3:{Path(spec[4:]).name}"
    if spec.startswith("privileged:"):
        return f"{spec.removeprefix('privileged:')} (privileged)"
    return spec


def markdown_report(results: dict) -> str:
    """The whole report: planner table, Fig. 7 table, Table 2, dynamic episodes."""
    cfg = results["config"]
    parts = [f"Static scenarios: {cfg['n_scenarios']} of {cfg.get('static_env', 'n/a')} "
             f"(env seeds {cfg['seed']}.."
             f"{cfg['seed'] + cfg['n_scenarios'] - 1}), largest budget {max(cfg['budgets'])} s, "
             f"{cfg['workers']} worker(s); wall time {results['wall_time_s']['total']:.0f} s."]

    pt = results["planner_table"]
    parts.append(f"\n### Static planning, budget {pt['budget_s']} s\n")
    parts.append(markdown_table(
        ["planner", "success", "first solution median [s]", "first solution p90 [s]",
         "cost median", "whole-run time median [s]", "collision checks median"],
        [[n, cell(r["success_rate"], "{:.0%}"), cell(r["first_solution_median_s"]),
          cell(r["first_solution_p90_s"]), cell(r["cost_median"]), cell(r["run_time_median_s"]),
          cell(r["collision_checks_median"], "{:.0f}")] for n, r in pt["rows"].items()]))
    parts.append("\n(success, time and cost as if the budget were the table's: read from one run"
                 " at the largest budget; anytime planners use their whole run budget)")

    f7 = results["fig7_success_vs_budget"]
    parts.append("\n### Fig. 7: success rate against planning budget\n")
    rows = [[n] + [cell(y, "{:.0%}") for y in ys] for n, ys in f7["success_rate"].items()]
    rows += [[f"paper: {n}"] + [""] * (len(f7["budgets_s"]) - 1) + [cell(v, "{:.0%}")]
             for n, v in results["paper"]["success_at_30s"].items()]
    parts.append(markdown_table(["planner"] + [f"{b:g} s" for b in f7["budgets_s"]], rows))
    if max(f7["budgets_s"]) != 30.0:
        parts.append("\n(the paper's figures are at 30 s; this run's largest budget is "
                     f"{max(f7['budgets_s']):g} s)")

    t2 = results["table2_motion_time"]
    parts.append("\n### Table 2: Eq. (16) motion time [s] by number of joints N "
                 "(mean over solved scenarios), TOPP-RA duration and planning time\n")
    rows = []
    for n, r in t2.items():
        if not r.get("solved"):
            rows.append([n, "0"] + ["n/a"] * 8)
            continue
        rows.append([n, str(r["solved"])] + [cell(x, "{:.1f}") for x in r["eq16_rows_s"]]
                    + [cell(r["trajectory_duration_s"], "{:.1f}"),
                       cell(r["planning_time_mean_s"])])
    rows += [[f"paper: {n}", ""] + [f"{x:.1f}" for x in v] + ["", ""]
             for n, v in results["paper"]["table2_s"].items()]
    parts.append(markdown_table(["planner", "solved"] + [f"N={k}" for k in range(1, 7)]
                        + ["TOPP-RA [s]", "planning [s]"], rows))

    matrix = results["dynamic_matrix"]
    if matrix:
        parts.append(f"\n### Dynamic episodes: tier x policy x mode ({cfg['n_episodes']} "
                     f"episodes each, env seeds {cfg['episode_seed']}.."
                     f"{cfg['episode_seed'] + cfg['n_episodes'] - 1}, PyBullet ground truth)\n")
        parts.append(markdown_table(
            ["tier", "policy", "mode", "episodes", "success", "collision", "timeout",
             "motion time [s]", "step ms median", "step ms p99", "step ms max"],
            [[r["env_id"].removeprefix("redarm_gym/"), _policy_label(r["policy"]), r["mode"],
              str(r["episodes"]), cell(r["success_rate"], "{:.1%}"),
              cell(r["collision_rate"], "{:.1%}"), cell(r["timeout_rate"], "{:.1%}"),
              cell(r["mean_motion_time"], "{:.1f}"), cell(r["step_time_ms"]["median"], "{:.2f}"),
              cell(r["step_time_ms"]["p99"], "{:.1f}"), cell(r["step_time_ms"]["max"], "{:.1f}")]
             for r in matrix]))
        for moved in results.get("dynamic_transferred", []):
            parts.append(f"\n{_policy_label(moved['policy'])} on "
                         f"{moved['env_id'].removeprefix('redarm_gym/')}: trained on "
                         f"{moved['trained_on'].removeprefix('redarm_gym/')}, sees the "
                         f"{moved['slots']} obstacles nearest the arm "
                         "(planners/rl/tier_transfer.py)")
        for skip in results.get("dynamic_skipped", []):
            why = skip["reason"].split(";")[0]
            parts.append(f"\n{_policy_label(skip['policy'])} not run on "
                         f"{skip['env_id'].removeprefix('redarm_gym/')}: {why}")
        parts.append("\n(paused: the simulation waits for each predict call; realtime: its "
                     "wall-clock time passes in simulation, the previous command held; "
                     "privileged: the scripted policy reads the obstacles' true motion)")
    parts.append("\n(sb3:<file> = a Stable-Baselines3 agent of planners/rl/models, observation "
                 "only; how each was trained: planners/rl/models/README.md)")
    return "\n".join(parts) + "\n"
