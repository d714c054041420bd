"""Conformance of the Gymnasium env: checkers, determinism, vector envs, collisions, errors."""

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.utils.passive_env_checker import env_render_passive_checker
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import redarm_gym
from planners.control import PathFollowerPolicy, StraightLinePolicy
from redarm_gym.collision import CollisionChecker, Sphere
from redarm_gym.collision.obstacles import MovingObstacle, Patrol
from redarm_gym.envs import (
    EnvConfigError,
    InvalidActionError,
    Scenario,
    StraightLineMotion,
)
from redarm_gym.envs.observation import decode_obstacles

AVOID = "redarm_gym/Avoid-v0"


def rollout(env, actions):
    out = []
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append((obs, r, term, trunc, info))
        if term or trunc:
            break
    return out


def same(a, b):
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, tuple | list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    return np.array_equal(a, b)


def test_registration():
    assert redarm_gym.ENV_IDS == ["redarm_gym/Avoid-v0", "redarm_gym/Reach-v0",
                                  *redarm_gym.V1_TIERS]
    assert list(redarm_gym.V1_TIERS) == [
        "redarm_gym/Avoid-v1", "redarm_gym/AvoidSurprise-v1", "redarm_gym/AvoidCrowded-v1",
        "redarm_gym/AvoidAdversarial-v1", "redarm_gym/Reach-v1"]
    for env_id in redarm_gym.ENV_IDS:
        assert gym.spec(env_id).max_episode_steps == redarm_gym.MAX_EPISODE_STEPS


