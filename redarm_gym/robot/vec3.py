"""Scalar 3-vector helpers for the numba kernels (inlined; no temporaries, no allocation).

numba keys a cached kernel by the content of its own file only. The collision kernels are cached
under a hash that covers this module (``robot.numba_cache``); the robot kernels that inline
it (``kinematics.py``, ``dynamics.py``) are not: after editing this module, delete the numba
cache files (``*.nbi``, ``*.nbc``) in ``redarm_gym/robot/__pycache__`` so they recompile.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(inline="always", cache=True)
def cross(ax: float, ay: float, az: float, bx: float, by: float, bz: float
          ) -> tuple[float, float, float]:
    """a x b."""
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@numba.njit(inline="always", cache=True)
def mat_vec(m: np.ndarray, x: float, y: float, z: float) -> tuple[float, float, float]:
    """m @ (x, y, z) for a 3x3 array m."""
    return (m[0, 0] * x + m[0, 1] * y + m[0, 2] * z,
            m[1, 0] * x + m[1, 1] * y + m[1, 2] * z,
            m[2, 0] * x + m[2, 1] * y + m[2, 2] * z)


@numba.njit(inline="always", cache=True)
def mat_t_vec(m: np.ndarray, x: float, y: float, z: float) -> tuple[float, float, float]:
    """m.T @ (x, y, z) for a 3x3 array m."""
    return (m[0, 0] * x + m[1, 0] * y + m[2, 0] * z,
            m[0, 1] * x + m[1, 1] * y + m[2, 1] * z,
            m[0, 2] * x + m[1, 2] * y + m[2, 2] * z)


@numba.njit(inline="always", cache=True)
def dh_transform(dh_row: np.ndarray, qi: float) -> tuple[float, float, float, float, float, float,
                                                          float, float, float, float, float,
                                                          float]:
    """^{i-1}_iR = RotX(alpha) RotZ(theta) row by row (9 values), then ^{i-1}P_i [m] (3).

    ``dh_row`` is a row of ``kinematics.DH_TABLE`` (a_{i-1}, alpha_{i-1}, d_i, theta_i,
    prismatic flag, cos/sin alpha_{i-1}, cos/sin theta_i); ``qi`` is the joint variable.
    """
    ca, sa = dh_row[5], dh_row[6]
    if dh_row[4] > 0.5:
        d, ct, st = qi, dh_row[7], dh_row[8]
    else:
        d, ct, st = dh_row[2], math.cos(qi), math.sin(qi)
    return (ct, -st, 0.0, st * ca, ct * ca, -sa, st * sa, ct * sa, ca,
            dh_row[0], -sa * d, ca * d)


@numba.njit(inline="always", cache=True)
def cross_cross(wx: float, wy: float, wz: float, px: float, py: float, pz: float
                ) -> tuple[float, float, float]:
    """w x (w x p): the centripetal term."""
    tx, ty, tz = wy * pz - wz * py, wz * px - wx * pz, wx * py - wy * px
    return wy * tz - wz * ty, wz * tx - wx * tz, wx * ty - wy * tx
