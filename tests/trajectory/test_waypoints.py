import numpy as np
import pytest

from trajectory.errors import InvalidWaypointsError
from trajectory.waypoints import clean_waypoints, polyline_deviation


def test_repeated_consecutive_waypoints_are_merged_and_goal_kept_exactly():
    w = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [1.0, 1e-12], [1.0, 1.0], [1.0, 1.0]])
    out = clean_waypoints(w)
    np.testing.assert_array_equal(out, [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])


@pytest.mark.parametrize(
    ("waypoints", "message"),
    [
        (np.zeros((1, 6)), "at least 2 waypoints"),
        (np.zeros((3, 6)), "at least 2 distinct waypoints"),
        (np.zeros(6), r"shape \(M, 6\)"),
        (np.array([[0.0] * 6, [np.nan] + [0.0] * 5]), r"NaN or inf \(rows \[1\]\)"),
        (np.array([[0.0] * 6, [np.inf] + [0.0] * 5]), "NaN or inf"),
    ],
)
def test_bad_waypoints_raise_clear_errors(waypoints, message):
    with pytest.raises(InvalidWaypointsError, match=message):
        clean_waypoints(waypoints, dof=6)
    assert issubclass(InvalidWaypointsError, ValueError)


def test_polyline_deviation_against_hand_computed_distances():
    w = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]])
    pts = np.array([[1.0, 0.5], [3.0, 1.0], [-1.0, 0.0], [2.0, 2.0], [1.5, 1.0]])
    np.testing.assert_allclose(polyline_deviation(pts, w), [0.5, 1.0, 1.0, 0.0, 0.5])
