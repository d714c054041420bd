"""Env construction for training and evaluation: ``gym.make`` + ``Monitor``, vectorised.

Workers of a ``SubprocVecEnv`` ignore SIGINT so that Ctrl-C reaches only the training process,
which then saves a checkpoint and closes the workers itself.
"""

from __future__ import annotations

import signal
from collections.abc import Callable
from typing import Any

import gymnasium as gym
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv

import redarm_gym
from planners.evaluation import make_env
from planners.rl.errors import RLError
from planners.rl.rewards import ProgressReward, RewardChoice

_INFO_KEYWORDS = ("is_success", "collision")


def _env_factory(
    env_id: str, env_kwargs: dict[str, Any], rank: int, seed: int, in_subprocess: bool,
    reward: RewardChoice, reward_kwargs: dict[str, Any],
) -> Callable[[], gym.Env]:
    def factory() -> gym.Env:
        if in_subprocess:
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        env = make_env(env_id, env_kwargs)
        if reward is RewardChoice.PROGRESS:
            env = ProgressReward(env, **reward_kwargs)
        env = Monitor(env, info_keywords=_INFO_KEYWORDS)
        env.reset(seed=seed + rank)
        env.action_space.seed(seed + rank)
        return env

    return factory


def make_vec_env(
    env_id: str = redarm_gym.DEFAULT_ENV_ID,
    env_kwargs: dict[str, Any] | None = None,
    n_envs: int = 1,
    seed: int = 0,
    reward: RewardChoice = RewardChoice.ENV,
    reward_kwargs: dict[str, Any] | None = None,
) -> VecEnv:
    """``n_envs`` monitored copies; ``SubprocVecEnv`` when ``n_envs > 1``, else ``DummyVecEnv``.

    Copy ``i`` is seeded with ``seed + i``. ``reward`` selects the training reward (``rewards``).
    """
    if n_envs < 1:
        raise RLError(f"n_envs must be >= 1, got {n_envs}")
    kwargs = dict(env_kwargs or {})
    sub = n_envs > 1
    rkw = dict(reward_kwargs or {})
    fns = [_env_factory(env_id, kwargs, i, seed, sub, reward, rkw) for i in range(n_envs)]
    vec: VecEnv = SubprocVecEnv(fns) if sub else DummyVecEnv(fns)
    vec.seed(seed)
    return vec
