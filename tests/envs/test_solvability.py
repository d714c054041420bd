"""The offline solvability check: a sweep-free OMPL RRTConnect path runs without collision."""

import gymnasium as gym
import numpy as np
import pytest

import planners
from redarm_gym.collision import CollisionChecker, Sphere
from redarm_gym.collision.obstacles import MovingObstacle, Patrol
from redarm_gym.envs import PathFollowerPolicy
from redarm_gym.envs.solvability import swept_shapes

pytest.importorskip("ompl")


def test_swept_shapes_cover_the_motion():
    ob = MovingObstacle(Sphere(center=(0, 0, 1), radius=0.4),
                        Patrol(np.array([[0, 0, 1.0], [2, 0, 1.0]]), 0.5))
    shapes = swept_shapes([ob], horizon=8.0)
    centres = np.array([s.center for s in shapes])
    assert centres[:, 0].min() == pytest.approx(0.0) and centres[:, 0].max() == pytest.approx(2.0)
    gaps = np.linalg.norm(np.diff(centres, axis=0), axis=1)
    assert gaps.max() <= 0.25 * 0.4 + 1e-9
    assert len(swept_shapes([MovingObstacle(Sphere(center=(0, 0, 1), radius=0.4))], 8.0)) == 1


def test_sweep_free_path_is_executed_without_collision():
    # 30 s episodes: the follower stops at every waypoint, the sweep covers the same 30 s
    env = gym.make("redarm_gym/Avoid-v0", max_episode_steps=600)
    u = env.unwrapped
    checker = CollisionChecker(u.arm, margin=0.05)
    exact = CollisionChecker(u.arm)
    solved = 0
    for seed in (5, 3, 1):  # planning is time-budgeted: a loaded machine may need a retry
        if solved:
            break
        obs, _ = env.reset(seed=seed)
        shapes = swept_shapes(u.obstacles, horizon=30.0)
        problem = planners.Problem.create(checker, u.q, u.q_goal, obstacles=shapes)
        result = planners.make("ompl-rrtconnect").plan(problem, time_budget=2.0, seed=seed)
        if not result.success:
            continue
        path = result.waypoints
        assert not checker.edge_in_collision(path[0], path[1], shapes)
        solved += 1
        policy = PathFollowerPolicy(env, path)
        qs, ts = [], []
        for _ in range(600):
            obs, _, term, trunc, info = env.step(policy.predict(obs)[0])
            qs.append(u.q.copy())
            ts.append(u.sim_time)
            if term or trunc:
                break
        assert info["is_success"] and not info["collision"]
        assert exact.clearance(np.array(qs), u.obstacles, times=np.array(ts)).min() > 0
    assert solved >= 1
    env.close()
