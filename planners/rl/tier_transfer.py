"""An agent of one v1 tier on another: its observation cut or padded to the slots it knows.

A v1 tier's ``observation`` has one 11-entry slot per obstacle the tier can hold
(``Tier.max_obstacles``: Reach 0, Avoid 3, Surprise 4, Adversarial 8, Crowded 12), so an
agent's network takes the slot count of the tier it was trained on. All v1 tiers share the
arm, the control period, the action, the episode length and the success rule; only the
obstacles differ (``redarm_gym.envs.tiers``). :class:`NearestSlots` maps an observation of any
of them onto ``k`` slots: the ``k`` present obstacles nearest to the arm
(``clearance.slot_clearances``), nearest first, the rest dropped; fewer than ``k``: the
remaining slots empty (all zeros, as the env leaves an empty slot). The robot entries and the
goals are unchanged.

On a tier with more obstacles than ``k`` the agent does not see them all, and every other
tier's obstacles move otherwise than its training tier's: its figures there measure transfer,
not what it was trained for. :func:`transfer_slots` says when the mapping applies: both env
ids v1 tiers, every other env setting (keyword arguments but ``tier``, episode length, action
space) as trained.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

import redarm_gym
from planners.rl.clearance import slot_clearances
from planners.rl.errors import EnvMismatchError
from planners.rl.metadata import REWARD_ONLY_KWARGS, ModelMetadata, env_settings
from redarm_gym.collision.arm_geometry import arm_geometry
from redarm_gym.envs import observation as layout
from redarm_gym.envs.tiers import TIERS
from redarm_gym.robot import RedArm


class TierTransferError(EnvMismatchError):
    """The env is not a v1 tier the model can be run on with :class:`NearestSlots`."""


def transfer_slots(meta: ModelMetadata, env: gym.Env) -> int:
    """The slot count ``k`` of the model ``meta`` describes, after checking that it may drive
    ``env`` through ``NearestSlots(k)`` (module docstring); raises :class:`TierTransferError`
    with what differs."""
    env_id, kwargs, max_steps = env_settings(env)
    problems = [f"{name} {value!r} is not a v1 tier" for name, value
                in (("env id", env_id), ("training env id", meta.env_id))
                if value not in redarm_gym.V1_TIERS]
    ignored = {"tier", *REWARD_ONLY_KWARGS}
    for key in sorted((set(kwargs) | set(meta.env_kwargs)) - ignored):
        if kwargs.get(key, "<unset>") != meta.env_kwargs.get(key, "<unset>"):
            problems.append(f"env kwarg {key}={kwargs.get(key, '<unset>')!r} (trained with "
                            f"{meta.env_kwargs.get(key, '<unset>')!r})")
    if max_steps != meta.max_episode_steps:
        problems.append(f"max_episode_steps={max_steps} (trained with {meta.max_episode_steps})")
    if repr(env.action_space) != meta.action_space:
        problems.append(f"action space {env.action_space!r} (trained with {meta.action_space})")
    if problems:
        raise TierTransferError("model cannot be run on this env through its nearest "
                                "obstacle slots: " + "; ".join(problems))
    return TIERS[redarm_gym.V1_TIERS[meta.env_id]].max_obstacles


class NearestSlots:
    """Observation dicts (single or batched) mapped onto ``k`` obstacle slots (module
    docstring)."""

    def __init__(self, k: int) -> None:
        if k < 0:
            raise TierTransferError(f"slot count must be >= 0, got {k}")
        self.k = int(k)
        self.arm = RedArm()
        self.geometry = arm_geometry()

    def flat(self, obs: np.ndarray) -> np.ndarray:
        """Flat observations (B, 15 + 11 n) -> (B, 15 + 11 k), same dtype."""
        b = obs.shape[0]
        n_slots = (obs.shape[1] - layout.N_ROBOT) // layout.SLOT_SIZE
        slots = obs[:, layout.N_ROBOT:].reshape(b, n_slots, layout.SLOT_SIZE)
        out = np.zeros((b, self.k, layout.SLOT_SIZE), dtype=obs.dtype)
        if n_slots:
            clear = slot_clearances(obs.astype(np.float64), self.arm, self.geometry)
            order = np.argsort(clear, axis=1, kind="stable")[:, : self.k]
            keep = np.take_along_axis(slots, order[:, :, None], axis=1)
            present = np.take_along_axis(np.isfinite(clear), order, axis=1)
            out[:, : keep.shape[1]] = np.where(present[:, :, None], keep, 0.0)
        return np.concatenate([obs[:, : layout.N_ROBOT], out.reshape(b, -1)], axis=1)

    def __call__(self, observation: dict[str, Any]) -> dict[str, Any]:
        flat = np.asarray(observation["observation"])
        mapped = self.flat(flat.reshape(-1, flat.shape[-1])).reshape(*flat.shape[:-1], -1)
        return {**observation, "observation": mapped}
