"""The robot model of the seed paper: spec (Table 1 + assumptions), kinematics, dynamics, URDF."""

from redarm_gym.robot.arm import RedArm
from redarm_gym.robot.errors import UnreachableError

__all__ = ["RedArm", "UnreachableError"]
