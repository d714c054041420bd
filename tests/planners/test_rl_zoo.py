"""rl-baselines3-zoo trains on the redarm env with the repository's hyper-parameters file.

Runs ``python -m rl_zoo3.train`` as its users do (``--gym-packages redarm_gym``, ``-conf``
the file in ``planners/rl/zoo``) for a few hundred steps, with small networks so that it stays
short, and checks that the zoo saved its model and that SB3 loads it.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

import redarm_gym

pytest.importorskip("rl_zoo3")
pytest.importorskip("sb3_contrib")

ROOT = Path(__file__).resolve().parents[2]
CONF = ROOT / "planners" / "rl" / "zoo" / "hyperparams.yml"
ENV_ID = "redarm_gym/Avoid-v1"


def test_hyperparams_cover_every_registered_env() -> None:
    entries = yaml.safe_load(CONF.read_text())
    assert set(redarm_gym.ENV_IDS) <= set(entries)
    for env_id, params in entries.items():
        assert params["policy"] == "MultiInputPolicy", env_id
        assert params["replay_buffer_class"] == "HerReplayBuffer", env_id


def test_zoo_trains_tqc_her_on_the_env(tmp_path: Path) -> None:
    from sb3_contrib import TQC

    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]), "OMP_NUM_THREADS": "1"}
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "tqc", "--env", ENV_ID,
           "--gym-packages", "redarm_gym", "-conf", str(CONF), "-n", "400", "--seed", "0",
           "-f", str(tmp_path / "logs"), "--eval-freq", "-1", "-params", "learning_starts:301",
           "batch_size:32", "buffer_size:1000",
           "policy_kwargs:dict(net_arch=[32, 32], n_critics=2)"]
    res = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True,
                         timeout=480)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-3000:]
    name = ENV_ID.replace("/", "-")
    model = tmp_path / "logs" / "tqc" / f"{name}_1" / f"{name}.zip"
    assert model.is_file(), sorted(p.name for p in (tmp_path / "logs").rglob("*"))
    inference_only = {"buffer_size": 1, "replay_buffer_class": None, "replay_buffer_kwargs": {}}
    loaded = TQC.load(model, device="cpu", custom_objects=inference_only)
    assert loaded.num_timesteps == 400
