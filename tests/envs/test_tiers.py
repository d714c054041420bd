"""The v1 tiers: the tier spec on every env, its bounds kept by every obstacle, same seed same
obstacles, holding still hit in the adversarial tier, the arrive-and-stop success rule, the
observation an observation-only policy needs, and clear errors for bad tiers.

(Gymnasium's and SB3's ``check_env`` run on every id of ``ENV_IDS``, v1 included, in
``test_avoid.py``; the v0 ids replay their recorded episodes in ``test_v0_unchanged.py``.)"""

import dataclasses
import math
import pickle

import gymnasium as gym
import numpy as np
import pytest

import redarm_gym
from redarm_gym.collision import distance
from redarm_gym.collision.arm_geometry import arm_geometry
from redarm_gym.collision.behaviours import PiecewiseAcceleration
from redarm_gym.collision.primitives import Box, Sphere
from redarm_gym.envs import EnvConfigError, Scenario
from redarm_gym.envs.observation import decode_obstacles, decode_robot
from redarm_gym.envs.tiers import TIERS, Tier, TierError

V1_IDS = list(redarm_gym.V1_TIERS)
AVOID_IDS = [i for i in V1_IDS if "Avoid" in i]
TUNING_SEEDS = range(8)  # tuning seeds (0-9,999)


def make(env_id, **kwargs):
    return gym.make(env_id, **kwargs)


def obstacle_track(env, n_steps):
    """Obstacle centres (n_steps + 1, n, 3) [m] at the control instants of an episode."""
    u = env.unwrapped
    t = np.arange(n_steps + 1) * u.control_dt
    return np.stack([ob.position_at(t) for ob in u.obstacles], axis=1)


def test_every_env_exposes_its_tier():
    for env_id in redarm_gym.ENV_IDS:
        env = make(env_id)
        tier = env.unwrapped.tier
        assert isinstance(tier, Tier)
        if env_id in redarm_gym.V1_TIERS:
            assert tier == TIERS[redarm_gym.V1_TIERS[env_id]]
            assert math.isfinite(tier.obstacle_max_acceleration)
            assert tier.success_speed == 0.05
        else:
            assert tier.is_v0 and tier.success_speed is None
        env.close()
    avoid_v0 = make("redarm_gym/Avoid-v0").unwrapped.tier
    assert avoid_v0.obstacle_max_speed == 0.6 and avoid_v0.obstacle_max_acceleration == math.inf


@pytest.mark.parametrize("env_id", AVOID_IDS)
def test_every_obstacle_keeps_the_tier_bounds(env_id):
    env = make(env_id)
    tier = env.unwrapped.tier
    t = np.arange(0.0, 20.0, 2e-3)
    for seed in TUNING_SEEDS:
        env.reset(seed=seed)
        for ob in env.unwrapped.obstacles:
            assert isinstance(ob.motion, PiecewiseAcceleration)
            p = ob.position_at(t)
            speed = np.linalg.norm(np.diff(p, axis=0), axis=1) / 2e-3
            accel = np.linalg.norm(p[2:] - 2 * p[1:-1] + p[:-2], axis=1) / 4e-6
            assert speed.max() <= tier.obstacle_max_speed * (1 + 1e-9)
            assert accel.max() <= tier.obstacle_max_acceleration * (1 + 1e-6)
            assert ob.max_speed <= tier.obstacle_max_speed
            assert ob.motion.max_acceleration <= tier.obstacle_max_acceleration
            if isinstance(ob.shape, Box):  # v1 boxes are axis-aligned: the slot is exact
                np.testing.assert_array_equal(ob.shape.rotation, np.eye(3))
    env.close()


@pytest.mark.parametrize("env_id", AVOID_IDS)
def test_no_obstacle_ever_touches_the_base_or_the_column(env_id):
    """Links 0 and 1 only turn about the base axis and cannot dodge: checked against their
    capsules at seven theta1 over the range, every obstacle by its bounding sphere."""
    env = make(env_id)
    geometry = arm_geometry()
    fixed = geometry.link <= 1
    arm = env.unwrapped.arm
    q = np.tile(arm.q_home, (7, 1))
    q[:, 0] = np.linspace(arm.lower[0], arm.upper[0], 7)
    caps = geometry.capsules_in_world(q)[:, fixed].reshape(-1, 6)
    radius = np.tile(geometry.radius[fixed], 7)
    t = np.arange(0.0, 15.0, 0.02)
    for seed in range(20):  # without the generator's check 4 adversarial obstacles touch it
        env.reset(seed=seed)
        for ob in env.unwrapped.obstacles:
            shape = ob.shape
            r = shape.radius if isinstance(shape, Sphere) else np.linalg.norm(shape.half_extents)
            d = distance.capsule_sphere(caps[None, :, :3], caps[None, :, 3:], radius,
                                        ob.position_at(t)[:, None], r)
            assert d.min() > 0.0, (seed, d.min())
    env.close()


