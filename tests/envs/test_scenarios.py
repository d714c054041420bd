"""Scenario generation: seeded, reachable targets, obstacles clear of start and goal."""

import numpy as np
import pytest

from redarm_gym.collision import CollisionChecker
from redarm_gym.collision.obstacles import ConstantVelocity, Patrol, Static
from redarm_gym.envs import scenarios
from redarm_gym.envs.errors import EnvConfigError, ScenarioGenerationError
from redarm_gym.envs.scenarios import ObstacleMotion, ScenarioConfig, generate
from redarm_gym.robot import RedArm, spec

ARM = RedArm()
CHECKER = CollisionChecker(ARM, margin=0.1)


def collision_free(q, obstacles, times):
    return ~CHECKER.in_collision(q, obstacles, times=times)


@pytest.mark.parametrize("motion", ["patrol", "constant_velocity", "static", "mixed"])
def test_scenarios_are_reproducible_reachable_and_clear(motion):
    cfg = ScenarioConfig(obstacle_motion=motion)
    exact = CollisionChecker(ARM)
    for seed in range(4):
        a = generate(np.random.default_rng(seed), ARM, cfg, collision_free)
        b = generate(np.random.default_rng(seed), ARM, cfg, collision_free)
        np.testing.assert_array_equal(a.q_start, b.q_start)
        np.testing.assert_array_equal(a.q_goal, b.q_goal)
        t = np.linspace(0, 20, 7)
        for oa, ob in zip(a.obstacles, b.obstacles, strict=True):
            np.testing.assert_array_equal(oa.position_at(t), ob.position_at(t))
        assert len(a.obstacles) == cfg.n_obstacles
        assert ARM.within_limits(a.q_start) and ARM.within_limits(a.q_goal)
        np.testing.assert_allclose(ARM.fk(a.q_goal)[:3, 3], a.goal_position, atol=1e-9)
        assert np.linalg.norm(ARM.fk(a.q_start)[:3, 3] - a.goal_position) >= cfg.min_goal_distance
        # start clear during start_clear_time, goal clear over the horizon
        ts = np.linspace(0, cfg.start_clear_time, 21)
        assert not exact.in_collision(np.broadcast_to(a.q_start, (21, 6)), a.obstacles,
                                      times=ts).any()
        tg = np.linspace(0, cfg.horizon, 121)
        assert not exact.in_collision(np.broadcast_to(a.q_goal, (121, 6)), a.obstacles,
                                      times=tg).any()
        kinds = {ObstacleMotion.PATROL: Patrol, ObstacleMotion.CONSTANT_VELOCITY: ConstantVelocity,
                 ObstacleMotion.STATIC: Static}
        if cfg.obstacle_motion in kinds:
            assert all(isinstance(o.motion, kinds[cfg.obstacle_motion]) for o in a.obstacles)


def test_obstacles_cross_the_naive_motion():
    """The timed naive motion collides (exact checker) in most seeds: avoidance matters."""
    cfg = ScenarioConfig()
    checker = CollisionChecker(ARM)
    hits = 0
    for seed in range(10):
        sc = generate(np.random.default_rng(seed), ARM, cfg, collision_free)
        t = np.linspace(0, sc.naive_motion.duration, 400)
        q = sc.naive_motion.position(t)
        hits += bool(checker.in_collision(q, sc.obstacles, times=t).any())
    assert hits >= 8


def test_near_goal_with_distractor_obstacles():
    cfg = ScenarioConfig(n_obstacles=2, near_goal=True)
    for seed in range(3):
        sc = generate(np.random.default_rng(seed), ARM, cfg, collision_free)
        assert len(sc.obstacles) == 2
        assert 0.15 <= np.linalg.norm(ARM.fk(sc.q_start)[:3, 3] - sc.goal_position) <= 0.6


def test_near_goal_variant():
    cfg = ScenarioConfig(n_obstacles=0, near_goal=True)
    for seed in range(5):
        sc = generate(np.random.default_rng(seed), ARM, cfg, collision_free)
        d = np.linalg.norm(ARM.fk(sc.q_start)[:3, 3] - sc.goal_position)
        assert 0.15 <= d <= 0.6
        assert sc.obstacles == ()


@pytest.mark.parametrize("kwargs, message", [
    ({"n_obstacles": -1}, "n_obstacles must be an integer in [0, 16]"),
    ({"n_obstacles": 2.5}, "n_obstacles must be an integer"),
    ({"obstacle_shape": "cube"}, "obstacle_shape must be one of 'sphere', 'box', 'mixed'"),
    ({"obstacle_motion": "fast"}, "obstacle_motion must be one of 'patrol'"),
    ({"speed_range": (0.5, 0.1)}, "speed_range must satisfy"),
    ({"speed_range": 3}, "speed_range must be a pair"),
    ({"size_range": (0.0, 0.3)}, "size_range must satisfy 0.05 <="),
    ({"near_goal": "yes"}, "near_goal must be True or False"),
    ({"near_goal": True, "hit_offset": 0.2}, "hit_offset applies only with near_goal=False"),
])
def test_bad_config_is_rejected(kwargs, message):
    with pytest.raises(EnvConfigError, match=message.replace("[", r"\[").replace("]", r"\]")):
        ScenarioConfig(**kwargs)


def test_impossible_config_raises_scenario_generation_error(monkeypatch):
    """Obstacles of 6 m never clear the start and goal postures: a documented ValueError."""
    monkeypatch.setattr(scenarios, "_MAX_ATTEMPTS", 5)
    cfg = ScenarioConfig(n_obstacles=1, size_range=(6.0, 6.0))
    with pytest.raises(ScenarioGenerationError, match="no valid scenario in 5 attempts"):
        generate(np.random.default_rng(0), ARM, cfg, collision_free)
    assert issubclass(ScenarioGenerationError, EnvConfigError)
    assert issubclass(ScenarioGenerationError, ValueError)


def test_arm_clearance_is_the_point_capsule_surface_distance():
    """The pre-filter's distance against a direct evaluation from the spec's capsules."""
    rng = np.random.default_rng(3)
    q = rng.uniform(ARM.lower, ARM.upper)
    points = rng.uniform(-3.0, 9.0, (50, 3))
    frames = np.concatenate([np.eye(4)[None], ARM.link_poses(q)])
    expected = np.full(50, np.inf)
    for index, link in enumerate((spec.BASE, *spec.LINKS)):
        rot, origin = frames[index, :3, :3], frames[index, :3, 3]
        for cap in link.capsules:
            a, b = rot @ cap.p0 + origin, rot @ cap.p1 + origin
            w = np.clip((points - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
            d = np.linalg.norm(points - a - w[:, None] * (b - a), axis=1) - cap.radius
            expected = np.minimum(expected, d)
    got = scenarios._arm_clearance(scenarios._arm_capsules(q), points)
    np.testing.assert_allclose(got, expected, atol=1e-9)
