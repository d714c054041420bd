"""The obstacles' predicted future: reachable sets contain the true obstacle; known motion is
the checker's own query."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import planners
import redarm_gym
from planners.control import ControlSetup
from planners.control.config import PredictionConfig
from planners.control.observer import Observer, boxes_axis_aligned, tier_bounds
from planners.control.prediction import (
    KnownMotion,
    ObstacleBounds,
    ReachableSets,
    travel_bound,
)
from redarm_gym.collision import Box, Sphere
from redarm_gym.collision.obstacles import ConstantVelocity, MovingObstacle


def _inside(shape, cover) -> bool:
    """Whether the true obstacle ``shape`` lies inside the predicted ``cover``."""
    offset = np.abs(shape.center - cover.center)
    if isinstance(cover, Sphere):
        reach = shape.radius if isinstance(shape, Sphere) else float(
            np.linalg.norm(shape.half_extents))
        return float(np.linalg.norm(offset)) + reach <= cover.radius + 1e-9
    # an axis-aligned box cover holds an axis-aligned box (v1 boxes) or a sphere
    assert np.allclose(cover.rotation, np.eye(3)) and np.allclose(shape.rotation, np.eye(3))
    return bool(np.all(offset + shape.half_extents <= cover.half_extents + 1e-9))


def _inside_grown(shape, observed, center, growth) -> bool:
    """Whether ``shape`` lies inside the ``observed`` shape moved to ``center`` and grown by a
    ball of radius ``growth`` (their Minkowski sum, what the queries check against)."""
    offset = np.abs(shape.center - center)
    reach = (np.full(3, shape.radius) if isinstance(shape, Sphere) else shape.half_extents)
    if isinstance(observed, Sphere):
        norm = shape.radius if isinstance(shape, Sphere) else float(np.linalg.norm(reach))
        return float(np.linalg.norm(offset)) + norm <= observed.radius + growth + 1e-9
    excess = np.maximum(offset + reach - observed.half_extents, 0.0)  # beyond the box, per axis
    return float(np.linalg.norm(excess)) <= growth + 1e-9


@pytest.mark.parametrize("env_id", [e for e in redarm_gym.ENV_IDS if "Reach" not in e])
def test_reachable_sets_contain_the_true_obstacles(env_id):
    """Property over seeds, on every tier with obstacles: observed at a random instant, every
    obstacle's true shape over the next 6 s lies inside its predicted cover, at each instant
    and over each slice the queries use (bounds: the tier's)."""
    env = gym.make(env_id)
    setup = ControlSetup.from_env(env)
    bounds = tier_bounds(env, PredictionConfig())
    u = env.unwrapped
    rng = np.random.default_rng(0)
    n_checked = 0
    for seed in range(8):
        obs, _ = env.reset(seed=seed)
        for _ in range(int(rng.integers(0, 60))):
            obs, _, term, trunc, _ = env.step(rng.uniform(-0.3, 0.3, 6).astype(np.float32))
            if term or trunc:
                break
        observer = Observer(setup, bounds, PredictionConfig(), boxes_axis_aligned(env))
        pred, t_obs = observer.observe(obs).obstacles, u.sim_time
        assert isinstance(pred, ReachableSets) and len(pred.radii) == len(u.obstacles)
        for tau in np.linspace(0.0, 6.0, 49):
            for ob, cover in zip(u.obstacles, pred._cover(tau, tau), strict=True):
                assert _inside(ob.state_at(t_obs + tau), cover)
                n_checked += 1
        for j in range(len(pred.edges) - 1):  # slice covers, as the queries use them
            if pred.edges[j] > 6.0:
                break
            lo, hi = max(0.0, pred.edges[j] - pred.substep), pred.edges[j + 1]
            centers, growth = pred.slice_cover(j)
            for tau in np.linspace(lo, hi, 4):
                for i, (ob, shape) in enumerate(zip(u.obstacles, pred.observed(), strict=True)):
                    for k in range(centers.shape[1]):  # inside each of its covers
                        assert _inside_grown(ob.state_at(t_obs + tau), shape, centers[i, k],
                                             growth[i, k])
    assert n_checked > 500
    env.close()


def test_reach_takes_the_smaller_ball():
    sets = ReachableSets(np.zeros((1, 3)), np.array([[1.0, 0.0, 0.0]]), np.array([0.5]), 0.0,
                         ObstacleBounds(max_speed=2.0, max_acceleration=1.0), np.arange(0, 2, 0.1),
                         0.01)
    center, growth = sets.reach(1.0, 1.0)  # drift ball: a/2 = 0.5 < v_max = 2
    np.testing.assert_allclose(center[0], [1.0, 0.0, 0.0])
    assert growth[0] == pytest.approx(0.5)
    center, growth = sets.reach(5.0, 5.0)  # speed ball: 1 + 1/2 + 2 * 4 = 9.5 < 12.5
    np.testing.assert_allclose(center[0], [0.0, 0.0, 0.0])
    assert growth[0] == pytest.approx(9.5)
    center, growth = sets.reach(1.0, 1.2)  # an interval: its midpoint and its spread
    np.testing.assert_allclose(center[0], [1.1, 0.0, 0.0])
    assert growth[0] == pytest.approx(0.5 * 1.2**2 + 0.1)
    assert sets._cover(1.0, 1.0)[0].radius == pytest.approx(1.0)


def test_travel_bound_is_the_distance_of_flooring_it():
    """The bound is reached by speeding up straight at a_max until v_max (integrated finely
    here), and no random motion within the bounds gets farther."""
    bounds = ObstacleBounds(max_speed=1.2, max_acceleration=2.0)
    dt, n = 1e-4, 15_000  # 1.5 s
    rng = np.random.default_rng(3)
    for v0 in (0.0, 0.5, 1.2):
        v = np.minimum(v0 + bounds.max_acceleration * dt * np.arange(1, n + 1), bounds.max_speed)
        extreme = np.cumsum(v) * dt
        taus = np.array([0.1, 0.35, 0.6, 1.0, 1.5])
        bound = travel_bound(np.full(len(taus), v0), taus, bounds)
        np.testing.assert_allclose(bound, extreme[np.round(taus / dt).astype(int) - 1], atol=1e-3)
        # 64 random motions: accelerations redrawn every 0.1 s, speeds clipped to v_max
        vel, pos = np.tile([v0, 0.0, 0.0], (64, 1)), np.zeros((64, 3))
        far = np.zeros((64, len(taus)))
        steps = np.round(taus / 1e-3).astype(int)
        for k in range(1, 1501):
            if k % 100 == 1:
                acc = rng.normal(size=(64, 3))
                acc *= bounds.max_acceleration / np.linalg.norm(acc, axis=1, keepdims=True)
            new = vel + acc * 1e-3
            new *= np.minimum(1.0, bounds.max_speed / np.linalg.norm(new, axis=1))[:, None]
            pos, vel = pos + 0.5 * (vel + new) * 1e-3, new  # exact for piecewise-linear speeds
            far[:, steps == k] = np.linalg.norm(pos, axis=1)[:, None]
        assert np.all(far <= bound + 1e-9)
        assert np.max(far[:, -1]) > 0.5 * bound[-1]  # the motions do go somewhere
    assert travel_bound(np.array([0.5]), np.array([1.0]), ObstacleBounds(1.0, math.inf))[0] == 1.0
    assert travel_bound(np.array([0.5]), np.array([1.0]), ObstacleBounds(1.0, 0.0))[0] == 0.5
    assert travel_bound(np.array([0.5]), np.array([1.0]), ObstacleBounds(math.inf, 2.0))[0] == 1.5


def test_unbounded_motion_may_be_anywhere(arm, checker):
    """Without bounds only the observation instant is known (``reach(0, 0)``); every query,
    which covers a slice of time, may collide."""
    sets = ReachableSets(np.array([[50.0, 0.0, 0.0]]), np.zeros((1, 3)), np.array([0.5]), 2.0,
                         ObstacleBounds(math.inf, math.inf), np.arange(0, 2, 0.05), 0.0125)
    centers, growth = sets.reach(0.0, 0.0)
    np.testing.assert_array_equal(centers, [[50.0, 0.0, 0.0]])
    assert growth[0] == 0.0
    assert np.isinf(sets.reach(0.0, 0.01)[1][0])
    q = np.stack([arm.q_home, arm.q_home])
    assert np.all(sets.in_collision(checker, q, np.array([2.0, 3.0])))
    assert np.all(sets.clearance(checker, q, 2.5) == -np.inf)
    assert sets.first_collision(checker, q, np.array([2.0, 2.5])) == 0
    assert sets.snapshots(2.0, (0.0,))[0].radius == 0.5 and sets.snapshots(2.0, (1.0,)) == ()


def test_sliced_queries_agree_with_static_covers(arm, checker):
    """A query at tau answers for the covers of tau's slice, the farther of the two."""
    sets = ReachableSets(np.array([[6.0, 0.0, 4.0]]), np.array([[0.0, 0.5, 0.0]]),
                         np.array([0.4]), 0.0, ObstacleBounds(1.0, 2.0),
                         np.arange(0.0, 3.0, 0.25), 0.0125)
    rng = np.random.default_rng(3)
    q = rng.uniform(arm.lower, arm.upper, (40, 6))
    times = np.sort(rng.uniform(0.0, 2.9, 40))
    got = sets.clearance(checker, q, times)
    for i, t in enumerate(times):
        j = int(np.searchsorted(sets.edges, t, side="right") - 1)
        center, growth = sets.slice_cover(j)  # the farther of the two covers counts
        want = max(float(checker.clearance(q[i], [Sphere(center=c, radius=0.4 + g)]))
                   for c, g in zip(center[0], growth[0], strict=True))
        assert got[i] == pytest.approx(want)
    hit = sets.in_collision(checker, q, times)
    np.testing.assert_array_equal(hit, got <= 0.0)


def test_axis_aligned_boxes_are_covered_by_grown_boxes():
    sets = ReachableSets(np.zeros((2, 3)), np.zeros((2, 3)), np.array([0.5, 0.7]), 0.0,
                         ObstacleBounds(1.0, 1.0), np.arange(0, 2, 0.1), 0.01,
                         half_extents=np.array([[np.nan] * 3, [0.3, 0.4, 0.5]]))
    sphere, box = sets._cover(1.0, 1.0)
    assert isinstance(sphere, Sphere) and sphere.radius == pytest.approx(1.0)
    assert isinstance(box, Box)
    np.testing.assert_allclose(box.half_extents, [0.8, 0.9, 1.0])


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


def test_an_env_without_a_tier_needs_explicit_bounds():
    from types import SimpleNamespace

    no_tier = SimpleNamespace(unwrapped=SimpleNamespace())
    with pytest.raises(planners.PlannerParameterError, match="privileged=True"):
        tier_bounds(no_tier, PredictionConfig())
    given = PredictionConfig(obstacle_max_speed=1.0, obstacle_max_acceleration=2.0)
    assert tier_bounds(no_tier, given) == ObstacleBounds(1.0, 2.0)
    assert not boxes_axis_aligned(no_tier)