@pytest.mark.parametrize("env_id", AVOID_IDS)
def test_same_seed_same_obstacle_behaviour(env_id):
    a, b = make(env_id), make(env_id)
    actions = np.random.default_rng(0).uniform(-1, 1, (40, 6)).astype(np.float32)
    for env in (a, b):
        env.reset(seed=21)
    np.testing.assert_array_equal(obstacle_track(a, 300), obstacle_track(b, 300))
    for action in actions:
        oa, *_ = a.step(action)
        ob, *_ = b.step(action)
        np.testing.assert_array_equal(oa["observation"], ob["observation"])
    b.reset(seed=22)
    other = obstacle_track(b, 300)
    a.reset(seed=21)
    assert other.shape != obstacle_track(a, 300).shape or not np.allclose(
        other, obstacle_track(a, 300))


def test_holding_still_collides_in_the_adversarial_tier():
    env = make("redarm_gym/AvoidAdversarial-v1")
    hold = np.zeros(6, dtype=np.float32)
    collided = []
    for seed in range(10):
        env.reset(seed=seed)
        q0 = env.unwrapped.q.copy()
        for _ in range(300):
            _, _, terminated, truncated, info = env.step(hold)
            if terminated or truncated:
                break
        np.testing.assert_array_equal(env.unwrapped.q, q0)  # it did hold still
        collided.append(info["collision"])
    assert np.mean(collided) >= 0.5, collided


def test_holding_still_is_safe_where_start_and_goal_are_kept_clear():
    env = make("redarm_gym/AvoidSurprise-v1")
    for seed in range(3):
        env.reset(seed=seed)
        for _ in range(300):
            _, _, terminated, _, info = env.step(np.zeros(6, dtype=np.float32))
            assert not terminated
        assert not info["collision"]


def test_success_needs_the_tool_to_stop_in_v1_only():
    """At the target and at rest: success; a step later still within the tolerance but moving
    faster than 0.05 m/s: not a success in v1, still one under v0's rule."""
    outcomes = {}
    for env_id in ("redarm_gym/Reach-v1", "redarm_gym/Reach-v0"):
        env = make(env_id)
        env.reset(seed=0)
        q = env.unwrapped.q.copy()
        scenario = Scenario(q_start=q, q_goal=q, goal_position=env.unwrapped.arm.fk(q)[:3, 3])
        _, info0 = env.reset(options={"scenario": scenario})
        _, _, terminated, _, info1 = env.step(np.array([1, 0, 0, 0, 0, 0], dtype=np.float32))
        assert info0["is_success"] and info0["tool_speed"] == 0.0
        assert info1["ee_error"] < 0.05 and info1["tool_speed"] > 0.05
        outcomes[env_id] = (info1["is_success"], terminated)
    assert outcomes == {"redarm_gym/Reach-v1": (False, False),
                        "redarm_gym/Reach-v0": (True, True)}


def test_tool_speed_is_the_finite_difference_of_forward_kinematics():
    env = make("redarm_gym/Avoid-v1", control_mode="velocity")
    env.reset(seed=4)
    arm = env.unwrapped.arm
    for _ in range(5):
        _, _, _, _, info = env.step(np.array([0.6, -0.4, 0.3, 0.5, -0.7, 0.2], np.float32))
    q, qd = env.unwrapped.q, env.unwrapped.qd
    eps = 1e-6
    fd = (arm.fk(q + eps * qd)[:3, 3] - arm.fk(q - eps * qd)[:3, 3]) / (2 * eps)
    assert info["tool_speed"] > 0.1
    assert info["tool_speed"] == pytest.approx(np.linalg.norm(fd), rel=1e-6)


