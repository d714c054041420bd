"""The env's longest physics substep is short enough that no contact can be skipped."""

import inspect

from redarm_gym.envs.avoid import MAX_SUBSTEP, AvoidEnv
from redarm_gym.robot import spec
from redarm_gym.robot.motion_bound import MAX_POINT_SPEED


def test_nothing_passes_through_an_obstacle_within_one_substep() -> None:
    defaults = inspect.signature(AvoidEnv).parameters
    fastest_obstacle = defaults["obstacle_speed_range"].default[1]  # [m/s]
    thinnest_obstacle = 2 * defaults["obstacle_size_range"].default[0]  # [m], across
    thinnest_link = 2 * min(c.radius for link in spec.LINKS for c in link.capsules)  # [m]
    travel = (MAX_POINT_SPEED + fastest_obstacle) * MAX_SUBSTEP
    assert travel < thinnest_link + thinnest_obstacle
