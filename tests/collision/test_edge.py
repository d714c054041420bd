"""edge_in_collision: a 'free' answer must survive dense sampling; the displacement bound holds."""

import numpy as np
import pytest

from redarm_gym.collision import CollisionQueryError, Sphere
from redarm_gym.collision.edge import bisect_segment
from redarm_gym.collision.obstacles import ConstantVelocity, MovingObstacle
from redarm_gym.robot.motion_bound import joint_motion_bound


def test_displacement_weights_bound_capsule_motion(arm, checker) -> None:
    """Max endpoint displacement over small random joint steps <= sum_j w_j |dq_j|."""
    w = joint_motion_bound(np.asarray(arm.lower), np.asarray(arm.upper))
    rng = np.random.default_rng(8)
    q = rng.uniform(arm.lower, arm.upper, (5000, 6))
    dq = rng.normal(scale=1e-4, size=(5000, 6))
    a, b = checker.capsules_in_world(q), checker.capsules_in_world(q + dq)
    moved = np.maximum(np.linalg.norm(a[..., :3] - b[..., :3], axis=-1),
                       np.linalg.norm(a[..., 3:] - b[..., 3:], axis=-1))
    bound = np.abs(dq) @ w
    assert np.all(moved.max(axis=1) <= bound)
    assert np.median(moved.max(axis=1) / bound) > 0.2  # and the bound is not absurdly loose


def test_free_edges_are_free_under_dense_sampling(arm, checker, make_scene) -> None:
    rng = np.random.default_rng(9)
    n_free = n_edges = 0
    for _ in range(6):
        obs = make_scene(rng, 3, (0.2, 0.8))
        for _ in range(10):
            qa = rng.uniform(arm.lower, arm.upper)
            qb = np.clip(qa + rng.normal(scale=0.15, size=6) * (arm.upper - arm.lower),
                         arm.lower, arm.upper)
            s = np.linspace(0, 1, 1001)
            dense = checker.in_collision(qa + s[:, None] * (qb - qa), obs)
            verdict = checker.edge_in_collision(qa, qb, obs)
            n_edges += 1
            if not verdict:
                n_free += 1
                assert not dense.any()
            elif not dense.any():
                pass  # conservative: allowed
    assert n_free >= 5, (n_free, n_edges)


def test_moving_obstacle_crossing_the_edge(arm, checker) -> None:
    q = arm.q_home
    tool = arm.fk(q)[:3, 3]
    lo, hi = np.array([-12.0, -12, 0]), np.array([12.0, 12, 12])
    # a sphere that crosses the tool between t = 4 s and t = 6 s, far at both ends
    ob = MovingObstacle(Sphere(center=tool + np.array([0, -5.0, 0]), radius=0.2),
                        ConstantVelocity((0, 1.0, 0), lo, hi))
    assert not checker.in_collision(q, [ob], times=0.0)
    assert not checker.in_collision(q, [ob], times=10.0)
    assert checker.edge_in_collision(q, q, [ob], times=(0.0, 10.0))
    assert not checker.edge_in_collision(q, q, [ob], times=(0.0, 3.0))
    with pytest.raises(CollisionQueryError, match="times"):
        checker.edge_in_collision(q, q, [ob])
    with pytest.raises(CollisionQueryError, match="shape"):
        checker.edge_in_collision(q[:5], q, [])
    with pytest.raises(CollisionQueryError, match="NaN"):
        checker.edge_in_collision(q * np.nan, q, [])


def test_static_edge_blocked_in_the_middle(arm, checker) -> None:
    qa, qb = arm.q_home.copy(), arm.q_home.copy()
    qa[0], qb[0] = -0.6, 0.6
    tool = arm.fk(arm.q_home)[:3, 3]
    obs = [Sphere(center=tool, radius=0.15)]
    assert not checker.in_collision(np.stack([qa, qb]), obs).any()
    assert checker.edge_in_collision(qa, qb, obs)
    assert not checker.edge_in_collision(qa, qb, [])


def test_compiled_and_python_bisection_agree(arm, checker, make_scene) -> None:
    rng = np.random.default_rng(11)
    obs = make_scene(rng, 3, (0.2, 0.8))
    agree = 0
    for _ in range(80):
        qa = rng.uniform(arm.lower, arm.upper)
        qb = np.clip(qa + rng.normal(scale=0.1, size=6) * (arm.upper - arm.lower),
                     arm.lower, arm.upper)
        fast = checker.edge_in_collision(qa, qb, obs)
        lipschitz = float(checker.edge_bound.weights @ np.abs(qb - qa))
        slow = bisect_segment(lambda s, qa=qa, qb=qb: checker.clearance(
            qa + s[:, None] * (qb - qa), obs), lipschitz, checker.edge_bound.resolution,
            checker.edge_bound.max_samples)
        agree += fast == slow
    assert agree == 80


def test_weights_widen_beyond_the_limits(arm, checker) -> None:
    bound = checker.edge_bound
    inside = np.stack([arm.lower, arm.upper])
    assert bound.weights_for(inside) is bound.weights
    beyond = inside.copy()
    beyond[1, 2] += 1.0  # d3 one metre past its upper limit
    wide = bound.weights_for(beyond)
    assert np.all(wide >= bound.weights) and wide[0] > bound.weights[0]


def test_batched_edges_equal_single_edges(arm, checker, make_scene) -> None:
    rng = np.random.default_rng(13)
    obs = make_scene(rng, 3, (0.2, 0.8))
    qa = rng.uniform(arm.lower, arm.upper, (60, 6))
    qb = np.clip(qa + rng.normal(scale=0.08, size=(60, 6)) * (arm.upper - arm.lower),
                 arm.lower, arm.upper)
    single = [checker.edge_in_collision(a, b, obs) for a, b in zip(qa, qb, strict=True)]
    n0 = checker.n_checks
    batch = checker.edges_in_collision(qa, qb, obs)
    assert checker.n_checks > n0
    np.testing.assert_array_equal(batch, single)
    assert 0 < batch.sum() < 60
    assert checker.edges_in_collision(np.zeros((0, 6)), np.zeros((0, 6)), obs).shape == (0,)
    lo, hi = np.array([-12.0, -12, 0]), np.array([12.0, 12, 12])
    moving = [MovingObstacle(obs[0], ConstantVelocity((0.2, 0, 0), lo, hi))]
    times = np.tile([0.0, 1.0], (60, 1))
    want = [checker.edge_in_collision(a, b, moving, times=(0.0, 1.0))
            for a, b in zip(qa, qb, strict=True)]
    np.testing.assert_array_equal(checker.edges_in_collision(qa, qb, moving, times=times), want)
    with pytest.raises(CollisionQueryError, match="times must have shape"):
        checker.edges_in_collision(qa, qb, moving)
    with pytest.raises(CollisionQueryError, match="same shape"):
        checker.edges_in_collision(qa, qb[:3], obs)
