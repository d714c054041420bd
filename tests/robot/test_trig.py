"""``trig``: sin and cos against an exact reference (mpmath) and the C library, one angle and a
row of angles giving the same bits."""

import math

import mpmath
import numpy as np
import pytest

from redarm_gym.robot.dh_rows import sin_cos_row
from redarm_gym.robot.trig import POLY_RANGE, sin_cos

EDGES = np.array([0.0, -0.0, 5e-324, -1e-300, 1e-8, math.pi / 4, -math.pi / 4, math.pi / 2,
                  math.pi, -math.pi, 1.5 * math.pi, 2 * math.pi, 3 * math.pi / 4,
                  np.nextafter(math.pi / 4, 0.0), np.nextafter(math.pi / 4, 4.0),
                  1e5 * math.pi, POLY_RANGE, np.nextafter(POLY_RANGE, np.inf), -POLY_RANGE,
                  1e7, 1e22, -1e300])


def angles() -> np.ndarray:
    rng = np.random.default_rng(3)
    return np.concatenate([EDGES, rng.uniform(-7.0, 7.0, 3000), rng.uniform(-1e5, 1e5, 500),
                           rng.uniform(-POLY_RANGE, POLY_RANGE, 500)])


def ulps(value: float, exact: mpmath.mpf) -> float:
    """|value - exact| in units of the last place of the exact value rounded to float64."""
    return float(abs(mpmath.mpf(value) - exact)) / float(np.spacing(abs(float(exact))))


def test_within_one_ulp_of_the_exact_value() -> None:
    mpmath.mp.prec = 300
    worst = 0.0
    for x in angles():
        s, c = sin_cos(x)
        xm = mpmath.mpf(float(x))
        worst = max(worst, ulps(s, mpmath.sin(xm)), ulps(c, mpmath.cos(xm)))
    assert worst <= 1.0


def test_close_to_the_c_library_and_keeps_the_sign_of_zero() -> None:
    x = angles()
    got = np.array([sin_cos(v) for v in x])
    ref = np.column_stack([np.vectorize(math.sin)(x), np.vectorize(math.cos)(x)])
    assert np.all(np.abs(got - ref) <= np.spacing(np.abs(ref)))
    assert np.mean(got == ref) > 0.9  # the same method: mostly the very same bits
    assert math.copysign(1.0, sin_cos(-0.0)[0]) == -1.0 and sin_cos(0.0) == (0.0, 1.0)
    big = x[np.abs(x) > POLY_RANGE]  # beyond the polynomial's range: the C library itself
    assert big.size >= 3
    np.testing.assert_array_equal(np.array([sin_cos(v) for v in big]),
                                  np.column_stack([np.sin(big), np.cos(big)]))


@pytest.mark.parametrize("m", [1, 5, 128])
def test_a_row_gives_the_bits_of_one_angle_at_a_time(m: int) -> None:
    x = np.resize(angles(), 3 * m)[-m:]
    x[m // 2] = 1e9  # one angle beyond the polynomial's range in the row
    s, c = np.full(m, np.nan), np.full(m, np.nan)
    sin_cos_row(x, s, c, m)
    np.testing.assert_array_equal(np.column_stack([s, c]), np.array([sin_cos(v) for v in x]))
