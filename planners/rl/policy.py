"""Load a trained SB3 model as a policy, checking it against the env it will drive.

``load_sb3_policy(path, env)`` reads the model's metadata sidecar (see ``metadata``), raises
:class:`EnvMismatchError` if ``env`` has other settings than the training env, then loads the
network on the CPU. The returned object has the SB3 ``predict`` signature.

``other_tiers=True``: a model trained on one v1 tier may drive another (``tier_transfer``):
the env is checked by ``tier_transfer.transfer_slots`` instead, and every observation is
mapped onto the slot count the model was trained with (``NearestSlots``) before ``predict``.
The model file itself is unchanged and still loads with SB3's own ``load``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm

from planners.rl.algorithms import Algorithm
from planners.rl.digest import check_digest
from planners.rl.errors import EnvMismatchError, ModelFileError
from planners.rl.metadata import ModelMetadata
from planners.rl.tier_transfer import NearestSlots, transfer_slots


class SB3Policy:
    """A loaded SB3 model; ``predict`` as in SB3 (deterministic by default)."""

    def __init__(self, model: BaseAlgorithm, metadata: ModelMetadata,
                 adapter: NearestSlots | None = None) -> None:
        self.model = model
        self.metadata = metadata
        self.adapter = adapter  # maps the env's observations onto the model's (other tiers)

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """Action for ``observation`` (deterministic unless asked otherwise), SB3 semantics."""
        if self.adapter is not None:
            observation = self.adapter(observation)
        return self.model.predict(observation, state, episode_start, deterministic)


def model_zip(path: str | Path) -> Path:
    """``path`` as an existing ``.zip`` model file (``.zip`` may be omitted)."""
    p = Path(path)
    if p.suffix != ".zip":
        p = p.with_name(p.name + ".zip")
    if not p.is_file():
        raise ModelFileError(f"model file {p} does not exist")
    return p


def _adapter(meta: ModelMetadata, env: gym.Env, other_tiers: bool) -> NearestSlots | None:
    """None if ``env`` has the model's training settings; else, with ``other_tiers`` and a v1
    tier ``transfer_slots`` accepts, the slot mapping; else :class:`EnvMismatchError`."""
    try:
        meta.check_env(env)
        return None
    except EnvMismatchError:
        if not other_tiers:
            raise
        return NearestSlots(transfer_slots(meta, env))


def _load(path: str | Path, env: gym.Env | None, other_tiers: bool
          ) -> tuple[BaseAlgorithm, ModelMetadata, NearestSlots | None]:
    p = model_zip(path)
    check_digest(p)
    meta = ModelMetadata.load(p)
    adapter = None if env is None else _adapter(meta, env, other_tiers)
    algo = Algorithm.parse(meta.algo)
    # Inference only: no (HER) replay buffer is needed; a 1-slot plain buffer needs no env.
    custom = (
        {"buffer_size": 1, "replay_buffer_class": None, "replay_buffer_kwargs": {}}
        if algo.off_policy
        else {}
    )
    model = algo.sb3_class.load(p, device="cpu", custom_objects=custom)
    return model, meta, adapter


def load_model(path: str | Path, env: gym.Env | None = None, other_tiers: bool = False
               ) -> tuple[BaseAlgorithm, ModelMetadata]:
    """The SB3 model at ``path`` and its metadata; checks the recorded SHA-256 (if one is
    beside the file) and ``env`` first when given (``other_tiers``: an env the model was not
    trained on passes when ``transfer_slots`` accepts it). Loading unpickles code: load only
    models you trust."""
    model, meta, _ = _load(path, env, other_tiers)
    return model, meta


def load_sb3_policy(path: str | Path, env: gym.Env | None = None,
                    other_tiers: bool = False) -> SB3Policy:
    """The model at ``path`` as a policy for ``env`` (see module docstring); ``other_tiers``:
    also on a v1 tier it was not trained on, through ``NearestSlots``."""
    return SB3Policy(*_load(path, env, other_tiers))
