"""Saving models with their sidecar, and finding the checkpoint to resume from.

Layout of a training folder ``DIR``::

    DIR/run.json                    the run: config, command line, versions, throughput
    DIR/model.zip, model.json       final model (+ sidecar)
    DIR/best_model.zip, .json       best evaluated success rate so far
    DIR/checkpoints/step_<N>.zip    periodic and Ctrl-C checkpoints (+ sidecars)
    DIR/checkpoints/replay_buffer.pkl   replay buffer of the latest checkpoint (off-policy)
    DIR/eval.csv                    the training curve: success rate against steps
    DIR/tb/                         TensorBoard logs
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

from planners.rl.digest import record_digest
from planners.rl.errors import CheckpointNotFoundError
from planners.rl.metadata import ModelMetadata

_STEP_RE = re.compile(r"^step_(\d+)\.zip$")
REPLAY_BUFFER = "replay_buffer.pkl"


def save_model(model: BaseAlgorithm, path: Path, template: ModelMetadata) -> Path:
    """Save ``model`` to ``path`` (.zip) with its metadata sidecar and SHA-256; returns the
    .zip path."""
    path = Path(path).with_suffix(".zip")
    path.parent.mkdir(parents=True, exist_ok=True)
    model.save(path)
    record_digest(path)
    dataclasses.replace(template, num_timesteps=int(model.num_timesteps)).save(path)
    return path


def save_checkpoint(model: BaseAlgorithm, out_dir: Path, template: ModelMetadata) -> Path:
    """``out_dir/checkpoints/step_<N>.zip`` (+ the replay buffer, which is overwritten)."""
    ckpt_dir = Path(out_dir) / "checkpoints"
    path = save_model(model, ckpt_dir / f"step_{model.num_timesteps}.zip", template)
    if isinstance(model, OffPolicyAlgorithm) and model.replay_buffer is not None:
        tmp = ckpt_dir / (REPLAY_BUFFER + ".tmp")
        model.save_replay_buffer(tmp)
        tmp.replace(ckpt_dir / REPLAY_BUFFER)
    return path


def latest_checkpoint(out_dir: Path) -> Path:
    """The checkpoint with the most steps in ``out_dir/checkpoints``."""
    ckpt_dir = Path(out_dir) / "checkpoints"
    found = []
    if ckpt_dir.is_dir():
        for p in ckpt_dir.iterdir():
            m = _STEP_RE.match(p.name)
            if m:
                found.append((int(m.group(1)), p))
    if not found:
        raise CheckpointNotFoundError(
            f"--resume: no checkpoint step_<N>.zip in {ckpt_dir}; train without --resume first"
        )
    return max(found)[1]
