"""Scalar 3-vector helpers for the numba kernels (inlined; no temporaries, no allocation).

The robot and collision kernels that inline these are cached under a hash that covers this
module (``robot.kernel_cache``, ``robot.numba_cache``).
"""

from __future__ import annotations

from redarm_gym.robot.kernel_cache import njit


@njit(inline="always")
def cross(ax: float, ay: float, az: float, bx: float, by: float, bz: float
          ) -> tuple[float, float, float]:
    """a x b."""
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@njit(inline="always")
def dh_transform(a: float, ca: float, sa: float, d: float, ct: float, st: float
                 ) -> tuple[float, float, float, float, float, float, float, float, float, float,
                            float, float]:
    """^{i-1}_iR = RotX(alpha) RotZ(theta) row by row (9 values), then ^{i-1}P_i [m] (3).

    a = a_{i-1} [m], (ca, sa) = cos/sin alpha_{i-1}, d = d_i [m], (ct, st) = cos/sin theta_i
    (scalars: a loop over configurations keeps them in registers).
    """
    return (ct, -st, 0.0, st * ca, ct * ca, -sa, st * sa, ct * sa, ca, a, -sa * d, ca * d)


@njit(inline="always")
def cross_cross(wx: float, wy: float, wz: float, px: float, py: float, pz: float
                ) -> tuple[float, float, float]:
    """w x (w x p): the centripetal term."""
    tx, ty, tz = wy * pz - wz * py, wz * px - wx * pz, wx * py - wy * px
    return wy * tz - wz * ty, wz * tx - wx * tz, wx * ty - wy * tx


@njit(inline="always")
def mat9_vec(m: tuple[float, float, float, float, float, float, float, float, float], x: float,
             y: float, z: float) -> tuple[float, float, float]:
    """M @ (x, y, z) for a 3x3 matrix M given row by row as 9 scalars."""
    return (m[0] * x + m[1] * y + m[2] * z, m[3] * x + m[4] * y + m[5] * z,
            m[6] * x + m[7] * y + m[8] * z)
