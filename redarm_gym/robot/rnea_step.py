"""One link of the Newton-Euler recursion (``dynamics``, Eqs. (10)-(12)) on scalars.

The one-state kernel and the chunked kernel (``rnea_rows``) both go through these, in the same
order, so they give the same bits. Vectors are (x, y, z) scalars, rotations R = ^{i}_{i+1}R row
by row (``vec3.dh_transform``), all in the frame named in each function.
"""

from __future__ import annotations

from redarm_gym.robot.kernel_cache import njit
from redarm_gym.robot.vec3 import cross, cross_cross, mat9_vec

Vec9 = tuple[float, float, float, float, float, float, float, float, float]


@njit(fastmath=False, nogil=True, inline="always")
def link_motion(state: Vec9, rot: Vec9, px: float, py: float, pz: float, qd: float, qdd: float,
                prismatic: bool) -> Vec9:
    """(w, wd, vd) of link i -> of link i+1, each in its own frame: angular velocity [rad/s],
    angular acceleration [rad/s^2], linear acceleration of the origin [m/s^2]. ``rot`` and
    (px, py, pz) [m] place frame i+1 in frame i; qd, qdd the joint's rate and acceleration."""
    wx, wy, wz, ax, ay, az, vx, vy, vz = state
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    # R^T (wd_i x P + w_i x (w_i x P) + vd_i)
    cx, cy, cz = cross(ax, ay, az, px, py, pz)
    ex, ey, ez = cross_cross(wx, wy, wz, px, py, pz)
    ux, uy, uz = cx + ex + vx, cy + ey + vy, cz + ez + vz
    vx, vy, vz = (r00 * ux + r10 * uy + r20 * uz, r01 * ux + r11 * uy + r21 * uz,
                  r02 * ux + r12 * uy + r22 * uz)
    wx, wy, wz = (r00 * wx + r10 * wy + r20 * wz, r01 * wx + r11 * wy + r21 * wz,
                  r02 * wx + r12 * wy + r22 * wz)
    ax, ay, az = (r00 * ax + r10 * ay + r20 * az, r01 * ax + r11 * ay + r21 * az,
                  r02 * ax + r12 * ay + r22 * az)
    if prismatic:  # + 2 w x (qd z) + qdd z
        vx, vy, vz = vx + 2.0 * wy * qd, vy - 2.0 * wx * qd, vz + qdd
    else:  # + (R w_i) x (qd z) + qdd z, then w += qd z
        ax, ay, az = ax + wy * qd, ay - wx * qd, az + qdd
        wz = wz + qd
    return wx, wy, wz, ax, ay, az, vx, vy, vz


@njit(fastmath=False, nogil=True, inline="always")
def link_wrench(state: Vec9, gx: float, gy: float, gz: float, mass: float, inertia: Vec9
                ) -> tuple[float, float, float, float, float, float]:
    """Inertial force F [N] and moment N [N m] at the centre of mass (gx, gy, gz) [m] of a link
    of ``mass`` [kg] and ``inertia`` about the CoM [kg m^2] (row by row), in its frame."""
    wx, wy, wz, ax, ay, az, vx, vy, vz = state
    cx, cy, cz = cross(ax, ay, az, gx, gy, gz)
    ex, ey, ez = cross_cross(wx, wy, wz, gx, gy, gz)
    fx, fy, fz = mass * (cx + ex + vx), mass * (cy + ey + vy), mass * (cz + ez + vz)
    iax, iay, iaz = mat9_vec(inertia, ax, ay, az)
    iwx, iwy, iwz = mat9_vec(inertia, wx, wy, wz)
    gyx, gyy, gyz = cross(wx, wy, wz, iwx, iwy, iwz)
    return fx, fy, fz, iax + gyx, iay + gyy, iaz + gyz


@njit(fastmath=False, nogil=True, inline="always")
def child_wrench(fn: tuple[float, float, float, float, float, float], rot: Vec9, px: float,
                 py: float, pz: float) -> tuple[float, float, float, float, float, float]:
    """(f, n) exerted on link i+1 by link i, in frame i+1 -> in frame i: R f, R n + P x R f."""
    fx, fy, fz = mat9_vec(rot, fn[0], fn[1], fn[2])
    nx, ny, nz = mat9_vec(rot, fn[3], fn[4], fn[5])
    tx, ty, tz = cross(px, py, pz, fx, fy, fz)
    return fx, fy, fz, nx + tx, ny + ty, nz + tz


@njit(fastmath=False, nogil=True, inline="always")
def add_link_wrench(fn: tuple[float, float, float, float, float, float],
                    wrench: tuple[float, float, float, float, float, float], gx: float,
                    gy: float, gz: float) -> tuple[float, float, float, float, float, float]:
    """(f, n) on link i by link i-1, in frame i: the child's share ``fn`` (``child_wrench``)
    plus the link's own inertial F, N (``link_wrench``) at its CoM (gx, gy, gz) [m]."""
    fx, fy, fz, nx, ny, nz = fn
    ffx, ffy, ffz, nnx, nny, nnz = wrench
    tx, ty, tz = cross(gx, gy, gz, ffx, ffy, ffz)
    return fx + ffx, fy + ffy, fz + ffz, nx + nnx + tx, ny + nny + ty, nz + nnz + tz
