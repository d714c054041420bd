"""The obstacles' predicted future: reachable sets contain the true obstacle; known motion is
the checker's own query."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import planners
import redarm_gym  # noqa: F401 - registers the env ids
from planners.control import ControlSetup
from planners.control.config import PredictionConfig
from planners.control.observer import Observer
from planners.control.prediction import KnownMotion, ObstacleBounds, ReachableSets
from redarm_gym.collision import Box, Sphere
from redarm_gym.collision.obstacles import ConstantVelocity, MovingObstacle

# v0's obstacles patrol or fly straight at speeds up to obstacle_speed_range's top, turning
# instantly (unbounded acceleration)
V0_BOUNDS = {"redarm_gym/Avoid-v0": ObstacleBounds(0.6, math.inf)}


def _inside(shape, center: np.ndarray, radius: float) -> bool:
    """Whether ``shape`` lies inside the ball (center, radius)."""
    reach = shape.radius if isinstance(shape, Sphere) else float(np.linalg.norm(shape.half_extents))
    return float(np.linalg.norm(shape.center - center)) + reach <= radius + 1e-9


@pytest.mark.parametrize("env_id", sorted(V0_BOUNDS))
def test_reachable_sets_contain_the_true_obstacles(env_id):
    """Property over seeds: observed at a random instant, every obstacle's true shape over the
    next 6 s lies inside its predicted sphere at each instant and inside each slice's cover."""
    env = gym.make(env_id)
    setup = ControlSetup.from_env(env)
    bounds = V0_BOUNDS[env_id]
    u = env.unwrapped
    rng = np.random.default_rng(0)
    n_checked = 0
    for seed in range(12):
        obs, _ = env.reset(seed=seed)
        for _ in range(int(rng.integers(0, 60))):
            obs, _, term, trunc, _ = env.step(rng.uniform(-0.3, 0.3, 6).astype(np.float32))
            if term or trunc:
                break
        observer = Observer(setup, bounds, PredictionConfig())
        world = observer.observe(obs)
        pred, t_obs = world.obstacles, u.sim_time
        assert isinstance(pred, ReachableSets) and len(pred.radii) == len(u.obstacles)
        taus = np.linspace(0.0, 6.0, 97)
        for tau in taus:
            centers, radii = pred.reach(tau, tau)
            for k, ob in enumerate(u.obstacles):
                assert _inside(ob.state_at(t_obs + tau), centers[k], radii[k])
                n_checked += 1
        for j in range(len(pred.edges) - 1):  # slice covers, as the queries use them
            if pred.edges[j] > 6.0:
                break
            cover = pred._slice_cover(j)
            lo, hi = max(0.0, pred.edges[j] - pred.substep), pred.edges[j + 1]
            for tau in np.linspace(lo, hi, 5):
                for k, ob in enumerate(u.obstacles):
                    assert _inside(ob.state_at(t_obs + tau), cover[k].center, cover[k].radius)
    assert n_checked > 1000
    env.close()


def test_reach_takes_the_smaller_ball():
    sets = ReachableSets(np.zeros((1, 3)), np.array([[1.0, 0.0, 0.0]]), np.array([0.5]), 0.0,
                         ObstacleBounds(max_speed=2.0, max_acceleration=1.0), np.arange(0, 2, 0.1),
                         0.01)
    center, radius = sets.reach(1.0, 1.0)  # drift ball: 0.5 + a/2 = 1.0 < 0.5 + 2.0
    np.testing.assert_allclose(center[0], [1.0, 0.0, 0.0])
    assert radius[0] == pytest.approx(1.0)
    center, radius = sets.reach(5.0, 5.0)  # speed ball: 0.5 + 10 < 0.5 + 12.5
    np.testing.assert_allclose(center[0], [0.0, 0.0, 0.0])
    assert radius[0] == pytest.approx(10.5)
    center, radius = sets.reach(1.0, 1.2)  # an interval: its midpoint and its spread
    np.testing.assert_allclose(center[0], [1.1, 0.0, 0.0])
    assert radius[0] == pytest.approx(0.5 + 0.5 * 1.2**2 + 0.1)


def test_unbounded_motion_may_be_anywhere(arm, checker):
    """Without bounds only the observation instant is known (``reach(0, 0)``); every query,
    which covers a slice of time, may collide."""
    sets = ReachableSets(np.array([[50.0, 0.0, 0.0]]), np.zeros((1, 3)), np.array([0.5]), 2.0,
                         ObstacleBounds(math.inf, math.inf), np.arange(0, 2, 0.05), 0.0125)
    centers, radii = sets.reach(0.0, 0.0)
    np.testing.assert_array_equal(centers, [[50.0, 0.0, 0.0]])
    assert radii[0] == 0.5
    assert np.isinf(sets.reach(0.0, 0.01)[1][0])
    q = np.stack([arm.q_home, arm.q_home])
    assert np.all(sets.in_collision(checker, q, np.array([2.0, 3.0])))
    assert np.all(sets.clearance(checker, q, 2.5) == -np.inf)
    assert sets.first_collision(checker, q, np.array([2.0, 2.5])) == 0
    assert sets.snapshots(2.0, (0.0,))[0].radius == 0.5 and sets.snapshots(2.0, (1.0,)) == ()


def test_sliced_queries_agree_with_static_covers(arm, checker):
    """A query at tau answers for the cover of tau's slice."""
    sets = ReachableSets(np.array([[6.0, 0.0, 4.0]]), np.array([[0.0, 0.5, 0.0]]),
                         np.array([0.4]), 0.0, ObstacleBounds(1.0, 2.0),
                         np.arange(0.0, 3.0, 0.25), 0.0125)
    rng = np.random.default_rng(3)
    q = rng.uniform(arm.lower, arm.upper, (40, 6))
    times = np.sort(rng.uniform(0.0, 2.9, 40))
    got = sets.clearance(checker, q, times)
    for i, t in enumerate(times):
        j = int(np.searchsorted(sets.edges, t, side="right") - 1)
        want = checker.clearance(q[i], sets._slice_cover(j))
        assert got[i] == pytest.approx(float(want))
    hit = sets.in_collision(checker, q, times)
    np.testing.assert_array_equal(hit, got <= 0.0)


def test_known_motion_is_the_checkers_space_time_query(arm, checker):
    ob = MovingObstacle(Box(center=(6.0, 0.0, 4.0), half_extents=(0.4, 0.4, 0.4)),
                        ConstantVelocity((0.0, 0.5, 0.0), (-20, -20, -20), (20, 20, 20)))
    known = KnownMotion([ob])
    rng = np.random.default_rng(4)
    q = rng.uniform(arm.lower, arm.upper, (30, 6))
    times = np.sort(rng.uniform(0.0, 4.0, 30))
    np.testing.assert_array_equal(known.clearance(checker, q, times),
                                  checker.clearance(q, [ob], times=times))
    hit = checker.in_collision(q, [ob], times=times)
    assert known.first_collision(checker, q, times) == (int(np.argmax(hit)) if hit.any()
                                                         else None)


@pytest.mark.parametrize(("speed", "accel"), [(-1.0, 1.0), (1.0, -0.1), (math.nan, 1.0)])
def test_bad_bounds_are_clear_errors(speed, accel):
    with pytest.raises(planners.PlannerParameterError, match="must be >= 0"):
        ObstacleBounds(speed, accel)
    with pytest.raises(planners.PlannerParameterError, match="obstacle_max"):
        PredictionConfig(obstacle_max_speed=speed, obstacle_max_acceleration=accel)
