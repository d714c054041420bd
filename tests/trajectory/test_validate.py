import logging

import numpy as np
import pytest
import toppra
import toppra.algorithm
import toppra.constraint

from trajectory import (
    InvalidLimitsError,
    Limits,
    Trajectory,
    TrajectoryError,
    TrajectorySample,
    time_parameterize,
    validate,
)


class ToppraSplineTrajectory(Trajectory):
    """toppra's own default output (cubic spline through the gridpoint states), as a
    Trajectory: the reference case of toppra issues #56 / #150."""

    def __init__(self, spline, start, end):
        self.spline = spline
        self._start, self._end = np.asarray(start), np.asarray(end)

    @property
    def duration(self):
        return float(self.spline.duration)

    @property
    def dof(self):
        return self._start.shape[0]

    def _sample(self, t):
        q, qd, qdd = (self.spline(t, k) for k in range(3))
        return TrajectorySample(q, qd, qdd, self.spline.cspldd.derivative()(t))

    def _time_scaled(self, factor):
        raise NotImplementedError


@pytest.fixture(scope="module")
def spline_case(arm, walk):
    logging.getLogger("toppra").setLevel(logging.ERROR)
    w = walk(arm, 8, seed=0)
    path = toppra.SplineInterpolator(np.linspace(0.0, 1.0, len(w)), w)
    vlim = np.stack([-arm.max_velocity, arm.max_velocity], axis=1)
    alim = np.stack([-arm.max_acceleration, arm.max_acceleration], axis=1)
    algo = toppra.algorithm.TOPPRA([toppra.constraint.JointVelocityConstraint(vlim),
                                    toppra.constraint.JointAccelerationConstraint(alim)], path)
    return w, ToppraSplineTrajectory(algo.compute_trajectory(), w[0], w[-1])


def test_validate_catches_toppra_spline_overshoot_by_both_methods(arm, spline_case):
    _, spline = spline_case
    rep = validate(spline, Limits(arm.max_velocity, arm.max_acceleration))
    assert rep.acceleration_ratio.max() > 1.05
    assert rep.fd_acceleration_ratio.max() > 1.05
    assert not rep.within_limits()


def test_our_parameterization_of_the_same_waypoints_passes(arm, spline_case):
    w, _ = spline_case
    traj = time_parameterize(w, arm.max_velocity, arm.max_acceleration)
    rep = validate(traj, Limits(arm.max_velocity, arm.max_acceleration), waypoints=w)
    assert rep.within_limits(1e-6)
    assert rep.max_path_deviation <= traj.path_tolerance


def test_finite_differences_are_independent_of_the_reported_derivatives(arm):
    w = np.stack([arm.q_home, arm.q_home + 0.2])
    traj = time_parameterize(w, arm.max_velocity, arm.max_acceleration, arm.max_jerk)

    class Lying(Trajectory):
        """Same positions, derivatives reported as half of the truth."""

        duration = traj.duration
        dof = 6
        _start, _end = traj.start, traj.end

        def _sample(self, t):
            s = traj._sample(t)
            return TrajectorySample(s.positions, *(0.5 * x for x in s[1:]))

        def _time_scaled(self, factor):
            raise NotImplementedError

    lim = Limits(arm.max_velocity, arm.max_acceleration, arm.max_jerk)
    honest, lying = validate(traj, lim), validate(Lying(), lim)
    np.testing.assert_allclose(lying.velocity_ratio, 0.5 * honest.velocity_ratio)
    np.testing.assert_allclose(lying.fd_velocity_ratio, honest.fd_velocity_ratio)
    np.testing.assert_allclose(honest.fd_velocity_ratio, honest.velocity_ratio, rtol=1e-3)


def test_space_time_clearance_minimum_and_its_time(arm):
    a = arm.q_home
    b = a + np.array([0.3, 0.0, 0.4, 0.0, 0.0, 0.0])
    traj = time_parameterize(np.stack([a, b]), arm.max_velocity, arm.max_acceleration)
    centre = a + 0.5 * (b - a) + np.array([0.0, 0.1, 0.0, 0.0, 0.0, 0.0])

    def static_point(q, t):  # distance to a point 0.1 off the segment's middle, radius 0.05
        return np.linalg.norm(q - centre, axis=1) - 0.05

    rep = validate(traj, Limits(arm.max_velocity, arm.max_acceleration),
                   clearance_fn=static_point)
    assert rep.min_clearance == pytest.approx(0.05, abs=1e-6)
    t_star = 0.3 * traj.duration
    rep = validate(traj, Limits(arm.max_velocity, arm.max_acceleration),
                   clearance_fn=lambda q, t: np.abs(t - t_star) - 0.01)
    assert rep.min_clearance_time == pytest.approx(t_star, abs=1e-3)
    assert rep.min_clearance == pytest.approx(-0.01, abs=1e-3)


