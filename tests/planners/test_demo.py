"""``redarm demo`` runs on the default scenario, succeeds, and writes its files."""

from __future__ import annotations

import json

import imageio.v2 as imageio

from planners.cli import main


def test_demo_default_seed_succeeds_and_writes_files(tmp_path, capsys) -> None:
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out), "--frame-every", "8"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] is True and summary["collision"] is False
    assert summary["min_clearance_m"] > 0
    assert summary["final_tool_error_m"] < 0.05
    ratios = summary["first_plan_limit_ratios"]
    for name in ("velocity_ratio", "acceleration_ratio", "jerk_ratio", "fd_acceleration_ratio"):
        assert max(ratios[name]) <= 1.0 + 1e-6, name
    frames = imageio.mimread(out / "demo.gif")
    assert len(frames) >= 5 and frames[0].shape[2] in (3, 4)
    assert frames[0].std() > 5  # a rendered scene, not a blank image
    assert (out / "trajectory.png").stat().st_size > 10_000
    assert (out / "trajectory.csv").read_text().count("\n") > 100
    assert "reached the target" in capsys.readouterr().out


def test_demo_rejects_unknown_planner(tmp_path, capsys) -> None:
    assert main(["demo", "--planner", "nope", "--out", str(tmp_path)]) == 2
    assert "hs" in capsys.readouterr().out  # the error lists the valid names
