"""Geometric Jacobian of the tool frame {6}, batched, from the DH frames of ``kinematics``.

Column i (joint axis z_i at origin p_i of DH frame {i}, tool origin p_6, all in the base frame):
revolute [z_i x (p_6 - p_i); z_i], prismatic [z_i; 0]. Rows: linear velocity of the tool origin
[m/s], then angular velocity [rad/s], per unit joint rate [rad/s or m/s].
"""

from __future__ import annotations

import numpy as np

from redarm_gym.robot import kinematics
from redarm_gym.robot.spec import JOINTS, JointType

REVOLUTE = np.array([j.type is JointType.REVOLUTE for j in JOINTS])


def geometric_jacobian(q2d: np.ndarray) -> np.ndarray:
    """J(q) of validated configurations q2d (N, 6) -> (N, 6, 6)."""
    frames = kinematics.link_frames(q2d)
    z = frames[:, :, :3, 2]  # (N, 6, 3) joint axes
    p = frames[:, :, :3, 3]  # (N, 6, 3) joint origins
    lever = p[:, -1:, :] - p
    lin = np.where(REVOLUTE[None, :, None], np.cross(z, lever), z)
    ang = np.where(REVOLUTE[None, :, None], z, 0.0)
    return np.concatenate([lin, ang], axis=2).transpose(0, 2, 1)