@pytest.mark.parametrize("env_id", AVOID_IDS)
def test_the_observation_carries_what_an_observation_only_policy_needs(env_id):
    env = make(env_id)
    u = env.unwrapped
    obs, _ = env.reset(seed=2)
    for _ in range(7):
        obs, *_ = env.step(env.action_space.sample())
    q, qd, tool = decode_robot(obs["observation"], u.arm.lower, u.arm.upper, u.arm.max_velocity)
    np.testing.assert_allclose(q, u.q, atol=1e-5)
    np.testing.assert_allclose(qd, u.qd, atol=1e-6)
    np.testing.assert_allclose(tool, u.tool_position(), atol=1e-5)
    np.testing.assert_allclose(obs["desired_goal"], u.goal_position, atol=1e-5)
    slots = decode_obstacles(obs["observation"])
    assert len(slots) == u.tier.max_obstacles
    for k, slot in enumerate(slots):
        if k >= len(u.obstacles):
            assert not slot.present
            continue
        ob = u.obstacles[k]
        assert slot.present and slot.is_box == isinstance(ob.shape, Box)
        np.testing.assert_allclose(slot.position, ob.position_at(u.sim_time), atol=1e-5)
        np.testing.assert_allclose(slot.velocity, ob.velocity_at(u.sim_time), atol=1e-6)
        size = ob.shape.half_extents if isinstance(ob.shape, Box) else ob.shape.radius
        assert isinstance(ob.shape, Box | Sphere)
        np.testing.assert_allclose(slot.half_extents, np.broadcast_to(size, 3), atol=1e-6)


def test_a_v1_env_pickles_mid_episode():
    env = make("redarm_gym/AvoidCrowded-v1").unwrapped
    env.reset(seed=3)
    env.step(np.zeros(6, np.float32))
    clone = pickle.loads(pickle.dumps(env))
    action = np.full(6, 0.3, np.float32)
    np.testing.assert_array_equal(env.step(action)[0]["observation"],
                                  clone.step(action)[0]["observation"])


@pytest.mark.parametrize(("changes", "message"), [
    ({"obstacle_max_acceleration": -1.0}, "obstacle_max_acceleration must be a finite number >= 0"),
    ({"obstacle_max_acceleration": math.inf}, "obstacle_max_acceleration must be a finite number"),
    ({"obstacle_max_speed": math.inf}, "obstacle_max_speed must be a finite number >= 0"),
    ({"obstacle_max_speed": math.nan}, "obstacle_max_speed must be a finite number >= 0"),
    ({"obstacle_max_speed": 0.5}, r"speed_range \(0.2, 0.6\) exceeds obstacle_max_speed 0.5"),
    ({"obstacle_max_acceleration": 0.0}, "moving obstacles need"),
    ({"n_obstacles": (4, 2)}, "n_obstacles must be integers 0 <= low <= high"),
    ({"n_obstacles": (10, 17)}, "at most 16 obstacles"),
    ({"behaviours": ("teleport",)}, "behaviours must be among"),
    ({"success_speed": 0.0}, "success_speed must be > 0"),
    ({"start_walker_time": (3.0, 40.0)}, "walker times must end within motion_horizon"),
    ({"size_range": (0.01, 0.2)}, r"size_range\[0\] must be a finite number >= 0.05"),
    ({"start_walkers": (1, 1)}, r"start_walker_time \(3.0, 10.0\) must begin after "
                                "start_clear_time = 15.0 s"),
])
def test_bad_tier_parameters_are_clear_errors(changes, message):
    with pytest.raises(TierError, match=message):
        dataclasses.replace(TIERS["avoid"], **changes)
    assert issubclass(TierError, EnvConfigError) and issubclass(TierError, ValueError)


def test_a_custom_tier_is_accepted_and_v0_keywords_conflict_with_a_tier():
    tier = dataclasses.replace(TIERS["surprise"], n_obstacles=(1, 1), name="one")
    env = make("redarm_gym/AvoidSurprise-v1", tier=tier)
    env.reset(seed=0)
    assert len(env.unwrapped.obstacles) == 1 and env.unwrapped.tier is tier
    with pytest.raises(EnvConfigError, match="n_obstacles set the v0 obstacles"):
        make("redarm_gym/AvoidCrowded-v1", n_obstacles=4)
    with pytest.raises(EnvConfigError, match="tier must be a Tier or one of"):
        make("redarm_gym/Avoid-v1", tier="nightmare")
