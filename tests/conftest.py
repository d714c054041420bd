"""Fixtures shared by the test packages: the Table 1 arm and a collision checker for it.

Session-scoped: both are read-only after construction.
"""

import numpy as np
import pytest
from fixtures.optional import missing, requires

from redarm_gym.collision import Box, CollisionChecker, Sphere
from redarm_gym.collision.obstacles import ConstantVelocity, MovingObstacle
from redarm_gym.robot import RedArm


@pytest.fixture(scope="session")
def arm() -> RedArm:
    return RedArm()


@pytest.fixture(scope="session")
def checker(arm: RedArm) -> CollisionChecker:
    return CollisionChecker(arm)


@pytest.fixture(scope="session", autouse=True)
def _compiled_kernels() -> None:
    """Compile the collision kernels once per test process, before any test runs.

    With a cold numba cache (a fresh clone) the first query compiles for seconds; tests that
    give a planner a wall-clock budget would otherwise measure the compiler, not the planner.
    """
    arm = RedArm()
    warm = CollisionChecker(arm)
    q = np.stack([arm.q_home, arm.q_home + 0.05])
    few = [Sphere(center=(5.0, 1.0, 3.0), radius=0.4), Box(center=(4.0, -1.0, 2.0),
                                                            half_extents=(0.3, 0.3, 0.3))]
    many = [Sphere(center=(3.0 + 0.5 * k, -3.0 + 0.7 * k, 2.0), radius=0.3) for k in range(9)]
    moving = [MovingObstacle(few[0], ConstantVelocity((0.1, 0.0, 0.0), (-9, -9, 0), (9, 9, 9)))]
    for obstacles in (few, many):
        warm.in_collision(q, obstacles)
        warm.clearance(q, obstacles)
        warm.in_collision(q[0], obstacles)
        warm.edge_in_collision(q[0], q[1], obstacles)
        warm.edges_in_collision(q[:1], q[1:], obstacles)
    warm.in_collision(q, moving, times=np.array([0.0, 0.5]))
    warm.clearance(q, moving, times=0.0)
    warm.edge_in_collision(q[0], q[1], moving, times=(0.0, 0.5))
    # the trajectory kernels too (the scripted policy times every plan with them)
    from trajectory import time_parameterize

    path = np.stack([arm.q_home, arm.q_home + 0.1, arm.q_home + np.r_[0.2, 0, 0, 0, 0, 0]])
    time_parameterize(path, arm.max_velocity, arm.max_acceleration, max_jerk=arm.max_jerk)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Tests parametrised with an OMPL planner name need OMPL: skip exactly those without it."""
    if not missing("ompl"):
        return
    skip = requires("ompl").mark
    for item in items:
        params = getattr(item, "callspec", None)
        if params and any(isinstance(v, str) and v.startswith("ompl-")
                          for v in params.params.values()):
            item.add_marker(pytest.mark.skip(reason=skip.kwargs["reason"]))
