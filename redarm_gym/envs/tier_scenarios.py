"""Scenarios of the v1 tiers: v0's recipe with the tier's obstacle behaviours and walkers.

``place_obstacles(tier, arm, collision_free)`` is the obstacle step of
``scenarios.generate`` for a ``Tier``: start, goal and the naive motion are drawn as in v0, then

1. n ~ U{``n_obstacles``} obstacles are placed as in v0 (each crosses the naive motion at a
   time in [25 %, 65 %] of it, near a point of the boom, wrist or tool), but each moves by a
   behaviour drawn from ``tier.behaviours``, sampled with ``collision.behaviours.through`` to
   be at its crossing point at its crossing time with a speed in ``speed_range``, travelling
   roughly against the arm's motion there. Rejected while it comes within the clearance
   margin of the start posture before ``start_clear_time`` or of the goal posture before
   ``goal_clear_time`` (checked every 0.25 s).
2. Walkers: ``start_walkers`` obstacles walk straight (about horizontally, for 2-4 s each side)
   through a random point of the boom, wrist or tool axis of the start posture at a time in
   ``start_walker_time``; ``goal_walkers`` likewise through the goal posture at a time in
   ``goal_walker_time``. A walker's centre passes through the arm's capsule axis, so an arm
   that holds the posture then is hit. Walkers too keep the start clear before
   ``start_clear_time``.
3. No obstacle ever enters the column region: the vertical cylinder about the base axis that
   holds the base and the column with its arm (links 0 and 1, which only turn about that axis
   and cannot get out of the way) in every configuration, grown by the obstacle's bounding
   radius and the clearance margin (checked every 0.1 s, plus the distance it can cover in
   0.05 s).

Every motion keeps the tier's ``obstacle_max_speed`` and ``obstacle_max_acceleration`` and
stays in the workspace box ``scenarios.WORKSPACE_LOW/HIGH`` (grown to hold its crossing point).
All randomness comes from the env's generator.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from redarm_gym.collision.arm_geometry import arm_geometry
from redarm_gym.collision.behaviours import (
    Controller,
    MotionBounds,
    PiecewiseAcceleration,
    RandomWalk,
    StopAndGo,
    Walker,
    through,
)
from redarm_gym.collision.obstacles import MotionModel, MovingObstacle
from redarm_gym.collision.primitives import Box, Sphere
from redarm_gym.envs.scenarios import (
    WORKSPACE_HIGH,
    WORKSPACE_LOW,
    CollisionFree,
    ObstacleMotion,
    ObstaclePlacer,
    ScenarioConfig,
    _hit_candidates,
    _keeps_clear,
    _make_shape,
    _place_obstacle,
    _unit,
)
from redarm_gym.envs.straight_line import StraightLineMotion
from redarm_gym.envs.tiers import Behaviour, Tier
from redarm_gym.robot import RedArm

_CHECK_DT = 0.25  # [s] between the clearance checks of the start and goal postures
_COLUMN_DT = 0.1  # [s] between the checks of the column region
_WALKER_TRIES = 8


def _column_region() -> tuple[float, float]:
    """(radius, top) [m] of the cylinder about the base axis holding links 0 and 1 (their
    capsules only turn about that axis, so any configuration shows the extent)."""
    geometry = arm_geometry()
    fixed = geometry.link <= 1
    caps = geometry.capsules_in_world(RedArm().q_home[None])[0][fixed]
    radius, ends = geometry.radius[fixed], caps.reshape(-1, 2, 3)
    horizontal = np.linalg.norm(ends[..., :2], axis=-1).max(axis=1) + radius
    return float(horizontal.max()), float((ends[..., 2].max(axis=1) + radius).max())


_COLUMN_RADIUS, _COLUMN_TOP = _column_region()


def _bounding_radius(shape: Sphere | Box) -> float:
    return shape.radius if isinstance(shape, Sphere) else float(np.linalg.norm(shape.half_extents))


def _clear_of_column(obstacle: MovingObstacle, horizon: float, margin: float) -> bool:
    """True if the obstacle keeps out of the column region over [0, horizon] [s]."""
    p = obstacle.position_at(np.arange(0.0, horizon + _COLUMN_DT, _COLUMN_DT))
    reach = _bounding_radius(obstacle.shape) + margin + 0.5 * _COLUMN_DT * obstacle.max_speed
    inside = ((np.hypot(p[:, 0], p[:, 1]) < _COLUMN_RADIUS + reach)
              & (p[:, 2] < _COLUMN_TOP + reach))
    return not bool(np.any(inside))


def scenario_config(tier: Tier) -> ScenarioConfig:
    """The v0 generator's settings for the tier's crossing obstacles (at most
    ``tier.n_obstacles[1]`` of them)."""
    still = ObstacleMotion.STATIC if tier.speed_range[1] == 0 else ObstacleMotion.PATROL
    return ScenarioConfig(n_obstacles=tier.n_obstacles[1], obstacle_shape=tier.obstacle_shape,
                          obstacle_motion=still,  # unused: the tier's behaviours move them
                          speed_range=tier.speed_range, size_range=tier.size_range,
                          near_goal=tier.near_goal, horizon=tier.goal_clear_time,
                          start_clear_time=tier.start_clear_time)


def sample_motion(rng: np.random.Generator, tier: Tier, kind: Behaviour, point: np.ndarray,
                  velocity: np.ndarray, t_pass: float, straight_time: float | None = None
                  ) -> PiecewiseAcceleration:
    """A ``kind`` motion at ``point`` [m] with ``velocity`` [m/s] at ``t_pass`` [s], within
    the tier's bounds (a walker walks straight ``straight_time`` [s] each side, default
    U(1.5, 3) s)."""
    speed = float(np.linalg.norm(velocity))
    base = MotionBounds(tier.obstacle_max_speed, tier.obstacle_max_acceleration,
                        WORKSPACE_LOW, WORKSPACE_HIGH)
    bounds = base.grown_to(point, base.braking_distance(speed) + 0.1)
    axis = velocity / speed if speed > 0 else _unit(rng)
    make: Callable[[int], Controller]
    if kind in (Behaviour.PATROL, Behaviour.STOP_AND_GO):
        half = rng.uniform(0.5, 1.0) if kind is Behaviour.PATROL else rng.uniform(1.0, 2.5)
        anchor = point + axis * half * rng.uniform(-0.5, 0.5)
        pauses = None if kind is Behaviour.PATROL else (0.5, 2.5)

        def make(direction: int) -> Controller:
            return StopAndGo(rng, bounds, anchor, axis, speed, direction, half,
                             pause_range=pauses)
    elif kind is Behaviour.RANDOM_WALK:
        def make(direction: int) -> Controller:
            return RandomWalk(rng, bounds)
    else:
        straight = rng.uniform(1.5, 3.0) if straight_time is None else straight_time

        def make(direction: int) -> Controller:
            return Walker(rng, bounds, straight)
    return through(point, velocity, t_pass, tier.motion_horizon, bounds, make)


def _crossing_motion(tier: Tier) -> Callable[[np.random.Generator, np.ndarray, np.ndarray,
                                              float], tuple[np.ndarray, MotionModel]]:
    def make(rng: np.random.Generator, hit_point: np.ndarray, heading: np.ndarray,
             t_hit: float) -> tuple[np.ndarray, MotionModel]:
        kind = tier.behaviours[int(rng.integers(len(tier.behaviours)))]
        speed = rng.uniform(*tier.speed_range)
        u = -heading + 0.7 * _unit(rng)
        u /= np.linalg.norm(u)
        model = sample_motion(rng, tier, kind, hit_point, speed * u, t_hit)
        return model.center_at(np.asarray(0.0), hit_point), model
    return make


def _walker(rng: np.random.Generator, arm: RedArm, tier: Tier, q_posture: np.ndarray,
            times: tuple[float, float], q_start: np.ndarray, collision_free: CollisionFree,
            margin: float) -> MovingObstacle | None:
    """An obstacle walking through a point of the arm at ``q_posture`` at a time in
    ``times`` [s], clear of the start posture before ``tier.start_clear_time``."""
    still = StraightLineMotion(q_posture, q_posture, arm.max_velocity, arm.max_acceleration)
    clear_times = [np.arange(0.0, tier.start_clear_time + 1e-9, _CHECK_DT)]
    for _ in range(_WALKER_TRIES):
        point = _hit_candidates(rng, arm, still, np.zeros(1))[0][0]
        yaw = rng.uniform(-math.pi, math.pi)
        u = np.array([math.cos(yaw), math.sin(yaw), rng.uniform(-0.2, 0.2)])
        velocity = rng.uniform(*tier.speed_range) * u / np.linalg.norm(u)
        model = sample_motion(rng, tier, Behaviour.WALKER, point, velocity,
                              rng.uniform(*times), straight_time=rng.uniform(2.0, 4.0))
        shape = _make_shape(rng, tier.obstacle_shape, model.center_at(np.asarray(0.0), point),
                            rng.uniform(*tier.size_range), tier.yawed_boxes)
        walker = MovingObstacle(shape, model)
        if _clear_of_column(walker, tier.motion_horizon, margin) and _keeps_clear(
                walker, q_start[None], clear_times, collision_free):
            return walker
    return None


def place_obstacles(tier: Tier, arm: RedArm, collision_free: CollisionFree) -> ObstaclePlacer:
    """The obstacle step of ``scenarios.generate`` for ``tier`` (see the module docstring)."""
    make_motion = _crossing_motion(tier)

    def place(rng: np.random.Generator, q_start: np.ndarray, q_goal: np.ndarray,
              motion: StraightLineMotion, arms: tuple[np.ndarray, np.ndarray]
              ) -> list[MovingObstacle] | None:
        n = int(rng.integers(tier.n_obstacles[0], tier.n_obstacles[1] + 1))
        cfg = replace(scenario_config(tier), n_obstacles=n)
        margin = cfg.clearance_margin

        def accept(obstacle: MovingObstacle) -> bool:
            return _clear_of_column(obstacle, tier.motion_horizon, margin)

        obstacles = []
        for k in range(n):
            ob = _place_obstacle(rng, arm, cfg, motion, q_start, q_goal, arms, k,
                                 collision_free, make_motion, tier.yawed_boxes, accept)
            if ob is None:
                return None
            obstacles.append(ob)
        for count, q_posture, times in ((tier.start_walkers, q_start, tier.start_walker_time),
                                        (tier.goal_walkers, q_goal, tier.goal_walker_time)):
            for _ in range(int(rng.integers(count[0], count[1] + 1))):
                walker = _walker(rng, arm, tier, q_posture, times, q_start, collision_free,
                                 margin)
                if walker is None:
                    return None
                obstacles.append(walker)
        return obstacles

    return place
