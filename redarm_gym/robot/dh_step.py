"""One step of the DH chain, Eq. (1), on scalars: ^0_{i-1}T -> ^0_iT for one configuration.

A frame is 12 floats, R row by row then p [m], so it stays in registers. Every kernel that walks
the chain (``kinematics``, ``dh_rows``, the collision kernel's capsule placement) goes through
``compose_cs``, so the DH product exists once and all of them give the same bits.
"""

from __future__ import annotations

import numpy as np

from redarm_gym.robot.kernel_cache import njit
from redarm_gym.robot.trig import sin_cos
from redarm_gym.robot.vec3 import dh_transform

Frame = tuple[float, float, float, float, float, float, float, float, float, float, float, float]


@njit(fastmath=False, nogil=True, inline="always")
def joint_cos_sin(dh_row: np.ndarray, qi: float) -> tuple[float, float]:
    """(cos theta_i, sin theta_i) of joint i: of qi [rad] if revolute, the table's if prismatic."""
    if dh_row[4] > 0.5:
        return dh_row[7], dh_row[8]
    s, c = sin_cos(qi)
    return c, s


@njit(fastmath=False, nogil=True, inline="always")
def joint_d(dh_row: np.ndarray, qi: float) -> float:
    """d_i [m] of joint i: qi if prismatic, the table's if revolute."""
    return qi if dh_row[4] > 0.5 else dh_row[2]


ALPHA_ZERO = 0  # alpha_{i-1} = 0 exactly (cos 1, sin 0): ^{i-1}_iR = RotZ(theta)
ALPHA_RIGHT = 1  # alpha_{i-1} = +-90 deg exactly (cos 0, sin +-1)
ALPHA_OTHER = 2


@njit(fastmath=False, nogil=True, inline="always")
def alpha_kind(ca: float, sa: float) -> int:
    """Which specialised product ``compose_cs`` takes for cos/sin alpha_{i-1} = (ca, sa)."""
    if ca == 1.0 and sa == 0.0:
        return ALPHA_ZERO
    if ca == 0.0 and abs(sa) == 1.0:
        return ALPHA_RIGHT
    return ALPHA_OTHER


@njit(fastmath=False, nogil=True, inline="always")
def compose_kind(frame: Frame, kind: int, a: float, ca: float, sa: float, d: float, ct: float,
                 st: float) -> Frame:
    """``compose_cs`` with its ``alpha_kind`` given: for alpha = 0 or +-90 deg the terms of the
    product that are exact zeros are left out (the same values up to the sign of a zero)."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22, px, py, pz = frame
    if kind == ALPHA_ZERO:  # L = RotZ(theta), p = (a, 0, d)
        return (r00 * ct + r01 * st, r00 * -st + r01 * ct, r02,
                r10 * ct + r11 * st, r10 * -st + r11 * ct, r12,
                r20 * ct + r21 * st, r20 * -st + r21 * ct, r22,
                px + r00 * a + r02 * d, py + r10 * a + r12 * d, pz + r20 * a + r22 * d)
    if kind == ALPHA_RIGHT:  # L = (ct, -st, 0 | 0, 0, -sa | sa st, sa ct, 0), p = (a, -sa d, 0)
        l20, l21, ly = st * sa, ct * sa, -sa * d
        return (r00 * ct + r02 * l20, r00 * -st + r02 * l21, r01 * -sa,
                r10 * ct + r12 * l20, r10 * -st + r12 * l21, r11 * -sa,
                r20 * ct + r22 * l20, r20 * -st + r22 * l21, r21 * -sa,
                px + r00 * a + r01 * ly, py + r10 * a + r11 * ly, pz + r20 * a + r21 * ly)
    l00, l01, l02, l10, l11, l12, l20, l21, l22, lx, ly, lz = dh_transform(a, ca, sa, d, ct, st)
    return (r00 * l00 + r01 * l10 + r02 * l20, r00 * l01 + r01 * l11 + r02 * l21,
            r00 * l02 + r01 * l12 + r02 * l22,
            r10 * l00 + r11 * l10 + r12 * l20, r10 * l01 + r11 * l11 + r12 * l21,
            r10 * l02 + r11 * l12 + r12 * l22,
            r20 * l00 + r21 * l10 + r22 * l20, r20 * l01 + r21 * l11 + r22 * l21,
            r20 * l02 + r21 * l12 + r22 * l22,
            px + r00 * lx + r01 * ly + r02 * lz, py + r10 * lx + r11 * ly + r12 * lz,
            pz + r20 * lx + r21 * ly + r22 * lz)


@njit(fastmath=False, nogil=True, inline="always")
def compose_cs(frame: Frame, a: float, ca: float, sa: float, d: float, ct: float, st: float
               ) -> Frame:
    """One step of Eq. (1) on scalars: ^0_{i-1}T -> ^0_iT, each as R row by row (9) then p [m].

    The joint's DH values as in ``vec3.dh_transform``: a_{i-1} [m], cos/sin alpha_{i-1},
    ``joint_d``, ``joint_cos_sin``.
    """
    return compose_kind(frame, alpha_kind(ca, sa), a, ca, sa, d, ct, st)


@njit(fastmath=False, nogil=True, inline="always")
def compose(frame: Frame, dh_row: np.ndarray, qi: float) -> Frame:
    """``compose_cs`` of joint variable qi [rad or m] and ``dh_row``, a row of
    ``kinematics.DH_TABLE``."""
    ct, st = joint_cos_sin(dh_row, qi)
    return compose_cs(frame, dh_row[0], dh_row[5], dh_row[6], joint_d(dh_row, qi), ct, st)


@njit(fastmath=False, nogil=True, inline="always")
def first_frame(dh_row: np.ndarray, qi: float) -> Frame:
    """^0_1T of joint variable q_1 = qi: ``compose`` of the identity without the product."""
    ct, st = joint_cos_sin(dh_row, qi)
    return dh_transform(dh_row[0], dh_row[5], dh_row[6], joint_d(dh_row, qi), ct, st)


IDENTITY: Frame = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)  # ^0_0T
