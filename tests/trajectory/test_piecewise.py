from types import SimpleNamespace

import numpy as np
import pytest

from trajectory import InfeasibleTrajectoryError
from trajectory.piecewise import ruckig_pieces


def _profile(accel_duration):
    none = SimpleNamespace(duration=0.0, t=[0.0, 0.0], j=[0.0, 0.0], p=[0.0, 0.0],
                           v=[0.0, 0.0], a=[0.0, 0.0])
    accel = SimpleNamespace(**{**vars(none), "duration": accel_duration})
    return SimpleNamespace(brake=none, accel=accel, t=[0.5] + [0.0] * 6, j=[0.0] * 7,
                           p=[0.0] * 8, v=[1.0] * 8, a=[0.0] * 8)


def test_a_constant_speed_profile_converts():
    traj = SimpleNamespace(profiles=[[_profile(0.0)]], duration=0.5)
    times, p, v, a, j = ruckig_pieces(traj, 1)
    np.testing.assert_array_equal(times, [0.0, 0.5])
    assert p[0, 0] == 0.0 and v[0, 0] == 1.0 and a[0, 0] == j[0, 0] == 0.0


def test_an_accel_post_phase_is_a_trajectory_error_not_a_raw_one():
    traj = SimpleNamespace(profiles=[[_profile(0.0), _profile(0.1)]], duration=0.6)
    with pytest.raises(InfeasibleTrajectoryError, match="joint 1 has an 'accel' post-phase"):
        ruckig_pieces(traj, 2)
