"""The scripted reference motions: a sweep-free path executed by ``PathFollowerPolicy``."""

import gymnasium as gym
import numpy as np
import pytest

import planners
import redarm_gym  # noqa: F401 - registers the env ids
from planners.control import PathFollowerPolicy, PiecewiseLinearMotion
from redarm_gym.collision import CollisionChecker
from redarm_gym.envs.solvability import swept_shapes
from redarm_gym.robot import RedArm


@pytest.mark.parametrize("seed", [1, 3])
def test_sweep_free_path_is_executed_without_collision(seed):
    """A path around the obstacles' swept volumes (planned under an iteration budget, so the
    outcome is deterministic) runs without collision: PyBullet's contacts and the exact
    checker agree."""
    # 30 s episodes: the follower stops at every waypoint, the sweep covers the same 30 s
    env = gym.make("redarm_gym/Avoid-v0", max_episode_steps=600)
    u = env.unwrapped
    checker = CollisionChecker(u.arm, margin=0.05)
    obs, _ = env.reset(seed=seed)
    shapes = swept_shapes(u.obstacles, horizon=30.0)
    problem = planners.Problem.create(checker, u.q, u.q_goal, obstacles=shapes)
    result = planners.make("hs").plan(problem, time_budget=1e6, max_iterations=200, seed=seed)
    assert result.success
    path = result.waypoints
    policy = PathFollowerPolicy(env, path)
    qs, ts = [], []
    for _ in range(600):
        obs, _, term, trunc, info = env.step(policy.predict(obs)[0])
        qs.append(u.q.copy())
        ts.append(u.sim_time)
        if term or trunc:
            break
    assert info["is_success"] and not info["collision"]
    exact = CollisionChecker(u.arm)
    assert exact.clearance(np.array(qs), u.obstacles, times=np.array(ts)).min() > 0
    env.close()


def test_piecewise_motion_stops_at_each_waypoint():
    arm = RedArm()
    wp = np.stack([arm.q_home, arm.q_home + 0.2, arm.q_home - 0.1])
    m = PiecewiseLinearMotion(wp, arm.max_velocity, arm.max_acceleration)
    for k, start in enumerate(m.starts):
        np.testing.assert_allclose(m.position(float(start)), wp[k], atol=1e-12)
    dt = 1e-3
    for start in m.starts[1:-1]:  # at rest at an inner waypoint
        v = (m.position(float(start) + dt) - m.position(float(start) - dt)) / (2 * dt)
        assert np.max(np.abs(v)) < 1e-2
    with pytest.raises(ValueError, match="waypoints"):
        PiecewiseLinearMotion(np.zeros((2, 5)), arm.max_velocity, arm.max_acceleration)