def test_space_time_clearance_with_the_collision_checker_and_a_moving_sphere(arm):
    from redarm_gym.collision import CollisionChecker, Sphere
    from redarm_gym.collision.obstacles import ConstantVelocity, MovingObstacle

    checker = CollisionChecker(arm)
    w = np.stack([arm.q_home, arm.q_home + np.array([0.6, 0.0, 0.0, 0.0, 0.0, 0.0])])
    traj = time_parameterize(w, arm.max_velocity, arm.max_acceleration, arm.max_jerk)
    tool = arm.fk(traj.sample(0.5 * traj.duration).positions)[:3, 3]
    start = tool + np.array([0.0, 0.0, 1.5])
    velocity = np.array([0.0, 0.0, -1.5]) / (0.5 * traj.duration)  # at the tool mid-motion
    sphere = MovingObstacle(Sphere(center=tuple(start), radius=0.3),
                            ConstantVelocity(velocity, (-20.0, -20.0, -20.0), (20.0, 20.0, 20.0)))
    rep = validate(traj, Limits(arm.max_velocity, arm.max_acceleration),
                   clearance_fn=lambda q, t: checker.clearance(q, [sphere], times=t), rate=200.0)
    frozen = validate(traj, Limits(arm.max_velocity, arm.max_acceleration), rate=200.0,
                      clearance_fn=lambda q, t: checker.clearance(q, [sphere.state_at(0.0)]))
    assert rep.min_clearance < 0.0 < frozen.min_clearance  # only space-time sees the hit
    # independent path: the static shape at the reported time gives the same clearance
    t_star = rep.min_clearance_time
    q_star = traj.sample(t_star).positions
    again = checker.clearance(q_star[None], [sphere.state_at(t_star)])[0]
    assert again == pytest.approx(rep.min_clearance, abs=1e-9)


def test_very_short_motion_is_validated_with_enough_samples():
    w = np.array([[0.0, 0.0], [1e-8, 0.0]])
    traj = time_parameterize(w, [1.0, 1.0], [1.0, 1.0], [5.0, 5.0])
    assert traj.duration < 1e-2
    top = time_parameterize(w, [1.0, 1.0], [1.0, 1.0])
    assert top.duration < 1e-3
    assert validate(top, Limits([1.0, 1.0], [1.0, 1.0])).n_samples == 4
    rep = validate(traj, Limits([1.0, 1.0], [1.0, 1.0], [5.0, 5.0]), waypoints=w)
    assert rep.n_samples >= 4 and rep.within_limits() and rep.end_error == 0.0


def test_an_effort_limit_without_inverse_dynamics_is_refused_not_skipped(arm, toy_dynamics):
    w = np.stack([arm.q_home, arm.q_home + 0.2])
    traj = time_parameterize(w, arm.max_velocity, arm.max_acceleration)
    tiny = Limits(arm.max_velocity, arm.max_acceleration, max_effort=np.full(6, 1e-3))
    with pytest.raises(InvalidLimitsError, match="max_effort needs inverse_dynamics"):
        validate(traj, tiny)
    rep = validate(traj, tiny, inverse_dynamics=toy_dynamics)  # with the model: far over
    assert rep.effort_ratio.max() > 1.0 and not rep.within_limits()


@pytest.mark.parametrize("rate", [0.0, -5.0, np.nan, np.inf])
def test_bad_rate_raises(arm, rate):
    traj = time_parameterize(np.stack([arm.q_home, arm.q_home + 0.2]), arm.max_velocity,
                             arm.max_acceleration)
    with pytest.raises(TrajectoryError, match="rate must be a positive number of Hz"):
        validate(traj, Limits(arm.max_velocity, arm.max_acceleration), rate=rate)
