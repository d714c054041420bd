"""Rigid-body dynamics: the Newton-Euler recursion of Eqs. (10)-(12), batched and compiled.

Craig's formulation for modified DH frames (the paper's Eqs. (10)-(12)); for link i+1 with
R = ^{i+1}_iR, P = ^iP_{i+1}, joint axis z = (0, 0, 1):

outward  w_{i+1}  = R w_i + qd z                                   (qd only if revolute)
         wd_{i+1} = R wd_i + (R w_i) x qd z + qdd z                 (revolute terms)
         vd_{i+1} = R (wd_i x P + w_i x (w_i x P) + vd_i)
                    + 2 w_{i+1} x qd z + qdd z                      (prismatic terms)
         vd_c     = wd x P_c + w x (w x P_c) + vd,  F = m vd_c,  N = I_c wd + w x I_c w
inward   f_i = R^T f_{i+1} + F_i,  n_i = N_i + R^T n_{i+1} + P_c x F_i + P_{i+1} x R^T f_{i+1}
         tau_i = n_i . z (revolute) or f_i . z (prismatic)

Gravity enters as the base acceleration vd_0 = -g (``spec.GRAVITY``). Link parameters (mass,
centre of mass, inertia about it, in the DH frame of the link) come from ``spec.inertial``.
"""

from __future__ import annotations

import numba
import numpy as np

from redarm_gym.robot.kinematics import DH_TABLE
from redarm_gym.robot.spec import GRAVITY, LINKS, inertial
from redarm_gym.robot.validation import copy_finite
from redarm_gym.robot.vec3 import cross, cross_cross, dh_local, mat_t_vec, mat_vec

MASS = np.array([link.mass for link in LINKS])
COM = np.array([inertial(link)[0] for link in LINKS])  # (6, 3) [m] in the link's DH frame
INERTIA = np.array([inertial(link)[1] for link in LINKS])  # (6, 3, 3) [kg m^2] about the CoM


@numba.njit(cache=True, fastmath=False, nogil=True)
def _rnea_kernel(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, gravity: np.ndarray,
                 dh: np.ndarray, mass: np.ndarray, com: np.ndarray, inertia: np.ndarray,
                 out: np.ndarray) -> None:
    """Joint forces/torques tau (N, 6) of (q, qd, qdd) rows; gravity (3,) in the base frame."""
    nj = dh.shape[0]
    rot = np.empty((nj, 3, 3))  # ^{i}_{i+1}R (columns = child axes in the parent)
    pos = np.empty((nj, 3))  # ^{i}P_{i+1}
    fc = np.empty((nj, 3))  # F at the CoM, link frame
    nc = np.empty((nj, 3))  # N at the CoM, link frame
    for k in range(q.shape[0]):
        wx, wy, wz = 0.0, 0.0, 0.0  # angular velocity
        ax, ay, az = 0.0, 0.0, 0.0  # angular acceleration
        vx, vy, vz = -gravity[0], -gravity[1], -gravity[2]  # linear acceleration of the origin
        for i in range(nj):
            r = rot[i]
            px, py, pz = dh_local(dh[i], q[k, i], r)
            pos[i, 0], pos[i, 1], pos[i, 2] = px, py, pz
            # R^T (wd_i x P + w_i x (w_i x P) + vd_i)
            cx, cy, cz = cross(ax, ay, az, px, py, pz)
            ex, ey, ez = cross_cross(wx, wy, wz, px, py, pz)
            vx, vy, vz = mat_t_vec(r, cx + ex + vx, cy + ey + vy, cz + ez + vz)
            wx, wy, wz = mat_t_vec(r, wx, wy, wz)
            ax, ay, az = mat_t_vec(r, ax, ay, az)
            qdi, qddi = qd[k, i], qdd[k, i]
            if dh[i, 4] > 0.5:  # prismatic: + 2 w x (qd z) + qdd z
                vx, vy, vz = vx + 2.0 * wy * qdi, vy - 2.0 * wx * qdi, vz + qddi
            else:  # revolute: + (R w_i) x (qd z) + qdd z, then w += qd z
                ax, ay, az = ax + wy * qdi, ay - wx * qdi, az + qddi
                wz = wz + qdi
            # acceleration of the CoM and the inertial force / moment
            gx, gy, gz = com[i, 0], com[i, 1], com[i, 2]
            cx, cy, cz = cross(ax, ay, az, gx, gy, gz)
            ex, ey, ez = cross_cross(wx, wy, wz, gx, gy, gz)
            m = mass[i]
            fc[i, 0] = m * (cx + ex + vx)
            fc[i, 1] = m * (cy + ey + vy)
            fc[i, 2] = m * (cz + ez + vz)
            ic = inertia[i]
            iax, iay, iaz = mat_vec(ic, ax, ay, az)
            iwx, iwy, iwz = mat_vec(ic, wx, wy, wz)
            gyx, gyy, gyz = cross(wx, wy, wz, iwx, iwy, iwz)
            nc[i, 0], nc[i, 1], nc[i, 2] = iax + gyx, iay + gyy, iaz + gyz
        # inward recursion: force f / moment n exerted on link i by link i-1, link frame
        fx, fy, fz = 0.0, 0.0, 0.0
        nx, ny, nz = 0.0, 0.0, 0.0
        for i in range(nj - 1, -1, -1):
            if i < nj - 1:  # the child's f, n in this frame: R f, R n + P x R f
                rr = rot[i + 1]
                fx, fy, fz = mat_vec(rr, fx, fy, fz)
                nx, ny, nz = mat_vec(rr, nx, ny, nz)
                tx, ty, tz = cross(pos[i + 1, 0], pos[i + 1, 1], pos[i + 1, 2], fx, fy, fz)
                nx, ny, nz = nx + tx, ny + ty, nz + tz
            tx, ty, tz = cross(com[i, 0], com[i, 1], com[i, 2], fc[i, 0], fc[i, 1], fc[i, 2])
            nx, ny, nz = nx + nc[i, 0] + tx, ny + nc[i, 1] + ty, nz + nc[i, 2] + tz
            fx, fy, fz = fx + fc[i, 0], fy + fc[i, 1], fz + fc[i, 2]
            out[k, i] = fz if dh[i, 4] > 0.5 else nz


