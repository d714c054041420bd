"""sin and cos of one angle at once, in straight-line code the compiler vectorises over a batch.

``math.sin`` and ``math.cos`` are calls into the C library: a batch loop that calls them runs one
angle at a time and spends most of a forward-kinematics evaluation there. ``sin_cos_poly`` is
the C library's own method (fdlibm / musl): the angle reduced by multiples of pi/2 with pi/2 in
three parts (Cody-Waite), then the minimax polynomials of ``__kernel_sin`` / ``__kernel_cos`` on
[-pi/4, pi/4] and the quadrant's signs chosen without a branch. Within 1 ulp of the exact value
(like the C library's) for |x| <= ``POLY_RANGE`` [rad]; ``sin_cos`` falls back to ``math`` above
that, where the three-part reduction is no longer exact. Both run without fastmath, so a loop
vectorised over angles gives the same bits as one angle at a time.
"""

from __future__ import annotations

import math

import numpy as np

from redarm_gym.robot.kernel_cache import njit

# pi/2 = PIO2_1 + PIO2_2 + PIO2_2T: 33 + 33 + 53 bits (fdlibm's __ieee754_rem_pio2)
PIO2_1 = 1.57079632673412561417e+00
PIO2_2 = 6.07710050630396597660e-11
PIO2_2T = 2.02226624879595063154e-21
INV_PIO2 = 6.36619772367581382433e-01
ROUND = 6755399441055744.0  # 1.5 * 2^52: x + ROUND - ROUND rounds x to an integer (|x| < 2^51)
POLY_RANGE = 2.0**19 * (math.pi / 2.0)  # n * PIO2_1 exact for |n| < 2^20
# fdlibm's __kernel_sin and __kernel_cos coefficients
S1, S2, S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
S4, S5, S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
C1, C2, C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
C4, C5, C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11


@njit(fastmath=False, nogil=True, inline="always")
def sin_cos_poly(x: float) -> tuple[float, float]:
    """(sin x, cos x) for |x| <= ``POLY_RANGE`` [rad]; no branch, no call (vectorisable)."""
    n = (x * INV_PIO2 + ROUND) - ROUND  # nearest integer to x / (pi/2)
    # y0 + y1 = x - n pi/2 in double-double, |y0| <= pi/4 (+ rounding)
    r0 = x - n * PIO2_1
    w = n * PIO2_2
    r = r0 - w
    w = n * PIO2_2T - ((r0 - r) - w)
    y0 = r - w
    y1 = (r - y0) - w
    z = y0 * y0
    zz = z * z
    ps = S2 + z * (S3 + z * S4) + z * zz * (S5 + z * S6)
    v = z * y0
    s = y0 - ((z * (0.5 * y1 - v * ps) - y1) - v * S1)
    pc = z * (C1 + z * (C2 + z * C3)) + zz * zz * (C4 + z * (C5 + z * C6))
    hz = 0.5 * z
    one_hz = 1.0 - hz
    c = one_hz + (((1.0 - one_hz) - hz) + (z * pc - y0 * y1))
    quadrant = np.int64(n) & 3  # x = y + quadrant pi/2 (mod 2 pi)
    swap = (quadrant & 1) != 0
    sign_sin = 1.0 - (quadrant & 2)
    sign_cos = 1.0 - ((quadrant + 1) & 2)
    return sign_sin * (c if swap else s), sign_cos * (s if swap else c)


@njit(fastmath=False, nogil=True, inline="always")
def sin_cos(x: float) -> tuple[float, float]:
    """(sin x, cos x) for any finite x [rad]: ``sin_cos_poly``, or ``math`` beyond its range."""
    if abs(x) > POLY_RANGE:
        return math.sin(x), math.cos(x)
    return sin_cos_poly(x)
