"""``Observer``: the observation-only ``WorldState``, from each observation and nothing else.

Read once at construction (``ControlSetup``: the arm model, the control period, the servo
substeps, the action mode; the obstacle bounds and whether boxes are axis-aligned). Per
observation (``observe``): the
joint positions and velocities and each present obstacle's position, velocity and size are
decoded from the observation vector (``redarm_gym.envs.observation``), the goal configuration
is the arm's closed-form IK of ``desired_goal`` from the episode's first configuration (as the
env's scenario generation does), and the time is counted in control periods since the episode
began. A new episode is recognised by ``episode_start``, by a new ``desired_goal`` or by a
joint jump no servo motion can make in one period.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from planners.control.config import PredictionConfig
from planners.control.prediction import ObstacleBounds, ReachableSets, slice_edges
from planners.control.world import ControlSetup, WorldState
from planners.errors import PlannerParameterError
from redarm_gym.envs.observation import decode_obstacles, decode_robot


def boxes_axis_aligned(env: Any) -> bool:
    """Whether the env's tier documents its boxes as axis-aligned (else any orientation)."""
    tier = getattr(env.unwrapped, "tier", None)  # an env without a tier documents nothing
    return tier is not None and not tier.yawed_boxes


def tier_bounds(env: Any, config: PredictionConfig) -> ObstacleBounds:
    """The obstacle bounds: ``config``'s where given, else the env tier's documented ones."""
    speed, accel = config.obstacle_max_speed, config.obstacle_max_acceleration
    if speed is None or accel is None:
        u = env.unwrapped
        if not hasattr(u, "tier"):
            raise PlannerParameterError(
                f"{type(u).__name__} documents no obstacle bounds (no env.unwrapped.tier): pass "
                "obstacle_max_speed and obstacle_max_acceleration, or privileged=True")
        tier = u.tier
        speed = float(tier.obstacle_max_speed) if speed is None else speed
        accel = float(tier.obstacle_max_acceleration) if accel is None else accel
    return ObstacleBounds(speed, accel)


class Observer:
    """Turns the observations of one env into ``WorldState``s (see module docstring)."""

    def __init__(self, setup: ControlSetup, bounds: ObstacleBounds, config: PredictionConfig,
                 axis_aligned_boxes: bool = False) -> None:
        self.setup = setup
        self.bounds = bounds
        self.axis_aligned_boxes = bool(axis_aligned_boxes)
        self.config = config
        dt = setup.control_dt
        self._edges = slice_edges(dt, max(config.fine_slice_until, dt), config.coarse_slice,
                                  until=10.0)
        self.steps = 0
        self.goal_position: np.ndarray | None = None
        self.q_goal = np.zeros(6)
        self.last_q: np.ndarray | None = None
        q = 0.5 * (setup.arm.lower + setup.arm.upper)
        self._goal_configuration(setup.arm.fk(q)[:3, 3].copy(), q)  # load the IK kernels now

    def reset(self) -> None:
        """Forget the episode (the next observation starts one)."""
        self.steps = 0
        self.goal_position = None
        self.last_q = None

    def _jumped(self, q: np.ndarray) -> bool:
        if self.last_q is None:
            return False
        reach = 2.0 * self.setup.arm.max_velocity * self.setup.control_dt
        return bool(np.any(np.abs(q - self.last_q) > reach))

    def _goal_configuration(self, target: np.ndarray, q: np.ndarray) -> np.ndarray:
        arm = self.setup.arm
        q_goal = np.asarray(arm.ik(target, q_prev=q, errors="nan"), dtype=np.float64)
        if not np.all(np.isfinite(q_goal)):
            q_goal = np.asarray(arm.ik_numeric(target, q0=q, errors="nan"), dtype=np.float64)
        if not np.all(np.isfinite(q_goal)):
            q_goal = q.copy()  # an unreachable target: hold (the env never poses one)
        return np.clip(q_goal, arm.lower, arm.upper)

    def observe(self, observation: dict, episode_start: bool = False) -> WorldState:
        """The state at this observation; advances the clock by one control period."""
        arm = self.setup.arm
        flat = np.asarray(observation["observation"], dtype=np.float64)
        q, qd, _ = decode_robot(flat, arm.lower, arm.upper, arm.max_velocity)
        q = np.clip(q, arm.lower, arm.upper)
        target = np.asarray(observation["desired_goal"], dtype=np.float64)
        if (episode_start or self.goal_position is None
                or not np.array_equal(target, self.goal_position) or self._jumped(q)):
            self.reset()
            self.goal_position = target
            self.q_goal = self._goal_configuration(target, q)
        slots = [s for s in decode_obstacles(flat) if s.present]
        tol = self.config.observation_tolerance
        boxes = [s.is_box and self.axis_aligned_boxes for s in slots]
        radii = [(float(np.linalg.norm(s.half_extents)) if s.is_box else float(s.half_extents[0]))
                 + tol for s in slots]
        half = [s.half_extents + tol if box else np.full(3, np.nan)
                for s, box in zip(slots, boxes, strict=True)]
        time = self.steps * self.setup.control_dt
        obstacles = ReachableSets(
            np.array([s.position for s in slots]).reshape(-1, 3),
            np.array([s.velocity for s in slots]).reshape(-1, 3),
            np.array(radii), time, self.bounds, self._edges,
            self.setup.control_dt / self.setup.physics_substeps,
            np.array(half).reshape(-1, 3))
        self.steps += 1
        self.last_q = q
        return WorldState(time, q, qd, self.q_goal.copy(), obstacles)

