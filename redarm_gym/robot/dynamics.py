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
``rnea_one`` takes one float64 state, (6,) each, straight to the kernel (the fast path of
``RedArm.inverse_dynamics``).
"""

from __future__ import annotations

import numpy as np

from redarm_gym.robot.dh_rows import CHUNK, COS, N_ROWS, SIN, load_chunk
from redarm_gym.robot.dh_step import joint_d
from redarm_gym.robot.kernel_cache import njit
from redarm_gym.robot.kinematics import DH_TABLE
from redarm_gym.robot.spec import GRAVITY, LINKS, inertial
from redarm_gym.robot.validation import copy_finite
from redarm_gym.robot.vec3 import cross, cross_cross, dh_transform, mat_vec

MASS = np.array([link.mass for link in LINKS])
COM = np.array([inertial(link)[0] for link in LINKS])  # (6, 3) [m] in the link's DH frame
INERTIA = np.array([inertial(link)[1] for link in LINKS])  # (6, 3, 3) [kg m^2] about the CoM


@njit(fastmath=False, nogil=True)
def _rnea_kernel(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, gravity: np.ndarray,
                 dh: np.ndarray, mass: np.ndarray, com: np.ndarray, inertia: np.ndarray,
                 out: np.ndarray) -> None:
    """Joint forces/torques tau (N, 6) of (q, qd, qdd) rows; gravity (3,) in the base frame."""
    nj = dh.shape[0]
    # per joint i: ^{i}_{i+1}R row-major (9; columns = child axes in the parent), ^{i}P_{i+1}
    # (3), F and N at the CoM in the link frame (3 + 3). One allocation, and scalars rather than
    # 3x3 views: a single configuration notices both.
    saved = np.empty((nj, 18))
    chunk = min(CHUNK, q.shape[0])
    rows = np.empty((N_ROWS, chunk))  # the joint cosines and sines of a chunk (``dh_rows``)
    for k in range(q.shape[0]):
        kc = k % chunk
        if kc == 0:
            load_chunk(q, k, min(k + chunk, q.shape[0]), dh, rows)
        wx, wy, wz = 0.0, 0.0, 0.0  # angular velocity
        ax, ay, az = 0.0, 0.0, 0.0  # angular acceleration
        vx, vy, vz = -gravity[0], -gravity[1], -gravity[2]  # linear acceleration of the origin
        for i in range(nj):
            s = saved[i]
            r00, r01, r02, r10, r11, r12, r20, r21, r22, px, py, pz = dh_transform(
                dh[i, 0], dh[i, 5], dh[i, 6], joint_d(dh[i], q[k, i]), rows[COS + i, kc],
                rows[SIN + i, kc])
            s[0], s[1], s[2], s[3], s[4], s[5] = r00, r01, r02, r10, r11, r12
            s[6], s[7], s[8], s[9], s[10], s[11] = r20, r21, r22, px, py, pz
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
            s[12] = m * (cx + ex + vx)
            s[13] = m * (cy + ey + vy)
            s[14] = m * (cz + ez + vz)
            ic = inertia[i]
            iax, iay, iaz = mat_vec(ic, ax, ay, az)
            iwx, iwy, iwz = mat_vec(ic, wx, wy, wz)
            gyx, gyy, gyz = cross(wx, wy, wz, iwx, iwy, iwz)
            s[15], s[16], s[17] = iax + gyx, iay + gyy, iaz + gyz
        # inward recursion: force f / moment n exerted on link i by link i-1, link frame
        fx, fy, fz = 0.0, 0.0, 0.0
        nx, ny, nz = 0.0, 0.0, 0.0
        for i in range(nj - 1, -1, -1):
            if i < nj - 1:  # the child's f, n in this frame: R f, R n + P x R f
                c = saved[i + 1]
                fx, fy, fz = (c[0] * fx + c[1] * fy + c[2] * fz, c[3] * fx + c[4] * fy + c[5] * fz,
                              c[6] * fx + c[7] * fy + c[8] * fz)
                nx, ny, nz = (c[0] * nx + c[1] * ny + c[2] * nz, c[3] * nx + c[4] * ny + c[5] * nz,
                              c[6] * nx + c[7] * ny + c[8] * nz)
                tx, ty, tz = cross(c[9], c[10], c[11], fx, fy, fz)
                nx, ny, nz = nx + tx, ny + ty, nz + tz
            s = saved[i]
            tx, ty, tz = cross(com[i, 0], com[i, 1], com[i, 2], s[12], s[13], s[14])
            nx, ny, nz = nx + s[15] + tx, ny + s[16] + ty, nz + s[17] + tz
            fx, fy, fz = fx + s[12], fy + s[13], fz + s[14]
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


@njit(nogil=True)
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
