"""``PointGoal-v0``: a tiny goal-conditioned env with the Avoid-v0 interface, for fast tests.

A point in a cube moves by ``action[:3] * step_size`` per step; the goal is a point within
``goal_range`` [m] of the start. Same spaces structure as ``redarm_gym/Avoid-v0``
(``Dict(observation, achieved_goal, desired_goal)``, 6-D action in [-1, 1]) and the same
``info`` keys, so the training and evaluation code is exercised without the arm. It is
registered as ``planners.rl.point_env:PointGoal-v0``.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

ENV_ID = "planners.rl.point_env:PointGoal-v0"


class PointGoalEnv(gym.Env):
    """Move a point to a goal within ``success_tolerance`` [m]; sparse or dense reward."""

    metadata = {"render_modes": []}  # noqa: RUF012  (gymnasium convention)

    def __init__(
        self,
        goal_range: float = 0.3,
        step_size: float = 0.05,
        success_tolerance: float = 0.05,
        control_dt: float = 0.05,
        reward_type: str = "sparse",
        render_mode: str | None = None,
    ) -> None:
        if goal_range <= 0 or step_size <= 0 or success_tolerance <= 0:
            raise ValueError("goal_range, step_size and success_tolerance must be > 0 [m]")
        if reward_type not in ("sparse", "dense"):
            raise ValueError(f"reward_type must be 'sparse' or 'dense', got {reward_type!r}")
        self.reward_type = reward_type
        self.goal_range = float(goal_range)
        self.step_size = float(step_size)
        self.success_tolerance = float(success_tolerance)
        self.control_dt = float(control_dt)
        self.render_mode = render_mode
        box3 = spaces.Box(-10.0, 10.0, (3,), np.float32)
        self.observation_space = spaces.Dict(
            observation=spaces.Box(-10.0, 10.0, (3,), np.float32),
            achieved_goal=box3,
            desired_goal=box3,
        )
        self.action_space = spaces.Box(-1.0, 1.0, (6,), np.float32)
        self.position = np.zeros(3)
        self.goal_position = np.zeros(3)
        self.path_length = 0.0
        self.sim_time = 0.0

    def _obs(self) -> dict[str, np.ndarray]:
        p = self.position.astype(np.float32)
        return {
            "observation": p.copy(),
            "achieved_goal": p.copy(),
            "desired_goal": self.goal_position.astype(np.float32),
        }

    def _info(self) -> dict[str, Any]:
        err = float(np.linalg.norm(self.position - self.goal_position))
        return {
            "is_success": err < self.success_tolerance,
            "collision": False,
            "min_clearance": float("inf"),
            "path_length": self.path_length,
            "ee_error": err,
        }

    def compute_reward(
        self, achieved_goal: np.ndarray, desired_goal: np.ndarray, info: Any
    ) -> np.ndarray:
        """Batched reward (..., 3) -> (...): dense -distance [m]; sparse 0 within tolerance
        else -1."""
        d = np.linalg.norm(np.asarray(achieved_goal) - np.asarray(desired_goal), axis=-1)
        if self.reward_type == "dense":
            return -d.astype(np.float32)
        return -(d >= self.success_tolerance).astype(np.float32)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        super().reset(seed=seed)
        self.position = self.np_random.uniform(-0.5, 0.5, 3)
        offset = self.np_random.uniform(-1.0, 1.0, 3)
        self.goal_position = self.position + self.goal_range * offset / max(
            1.0, float(np.linalg.norm(offset))
        )
        self.path_length = 0.0
        self.sim_time = 0.0
        return self._obs(), self._info()

    def step(
        self, action: np.ndarray
    ) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        a = np.clip(np.asarray(action, dtype=float).reshape(6), -1.0, 1.0)
        new = np.clip(self.position + a[:3] * self.step_size, -2.0, 2.0)
        self.path_length += float(np.linalg.norm(new - self.position))
        self.position = new
        self.sim_time += self.control_dt
        info = self._info()
        reward = float(self.compute_reward(self.position, self.goal_position, info))
        return self._obs(), reward, bool(info["is_success"]), False, info


gym.register(id="PointGoal-v0", entry_point=PointGoalEnv, max_episode_steps=30)
