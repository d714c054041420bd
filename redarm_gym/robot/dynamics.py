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

import math

import numba
import numpy as np

from redarm_gym.robot.kinematics import DH_TABLE
from redarm_gym.robot.spec import GRAVITY, LINKS, inertial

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
    w = np.empty((nj, 3))
    fc = np.empty((nj, 3))  # F at the CoM, link frame
    nc = np.empty((nj, 3))  # N at the CoM, link frame
    for k in range(q.shape[0]):
        wx, wy, wz = 0.0, 0.0, 0.0
        ax, ay, az = 0.0, 0.0, 0.0  # angular acceleration
        vx, vy, vz = -gravity[0], -gravity[1], -gravity[2]  # linear acceleration of the origin
        for i in range(nj):
            prismatic = dh[i, 4] > 0.5
            ca, sa = math.cos(dh[i, 1]), math.sin(dh[i, 1])
            if prismatic:
                d, th = q[k, i], dh[i, 3]
            else:
                d, th = dh[i, 2], q[k, i]
            ct, st = math.cos(th), math.sin(th)
            # ^{i}_{i+1}R = RotX(alpha) RotZ(theta); rows of R^T give the child components
            r00, r01, r02 = ct, -st, 0.0
            r10, r11, r12 = st * ca, ct * ca, -sa
            r20, r21, r22 = st * sa, ct * sa, ca
            rot[i, 0, 0], rot[i, 0, 1], rot[i, 0, 2] = r00, r01, r02
            rot[i, 1, 0], rot[i, 1, 1], rot[i, 1, 2] = r10, r11, r12
            rot[i, 2, 0], rot[i, 2, 1], rot[i, 2, 2] = r20, r21, r22
            px, py, pz = dh[i, 0], -sa * d, ca * d
            pos[i, 0], pos[i, 1], pos[i, 2] = px, py, pz
            # a_i x P + w_i x (w_i x P) + vd_i, in the parent frame
            cx = ay * pz - az * py
            cy = az * px - ax * pz
            cz = ax * py - ay * px
            wpx = wy * pz - wz * py
            wpy = wz * px - wx * pz
            wpz = wx * py - wy * px
            tx = cx + (wy * wpz - wz * wpy) + vx
            ty = cy + (wz * wpx - wx * wpz) + vy
            tz = cz + (wx * wpy - wy * wpx) + vz
            # rotate into the child: R^T t
            nvx = r00 * tx + r10 * ty + r20 * tz
            nvy = r01 * tx + r11 * ty + r21 * tz
            nvz = r02 * tx + r12 * ty + r22 * tz
            rwx = r00 * wx + r10 * wy + r20 * wz
            rwy = r01 * wx + r11 * wy + r21 * wz
            rwz = r02 * wx + r12 * wy + r22 * wz
            rax = r00 * ax + r10 * ay + r20 * az
            ray = r01 * ax + r11 * ay + r21 * az
            raz = r02 * ax + r12 * ay + r22 * az
            qdi, qddi = qd[k, i], qdd[k, i]
            if prismatic:
                wx, wy, wz = rwx, rwy, rwz
                ax, ay, az = rax, ray, raz
                # + 2 w x (qd z) + qdd z
                vx = nvx + 2.0 * wy * qdi
                vy = nvy - 2.0 * wx * qdi
                vz = nvz + qddi
            else:
                wx, wy, wz = rwx, rwy, rwz + qdi
                # + (R w_i) x (qd z) + qdd z
                ax = rax + rwy * qdi
                ay = ray - rwx * qdi
                az = raz + qddi
                vx, vy, vz = nvx, nvy, nvz
            w[i, 0], w[i, 1], w[i, 2] = wx, wy, wz
            # acceleration of the CoM and the inertial force / moment
            gx, gy, gz = com[i, 0], com[i, 1], com[i, 2]
            wgx = wy * gz - wz * gy
            wgy = wz * gx - wx * gz
            wgz = wx * gy - wy * gx
            vcx = (ay * gz - az * gy) + (wy * wgz - wz * wgy) + vx
            vcy = (az * gx - ax * gz) + (wz * wgx - wx * wgz) + vy
            vcz = (ax * gy - ay * gx) + (wx * wgy - wy * wgx) + vz
            m = mass[i]
            fc[i, 0], fc[i, 1], fc[i, 2] = m * vcx, m * vcy, m * vcz
            ic = inertia[i]
            iwx = ic[0, 0] * wx + ic[0, 1] * wy + ic[0, 2] * wz
            iwy = ic[1, 0] * wx + ic[1, 1] * wy + ic[1, 2] * wz
            iwz = ic[2, 0] * wx + ic[2, 1] * wy + ic[2, 2] * wz
            nc[i, 0] = ic[0, 0] * ax + ic[0, 1] * ay + ic[0, 2] * az + (wy * iwz - wz * iwy)
            nc[i, 1] = ic[1, 0] * ax + ic[1, 1] * ay + ic[1, 2] * az + (wz * iwx - wx * iwz)
            nc[i, 2] = ic[2, 0] * ax + ic[2, 1] * ay + ic[2, 2] * az + (wx * iwy - wy * iwx)
        # inward recursion: force / moment exerted on link i by link i-1, link frame
        fx, fy, fz = 0.0, 0.0, 0.0
        mx, my, mz = 0.0, 0.0, 0.0
        for i in range(nj - 1, -1, -1):
            if i < nj - 1:
                # child quantities in this frame: ^{i}_{i+1}R f_{i+1}, P_{i+1} x (...)
                rr = rot[i + 1]
                cfx = rr[0, 0] * fx + rr[0, 1] * fy + rr[0, 2] * fz
                cfy = rr[1, 0] * fx + rr[1, 1] * fy + rr[1, 2] * fz
                cfz = rr[2, 0] * fx + rr[2, 1] * fy + rr[2, 2] * fz
                cmx = rr[0, 0] * mx + rr[0, 1] * my + rr[0, 2] * mz
                cmy = rr[1, 0] * mx + rr[1, 1] * my + rr[1, 2] * mz
                cmz = rr[2, 0] * mx + rr[2, 1] * my + rr[2, 2] * mz
                ppx, ppy, ppz = pos[i + 1, 0], pos[i + 1, 1], pos[i + 1, 2]
                cmx += ppy * cfz - ppz * cfy
                cmy += ppz * cfx - ppx * cfz
                cmz += ppx * cfy - ppy * cfx
            else:
                cfx = cfy = cfz = cmx = cmy = cmz = 0.0
            gx, gy, gz = com[i, 0], com[i, 1], com[i, 2]
            fx = cfx + fc[i, 0]
            fy = cfy + fc[i, 1]
            fz = cfz + fc[i, 2]
            mx = nc[i, 0] + cmx + (gy * fc[i, 2] - gz * fc[i, 1])
            my = nc[i, 1] + cmy + (gz * fc[i, 0] - gx * fc[i, 2])
            mz = nc[i, 2] + cmz + (gx * fc[i, 1] - gy * fc[i, 0])
            out[k, i] = fz if dh[i, 4] > 0.5 else mz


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