@pytest.mark.parametrize("env_id", redarm_gym.ENV_IDS)
@pytest.mark.parametrize("kwargs", [{}, {"reward_type": "sparse", "control_mode": "velocity"}])
def test_gymnasium_and_sb3_checkers_pass_without_warnings(env_id, kwargs):
    env = gym.make(env_id, **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # The render check would open the GUI ("human") on a headless machine; rgb_array is
        # checked in test_render_rgb_array.
        check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(env.unwrapped, warn=True)
    env.close()


def test_render_rgb_array(tmp_path):
    env = gym.make(AVOID, render_mode="rgb_array", render_width=240, render_height=180)
    env.reset(seed=3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env_render_passive_checker(env.unwrapped)
    frame = env.render()
    assert frame.shape == (180, 240, 3) and frame.dtype == np.uint8
    assert frame.std() > 5
    # obstacles are drawn in their red colour: some strongly red pixels exist
    red = (frame[..., 0] > 150) & (frame[..., 1] < 110) & (frame[..., 2] < 110)
    assert red.sum() > 20
    env.close()


def test_render_none_returns_none():
    env = gym.make(AVOID)
    env.reset(seed=0)
    assert env.render() is None
    env.close()


def test_reset_with_seed_is_deterministic_and_obstacles_move_identically():
    a, b = gym.make(AVOID), gym.make(AVOID)
    oa, ia = a.reset(seed=11)
    ob, ib = b.reset(seed=11)
    assert same(oa, ob) and same(ia, ib)
    actions = np.random.default_rng(0).uniform(-1, 1, (40, 6)).astype(np.float32)
    steps = rollout(a, actions)
    assert same(steps, rollout(b, actions))
    t = np.linspace(0, 30, 50)
    for x, y in zip(a.unwrapped.obstacles, b.unwrapped.obstacles, strict=True):
        np.testing.assert_array_equal(x.position_at(t), y.position_at(t))
    # the obstacles in the observation are where their motion models say
    u = a.unwrapped
    slots = decode_obstacles(steps[-1][0]["observation"])
    np.testing.assert_allclose([s.position for s in slots],
                               [ob.position_at(u.sim_time) for ob in u.obstacles], atol=1e-5)
    np.testing.assert_allclose([s.velocity for s in slots],
                               [ob.velocity_at(u.sim_time) for ob in u.obstacles], atol=1e-6)
    a.reset(seed=12)
    assert not same(a.reset(seed=12)[0], oa)
    a.close()
    b.close()


def test_naive_motion_collides_and_episode_resets_after_termination():
    env = gym.make(AVOID)
    policy = StraightLinePolicy(env)
    obs, _ = env.reset(seed=5)
    for _ in range(400):
        obs, reward, term, trunc, info = env.step(policy.predict(obs)[0])
        if term or trunc:
            break
    assert term and info["collision"] and not info["is_success"]
    assert reward < -env.unwrapped.collision_penalty + 1e-9
    assert any(c.kind == "obstacle" for c in env.unwrapped.last_contacts)
    # the independent checker agrees there is a collision at the final state
    u = env.unwrapped
    assert u.checker.clearance(u.q, u.obstacles, times=u.sim_time) < 1e-3
    obs, info = env.reset(seed=6)
    assert not info["collision"] and env.unwrapped.sim_time == 0.0
    obs, reward, term, trunc, info = env.step(np.zeros(6, np.float32))
    assert not term and not info["collision"]
    env.close()


def test_collision_detected_when_driven_into_an_obstacle():
    env = gym.make(AVOID, n_obstacles=1)
    env.reset(seed=0)
    u = env.unwrapped
    q0 = u.arm.q_home.copy()
    q1 = q0.copy()
    q1[0] += 0.5  # slew theta1 by 0.5 rad
    tool_mid = u.arm.fk(0.5 * (q0 + q1))[:3, 3]
    sc = Scenario(q_start=q0, q_goal=q1, goal_position=u.arm.fk(q1)[:3, 3],
                  obstacles=(MovingObstacle(Sphere(center=tool_mid, radius=0.3)),),
                  naive_motion=StraightLineMotion(q0, q1, u.arm.max_velocity,
                                                  u.arm.max_acceleration))
    _, info = env.reset(options={"scenario": sc})
    assert not info["collision"]
    steps = rollout(env, [np.array([1, 0, 0, 0, 0, 0], np.float32)] * 200)
    term, info = steps[-1][2], steps[-1][4]
    assert term and info["collision"] and info["min_clearance"] <= 0
    assert {c.kind for c in u.last_contacts} == {"obstacle"}
    assert u.q[0] < q1[0]  # stopped before passing through
    env.close()


def test_no_collision_along_a_verified_free_motion():
    """A patrolling obstacle crosses the straight line but is gone when the arm passes: the
    checker proves the executed motion clear at its times; PyBullet must agree."""
    env = gym.make(AVOID, n_obstacles=1)
    env.reset(seed=0)
    u = env.unwrapped
    q0 = u.arm.q_home.copy()
    q1 = q0.copy()
    q1[0] += 0.5
    tool_mid = u.arm.fk(0.5 * (q0 + q1))[:3, 3]
    # starts 4 m above the path, comes down to 2 m above it, and goes back up: never touches
    top = tool_mid + np.array([0.0, 0.0, 4.0])
    ob = MovingObstacle(Sphere(center=top, radius=0.3),
                        Patrol(np.stack([top, tool_mid + np.array([0.0, 0.0, 1.2])]), 0.5))
    sc = Scenario(q_start=q0, q_goal=q1, goal_position=u.arm.fk(q1)[:3, 3], obstacles=(ob,),
                  naive_motion=StraightLineMotion(q0, q1, u.arm.max_velocity,
                                                  u.arm.max_acceleration))
    obs, info = env.reset(options={"scenario": sc})
    policy = PathFollowerPolicy(env, np.stack([q0, q1]))
    qs, ts, infos = [], [], []
    for _ in range(300):
        obs, _, term, _, info = env.step(policy.predict(obs)[0])
        qs.append(u.q.copy())
        ts.append(u.sim_time)
        infos.append(info)
        if term:
            break
    assert info["is_success"] and not info["collision"]
    assert info["ee_error"] <= u.success_tolerance
    checker = CollisionChecker(u.arm)
    clearance = checker.clearance(np.array(qs), u.obstacles, times=np.array(ts))
    assert clearance.min() > 0.5
    # the env's min_clearance (PyBullet, arm-obstacle) agrees with the checker's
    # (which also counts the floor and self-collision: the smaller of the two)
    pybullet_clearance = np.array([i["min_clearance"] for i in infos])
    others = checker.clearance(np.array(qs), [])
    np.testing.assert_allclose(np.minimum(pybullet_clearance, others), clearance, atol=1e-6)
    assert info["path_length"] == pytest.approx(0.5, abs=0.06)
    env.close()


def test_several_envs_in_one_process_are_independent():
    envs = [gym.make(AVOID) for _ in range(3)]
    first = [e.reset(seed=s)[0] for e, s in zip(envs, (1, 2, 1), strict=True)]
    envs[1].step(np.ones(6, np.float32))
    assert same(first[0], first[2])
    a = rollout(envs[0], [np.full(6, 0.5, np.float32)] * 5)
    b = rollout(envs[2], [np.full(6, 0.5, np.float32)] * 5)
    assert same(a, b)
    for e in envs:
        e.close()


@pytest.mark.parametrize("vector_cls", [gym.vector.SyncVectorEnv, gym.vector.AsyncVectorEnv])
def test_vector_envs(vector_cls):
    venv = vector_cls([lambda: gym.make(AVOID) for _ in range(2)])
    obs, _ = venv.reset(seed=[0, 1])
    assert obs["observation"].shape == (2, 48)
    for _ in range(5):
        obs, reward, *_ = venv.step(venv.action_space.sample())
    assert reward.shape == (2,) and obs["desired_goal"].shape == (2, 3)
    venv.close()


def test_pickle_round_trip_continues_identically():
    env = gym.make(AVOID)
    env.reset(seed=4)
    rollout(env, [np.full(6, 0.3, np.float32)] * 3)
    clone = pickle.loads(pickle.dumps(env.unwrapped))
    actions = np.random.default_rng(1).uniform(-1, 1, (10, 6)).astype(np.float32)
    assert same(rollout(env.unwrapped, actions), rollout(clone, actions))
    assert same(env.unwrapped.reset()[0], clone.reset()[0])  # same RNG state
    clone.close()
    env.close()


@pytest.mark.parametrize("action, message", [
    (np.zeros(5), r"action must have shape \(6,\)"),
    (np.array([0, 0, np.nan, 0, 0, 0]), "action contains NaN or inf"),
    ("left", "action must be 6 numbers"),
])
def test_bad_actions_raise_and_leave_state_unchanged(action, message):
    env = gym.make(AVOID).unwrapped
    env.reset(seed=2)
    q, t = env.q.copy(), env.sim_time
    with pytest.raises(InvalidActionError, match=message):
        env.step(action)
    assert np.array_equal(env.q, q) and env.sim_time == t
    env.step(np.zeros(6))  # still usable
    env.close()


@pytest.mark.parametrize("kwargs, message", [
    ({"reward_type": "shaped"}, "reward_type must be one of 'dense', 'sparse'"),
    ({"control_mode": "torque"}, "control_mode must be one of 'position_increment', 'velocity'"),
    ({"render_mode": "rgb"}, "render_mode must be None, 'rgb_array' or 'human'"),
    ({"control_freq": 0}, "control_freq must be a positive finite number"),
    ({"physics_substeps": 2.5}, "physics_substeps must be a positive integer"),
    ({"control_freq": 2.0}, "raise physics_substeps to at least 10"),
    ({"n_obstacles": 99}, r"n_obstacles must be an integer in \[0, 16\]"),
    ({"collision_penalty": -1.0}, "collision_penalty must be a finite number >= 0"),
    ({"obstacle_speed_range": (1.0, 0.5)}, "speed_range must satisfy"),
])
@pytest.mark.filterwarnings("ignore:.*render_mode='rgb'")
def test_invalid_arguments_raise(kwargs, message):
    with pytest.raises(EnvConfigError, match=message):
        gym.make(AVOID, **kwargs)


def test_unknown_argument_and_reset_option_raise():
    with pytest.raises(TypeError, match="n_obstacle"):
        gym.make(AVOID, n_obstacle=3)
    env = gym.make(AVOID)
    with pytest.raises(EnvConfigError, match="unknown reset options"):
        env.reset(options={"start": 1})
    env.close()


def test_compute_reward_is_vectorised_and_matches_step():
    for reward_type in ("dense", "sparse"):
        env = gym.make(AVOID, reward_type=reward_type)
        obs, _ = env.reset(seed=7)
        obs, reward, *_, info = env.step(np.zeros(6, np.float32))
        u = env.unwrapped
        assert u.compute_reward(obs["achieved_goal"], obs["desired_goal"], info) == reward
        ag = np.stack([obs["achieved_goal"], obs["desired_goal"]])
        dg = np.stack([obs["desired_goal"], obs["desired_goal"]])
        infos = np.array([{"collision": True}, {"collision": False}])
        got = u.compute_reward(ag, dg, infos)
        d = float(np.linalg.norm(ag[0] - dg[0]))
        first = -d if reward_type == "dense" else -1.0
        np.testing.assert_allclose(got, [first - u.collision_penalty, 0.0], atol=1e-6)
        env.close()


def test_reach_variant_is_solved_by_the_straight_line():
    env = gym.make("redarm_gym/Reach-v0")
    policy = StraightLinePolicy(env)
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        assert obs["observation"].shape == (15,)
        for _ in range(300):
            obs, _, term, trunc, info = env.step(policy.predict(obs)[0])
            if term or trunc:
                break
        assert info["is_success"] and not info["collision"]
    env.close()


def test_velocity_mode_moves_at_the_commanded_speed():
    env = gym.make(AVOID, control_mode="velocity", n_obstacles=0)
    env.reset(seed=0)
    u = env.unwrapped
    q = u.arm.q_home.copy()
    q_goal = q + np.array([0.6, 0, 0, 0, 0, 0])
    sc = Scenario(q_start=q, q_goal=q_goal, goal_position=u.arm.fk(q_goal)[:3, 3],
                  obstacles=(), naive_motion=StraightLineMotion(q, q_goal, u.arm.max_velocity,
                                                                u.arm.max_acceleration))
    env.reset(options={"scenario": sc})
    a = np.array([0.5, 0, 0, 0, 0, 0], np.float32)
    assert len(rollout(env, [a] * 40)) == 40  # 2 s: ramp (0.35 s) then cruise
    assert u.qd[0] == pytest.approx(0.5 * u.arm.max_velocity[0])
    np.testing.assert_array_equal(u.qd[1:], 0.0)
    env.close()


def test_sb3_her_replay_buffer_runs():
    """SB3 SAC with HerReplayBuffer relabels goals through the env's vectorised
    ``compute_reward`` (a few hundred steps, tiny networks)."""
    import torch
    from stable_baselines3 import SAC, HerReplayBuffer

    torch.set_num_threads(1)
    env = gym.make(AVOID, n_obstacles=1, max_episode_steps=40)
    model = SAC("MultiInputPolicy", env, replay_buffer_class=HerReplayBuffer,
                replay_buffer_kwargs={"n_sampled_goal": 2, "goal_selection_strategy": "future"},
                learning_starts=50, batch_size=32, policy_kwargs={"net_arch": [16]}, seed=0,
                device="cpu")
    model.learn(90)
    assert model.replay_buffer.size() > 0
    obs, _ = env.reset(seed=0)
    action, _ = model.predict(obs, deterministic=True)
    assert env.action_space.contains(action)
    env.close()


def test_close_releases_the_client_and_is_idempotent():
    env = gym.make(AVOID)
    env.reset(seed=0)
    world = env.unwrapped._world
    assert world.connected
    env.close()
    assert not world.connected
    env.close()


def test_urdf_is_loaded_once_and_reset_only_resets_state(monkeypatch):
    import pybullet

    env = gym.make(AVOID)
    env.reset(seed=0)
    robot = env.unwrapped._world.robot

    def no_reload(*args, **kwargs):
        raise AssertionError("reset must not load the URDF again")

    monkeypatch.setattr(pybullet, "loadURDF", no_reload)
    for seed in range(1, 6):
        env.reset(seed=seed)
        env.step(np.zeros(6, np.float32))
    assert env.unwrapped._world.robot == robot
    env.close()


def test_human_mode_without_display_is_a_clear_error(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(EnvConfigError, match="needs a display"):
        gym.make(AVOID, render_mode="human")


def test_hand_made_scenario_is_validated():
    env = gym.make(AVOID, n_obstacles=1)
    u = env.unwrapped
    q = u.arm.q_home.copy()
    sc = Scenario(q_start=q, q_goal=q, goal_position=u.arm.fk(q)[:3, 3])
    assert sc.naive_motion.duration == 0.0
    env.reset(options={"scenario": sc})
    bad = q.copy()
    bad[0] = 3.0
    with pytest.raises(EnvConfigError, match="inside the joint limits"):
        env.reset(options={"scenario": Scenario(q_start=bad, q_goal=q, goal_position=(1, 2, 3))})
    with pytest.raises(EnvConfigError, match="q_start must be 6 finite numbers"):
        Scenario(q_start=q[:5], q_goal=q, goal_position=(1, 2, 3))
    with pytest.raises(EnvConfigError, match="has 2 obstacles, the env 1 slots"):
        ob = MovingObstacle(Sphere(center=(20, 0, 1), radius=0.3))
        env.reset(options={"scenario": Scenario(q, q, (1, 2, 3), (ob, ob))})
    env.close()


def test_tool_position_is_the_current_fk():
    env = gym.make("redarm_gym/Avoid-v0")
    u = env.unwrapped
    obs, _ = env.reset(seed=4)
    np.testing.assert_allclose(u.tool_position(), u.arm.fk(u.q)[:3, 3], atol=1e-12)
    for _ in range(3):
        obs, *_ = env.step(np.full(6, 0.7))
    np.testing.assert_allclose(u.tool_position(), u.arm.fk(u.q)[:3, 3], atol=1e-12)
    np.testing.assert_allclose(u.tool_position(), obs["achieved_goal"], atol=1e-5)
    u.tool_position()[:] = 0.0  # a copy: the env's state is untouched
    np.testing.assert_allclose(u.tool_position(), u.arm.fk(u.q)[:3, 3], atol=1e-12)
    env.close()
