import numpy as np
import pytest

from trajectory import OnlineTracker, TrajectoryError, time_parameterize

DT = 0.05


@pytest.fixture()
def setup(arm, walk):
    w = walk(arm, 6, seed=3)
    traj = time_parameterize(w, arm.max_velocity, arm.max_acceleration, arm.max_jerk)
    tracker = OnlineTracker(arm.max_velocity, arm.max_acceleration, arm.max_jerk, DT)
    tracker.reset(w[0])
    return w, traj, tracker


def _run(tracker, limit=100_000):
    states = [tracker.state]
    while not tracker.done and len(states) < limit:
        states.append(tracker.update())
    return states


def _assert_within_limits(arm, states):
    v = np.array([s.velocity for s in states])
    a = np.array([s.acceleration for s in states])
    assert np.all(np.abs(v) <= arm.max_velocity * (1 + 1e-9))
    assert np.all(np.abs(a) <= arm.max_acceleration * (1 + 1e-9))
    # mean jerk over every cycle, from the commanded accelerations
    assert np.all(np.abs(np.diff(a, axis=0)) / DT <= arm.max_jerk * (1 + 1e-9))


def test_follows_a_trajectory_exactly_after_the_merge(arm, setup):
    w, traj, tracker = setup
    tracker.set_trajectory(traj)
    states = _run(tracker)
    times = np.array([s.time for s in states])
    after = times >= tracker.merge_horizon + 1e-9
    ref = traj.sample(times[after])
    np.testing.assert_allclose(np.array([s.position for s in states])[after], ref.positions,
                               atol=1e-9)
    np.testing.assert_allclose(np.array([s.velocity for s in states])[after], ref.velocities,
                               atol=1e-9)
    np.testing.assert_array_equal(states[-1].position, w[-1])
    assert states[-1].time == pytest.approx(traj.duration, abs=DT)
    _assert_within_limits(arm, states)


def test_new_trajectory_mid_motion_keeps_limits_and_reaches_its_end(arm, setup, walk):
    _, traj, tracker = setup
    tracker.set_trajectory(traj)
    states = [tracker.state] + [tracker.update() for _ in range(40)]
    assert np.linalg.norm(states[-1].velocity) > 0.05  # really mid-motion
    w2 = walk(arm, 5, seed=9)
    w2[0] = states[-1].position
    new = time_parameterize(w2, arm.max_velocity, arm.max_acceleration, arm.max_jerk)
    tracker.set_trajectory(new)  # starts at rest where we are, but we are moving: merge
    states += _run(tracker)[1:]
    _assert_within_limits(arm, states)
    np.testing.assert_array_equal(states[-1].position, w2[-1])
    assert np.all(states[-1].velocity == 0.0)


def test_new_target_mid_motion_is_reached_at_rest(arm, setup):
    w, traj, tracker = setup
    tracker.set_trajectory(traj)
    states = [tracker.state] + [tracker.update() for _ in range(30)]
    tracker.set_target(w[0])
    states += _run(tracker)[1:]
    _assert_within_limits(arm, states)
    np.testing.assert_allclose(states[-1].position, w[0], atol=1e-9)
    np.testing.assert_allclose(states[-1].velocity, 0.0, atol=1e-9)


def test_refuses_a_reference_that_is_not_jerk_limited(arm, walk):
    w = walk(arm, 6, seed=3)
    topp_only = time_parameterize(w, arm.max_velocity, arm.max_acceleration)
    tracker = OnlineTracker(arm.max_velocity, arm.max_acceleration, arm.max_jerk, DT)
    tracker.reset(w[0])
    with pytest.raises(TrajectoryError, match="max_jerk"):
        tracker.set_trajectory(topp_only)


def test_bad_input(arm):
    tracker = OnlineTracker(arm.max_velocity, arm.max_acceleration, arm.max_jerk, DT)
    with pytest.raises(TrajectoryError, match=r"shape \(6,\)"):
        tracker.reset(np.zeros(5))
    with pytest.raises(TrajectoryError, match="control_dt"):
        OnlineTracker(arm.max_velocity, arm.max_acceleration, arm.max_jerk, 0.0)


@pytest.mark.parametrize("horizon", [0.0, -0.5, np.nan, np.inf])
def test_bad_merge_horizon_raises(arm, horizon):
    with pytest.raises(TrajectoryError, match="merge_horizon must be finite and > 0 s"):
        OnlineTracker(arm.max_velocity, arm.max_acceleration, arm.max_jerk, DT,
                      merge_horizon=horizon)
