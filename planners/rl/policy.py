"""Load a trained SB3 model as a policy, checking it against the env it will drive.

``load_sb3_policy(path, env)`` reads the model's metadata sidecar (see ``metadata``), raises
:class:`EnvMismatchError` if ``env`` has other settings than the training env, then loads the
network on the CPU. The returned object has the SB3 ``predict`` signature.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm

from planners.rl.algorithms import Algorithm
from planners.rl.digest import check_digest
from planners.rl.errors import ModelFileError
from planners.rl.metadata import ModelMetadata


class SB3Policy:
    """A loaded SB3 model; ``predict`` as in SB3 (deterministic by default)."""

    def __init__(self, model: BaseAlgorithm, metadata: ModelMetadata) -> None:
        self.model = model
        self.metadata = metadata

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """Action for ``observation`` (deterministic unless asked otherwise), SB3 semantics."""
        return self.model.predict(observation, state, episode_start, deterministic)


def model_zip(path: str | Path) -> Path:
    """``path`` as an existing ``.zip`` model file (``.zip`` may be omitted)."""
    p = Path(path)
    if p.suffix != ".zip":
        p = p.with_name(p.name + ".zip")
    if not p.is_file():
        raise ModelFileError(f"model file {p} does not exist")
    return p


def load_model(path: str | Path, env: gym.Env | None = None) -> tuple[BaseAlgorithm, ModelMetadata]:
    """The SB3 model at ``path`` and its metadata; checks the recorded SHA-256 (if one is
    beside the file) and ``env`` first when given. Loading unpickles code: load only models
    you trust."""
    p = model_zip(path)
    check_digest(p)
    meta = ModelMetadata.load(p)
    if env is not None:
        meta.check_env(env)
    algo = Algorithm.parse(meta.algo)
    # Inference only: no (HER) replay buffer is needed; a 1-slot plain buffer needs no env.
    custom = (
        {"buffer_size": 1, "replay_buffer_class": None, "replay_buffer_kwargs": {}}
        if algo.off_policy
        else {}
    )
    model = algo.sb3_class.load(p, device="cpu", custom_objects=custom)
    return model, meta


def load_sb3_policy(path: str | Path, env: gym.Env | None = None) -> SB3Policy:
    """The model at ``path`` as a policy for ``env`` (see module docstring)."""
    model, meta = load_model(path, env)
    return SB3Policy(model, meta)
