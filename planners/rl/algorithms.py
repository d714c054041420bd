"""The SB3 algorithms the baseline supports and their default hyper-parameters.

Off-policy algorithms (SAC, TD3) can use ``HerReplayBuffer`` on goal-conditioned envs; PPO
cannot. The defaults follow the rl-zoo settings for the panda-gym reach tasks (small nets,
gamma 0.95, 4 relabelled goals per transition with the "future" strategy), shrunk so that a
policy network stays well under a few MB.
"""

from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.her import HerReplayBuffer

from planners.rl.clearance import ClearanceFeatures
from planners.rl.errors import RLError, UnknownAlgorithmError
from planners.rl.features import GoalFeatures, IKGoalFeatures, is_goal_space


class Algorithm(str, Enum):
    SAC = "sac"
    TD3 = "td3"
    PPO = "ppo"

    @classmethod
    def parse(cls, name: str) -> Algorithm:
        """The algorithm called ``name`` (case-insensitive); lists the choices otherwise."""
        try:
            return cls(name.lower())
        except ValueError:
            choices = ", ".join(a.value for a in cls)
            raise UnknownAlgorithmError(
                f"unknown algorithm {name!r}; choose one of {choices}"
            ) from None

    @property
    def sb3_class(self) -> type[BaseAlgorithm]:
        return {Algorithm.SAC: SAC, Algorithm.TD3: TD3, Algorithm.PPO: PPO}[self]

    @property
    def off_policy(self) -> bool:
        return self is not Algorithm.PPO


def default_hyperparams(algo: Algorithm) -> dict[str, Any]:
    """SB3 keyword arguments used unless overridden (see module docstring)."""
    if algo is Algorithm.PPO:
        return {"learning_rate": 3e-4, "n_steps": 512, "batch_size": 64, "gamma": 0.98}
    common = {
        "learning_rate": 1e-3,
        "buffer_size": 200_000,
        "batch_size": 256,
        "gamma": 0.95,
        "tau": 0.05,
        "learning_starts": 1_000,
    }
    return common


# ``--features``: the extractor of a goal env's networks (all computed from the observation only)
FEATURES: dict[str, type[GoalFeatures]] = {
    "goal": GoalFeatures, "ik": IKGoalFeatures, "clearance": ClearanceFeatures}


def build_model(
    algo: Algorithm,
    env: VecEnv,
    *,
    her: bool,
    seed: int,
    net_arch: tuple[int, ...] = (256, 256),
    hyperparams: dict[str, Any] | None = None,
    tensorboard_log: Path | None = None,
    verbose: int = 0,
    features: str = "goal",
) -> BaseAlgorithm:
    """A fresh SB3 model of ``algo`` on ``env`` (``MultiInputPolicy`` for the Dict observation).

    ``hyperparams`` override :func:`default_hyperparams`; ``her`` selects ``HerReplayBuffer``
    (future strategy, 4 sampled goals) and needs an off-policy algorithm. Goal envs get the
    extractor ``FEATURES[features]`` (default :class:`GoalFeatures`).
    """
    if features not in FEATURES:
        raise RLError(f"unknown features {features!r}; valid: {', '.join(FEATURES)}")
    if her and not algo.off_policy:
        raise RLError(f"--her needs an off-policy algorithm (sac, td3), not {algo.value}")
    kwargs = default_hyperparams(algo)
    kwargs.update(hyperparams or {})
    policy_kwargs: dict[str, Any] = {"net_arch": list(net_arch)}
    if is_goal_space(env.observation_space):
        policy_kwargs["features_extractor_class"] = FEATURES[features]
    kwargs["policy_kwargs"] = {**policy_kwargs, **kwargs.get("policy_kwargs", {})}
    if her:
        kwargs["replay_buffer_class"] = HerReplayBuffer
        kwargs["replay_buffer_kwargs"] = {
            "n_sampled_goal": 4,
            "goal_selection_strategy": "future",
            # relabelled rewards need info (collision flag, progress reward's previous goal)
            "copy_info_dict": True,
            **kwargs.get("replay_buffer_kwargs", {}),
        }
    if algo is Algorithm.TD3 and "action_noise" not in kwargs:
        n = env.action_space.shape[0]
        kwargs["action_noise"] = NormalActionNoise(np.zeros(n), 0.1 * np.ones(n))
    if not algo.off_policy and env.num_envs > 1:
        kwargs["n_steps"] = max(kwargs["n_steps"] // env.num_envs, kwargs["batch_size"])
    return algo.sb3_class(
        "MultiInputPolicy",
        env,
        seed=seed,
        device="cpu",
        tensorboard_log=None if tensorboard_log is None else str(tensorboard_log),
        verbose=verbose,
        **kwargs,
    )
