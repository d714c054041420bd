"""Shared planning scenarios for the planner tests (``arm``, ``checker`` from tests/conftest.py)."""

from __future__ import annotations

import numpy as np
import pytest

from planners import Problem
from redarm_gym.collision import Box, CollisionChecker, Sphere
from redarm_gym.robot import RedArm


def _swing(arm: RedArm, theta1_start: float, theta1_goal: float) -> tuple[np.ndarray, ...]:
    start = arm.q_home.copy()
    goal = arm.q_home.copy()
    start[0], goal[0] = theta1_start, theta1_goal
    return start, goal


@pytest.fixture(scope="session")
def blocked_problem(arm: RedArm, checker: CollisionChecker) -> Problem:
    """A slew of theta1 from -0.5 to 0.5 rad with a sphere on the straight-line path."""
    start, goal = _swing(arm, -0.5, 0.5)
    mid = arm.fk(0.5 * (start + goal))[:3, 3]
    obstacles = (Sphere(center=mid, radius=0.5),)
    return Problem(arm.lower, arm.upper, start, goal, checker, obstacles)


@pytest.fixture(scope="session")
def impossible_problem(arm: RedArm, checker: CollisionChecker) -> Problem:
    """A wall every configuration with theta1 in [-0.6, 0.42] rad hits; start and goal on
    either side of it (verified by dense sampling in ``test_impossible_is_impossible``)."""
    start, goal = _swing(arm, -0.72, 0.6)
    wall = Box(center=(7.0, 0.825, 6.0), half_extents=(5.8, 0.3, 7.0))
    return Problem(arm.lower, arm.upper, start, goal, checker, (wall,))
