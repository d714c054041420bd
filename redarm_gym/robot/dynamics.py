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
Batches go through ``rnea_rows`` (chunks of states as rows, vectorised); ``rnea_one`` takes one
float64 state, (6,) each, straight to the scalar kernel (the fast path of
``RedArm.inverse_dynamics``). Both take the steps of ``rnea_step``: the same bits.
"""

from __future__ import annotations

import numpy as np

from redarm_gym.robot import rnea_rows
from redarm_gym.robot.dh_step import joint_cos_sin, joint_d
from redarm_gym.robot.kernel_cache import njit
from redarm_gym.robot.kinematics import DH_TABLE
from redarm_gym.robot.rnea_rows import rnea_kernel
from redarm_gym.robot.rnea_step import add_link_wrench, child_wrench, link_motion, link_wrench
from redarm_gym.robot.spec import GRAVITY, LINKS, inertial
from redarm_gym.robot.validation import copy_finite
from redarm_gym.robot.vec3 import dh_transform

MASS = np.array([link.mass for link in LINKS])
COM = np.array([inertial(link)[0] for link in LINKS])  # (6, 3) [m] in the link's DH frame
INERTIA = np.array([inertial(link)[1] for link in LINKS])  # (6, 3, 3) [kg m^2] about the CoM


@njit(fastmath=False, nogil=True, _nrt=False)
def _rnea_state(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, gravity: np.ndarray,
                dh: np.ndarray, mass: np.ndarray, com: np.ndarray, inertia: np.ndarray,
                saved: np.ndarray, out: np.ndarray) -> None:
    """tau (6,) of one state (q, qd, qdd), (6,) each; gravity (3,) in the base frame. saved
    (6, 18) is scratch: per joint i, ^{i}_{i+1}R row-major (9), ^{i}P_{i+1} (3), F and N at the
    CoM in the link frame (3 + 3). The steps are ``rnea_step``'s, as in ``rnea_rows``."""
    nj = dh.shape[0]
    state = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -gravity[0], -gravity[1], -gravity[2])
    for i in range(nj):
        ct, st = joint_cos_sin(dh[i], q[i])
        r = dh_transform(dh[i, 0], dh[i, 5], dh[i, 6], joint_d(dh[i], q[i]), ct, st)
        for j in range(12):
            saved[i, j] = r[j]
        state = link_motion(state, (r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8]), r[9],
                            r[10], r[11], qd[i], qdd[i], dh[i, 4] > 0.5)
        ic = inertia[i]
        wr = link_wrench(state, com[i, 0], com[i, 1], com[i, 2], mass[i],
                         (ic[0, 0], ic[0, 1], ic[0, 2], ic[1, 0], ic[1, 1], ic[1, 2], ic[2, 0],
                          ic[2, 1], ic[2, 2]))
        for j in range(6):
            saved[i, 12 + j] = wr[j]
    fn = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)  # f, n on link i by link i-1, in frame i
    for i in range(nj - 1, -1, -1):
        if i < nj - 1:
            c = saved[i + 1]
            fn = child_wrench(fn, (c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8]), c[9],
                              c[10], c[11])
        w = saved[i]
        fn = add_link_wrench(fn, (w[12], w[13], w[14], w[15], w[16], w[17]), com[i, 0],
                             com[i, 1], com[i, 2])
        out[i] = fn[2] if dh[i, 4] > 0.5 else fn[5]


def rnea(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray,
         gravity: np.ndarray = GRAVITY) -> np.ndarray:
    """tau (N, 6) [N m or N] of validated (N, 6) arrays, with gravity (3,) [m/s^2]."""
    out = np.empty_like(q)
    rnea_kernel(q, qd, qdd, np.asarray(gravity, dtype=np.float64), DH_TABLE, MASS, COM, INERTIA,
                rnea_rows.scratch(), out)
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
    rows = np.empty((3 + 3 * nj, nj))  # q, qd, qdd, then the scratch of ``_rnea_state``
    if not (copy_finite(q, rows[0]) and copy_finite(qd, rows[1]) and copy_finite(qdd, rows[2])):
        return False
    width = (model.shape[0] - 3) // nj - 13  # columns of DH_TABLE
    o = 3 + nj * width
    dh = model[3:o].reshape((nj, width))
    com = model[o + nj: o + 4 * nj].reshape((nj, 3))
    inertia = model[o + 4 * nj: o + 13 * nj].reshape((nj, 3, 3))
    _rnea_state(rows[0], rows[1], rows[2], model[:3], dh, model[o: o + nj], com, inertia,
                rows[3:].reshape((nj, 18)), out)
    return True


def rnea_one(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray | None:
    """tau (6,) [N m or N] of one float64 (q, qd, qdd), (6,) each, with gravity; None if any
    value is NaN or inf."""
    out = np.empty(q.shape[0])
    return out if _rnea_one(q, qd, qdd, MODEL, out) else None
