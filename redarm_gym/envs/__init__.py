"""The Gymnasium env(s) of the arm among moving obstacles, their scenarios and PyBullet world."""

from redarm_gym.envs.avoid import AvoidEnv, ControlMode, RewardType
from redarm_gym.envs.errors import EnvConfigError, InvalidActionError, ScenarioGenerationError
from redarm_gym.envs.scenarios import ObstacleMotion, ObstacleShape, Scenario, ScenarioConfig
from redarm_gym.envs.straight_line import StraightLineMotion
from redarm_gym.envs.tiers import TIERS, Tier, TierError

__all__ = [
    "TIERS",
    "AvoidEnv",
    "ControlMode",
    "EnvConfigError",
    "InvalidActionError",
    "ObstacleMotion",
    "ObstacleShape",
    "RewardType",
    "Scenario",
    "ScenarioConfig",
    "ScenarioGenerationError",
    "StraightLineMotion",
    "Tier",
    "TierError",
]
