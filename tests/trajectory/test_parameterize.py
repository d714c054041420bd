import numpy as np
import pytest

from trajectory import (
    InfeasibleTrajectoryError,
    InvalidLimitsError,
    InvalidWaypointsError,
    Limits,
    TrajectoryError,
    time_parameterize,
    validate,
)

REL_TOL = 1e-6
# stated bound: jerk-limited duration <= 2 x the TOPP-RA duration (with a margin over the worst
# seeded random walks of 2-60 waypoints and tolerances 1e-3..5e-2: short segments, tight corners)
JERK_DURATION_FACTOR = 2.0
# (30, 0) has two blends that meet with a ~1e-16 line between them
CASES = [(2, 0), (3, 1), (8, 2), (20, 3), (30, 0), (35, 4), (60, 5)]


@pytest.fixture(scope="module", params=CASES, ids=[f"{n}wp-seed{s}" for n, s in CASES])
def case(request, arm, walk):
    n, seed = request.param
    w = walk(arm, n, seed)
    topp = time_parameterize(w, arm.max_velocity, arm.max_acceleration, path_tolerance=5e-3)
    jerk = time_parameterize(w, arm.max_velocity, arm.max_acceleration, arm.max_jerk,
                             path_tolerance=5e-3)
    return w, topp, jerk


def _check(traj, w, limits):
    rep = validate(traj, limits, waypoints=w)
    assert rep.within_limits(REL_TOL), rep
    assert rep.max_path_deviation <= traj.path_tolerance * (1 + 1e-9)
    np.testing.assert_array_equal(traj.sample(0.0).positions, w[0])
    np.testing.assert_array_equal(traj.sample(traj.duration).positions, w[-1])
    for t in (0.0, traj.duration):
        s = traj.sample(t)
        assert np.all(s.velocities == 0.0) and np.all(s.accelerations == 0.0)
    return rep


def test_topp_ra_respects_limits_path_and_ends(case, arm):
    w, topp, _ = case
    rep = _check(topp, w, Limits(arm.max_velocity, arm.max_acceleration))
    # time-optimal: some joint runs at (safety-scaled) velocity or acceleration limit
    assert max(rep.velocity_ratio.max(), rep.acceleration_ratio.max()) > 0.97


def test_jerk_limited_respects_limits_and_is_slower_than_topp_within_factor(case, arm):
    w, topp, jerk = case
    rep = _check(jerk, w, Limits(arm.max_velocity, arm.max_acceleration, arm.max_jerk))
    assert rep.fd_jerk_ratio.max() <= 1 + REL_TOL
    # TOPP-RA's time-optimal duration (before its overshoot slowdown) is a lower bound
    assert jerk.topp_duration == pytest.approx(topp.topp_duration, rel=1e-12)
    assert jerk.topp_duration <= topp.duration
    assert jerk.topp_duration <= jerk.duration <= JERK_DURATION_FACTOR * jerk.topp_duration


def test_jerk_limited_flows_through_waypoints_without_stopping(arm):
    offsets = np.array([[0.0] * 6, [0.2, 0.1, 0.3, 0.3, 0.2, 0.5],
                        [0.4, -0.05, 0.6, 0.1, 0.4, 0.0]])
    w = arm.q_home + offsets
    traj = time_parameterize(w, arm.max_velocity, arm.max_acceleration, arm.max_jerk)
    t, s = traj.sample_uniform(1000)
    speed = np.linalg.norm(s.velocities, axis=1)
    inner = (t > 0.05 * traj.duration) & (t < 0.95 * traj.duration)
    assert speed[inner].min() > 0.05


def test_sample_is_vectorised_over_any_time_shape(case):
    _, _, jerk = case
    t = np.linspace(-1.0, jerk.duration + 1.0, 24).reshape(2, 3, 4)
    s = jerk.sample(t)
    assert s.positions.shape == s.jerks.shape == (2, 3, 4, 6)
    flat = jerk.sample(t.ravel())
    np.testing.assert_array_equal(flat.velocities.reshape(2, 3, 4, 6), s.velocities)


