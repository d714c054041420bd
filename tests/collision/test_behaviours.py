"""Pre-sampled obstacle behaviours: documented bounds (by finite differences), determinism,
the crossing they are built for, validation, and the checker reading them like any model."""

import numpy as np
import pytest

from redarm_gym.collision import CollisionChecker, GeometryError, Sphere
from redarm_gym.collision.behaviours import (
    MotionBounds,
    PiecewiseAcceleration,
    RandomWalk,
    StopAndGo,
    Walker,
    simulate,
    through,
)
from redarm_gym.collision.obstacles import MovingObstacle
from redarm_gym.robot import RedArm

BOUNDS = MotionBounds(max_speed=1.2, max_acceleration=2.0, low=[-3.0, -9.0, 0.0],
                      high=[12.0, 9.0, 10.0])
HORIZON = 20.0
ROOMY = MotionBounds(max_speed=1.2, max_acceleration=2.0, low=[-100.0] * 3, high=[100.0] * 3)
"""Walls too far to matter: the behaviour itself, unbraked."""
DT = 1e-3  # [s] finite-difference step


def behaviour(kind, rng, bounds, point, velocity):
    speed = np.linalg.norm(velocity)
    axis = velocity / speed
    if kind == "random_walk":
        return lambda d: RandomWalk(rng, bounds, mean_hold=1.0)
    if kind == "walker":
        return lambda d: Walker(rng, bounds, straight_time=2.0, mean_hold=1.0)
    pauses = None if kind == "patrol" else (0.3, 1.5)
    return lambda d: StopAndGo(rng, bounds, point, axis, speed, d, 1.5, pause_range=pauses)


def sample(kind, seed, bounds=BOUNDS):
    rng = np.random.default_rng(seed)
    point = rng.uniform(bounds.low + 1.0, bounds.high - 1.0)
    direction = rng.normal(size=3)
    velocity = rng.uniform(0.3, 1.0) * bounds.max_speed * direction / np.linalg.norm(direction)
    t_pass = rng.uniform(0.0, 10.0)
    model = through(point, velocity, t_pass, HORIZON, bounds,
                    behaviour(kind, rng, bounds, point, velocity))
    return model, point, velocity, t_pass


def obstacle(model):
    return MovingObstacle(Sphere(model.center_at(np.asarray(0.0), None), 0.3), model)


KINDS = ("random_walk", "stop_and_go", "patrol", "walker")


@pytest.mark.parametrize("kind", KINDS)
def test_finite_differences_never_exceed_the_speed_and_acceleration_bounds(kind):
    t = np.arange(0.0, HORIZON + 5.0, DT)
    for seed in range(40):
        model, *_ = sample(kind, seed)
        p = obstacle(model).position_at(t)
        speed = np.linalg.norm(np.diff(p, axis=0), axis=1) / DT
        accel = np.linalg.norm(p[2:] - 2.0 * p[1:-1] + p[:-2], axis=1) / DT**2
        assert speed.max() <= BOUNDS.max_speed * (1 + 1e-9), (seed, speed.max())
        assert accel.max() <= BOUNDS.max_acceleration * (1 + 1e-6), (seed, accel.max())
        assert np.all(p >= BOUNDS.low - 1e-9) and np.all(p <= BOUNDS.high + 1e-9), seed
        assert model.max_speed <= BOUNDS.max_speed  # exactly, rounding included
        assert model.max_acceleration <= BOUNDS.max_acceleration


@pytest.mark.parametrize("kind", KINDS)
def test_the_motion_passes_its_point_with_its_velocity_and_ends_at_rest(kind):
    for seed in range(10):
        model, point, velocity, t_pass = sample(kind, seed)
        ob = obstacle(model)
        np.testing.assert_allclose(ob.position_at(t_pass), point, atol=1e-9)
        np.testing.assert_allclose(ob.velocity_at(t_pass), velocity, atol=1e-9)
        assert model.t0 <= 0.0 < HORIZON < model.t_end
        np.testing.assert_array_equal(ob.velocity_at(model.t_end + 1.0), np.zeros(3))
        np.testing.assert_array_equal(ob.position_at(model.t_end + 7.0),
                                      ob.position_at(model.t_end))


@pytest.mark.parametrize("kind", KINDS)
def test_velocity_is_the_derivative_of_position(kind):
    t = np.arange(0.0, HORIZON, 0.0137)
    model, *_ = sample(kind, 3)
    ob = obstacle(model)
    fd = (ob.position_at(t + 1e-6) - ob.position_at(t - 1e-6)) / 2e-6
    np.testing.assert_allclose(ob.velocity_at(t), fd, atol=1e-5)


@pytest.mark.parametrize("kind", KINDS)
def test_same_seed_same_motion_other_seed_other_motion(kind):
    t = np.linspace(0.0, HORIZON, 401)
    a, b, c = (obstacle(sample(kind, s)[0]).position_at(t) for s in (5, 5, 6))
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def test_random_walk_changes_direction_so_constant_velocity_extrapolation_fails():
    model, point, velocity, t_pass = sample("random_walk", 1)
    ob = obstacle(model)
    later = t_pass + 4.0
    guess = point + velocity * 4.0
    assert np.linalg.norm(ob.position_at(later) - guess) > 0.5


