"""Training-only reward: progress towards the target, a collision penalty, a success bonus.

The env's dense reward (minus the distance, every step) makes an early collision cheaper than a
long survival far from the target, so an agent learns to crash or to flee (seen with SAC on
Avoid-v0). ``ProgressReward`` replaces it during training only::

    r = (d_prev - d) * progress_scale - collision_penalty * collision + success_bonus * success
        - clearance_penalty * max(0, 1 - c / clearance_margin)

with d the tool-target distance [m] after the step and d_prev before it, c the arm's smallest
clearance [m] to any obstacle after the step (the env's PyBullet distance, stored in
``info["min_clearance"]``; training only, the policy never sees it). ``require_stop``: success
also needs the tool slower than the env's ``success_speed`` [m/s] (``info["tool_speed"]``),
as the v1 envs count it. The sum of the
progress terms is d_0 - d_T whatever the duration, so neither crashing nor fleeing pays.
``compute_reward`` is vectorised (HER relabels goals with it; d_prev comes from
``info["prev_achieved_goal"]``). The policy never sees the reward: evaluation uses the env.
"""

from __future__ import annotations

from enum import Enum
from typing import Any

import gymnasium as gym
import numpy as np

from planners.rl.errors import RLError


class RewardChoice(str, Enum):
    ENV = "env"  # the env's own reward
    PROGRESS = "progress"  # ProgressReward


def _infos(info: Any, n: int) -> list[dict[str, Any]]:
    if isinstance(info, dict):
        return [info] * n
    return list(np.asarray(info, dtype=object).reshape(-1))


class ProgressReward(gym.Wrapper):
    """Wrap a goal env (``is_success``/``collision`` in info) with the progress reward."""

    def __init__(
        self,
        env: gym.Env,
        collision_penalty: float = 10.0,
        success_bonus: float = 5.0,
        progress_scale: float = 1.0,
        clearance_penalty: float = 0.0,
        clearance_margin: float = 0.2,
        require_stop: bool = False,
    ) -> None:
        super().__init__(env)
        for name, v in (("collision_penalty", collision_penalty),
                        ("success_bonus", success_bonus), ("progress_scale", progress_scale),
                        ("clearance_penalty", clearance_penalty)):
            if not np.isfinite(v) or v < 0:
                raise RLError(f"{name} must be a finite number >= 0, got {v!r}")
        if not np.isfinite(clearance_margin) or clearance_margin <= 0:
            raise RLError(f"clearance_margin must be a finite number > 0, got {clearance_margin!r}")
        self.collision_penalty = float(collision_penalty)
        self.success_bonus = float(success_bonus)
        self.progress_scale = float(progress_scale)
        self.clearance_penalty = float(clearance_penalty)
        self.clearance_margin = float(clearance_margin)
        self.tolerance = float(env.unwrapped.success_tolerance)
        speed = getattr(env.unwrapped, "success_speed", None)
        self.stop_speed = float(speed) if require_stop and speed is not None else None
        self._prev = np.zeros(3)

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._prev = np.array(obs["achieved_goal"], dtype=np.float64)
        return obs, info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        obs, _, terminated, truncated, info = self.env.step(action)
        info = {**info, "prev_achieved_goal": self._prev.copy()}
        if self.clearance_penalty > 0.0:
            clear = np.asarray(self.env.unwrapped.obstacle_clearances(), dtype=np.float64)
            info["min_clearance"] = float(clear.min()) if clear.size else np.inf
        self._prev = np.array(obs["achieved_goal"], dtype=np.float64)
        reward = float(self.compute_reward(obs["achieved_goal"], obs["desired_goal"], info))
        return obs, reward, terminated, truncated, info

    def compute_reward(self, achieved_goal: Any, desired_goal: Any, info: Any) -> np.ndarray:
        """Batched reward: goals (..., 3) [m], info one dict or an array of dicts -> (...)."""
        ag = np.asarray(achieved_goal, dtype=np.float64)
        dg = np.asarray(desired_goal, dtype=np.float64)
        shape = ag.shape[:-1]
        n = int(np.prod(shape))
        infos = _infos(info, n)
        prev = np.stack([np.asarray(i["prev_achieved_goal"], np.float64) for i in infos])
        collision = np.array([bool(i.get("collision", False)) for i in infos])
        prev = prev.reshape((*shape, 3))
        collision = collision.reshape(shape)
        d = np.linalg.norm(ag - dg, axis=-1)
        d_prev = np.linalg.norm(prev - dg, axis=-1)
        success = (d <= self.tolerance) & ~collision
        if self.stop_speed is not None:
            speed = np.array([float(i.get("tool_speed", np.inf)) for i in infos])
            success &= speed.reshape(shape) < self.stop_speed
        r = ((d_prev - d) * self.progress_scale - self.collision_penalty * collision
             + self.success_bonus * success)
        if self.clearance_penalty > 0.0:
            clear = np.array([float(i.get("min_clearance", np.inf)) for i in infos])
            near = np.clip(1.0 - clear.reshape(shape) / self.clearance_margin, 0.0, 1.0)
            r = r - self.clearance_penalty * near
        return r.astype(np.float32)