@pytest.mark.parametrize("length", [0.05, 0.4, 2.0])
def test_single_segment_matches_analytic_trapezoid_within_one_percent(arm, length):
    direction = np.array([0.3, -0.2, 0.5, 0.6, -0.4, 0.3])
    direction /= np.linalg.norm(direction)
    a = np.array([0.0, -1.9, 1.0, 3.5, 0.6, 0.0])
    w = np.stack([a, a + length * direction])
    traj = time_parameterize(w, arm.max_velocity, arm.max_acceleration, safety=1.0)
    v = np.min(arm.max_velocity / np.abs(direction))
    acc = np.min(arm.max_acceleration / np.abs(direction))
    t_min = length / v + v / acc if length >= v * v / acc else 2.0 * np.sqrt(length / acc)
    assert traj.duration == pytest.approx(t_min, rel=0.01)
    assert traj.duration >= t_min * (1 - 1e-9)
    assert validate(traj, Limits(arm.max_velocity, arm.max_acceleration)).within_limits(1e-6)


def _effort_limit(dyn, traj, factor):
    """``factor`` x the largest static gravity load along the path for the joints that carry
    one; joints without gravity load get their full-acceleration inertial effort."""
    _, s = traj.sample_uniform(200)
    grav = np.abs(dyn.gravity(s.positions)).max(axis=0)
    inertial = np.abs(dyn.M).sum(axis=1) * 2.0
    return np.where(grav > 0.0, factor * grav, inertial)


def test_effort_just_above_gravity_load_is_slower_and_within_limit(arm, walk, toy_dynamics):
    dyn = toy_dynamics
    w = walk(arm, 6, seed=7)
    free = time_parameterize(w, arm.max_velocity, arm.max_acceleration)
    limit = _effort_limit(dyn, free, 1.05)
    slow = time_parameterize(w, arm.max_velocity, arm.max_acceleration, max_effort=limit,
                             inverse_dynamics=dyn)
    assert slow.duration > 1.05 * free.duration
    rep = validate(slow, Limits(arm.max_velocity, arm.max_acceleration, max_effort=limit),
                   inverse_dynamics=dyn)
    assert rep.effort_ratio.max() <= 1 + REL_TOL
    assert rep.effort_ratio.max() > 0.9  # the effort limit is what slows it down
    jerk = time_parameterize(w, arm.max_velocity, arm.max_acceleration, arm.max_jerk,
                             max_effort=limit, inverse_dynamics=dyn)
    rep = validate(jerk, Limits(arm.max_velocity, arm.max_acceleration, arm.max_jerk, limit),
                   inverse_dynamics=dyn)
    assert rep.within_limits(REL_TOL), rep


def test_effort_below_gravity_load_raises(arm, walk, toy_dynamics):
    dyn = toy_dynamics
    w = walk(arm, 6, seed=7)
    free = time_parameterize(w, arm.max_velocity, arm.max_acceleration)
    limit = _effort_limit(dyn, free, 0.9)
    with pytest.raises(InfeasibleTrajectoryError, match="below the static load"):
        time_parameterize(w, arm.max_velocity, arm.max_acceleration, max_effort=limit,
                          inverse_dynamics=dyn)


def test_effort_with_the_arms_newton_euler_model(arm, walk):
    w = walk(arm, 8, seed=11)
    traj = time_parameterize(w, arm.max_velocity, arm.max_acceleration, arm.max_jerk,
                             max_effort=arm.max_effort, inverse_dynamics=arm.inverse_dynamics)
    rep = validate(traj, Limits(arm.max_velocity, arm.max_acceleration, arm.max_jerk,
                                arm.max_effort), inverse_dynamics=arm.inverse_dynamics)
    assert rep.within_limits(REL_TOL), rep


def test_repeated_waypoints_are_merged(arm):
    w = np.array([arm.q_home, arm.q_home, arm.q_home + 0.1, arm.q_home + 0.1])
    traj = time_parameterize(w, arm.max_velocity, arm.max_acceleration, arm.max_jerk)
    assert traj.waypoints.shape == (2, 6)
    np.testing.assert_array_equal(traj.sample(traj.duration).positions, w[-1])


