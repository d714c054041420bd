"""``GoalFeatures``: the features the networks see, computed from the observation dict only.

Concatenation of: ``observation`` as the env gives it; ``achieved_goal`` and ``desired_goal``
scaled by ``goal_scale`` (they are in metres, up to ~10 m for this arm); the tool-to-target
vector ``desired - achieved`` scaled by ``delta_scale``, its ``tanh`` at ``fine_scale`` [m]
(resolution near the 5 cm success tolerance) and its length. Nothing beyond the observation
is used (no privileged information); the derived terms only ease learning.
"""

from __future__ import annotations

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

from planners.rl.errors import RLError

GOAL_KEYS = ("observation", "achieved_goal", "desired_goal")


def is_goal_space(space: spaces.Space) -> bool:
    """True for a goal-env ``Dict(observation, achieved_goal, desired_goal)`` of Boxes."""
    return isinstance(space, spaces.Dict) and all(
        isinstance(space.spaces.get(k), spaces.Box) for k in GOAL_KEYS
    )


class GoalFeatures(BaseFeaturesExtractor):
    """Flat features of a goal observation (see module docstring)."""

    def __init__(
        self,
        observation_space: spaces.Dict,
        goal_scale: float = 0.1,
        delta_scale: float = 0.5,
        fine_scale: float = 0.1,
    ) -> None:
        if not is_goal_space(observation_space):
            raise RLError(f"GoalFeatures needs Dict({', '.join(GOAL_KEYS)}), got "
                          f"{observation_space}")
        n_obs = int(spaces.flatdim(observation_space["observation"]))
        n_goal = int(spaces.flatdim(observation_space["desired_goal"]))
        super().__init__(observation_space, features_dim=n_obs + 4 * n_goal + 1)
        self.goal_scale, self.delta_scale, self.fine_scale = goal_scale, delta_scale, fine_scale

    def forward(self, observations: dict[str, torch.Tensor]) -> torch.Tensor:
        obs = observations["observation"].flatten(1)
        achieved = observations["achieved_goal"].flatten(1)
        desired = observations["desired_goal"].flatten(1)
        delta = desired - achieved
        return torch.cat(
            [
                obs,
                achieved * self.goal_scale,
                desired * self.goal_scale,
                delta * self.delta_scale,
                torch.tanh(delta / self.fine_scale),
                delta.norm(dim=1, keepdim=True) * self.delta_scale,
            ],
            dim=1,
        )


class IKGoalFeatures(GoalFeatures):
    """:class:`GoalFeatures` plus the IK joint offset to the target (see module docstring)."""

    N_JOINTS = 6

    def __init__(self, observation_space: spaces.Dict, **kwargs: float) -> None:
        super().__init__(observation_space, **kwargs)
        self._features_dim += self.N_JOINTS + 1
        from redarm_gym.robot import RedArm

        self.arm = RedArm()

    def ik_offset(self, observation: torch.Tensor, desired: torch.Tensor) -> torch.Tensor:
        """(B, 7): normalised IK configuration minus normalised joints, and a reachable flag."""
        arm = self.arm
        span = arm.upper - arm.lower
        q_norm = observation[:, : self.N_JOINTS].detach().cpu().numpy().astype(np.float64)
        q = arm.lower + (np.clip(q_norm, -1.0, 1.0) + 1.0) * 0.5 * span
        target = desired.detach().cpu().numpy().astype(np.float64)
        q_ik = arm.ik(target, q_prev=q, errors="nan")
        ok = np.all(np.isfinite(q_ik), axis=1)
        offset = np.where(ok[:, None], 2.0 * (np.nan_to_num(q_ik) - arm.lower) / span - 1.0
                          - q_norm, 0.0)
        out = np.concatenate([offset, ok[:, None].astype(np.float64)], axis=1)
        return torch.as_tensor(out, dtype=observation.dtype, device=observation.device)

    def forward(self, observations: dict[str, torch.Tensor]) -> torch.Tensor:
        base = super().forward(observations)
        obs = observations["observation"].flatten(1)
        return torch.cat([base, self.ik_offset(obs, observations["desired_goal"].flatten(1))],
                         dim=1)