def test_stop_and_go_pauses_and_sometimes_reverses():
    t = np.arange(0.0, HORIZON, 0.05)
    paused, reversed_ = [], []
    for seed in range(10):
        model, _, velocity, _ = sample("stop_and_go", seed, ROOMY)
        v = obstacle(model).velocity_at(t)
        along = v @ (velocity / np.linalg.norm(velocity))
        paused.append(np.mean(np.linalg.norm(v, axis=1) == 0.0))
        reversed_.append(np.any(along < -0.1) and np.any(along > 0.1))
        # it moves along its line only
        np.testing.assert_allclose(np.linalg.norm(v, axis=1), np.abs(along), atol=1e-9)
    assert min(paused) > 0.0 and np.mean(reversed_) > 0.5


def test_a_walker_walks_straight_through_its_point():
    for seed in range(10):
        model, point, velocity, t_pass = sample("walker", seed, ROOMY)
        t = t_pass + np.linspace(-2.0, 2.0, 81)
        t = t[t >= 0.0]
        straight = point + np.outer(t - t_pass, velocity)
        np.testing.assert_allclose(obstacle(model).position_at(t), straight, atol=1e-9)


def test_a_wall_is_met_by_braking_not_a_bounce():
    """Heading into the x = high face at full speed: the centre brakes, stops inside the box
    and the largest acceleration stays the bound (an elastic bounce would need infinity)."""
    bounds = MotionBounds(1.0, 0.5, [0.0, 0.0, 0.0], [4.0, 4.0, 4.0])
    start = np.array([2.0, 2.0, 2.0])
    p, _, a = simulate(Walker(np.random.default_rng(0), bounds, straight_time=100.0), bounds,
                       start, np.array([1.0, 0.0, 0.0]), 100, come_to_rest=True)
    assert p[:, 0].max() <= 4.0
    assert np.linalg.norm(a, axis=1).max() <= 0.5 + 1e-12
    assert p[:, 0].max() > 3.5  # it used the room it had before braking


def test_the_checker_sees_the_sampled_motion_like_any_model():
    arm = RedArm()
    checker = CollisionChecker(arm)
    model, *_ = sample("random_walk", 2)
    ob = obstacle(model)
    rng = np.random.default_rng(0)
    q = rng.uniform(arm.lower, arm.upper, (64, 6))
    times = rng.uniform(0.0, HORIZON, 64)
    moving = np.asarray(checker.clearance(q, [ob], times=times))
    frozen = [checker.clearance(q[i], [ob.state_at(times[i])]) for i in range(64)]
    np.testing.assert_allclose(moving, np.ravel(frozen), atol=1e-9)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"max_speed": -1.0}, "max_speed must be a positive finite number"),
    ({"max_speed": np.inf}, "max_speed must be a positive finite number"),
    ({"max_acceleration": np.nan}, "max_acceleration must be a positive finite number"),
    ({"low": [0.0, 0.0, 5.0], "high": [1.0, 1.0, 5.0]}, "low must be < high"),
])
def test_bad_bounds_are_geometry_errors(kwargs, message):
    args = {"max_speed": 1.0, "max_acceleration": 1.0, "low": [0.0] * 3, "high": [1.0] * 3,
            **kwargs}
    with pytest.raises(GeometryError, match=message):
        MotionBounds(**args)


def test_inconsistent_knots_and_a_motion_that_does_not_end_at_rest_are_rejected():
    p = np.zeros((3, 3))
    v = np.zeros((3, 3))
    a = np.zeros((2, 3))
    PiecewiseAcceleration(0.0, 0.1, p, v, a)  # a valid rest
    with pytest.raises(GeometryError, match="disagree"):
        PiecewiseAcceleration(0.0, 0.1, p, v, a + np.array([1.0, 0.0, 0.0]))
    cruising_p = np.outer([0.0, 0.1, 0.2], [1.0, 0.0, 0.0])
    cruising_v = np.tile([1.0, 0.0, 0.0], (3, 1))
    with pytest.raises(GeometryError, match="end at rest"):
        PiecewiseAcceleration(0.0, 0.1, cruising_p, cruising_v, a)
    with pytest.raises(GeometryError, match="t0 must be"):
        PiecewiseAcceleration(0.5, 0.1, p, v, a)


def test_a_start_state_outside_the_bounds_is_an_error():
    with pytest.raises(GeometryError, match="breaks the bounds"):
        simulate(RandomWalk(np.random.default_rng(0), BOUNDS), BOUNDS, np.array([20.0, 0, 1]),
                 np.zeros(3), 10, come_to_rest=True)
    with pytest.raises(GeometryError, match="t_pass must lie"):
        through(np.ones(3), np.zeros(3), 30.0, HORIZON, BOUNDS,
                lambda d: RandomWalk(np.random.default_rng(0), BOUNDS))
