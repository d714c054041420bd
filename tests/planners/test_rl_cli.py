"""``redarm train`` / ``redarm eval`` end to end: the table and the JSON for each policy kind."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from fixtures.optional import requires
from fixtures.point_env import ENV_ID

from planners.cli import main
from planners.registry import planner_names
from planners.rl.shipped import SHIPPED_MODEL

pytestmark = requires("stable_baselines3")


@pytest.fixture(scope="module")
def toy_model(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("toy")
    rc = main(["train", "--algo", "sac", "--her", "--timesteps", "300", "--env", ENV_ID,
               "--out", str(out), "--eval-freq", "0", "--checkpoint-freq", "0",
               "--net-arch", "16", "--no-progress-bar", "--no-tensorboard",
               "--hyperparams", '{"learning_starts": 100}'])
    assert rc == 0
    return out / "model.zip"


def test_eval_sb3_table_and_json(toy_model: Path, tmp_path: Path, capsys) -> None:
    out = tmp_path / "eval.json"
    rc = main(["eval", "--policy", f"sb3:{toy_model}", "--episodes", "3", "--seed", "5",
               "--env", ENV_ID, "--json", str(out)])
    assert rc == 0
    text = capsys.readouterr().out
    assert "| policy" in text and f"sb3:{toy_model}" in text
    report = json.loads(out.read_text())
    (row,) = report["policies"]
    assert report["episodes"] == 3 and [e["seed"] for e in row["per_episode"]] == [5, 6, 7]
    assert 0.0 <= row["success_rate"] <= 1.0 and row["mean_length"] > 0


def test_eval_refuses_model_trained_with_other_settings(toy_model: Path, tmp_path: Path,
                                                         capsys) -> None:
    rc = main(["eval", "--policy", f"sb3:{toy_model}", "--episodes", "1", "--env", ENV_ID,
               "--env-kwargs", '{"goal_range": 0.5}', "--json", str(tmp_path / "e.json")])
    assert rc == 2
    assert "goal_range=0.5 (trained with 0.3)" in capsys.readouterr().out


def test_eval_rejects_unknown_policy() -> None:
    with pytest.raises(SystemExit):
        main(["eval", "--policy", "dqn", "--episodes", "1"])


def test_eval_missing_model(tmp_path: Path, capsys) -> None:
    rc = main(["eval", "--policy", f"sb3:{tmp_path}/nope.zip", "--episodes", "1",
               "--env", ENV_ID, "--json", str(tmp_path / "e.json")])
    assert rc == 2 and "does not exist" in capsys.readouterr().out


@pytest.mark.slow
def test_eval_scripted_policies_table(tmp_path: Path, capsys) -> None:
    out = tmp_path / "eval.json"
    argv = ["eval", "--episodes", "1", "--env", "redarm_gym/Reach-v0", "--json", str(out),
            "--policy-params", '{"plan_budget": 0.05}']
    for name in planner_names():
        argv += ["--policy", name]
    assert main(argv) == 0
    text = capsys.readouterr().out
    names = [row["policy"] for row in json.loads(out.read_text())["policies"]]
    assert names == list(planner_names())
    for name in planner_names():
        assert f"| {name} " in text


def test_shipped_model_evaluates_out_of_the_box(tmp_path: Path, capsys) -> None:
    model = SHIPPED_MODEL
    assert model.is_file(), "the trained model is part of the repository"
    meta = json.loads(model.with_suffix(".json").read_text())
    assert meta["env_id"] == "redarm_gym/Avoid-v0" and meta["num_timesteps"] > 0
    out = tmp_path / "eval.json"
    rc = main(["eval", "--policy", f"sb3:{model}", "--env", meta["env_id"], "--episodes", "2",
               "--json", str(out)])
    assert rc == 0
    (row,) = json.loads(out.read_text())["policies"]
    assert row["episodes"] == 2 and row["mean_length"] > 0
