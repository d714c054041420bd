"""Timed plans and their space-time scoring: samples shared across timings, pure scoring."""

from __future__ import annotations

import numpy as np
import pytest

from planners.control.config import ReplanningConfig
from planners.control.prediction import KnownMotion
from planners.control.replanning import free_time, obstacle_sets, score
from planners.control.timed_plan import TimedPlan, time_path
from planners.control.world import WorldState
from redarm_gym.collision import CollisionChecker, Sphere
from redarm_gym.collision.obstacles import ConstantVelocity, MovingObstacle

DT = 0.05


@pytest.fixture(scope="module")
def swing(arm):
    """theta1 from -0.5 to 0.5 rad, timed, and the tool position half-way."""
    start, goal = arm.q_home.copy(), arm.q_home.copy()
    start[0], goal[0] = -0.5, 0.5
    traj = time_path(np.stack([start, goal]), arm)
    return TimedPlan.sample(traj, DT), start, goal, arm.fk(0.5 * (start + goal))[:3, 3]


def test_no_motion_needs_no_timing(arm):
    assert time_path(np.stack([arm.q_home, arm.q_home + 1e-7]), arm) is None


def test_reference_starts_holds_and_stretches(swing):
    plan, start, goal, _ = swing
    later = plan.started(2.0, scale=2.0)
    assert later.grid_q is plan.grid_q  # same samples, no resampling
    np.testing.assert_allclose(later.reference(0.0), start)
    np.testing.assert_allclose(later.reference(2.0), start)
    np.testing.assert_allclose(later.reference(later.end_time + 1.0), goal, atol=1e-9)
    taus = np.linspace(0.0, plan.duration, 17)
    np.testing.assert_allclose(later.reference(2.0 + 2.0 * taus), plan.reference(taus),
                               atol=1e-12)
    # samples every DT / 4 of the trajectory's own time, interpolated between them
    np.testing.assert_allclose(plan.reference(taus), plan.trajectory.sample(taus).positions,
                               atol=2e-3)


def test_free_time_finds_the_first_collision(arm, swing, checker):
    plan, _, _, mid = swing
    blocked = (Sphere(center=mid, radius=0.3),)
    hit = free_time(plan, 0.0, 8.0, checker, KnownMotion(blocked), DT)
    assert 0.0 < hit < plan.duration
    times = np.arange(0.0, hit + 1e-9, DT / 4)
    assert not np.any(checker.in_collision(plan.reference(times[:-1]), blocked))
    assert checker.in_collision(plan.reference(hit), blocked)
    assert free_time(plan, 0.0, 8.0, checker, KnownMotion(()), DT) == np.inf


def test_score_is_pure_and_waiting_lets_an_obstacle_pass(arm, swing):
    """A sphere crosses the swing's middle and leaves: starting at once collides, waiting
    does not; scoring changes neither the plan nor its inputs."""
    plan, start, goal, mid = swing
    checker = CollisionChecker(arm, margin=0.05)
    v = np.array([0.0, 0.0, 2.0])  # at the middle when the arm passes it without waiting
    ob = MovingObstacle(Sphere(center=mid - 0.5 * plan.duration * v, radius=0.3),
                        ConstantVelocity(v, mid - 50.0, mid + 50.0))
    state = WorldState(0.0, start, np.zeros(6), goal, KnownMotion([ob]))
    config = ReplanningConfig()
    grid = plan.grid_q.copy()
    now = score(plan, 0.0, 1.0, 0.0, checker, state, config, DT)
    wait = score(plan, 2.0, 1.0, 0.0, checker, state, config, DT)
    assert not now.complete and wait.complete
    assert wait.plan.t0 == 2.0 and wait.arrival == pytest.approx(2.0 + plan.duration)
    assert now.moving_free == now.free
    assert plan.t0 == 0.0 and plan.scale == 1.0
    np.testing.assert_array_equal(plan.grid_q, grid)
    again = score(plan, 0.0, 1.0, 0.0, checker, state, config, DT)
    assert again.free == now.free


def test_obstacle_sets_sweep_moving_obstacles_only(arm):
    still = MovingObstacle(Sphere(center=(5.0, 0.0, 3.0), radius=0.4))
    moving = MovingObstacle(Sphere(center=(5.0, 3.0, 3.0), radius=0.4),
                            ConstantVelocity((0.5, 0.0, 0.0), (-20, -20, -20), (20, 20, 20)))
    config = ReplanningConfig(sweep_times=(0.0, 1.0, 2.0), long_sweep=4.0)
    now_set, half, full, long = obstacle_sets(KnownMotion([still, moving]), 1.0, config)
    assert len(now_set) == 2 and len(half) == 1 + 2 and len(full) == 1 + 3
    xs = sorted(s.center[0] for s in long[1:])
    assert xs[0] == pytest.approx(5.5) and xs[-1] == pytest.approx(5.5 + 2.0)
    assert max(np.diff(xs)) <= 0.4 + 1e-9  # consecutive copies (radius 0.4) overlap
