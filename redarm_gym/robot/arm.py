"""``RedArm``: the Table 1 arm in SI units, batched over leading dimensions."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from redarm_gym.robot import kinematics
from redarm_gym.robot.spec import JOINTS, Q_HOME
from redarm_gym.robot.validation import as_batch


class RedArm:
    """The six-joint redundant boom manipulator of the seed paper (Table 1).

    q = (theta1 [rad], theta2 [rad], d3 [m], d4 [m], theta5 [rad], theta6 [rad]). Every method
    accepts arrays of shape (..., 6) and returns results with the same leading dimensions.
    """

    n_joints = len(JOINTS)
    joint_names = tuple(j.name for j in JOINTS)

    def __init__(self) -> None:
        self.lower = np.array([j.lower for j in JOINTS])
        self.upper = np.array([j.upper for j in JOINTS])
        self.max_velocity = np.array([j.max_velocity for j in JOINTS])
        self.max_acceleration = np.array([j.max_acceleration for j in JOINTS])
        self.max_jerk = np.array([j.max_jerk for j in JOINTS])
        self.max_effort = np.array([j.max_effort for j in JOINTS])
        self.q_home = Q_HOME.copy()
        for a in (self.lower, self.upper, self.max_velocity, self.max_acceleration,
                  self.max_jerk, self.max_effort, self.q_home):
            a.setflags(write=False)

    def fk(self, q: object) -> np.ndarray:
        """Tool pose ^0_6T of Eq. (2) [m]: (..., 6) -> (..., 4, 4), base frame {0}."""
        q2d, batch = as_batch(q, "q")
        return kinematics.tool_pose(q2d).reshape((*batch, 4, 4))

    def link_poses(self, q: object) -> np.ndarray:
        """DH frames ^0_iT, i = 1..6 [m]: (..., 6) -> (..., 6, 4, 4); the last is ``fk(q)``."""
        q2d, batch = as_batch(q, "q")
        return kinematics.link_frames(q2d).reshape((*batch, kinematics.N_FRAMES, 4, 4))

    def within_limits(self, q: object, tol: float = 0.0) -> np.ndarray:
        """True where every joint of q (..., 6) is inside [lower - tol, upper + tol]."""
        q2d, batch = as_batch(q, "q")
        ok = np.all((q2d >= self.lower - tol) & (q2d <= self.upper + tol), axis=-1)
        return ok.reshape(batch)

    @staticmethod
    def urdf_path() -> Path:
        """Path of the URDF written from the spec (``redarm_gym/robot/assets/redarm.urdf``)."""
        return Path(__file__).parent / "assets" / "redarm.urdf"