@pytest.mark.parametrize("jerk", [False, True], ids=["topp", "jerk"])
def test_time_scaled_slows_down_and_keeps_what_the_trajectory_was_made_from(arm, jerk):
    w = arm.q_home + np.array([[0.0] * 6, [0.1] * 6, [0.2, 0.0, 0.1, 0.2, 0.1, 0.3]])
    traj = time_parameterize(w, arm.max_velocity, arm.max_acceleration,
                             arm.max_jerk if jerk else None, path_tolerance=4e-3)
    slow = traj.time_scaled(2.0)
    assert slow.duration == pytest.approx(2.0 * traj.duration, rel=1e-12)
    a, b = traj.sample(0.3 * traj.duration), slow.sample(0.6 * traj.duration)
    np.testing.assert_allclose(b.positions, a.positions, atol=1e-12)
    np.testing.assert_allclose(b.velocities, a.velocities / 2.0, atol=1e-12)
    np.testing.assert_allclose(b.accelerations, a.accelerations / 4.0, atol=1e-12)
    np.testing.assert_array_equal(slow.waypoints, traj.waypoints)
    assert slow.path is traj.path
    assert slow.path_tolerance == traj.path_tolerance == 4e-3
    assert slow.topp_duration == traj.topp_duration
    rep = validate(slow, Limits(arm.max_velocity, arm.max_acceleration))  # own waypoints
    assert rep.max_path_deviation <= 4e-3 * (1 + 1e-9) and rep.end_error == 0.0


@pytest.mark.parametrize("factor", [0.5, 0.0, -2.0, np.nan, np.inf, "fast"])
def test_time_scaled_refuses_a_speed_up_or_a_non_finite_factor(arm, factor):
    traj = time_parameterize(np.stack([arm.q_home, arm.q_home + 0.1]), arm.max_velocity,
                             arm.max_acceleration, arm.max_jerk)
    for t in (traj, traj.lines):  # PathFollowingTrajectory and its PiecewiseJerkTrajectory
        with pytest.raises(TrajectoryError, match="factor must be finite and >= 1"):
            t.time_scaled(factor)
    topp = time_parameterize(np.stack([arm.q_home, arm.q_home + 0.1]), arm.max_velocity,
                             arm.max_acceleration)  # TimedPath
    with pytest.raises(TrajectoryError, match="factor must be finite and >= 1"):
        topp.time_scaled(factor)


@pytest.mark.parametrize("t", [np.nan, [0.0, np.inf]])
def test_sample_at_non_finite_times_raises(arm, t):
    traj = time_parameterize(np.stack([arm.q_home, arm.q_home + 0.1]), arm.max_velocity,
                             arm.max_acceleration)
    with pytest.raises(TrajectoryError, match="sample times must be finite, got 1 NaN/inf"):
        traj.sample(t)


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"waypoints": np.zeros((1, 6))}, InvalidWaypointsError, "at least 2"),
        ({"waypoints": np.full((3, 6), np.nan)}, InvalidWaypointsError, "NaN"),
        ({"waypoints": np.zeros((3, 5))}, InvalidWaypointsError, r"shape \(M, 6\)"),
        ({"max_velocity": np.zeros(6)}, InvalidLimitsError, "max_velocity"),
        ({"max_acceleration": -np.ones(6)}, InvalidLimitsError, "max_acceleration"),
        ({"max_jerk": np.full(6, np.nan)}, InvalidLimitsError, "max_jerk"),
        ({"max_effort": np.ones(6)}, InvalidLimitsError, "needs inverse_dynamics"),
        ({"path_tolerance": 0.0}, TrajectoryError, "path_tolerance"),
    ],
)
def test_bad_input_raises_clear_errors(arm, kwargs, error, message):
    args = {"waypoints": np.stack([arm.q_home, arm.q_home + 0.1]),
            "max_velocity": arm.max_velocity, "max_acceleration": arm.max_acceleration}
    args.update(kwargs)
    with pytest.raises(error, match=message):
        time_parameterize(**args)



def _generic_path(kind, seed):
    rng = np.random.default_rng(seed)
    if kind == "1d-reversals":  # every interior waypoint is a cusp (stop)
        return rng.uniform(-2.0, 2.0, size=(30, 1))
    if kind == "grid-zigzag":  # unit steps incl. zeros: repeats, collinear runs, reversals
        return np.cumsum(rng.choice([-1, 0, 1], size=(33, 2)) * 0.1, axis=0)
    return np.cumsum(rng.normal(size=(20, 3)) * 1e-4, axis=0)  # "tiny": sub-mm path


@pytest.mark.parametrize("kind", ["1d-reversals", "grid-zigzag", "tiny"])
def test_generic_dof_paths_with_cusps_repeats_and_tiny_scales(kind):
    w = _generic_path(kind, seed=7)
    dof = w.shape[1]
    v, a, j = np.full(dof, 1.5), np.full(dof, 2.0), np.full(dof, 15.0)
    for jerk in (None, j):
        traj = time_parameterize(w, v, a, jerk, path_tolerance=3e-3)
        _check(traj, w, Limits(v, a, jerk))
