"""Short SB3 training runs: learning on the easy variant Reach-v0, checkpoints, resume, Ctrl-C.

The learning run (SAC + HER, 1500 steps, small nets) takes ~20-40 s on a shared 2-core machine;
the mechanics tests (Ctrl-C, subprocess envs, PPO) use the toy PointGoal env to stay fast.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from fixtures.point_env import ENV_ID as POINT_ID

pytest.importorskip("stable_baselines3", reason="needs stable_baselines3 (pip install -e '.[rl]')")

from planners.rl import (
    Algorithm,
    CheckpointNotFoundError,
    EnvMismatchError,
    TrainConfig,
    load_sb3_policy,
    train,
)

FIXTURES_ROOT = str(Path(__file__).resolve().parents[1])  # tests/: where `fixtures` lives
REACH = "redarm_gym/Reach-v0"  # no obstacles, goals 0.2-0.6 m from the start, dense reward
FAST = {"learning_starts": 300, "ent_coef": 0.01}


def _config(out: Path, steps: int, **kw) -> TrainConfig:
    base = dict(
        algo=Algorithm.SAC, out_dir=out, total_timesteps=steps, env_id=REACH,
        env_kwargs={}, her=True, net_arch=(64, 64), hyperparams=FAST, eval_freq=1000,
        eval_episodes=5, checkpoint_freq=1000, progress_bar=False, seed=0,
    )
    base.update(kw)
    return TrainConfig(**base)


@pytest.fixture(scope="module")
def trained(tmp_path_factory: pytest.TempPathFactory):
    out = tmp_path_factory.mktemp("sac_her")
    return out, train(_config(out, 1500, eval_freq=1500))


def test_short_training_improves_over_untrained(trained) -> None:
    _, result = trained
    first, last = result.eval_history[0], result.eval_history[-1]
    assert first["timesteps"] == 0 and last["timesteps"] == 1500
    # dense return = -sum over steps of the tool-target distance [m] on the same 5 seeded
    # episodes: the untrained policy drifts (~ -400), the trained one closes in (~ -100)
    assert last["mean_return"] > first["mean_return"] + 100.0, result.eval_history
    assert last["mean_return"] > 0.5 * first["mean_return"]


def test_saved_files_and_metadata(trained) -> None:
    out, result = trained
    for name in ("model.zip", "model.json", "best_model.zip", "eval.csv", "run.json",
                 "checkpoints/step_1000.zip", "checkpoints/replay_buffer.pkl"):
        assert (out / name).is_file(), name
    assert any((out / "tb").rglob("events.out.tfevents*"))
    meta = json.loads((out / "model.json").read_text())
    assert meta["env_id"] == REACH and meta["env_kwargs"]["n_obstacles"] == 0
    assert meta["num_timesteps"] == 1500 and meta["her"] and meta["algo"] == "sac"
    assert "stable-baselines3" in meta["versions"] and meta["command_line"]
    run = json.loads((out / "run.json").read_text())
    assert run["invocations"][0]["env_steps_per_s"] > 0
    assert len((out / "eval.csv").read_text().splitlines()) == 1 + 2
    # best_model is the evaluation ranked first by (success, fewer collisions, return)
    rank = [(h["success_rate"], -h["collision_rate"], h["mean_return"], h["timesteps"])
            for h in result.eval_history]
    best = json.loads((out / "best_model.json").read_text())
    assert best["num_timesteps"] == max(rank)[3]


def test_save_load_round_trip_same_actions(trained) -> None:
    out, result = trained
    env = gym.make(REACH)
    policy = load_sb3_policy(out / "model.zip", env)
    rng = np.random.default_rng(0)
    for _ in range(10):
        obs = {k: rng.uniform(-1, 1, s.shape).astype(np.float32)
               for k, s in env.observation_space.items()}
        a_mem, _ = result.model.predict(obs, deterministic=True)
        a_disk, _ = policy.predict(obs, deterministic=True)
        np.testing.assert_array_equal(a_mem, a_disk)


def test_loading_with_other_env_settings_fails(trained) -> None:
    out, _ = trained
    with pytest.raises(EnvMismatchError, match=r"n_obstacles=1 \(trained with 0\)"):
        load_sb3_policy(out / "model.zip", gym.make(REACH, n_obstacles=1))
    with pytest.raises(EnvMismatchError, match=r"env id 'redarm_gym/Avoid-v0'"):
        load_sb3_policy(out / "model.zip", gym.make("redarm_gym/Avoid-v0"))
    with pytest.raises(EnvMismatchError, match=r"max_episode_steps=10 \(trained with 300\)"):
        load_sb3_policy(out / "model.zip", gym.make(REACH, max_episode_steps=10))


def test_other_reward_only_warns(trained) -> None:
    out, _ = trained
    with pytest.warns(UserWarning, match="reward_type='sparse' \\(trained with 'dense'\\)"):
        policy = load_sb3_policy(out / "model.zip", gym.make(REACH, reward_type="sparse"))
    assert policy.metadata.env_kwargs["reward_type"] == "dense"


def test_resume_continues_to_the_total(trained, tmp_path: Path) -> None:
    out, _ = trained
    import shutil

    copy = tmp_path / "run"
    shutil.copytree(out, copy)
    result = train(_config(copy, 1700, resume=True, eval_freq=0))
    assert result.num_timesteps == 1700 and not result.interrupted
    run = json.loads((copy / "run.json").read_text())
    assert [i["end_timesteps"] for i in run["invocations"]] == [1500, 1700]
    assert (copy / "checkpoints/step_1700.zip").is_file()
    with pytest.raises(EnvMismatchError, match="env_kwargs"):
        train(_config(copy, 2400, resume=True, env_kwargs={"n_obstacles": 1}))


def test_resume_without_checkpoint(tmp_path: Path) -> None:
    with pytest.raises(CheckpointNotFoundError, match="no checkpoint"):
        train(_config(tmp_path, 100, resume=True))


def test_ctrl_c_saves_checkpoint_and_exits_cleanly(tmp_path: Path) -> None:
    cmd = [sys.executable, "-m", "planners.cli", "train", "--algo", "td3", "--her",
           "--timesteps", "1000000", "--env", POINT_ID, "--out", str(tmp_path),
           "--checkpoint-freq", "100", "--eval-freq", "0", "--net-arch", "16",
           "--no-progress-bar", "--hyperparams", '{"learning_starts": 50}']
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env={**os.environ, "OMP_NUM_THREADS": "1",
                                 "PYTHONPATH": os.pathsep.join([FIXTURES_ROOT, *sys.path])})
    deadline = time.monotonic() + 40
    while not (tmp_path / "checkpoints" / "step_100.zip").exists():
        assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()[0]
        time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 130, out
    assert "interrupted: checkpoint saved" in out and "Traceback" not in out
    steps = max(int(p.stem.split("_")[1]) for p in (tmp_path / "checkpoints").glob("step_*.zip"))
    assert 100 <= steps < 1_000_000
    assert json.loads((tmp_path / "run.json").read_text())["invocations"][0]["interrupted"]


def test_two_envs_in_subprocesses(tmp_path: Path) -> None:
    result = train(_config(tmp_path, 200, n_envs=2, eval_freq=0, checkpoint_freq=0,
                           env_id=POINT_ID, hyperparams={"learning_starts": 100}))
    assert result.num_timesteps == 200 and result.steps_per_second > 0


def test_bad_configs(tmp_path: Path) -> None:
    from planners.rl import RLError, UnknownAlgorithmError

    with pytest.raises(RLError, match="off-policy"):
        train(_config(tmp_path, 100, algo=Algorithm.PPO, her=True))
    with pytest.raises(UnknownAlgorithmError, match="choose one of sac, td3, ppo"):
        Algorithm.parse("dqn")
    with pytest.raises(RLError, match="n_envs must be >= 1"):
        train(_config(tmp_path, 100, n_envs=0))


def test_ppo_runs(tmp_path: Path) -> None:
    result = train(_config(tmp_path, 256, algo=Algorithm.PPO, her=False, eval_freq=0,
                           env_id=POINT_ID, hyperparams={"n_steps": 128, "batch_size": 64}))
    assert result.num_timesteps >= 256


def test_progress_reward_with_her_relabels(tmp_path: Path) -> None:
    from planners.rl.rewards import RewardChoice

    result = train(_config(tmp_path, 400, env_id=POINT_ID, reward=RewardChoice.PROGRESS,
                           eval_freq=0, checkpoint_freq=0, hyperparams={"learning_starts": 100}))
    assert result.num_timesteps == 400  # HER's compute_reward found prev_achieved_goal in info
    buffer = result.model.replay_buffer
    assert buffer.copy_info_dict and "prev_achieved_goal" in buffer.infos[0][0]
    meta = json.loads((tmp_path / "model.json").read_text())
    assert meta["extra"]["reward"] == "progress"
