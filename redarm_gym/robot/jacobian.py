"""Geometric Jacobian of the tool frame {6}, batched and compiled, from the DH frames of FK.

Column i (joint axis z_i at origin p_i of DH frame {i}, tool origin p_6, all in the base frame):
revolute [z_i x (p_6 - p_i); z_i], prismatic [z_i; 0]. Rows: linear velocity of the tool origin
[m/s], then angular velocity [rad/s], per unit joint rate [rad/s or m/s].
"""

from __future__ import annotations

import numpy as np

from redarm_gym.robot.kernel_cache import njit
from redarm_gym.robot.kinematics import DH_TABLE, FRAMES_CHUNK, _link_frames_one, chunk_frames
from redarm_gym.robot.vec3 import cross


@njit(nogil=True)
def _columns(f: np.ndarray, dh: np.ndarray, jac: np.ndarray) -> None:
    """Write J (6, 6) of one configuration from its DH frames f (6, 4, 4)."""
    nj = dh.shape[0]
    tx, ty, tz = f[nj - 1, 0, 3], f[nj - 1, 1, 3], f[nj - 1, 2, 3]
    for i in range(nj):
        zx, zy, zz = f[i, 0, 2], f[i, 1, 2], f[i, 2, 2]
        if dh[i, 4] > 0.5:  # prismatic: [z; 0]
            jac[0, i], jac[1, i], jac[2, i] = zx, zy, zz
            jac[3, i], jac[4, i], jac[5, i] = 0.0, 0.0, 0.0
        else:  # revolute: [z x (p_6 - p_i); z]
            lx, ly, lz = tx - f[i, 0, 3], ty - f[i, 1, 3], tz - f[i, 2, 3]
            jac[0, i], jac[1, i], jac[2, i] = cross(zx, zy, zz, lx, ly, lz)
            jac[3, i], jac[4, i], jac[5, i] = zx, zy, zz


@njit(nogil=True)
def _jacobian_kernel(q: np.ndarray, dh: np.ndarray, out: np.ndarray) -> None:
    """Write J of each row of q (N, 6) into out (N, 6, 6), from the frames of chunks of rows."""
    frames = None
    for k0 in range(0, q.shape[0], FRAMES_CHUNK):
        k1, frames = chunk_frames(q, dh, k0, frames)
        for k in range(k1 - k0):
            _columns(frames[k], dh, out[k0 + k])


@njit(nogil=True)
def _jacobian_one(q: np.ndarray, dh: np.ndarray, out: np.ndarray) -> bool:
    """J of one configuration q (6,) into out (6, 6); False (out unset) if q is not finite."""
    frames = np.empty((dh.shape[0], 4, 4))
    finite = _link_frames_one(q, dh, frames)
    if finite:
        _columns(frames, dh, out)
    return finite


def geometric_jacobian(q2d: np.ndarray) -> np.ndarray:
    """J(q) of validated configurations q2d (N, 6) -> (N, 6, 6)."""
    out = np.empty((q2d.shape[0], 6, q2d.shape[1]))
    _jacobian_kernel(q2d, DH_TABLE, out)
    return out


def jacobian_one(q: np.ndarray) -> np.ndarray | None:
    """J(q) (6, 6) of one float64 configuration q (6,), or None if q holds NaN or inf."""
    out = np.empty((6, q.shape[0]))
    return out if _jacobian_one(q, DH_TABLE, out) else None
