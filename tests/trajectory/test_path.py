import numpy as np
import pytest

from trajectory.path import BlendedPath
from trajectory.waypoints import polyline_deviation


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("tol", [1e-3, 1e-2])
def test_blended_path_stays_within_tolerance_and_hits_the_ends(seed, tol):
    w = np.random.default_rng(seed).uniform(-1.0, 1.0, size=(12, 6))
    path = BlendedPath(w, tol)
    s = np.linspace(0.0, path.total_length, 100_001)
    q = path(s)
    assert polyline_deviation(q, w).max() <= tol
    np.testing.assert_allclose(q[[0, -1]], w[[0, -1]], atol=1e-14)
    # the blended corner really is cut: not simply the polyline
    assert polyline_deviation(q, w).max() > 0.1 * tol


def test_path_is_c2_and_derivatives_match_finite_differences():
    w = np.random.default_rng(3).uniform(-1.0, 1.0, size=(6, 6))
    path = BlendedPath(w, 5e-3)
    b = path.piece_boundaries[1:-1]
    for order in (0, 1, 2):
        jump = np.abs(path(b - 1e-11, order) - path(b + 1e-11, order)).max()
        assert jump < 1e-5, (order, jump)
    k = int(np.nonzero(path.is_blend)[0][0])
    s = np.linspace(path.s0[k] + 1e-6, path.s0[k] + path.length[k] - 1e-6, 4001)
    h = s[1] - s[0]
    for order in (1, 2, 3):
        fd = np.gradient(path(s, order - 1), h, axis=0)[2:-2]
        scale = np.abs(path(s, order)).max()
        np.testing.assert_allclose(path(s, order)[2:-2], fd, atol=1e-4 * scale)


def test_reversal_becomes_a_cusp_without_blend():
    w = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 0.0]])
    path = BlendedPath(w, 1e-2)
    assert not path.is_blend.any()
    np.testing.assert_allclose(path.cusps, [1.0])


def test_derivatives_on_lines_are_exact():
    w = np.random.default_rng(4).uniform(-1.0, 1.0, size=(8, 6))
    path = BlendedPath(w, 1e-2)
    k = int(np.nonzero(~path.is_blend)[0][1])
    s = path.s0[k] + path.length[k] * np.linspace(0.0, 1.0, 7)[1:-1]
    p0, p1, p2, p3 = path.derivatives(s)
    np.testing.assert_array_equal(p1, np.broadcast_to(path.axis_x[k], p1.shape))
    np.testing.assert_array_equal(p2, 0.0)
    np.testing.assert_array_equal(p3, 0.0)
    np.testing.assert_allclose(p0, path.origin[k] + (s - path.s0[k])[:, None] * path.axis_x[k],
                               atol=1e-15)