def rnea(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray,
         gravity: np.ndarray = GRAVITY) -> np.ndarray:
    """tau (N, 6) [N m or N] of validated (N, 6) arrays, with gravity (3,) [m/s^2]."""
    out = np.empty_like(q)
    _rnea_kernel(q, qd, qdd, np.asarray(gravity, dtype=np.float64), DH_TABLE, MASS, COM,
                 INERTIA, out)
    return out


def mass_matrix(q: np.ndarray) -> np.ndarray:
    """Joint-space inertia M(q) (N, 6, 6) of validated q (N, 6): column j = tau(q, 0, e_j), no g."""
    n = q.shape[0]
    q_rep = np.repeat(q, 6, axis=0)
    qdd = np.tile(np.eye(6), (n, 1))
    cols = rnea(q_rep, np.zeros_like(q_rep), qdd, np.zeros(3))
    return cols.reshape(n, 6, 6).transpose(0, 2, 1)


# The model as one flat array for the one-configuration kernel (one argument to unbox instead
# of five): gravity (3), then DH_TABLE, MASS, COM and INERTIA, each flattened.
MODEL = np.concatenate([GRAVITY, DH_TABLE.ravel(), MASS, COM.ravel(), INERTIA.ravel()])


@numba.njit(cache=True, nogil=True)
def _rnea_one(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, model: np.ndarray,
              out: np.ndarray) -> bool:
    """tau of one (q, qd, qdd), (6,) each, into out (6,); False (out unset) if not all finite."""
    nj = q.shape[0]
    rows = np.empty((3, nj))
    if not (copy_finite(q, rows[0]) and copy_finite(qd, rows[1]) and copy_finite(qdd, rows[2])):
        return False
    width = (model.shape[0] - 3) // nj - 13  # columns of DH_TABLE
    o = 3 + nj * width
    dh = model[3:o].reshape((nj, width))
    com = model[o + nj: o + 4 * nj].reshape((nj, 3))
    inertia = model[o + 4 * nj: o + 13 * nj].reshape((nj, 3, 3))
    _rnea_kernel(rows[0:1], rows[1:2], rows[2:3], model[:3], dh, model[o: o + nj], com, inertia,
                 out.reshape((1, nj)))
    return True


def rnea_one(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray | None:
    """tau (6,) [N m or N] of one float64 (q, qd, qdd), (6,) each, with gravity; None if any
    value is NaN or inf."""
    out = np.empty(q.shape[0])
    return out if _rnea_one(q, qd, qdd, MODEL, out) else None
