"""``Problem``: validation, freezing moving obstacles, goal from a tool target (IK)."""

from __future__ import annotations

import numpy as np
import pytest

from planners import Problem, ProblemError
from redarm_gym.collision import Sphere
from redarm_gym.collision.obstacles import ConstantVelocity, MovingObstacle


def test_rejects_bad_shapes_and_limits(arm, checker):
    q = arm.q_home
    with pytest.raises(ProblemError, match="start must be 6"):
        Problem(arm.lower, arm.upper, q[:5], q, checker)
    with pytest.raises(ProblemError, match="outside the joint limits"):
        Problem(arm.lower, arm.upper, q, arm.upper + 0.1, checker)
    with pytest.raises(ProblemError, match="lower must be < upper"):
        Problem(arm.upper, arm.lower, q, q, checker)
    with pytest.raises(ProblemError, match="obstacles"):
        Problem(arm.lower, arm.upper, q, q, checker, ("sphere",))


def test_frozen_holds_moving_obstacles_at_start_time(arm, checker):
    moving = MovingObstacle(Sphere(center=(4.0, 0.0, 3.0), radius=0.3),
                            ConstantVelocity((0.5, 0.0, 0.0), (-10, -10, 0), (10, 10, 10)))
    static = Sphere(center=(0.0, 5.0, 1.0), radius=0.2)
    p = Problem(arm.lower, arm.upper, arm.q_home, arm.q_home, checker, (moving, static),
                start_time=2.0)
    assert not p.is_static
    f = p.frozen()
    assert f.is_static and f.start_time == 2.0
    np.testing.assert_allclose(f.obstacles[0].center, (5.0, 0.0, 3.0))
    assert f.obstacles[1] is static
    np.testing.assert_allclose(p.frozen(t=4.0).obstacles[0].center, (6.0, 0.0, 3.0))
    assert f.frozen() is f


def test_goal_from_a_tool_target_by_ik(arm, checker):
    q_goal = arm.q_home.copy()
    q_goal[0], q_goal[2] = 0.3, 1.8
    target = arm.fk(q_goal)[:3, 3]
    p = Problem.create(checker, arm.q_home, target=target)
    np.testing.assert_allclose(arm.fk(p.goal)[:3, 3], target, atol=1e-6)
    with pytest.raises(ProblemError, match="exactly one"):
        Problem.create(checker, arm.q_home)


def test_arrays_are_read_only(arm, checker):
    p = Problem(arm.lower, arm.upper, arm.q_home, arm.q_home, checker)
    with pytest.raises(ValueError):
        p.start[0] = 1.0


def test_from_env_moving_and_frozen():
    import gymnasium as gym

    import redarm_gym  # noqa: F401 - registers the env ids

    env = gym.make("redarm_gym/Avoid-v0")
    env.reset(seed=4)
    for _ in range(3):
        env.step(np.zeros(6, dtype=np.float32))
    u = env.unwrapped
    p = Problem.from_env(env)
    assert not p.is_static and p.start_time == pytest.approx(u.sim_time)
    np.testing.assert_allclose(p.start, u.q)
    np.testing.assert_allclose(p.goal, u.q_goal)
    f = Problem.from_env(env, frozen=True)
    assert f.is_static
    for shape, moving in zip(f.obstacles, u.obstacles, strict=True):
        np.testing.assert_allclose(shape.center, moving.position_at(u.sim_time))
    env.close()
