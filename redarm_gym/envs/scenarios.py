"""Seeded scenarios: a start configuration, a reachable target and obstacles in the way.

``generate(rng, arm, config, collision_free)`` draws, from ``rng`` only (same generator state,
same scenario):

1. ``q_start`` uniform inside the joint limits (5 % clear of each end), free of self- and floor
   contact.
2. A target tool position: the tool position of a second random configuration; ``q_goal`` is
   ``arm.ik(target, q_prev=q_start)`` (closed form, inside the limits; theta5 and theta6 stay
   at their start values where feasible). The target is at least ``min_goal_distance`` from
   the start tool position (``near_goal``: 0.15 m to 0.6 m, the easy variant).
3. Obstacles that avoidance must deal with: obstacle k is made to pass, at a time t_k in
   [25 %, 65 %] of the naive motion (``StraightLineMotion``, the straight joint-space line at
   full speed; the k-th obstacle in the k-th n-th of that window), through a random point of
   the boom_middle, boom_inner, wrist or tool capsule axis at that time, offset by at most
   ``hit_offset`` times its size. It travels roughly against the direction the arm's point
   moves; its motion model (``Patrol`` back and forth along a 1-2 m segment,
   ``ConstantVelocity`` reflected in the workspace box, or ``Static``) is phased so that it
   is there at t_k. Sizes: sphere radii rounded to 5 cm, box half extents to 10 cm (few
   distinct sizes, so the PyBullet world reuses its bodies), boxes yawed about z. A
   candidate is rejected while it comes within ``clearance_margin`` of the start
   configuration during the first ``start_clear_time`` (default: the whole 15 s
   ``horizon``) or of the goal configuration at any time of the ``horizon`` (checked every
   0.25 s), so waiting at the start and arriving at the goal are safe, and a path around the
   obstacles' swept volumes can exist (``redarm_gym.envs.solvability`` checks that offline).
   With ``near_goal`` the obstacles are distractors: aimed 0.5-1.5 m beyond contact with the
   arm (a 0.15-0.6 m motion cannot be crossed while its ends stay clear); ``hit_offset`` does
   not apply then and must keep its default.

When no scenario passes in ``_MAX_ATTEMPTS`` draws, ``generate`` raises
``ScenarioGenerationError``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import Enum

import numpy as np

from redarm_gym.collision import distance
from redarm_gym.collision.arm_geometry import arm_geometry
from redarm_gym.collision.obstacles import (
    ConstantVelocity,
    MotionModel,
    MovingObstacle,
    Patrol,
    Static,
)
from redarm_gym.collision.primitives import Box, Sphere
from redarm_gym.envs.errors import EnvConfigError, ScenarioGenerationError
from redarm_gym.envs.straight_line import StraightLineMotion
from redarm_gym.robot import RedArm, UnreachableError

CollisionFree = Callable[[np.ndarray, Sequence[MovingObstacle], np.ndarray | None], np.ndarray]
"""(Q (N, 6), obstacles, times (N,) or None) -> bool (N,): True where Q at its time keeps
``clearance_margin`` from the obstacles, the floor and itself (``CollisionChecker`` semantics)."""

WORKSPACE_LOW = np.array([-3.0, -9.0, 0.0])  # [m] box the constant-velocity obstacles bounce in
WORKSPACE_HIGH = np.array([12.0, 9.0, 10.0])  # [m]
_HIT_LINKS = (3, 4, 5, 6)  # boom_middle .. tool (spec link indices)
_MAX_ATTEMPTS = 200
_CANDIDATES = 16  # hit points drawn at once per obstacle
_MAX_CHECKED = 4  # candidates per batch that pass the pre-filter and get the full check
_BATCHES = 3  # batches of candidates per obstacle before the scenario is redrawn
# Size quanta [m]: few distinct sizes let the PyBullet world reuse its obstacle bodies
_SPHERE_STEP = 0.05
_BOX_STEP = 0.1
_DEFAULT_HIT_OFFSET = 0.5


class ObstacleShape(str, Enum):
    """Shape of the generated obstacles."""

    SPHERE = "sphere"
    BOX = "box"
    MIXED = "mixed"


class ObstacleMotion(str, Enum):
    """Motion model of the generated obstacles."""

    PATROL = "patrol"
    CONSTANT_VELOCITY = "constant_velocity"
    STATIC = "static"
    MIXED = "mixed"


def parse_choice(enum: type[Enum], value: object, name: str) -> Enum:
    """``value`` as a member of ``enum``; raises ``EnvConfigError`` listing the valid values."""
    try:
        return enum(value)
    except ValueError:
        choices = ", ".join(repr(m.value) for m in enum)
        raise EnvConfigError(f"{name} must be one of {choices}, got {value!r}") from None


def _range(value: object, name: str, low_ok: float) -> tuple[float, float]:
    try:
        lo, hi = (float(x) for x in value)  # type: ignore[union-attr]
    except (TypeError, ValueError):
        raise EnvConfigError(f"{name} must be a pair (low, high), got {value!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and low_ok <= lo <= hi):
        raise EnvConfigError(f"{name} must satisfy {low_ok} <= low <= high, got {value!r}")
    return lo, hi


@dataclass(frozen=True)
class ScenarioConfig:
    """Settings of the scenario generator (SI units). Strings are accepted for the enums."""

    n_obstacles: int = 3
    obstacle_shape: ObstacleShape | str = ObstacleShape.MIXED
    obstacle_motion: ObstacleMotion | str = ObstacleMotion.PATROL
    speed_range: tuple[float, float] = (0.2, 0.6)  # [m/s]
    size_range: tuple[float, float] = (0.3, 0.6)  # sphere radius / box half extent [m]
    near_goal: bool = False
    min_goal_distance: float = 2.0  # [m] tool start -> target
    # largest offset from the naive path, in units of the size (not with near_goal, whose
    # distractors are placed 0.5-1.5 m beyond contact instead)
    hit_offset: float = _DEFAULT_HIT_OFFSET
    horizon: float = 15.0  # [s] episode length the goal must stay clear for
    start_clear_time: float = 15.0  # [s]
    clearance_margin: float = 0.1  # [m]

    def __post_init__(self) -> None:
        n = self.n_obstacles
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or not 0 <= n <= 16:
            raise EnvConfigError(f"n_obstacles must be an integer in [0, 16], got {n!r}")
        object.__setattr__(self, "n_obstacles", int(n))
        object.__setattr__(self, "obstacle_shape",
                           parse_choice(ObstacleShape, self.obstacle_shape, "obstacle_shape"))
        object.__setattr__(self, "obstacle_motion",
                           parse_choice(ObstacleMotion, self.obstacle_motion, "obstacle_motion"))
        speed = _range(self.speed_range, "speed_range", 0.0)
        if speed[1] <= 0 and self.obstacle_motion not in (ObstacleMotion.STATIC,):
            raise EnvConfigError(f"moving obstacles need speed_range high > 0, got {speed}")
        object.__setattr__(self, "speed_range", speed)
        size = _range(self.size_range, "size_range", 0.05)
        object.__setattr__(self, "size_range", size)
        for name in ("min_goal_distance", "hit_offset", "horizon", "start_clear_time",
                     "clearance_margin"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v >= 0):
                raise EnvConfigError(f"{name} must be a finite number >= 0, got {v!r}")
        if not isinstance(self.near_goal, bool):
            raise EnvConfigError(f"near_goal must be True or False, got {self.near_goal!r}")
        if self.near_goal and self.hit_offset != _DEFAULT_HIT_OFFSET:
            raise EnvConfigError(
                f"hit_offset applies only with near_goal=False (near-goal obstacles are "
                f"distractors 0.5-1.5 m beyond contact), got hit_offset={self.hit_offset!r}")


@dataclass(frozen=True, eq=False)
class Scenario:
    """One episode's set-up: start, goal (configuration and tool position [m]), obstacles.

    ``naive_motion`` (the timed straight line start -> goal) may be omitted for a hand-made
    scenario; it is then computed from the spec's limits.
    """

    q_start: np.ndarray
    q_goal: np.ndarray
    goal_position: np.ndarray
    obstacles: tuple[MovingObstacle, ...] = ()
    naive_motion: StraightLineMotion | None = None

    def __post_init__(self) -> None:
        for name in ("q_start", "q_goal"):
            q = np.array(getattr(self, name), dtype=np.float64)
            if q.shape != (6,) or not np.all(np.isfinite(q)):
                raise EnvConfigError(f"{name} must be 6 finite numbers, got {q!r}")
            object.__setattr__(self, name, q)
        p = np.array(self.goal_position, dtype=np.float64)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise EnvConfigError(f"goal_position must be 3 finite numbers [m], got {p!r}")
        object.__setattr__(self, "goal_position", p)
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        if not all(isinstance(ob, MovingObstacle) for ob in self.obstacles):
            raise EnvConfigError("obstacles must be MovingObstacle instances")
        if self.naive_motion is None:
            lim = RedArm()
            object.__setattr__(self, "naive_motion", StraightLineMotion(
                self.q_start, self.q_goal, lim.max_velocity, lim.max_acceleration))


def _sample_start(rng: np.random.Generator, arm: RedArm) -> np.ndarray:
    pad = 0.05 * (arm.upper - arm.lower)
    return rng.uniform(arm.lower + pad, arm.upper - pad)


def _sample_goal(rng: np.random.Generator, arm: RedArm, q_start: np.ndarray,
                 p_start: np.ndarray, cfg: ScenarioConfig
                 ) -> tuple[np.ndarray, np.ndarray] | None:
    """(q_goal, target tool position [m]) or None; the distance test runs before the IK."""
    pad = 0.05 * (arm.upper - arm.lower)
    lo, hi = arm.lower + pad, arm.upper - pad
    if cfg.near_goal:
        q = np.clip(q_start + rng.uniform(-0.08, 0.08, 6) * (arm.upper - arm.lower), lo, hi)
    else:
        q = rng.uniform(lo, hi)
    target = arm.fk(q)[:3, 3]
    dist = float(np.linalg.norm(target - p_start))
    if (not 0.15 <= dist <= 0.6) if cfg.near_goal else dist < cfg.min_goal_distance:
        return None
    try:
        q = np.asarray(arm.ik(target, q_prev=q_start), dtype=np.float64)
    except UnreachableError:
        return None
    return (q, target) if bool(arm.within_limits(q)) else None


def _triangle(x: float, length: float) -> float:
    m = math.fmod(x, 2.0 * length)
    return m if m <= length else 2.0 * length - m


def _unit(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def _unit_rows(rng: np.random.Generator, m: int) -> np.ndarray:
    v = rng.normal(size=(m, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _make_shape(rng: np.random.Generator, kind: ObstacleShape, center: np.ndarray,
                size: float, yawed: bool = True) -> Sphere | Box:
    """A sphere or a box (yawed about z unless ``yawed=False``) of ``size`` [m] at ``center``."""
    if kind is ObstacleShape.MIXED:
        kind = ObstacleShape.SPHERE if rng.random() < 0.5 else ObstacleShape.BOX
    if kind is ObstacleShape.SPHERE:
        return Sphere(center=center, radius=max(round(size / _SPHERE_STEP) * _SPHERE_STEP, 0.05))
    yaw = rng.uniform(-math.pi, math.pi) if yawed else 0.0
    c, s = math.cos(yaw), math.sin(yaw)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    half = np.maximum(np.round(size * rng.uniform(0.7, 1.0, 3) / _BOX_STEP) * _BOX_STEP, 0.05)
    return Box(center=center, half_extents=half, rotation=rot)


def _make_motion(rng: np.random.Generator, kind: ObstacleMotion, hit_point: np.ndarray,
                 heading: np.ndarray, t_hit: float, speed_range: tuple[float, float]
                 ) -> tuple[np.ndarray, MotionModel]:
    """(centre at t = 0, motion) of an obstacle whose centre is at ``hit_point`` at ``t_hit``.

    The obstacle travels roughly against ``heading`` (unit, the direction the arm's point
    moves), so it comes from where the arm is going rather than from where it starts.
    """
    if kind is ObstacleMotion.MIXED:
        kind = (ObstacleMotion.PATROL, ObstacleMotion.CONSTANT_VELOCITY,
                ObstacleMotion.STATIC)[int(rng.integers(3))]
    speed = rng.uniform(*speed_range)
    if kind is ObstacleMotion.STATIC or speed <= 0.0:
        return hit_point, Static()
    u = -heading + 0.7 * _unit(rng)
    u /= np.linalg.norm(u)
    if kind is ObstacleMotion.PATROL:
        length = rng.uniform(1.0, 2.0)
        a = hit_point - u * _triangle(speed * t_hit, length)
        return a, Patrol(np.stack([a, a + u * length]), speed)
    start = hit_point - u * speed * t_hit
    low = np.minimum(WORKSPACE_LOW, np.minimum(start, hit_point))
    high = np.maximum(WORKSPACE_HIGH, np.maximum(start, hit_point))
    return start, ConstantVelocity(speed * u, low, high)


_ARM = arm_geometry()  # all capsules of the arm, as the collision checker has them
# Capsule axes of the links obstacles are aimed at: spec link index, p0, p1 (link frames).
_HIT = np.isin(_ARM.link, _HIT_LINKS)
_HIT_LINK, _HIT_P0, _HIT_P1 = _ARM.link[_HIT], _ARM.p0[_HIT], _ARM.p1[_HIT]


def _arm_capsules(q: np.ndarray) -> np.ndarray:
    """World capsule segments (C, 6) = (p0, p1) [m] of the arm at q (6,)."""
    return _ARM.capsules_in_world(q[None])[0]


def _arm_clearance(capsules: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Distance [m] from points (M, 3) to the surface of the arm's capsules (C, 6), (M,)."""
    d = distance.capsule_sphere(capsules[None, :, :3], capsules[None, :, 3:], _ARM.radius,
                                points[:, None], 0.0)  # a sphere of radius 0 is the point
    return d.min(axis=1)


def _hit_candidates(rng: np.random.Generator, arm: RedArm, motion: StraightLineMotion,
                    t_hit: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Random points [m] on the boom/wrist/tool capsule axes at times t_hit (M,) and their
    headings (unit directions of motion), both (M, 3)."""
    m = len(t_hit)
    pick = rng.integers(len(_HIT_LINK), size=m)
    local = _HIT_P0[pick] + rng.random(m)[:, None] * (_HIT_P1[pick] - _HIT_P0[pick])
    poses = arm.link_poses(motion.position(np.concatenate([t_hit, t_hit + 0.1])))
    poses = poses.reshape(2, m, *poses.shape[1:])[:, np.arange(m), _HIT_LINK[pick] - 1]
    points = np.einsum("hmij,mj->hmi", poses[..., :3, :3], local) + poses[..., :3, 3]
    step = points[1] - points[0]
    norm = np.linalg.norm(step, axis=1, keepdims=True)
    heading = np.where(norm > 1e-9, step / np.maximum(norm, 1e-12), np.array([0.0, 0.0, 1.0]))
    return points[0], heading


def _keeps_clear(obstacle: MovingObstacle, scenario_q: np.ndarray, times: Sequence[np.ndarray],
                 collision_free: CollisionFree) -> bool:
    """True if configuration j of scenario_q (J, 6) is free of the obstacle at all times[j]."""
    q = np.concatenate([np.broadcast_to(qj, (len(ts), 6)) for qj, ts in
                        zip(scenario_q, times, strict=True)])
    return bool(np.all(collision_free(q, [obstacle], np.concatenate(times))))


MotionFactory = Callable[[np.random.Generator, np.ndarray, np.ndarray, float],
                         tuple[np.ndarray, MotionModel]]
"""(rng, hit point (3,) [m], heading (3,), t_hit [s]) -> (centre at t = 0 [m], motion)."""


def _place_obstacle(rng: np.random.Generator, arm: RedArm, cfg: ScenarioConfig,
                    motion: StraightLineMotion, q_start: np.ndarray, q_goal: np.ndarray,
                    arms: tuple[np.ndarray, np.ndarray], k: int,
                    collision_free: CollisionFree, make_motion: MotionFactory | None = None,
                    yawed: bool = True,
                    accept: Callable[[MovingObstacle], bool] | None = None
                    ) -> MovingObstacle | None:
    """Obstacle k of ``cfg.n_obstacles``, crossing the naive ``motion`` (module docstring);
    ``make_motion`` replaces the motion models of ``cfg.obstacle_motion``, ``accept`` adds a
    test a candidate must pass."""
    times = (np.linspace(0.0, cfg.start_clear_time, int(cfg.start_clear_time / 0.25) + 1),
             np.linspace(0.0, cfg.horizon, int(cfg.horizon / 0.25) + 1))
    n = cfg.n_obstacles
    for _ in range(_BATCHES):
        t_hit = motion.duration * (0.25 + 0.4 * (k + rng.random(_CANDIDATES)) / n)
        sizes = rng.uniform(*cfg.size_range, size=_CANDIDATES)
        points, headings = _hit_candidates(rng, arm, motion, t_hit)
        if cfg.near_goal:  # a short motion cannot be crossed clear of its ends: distractors
            offset = sizes * math.sqrt(3.0) + 0.5 + rng.random(_CANDIDATES)
        else:
            offset = sizes * cfg.hit_offset * rng.random(_CANDIDATES)
        hits = points + _unit_rows(rng, _CANDIDATES) * offset[:, None]
        # cheap pre-filter: the obstacle's bounding sphere must clear the start and goal arms
        need = sizes * math.sqrt(3.0) + cfg.clearance_margin
        ok = (_arm_clearance(arms[0], hits) > need) & (_arm_clearance(arms[1], hits) > need)
        if not ok.any():
            return None  # the naive motion stays close to its ends: redraw the scenario
        for j in np.flatnonzero(ok)[:_MAX_CHECKED]:
            if make_motion is None:
                center0, model = _make_motion(rng, cfg.obstacle_motion, hits[j], headings[j],
                                              float(t_hit[j]), cfg.speed_range)
            else:
                center0, model = make_motion(rng, hits[j], headings[j], float(t_hit[j]))
            obstacle = MovingObstacle(
                _make_shape(rng, cfg.obstacle_shape, center0, sizes[j], yawed), model)
            if (accept is None or accept(obstacle)) and _keeps_clear(
                    obstacle, np.stack([q_start, q_goal]), times, collision_free):
                return obstacle
    return None


ObstaclePlacer = Callable[[np.random.Generator, np.ndarray, np.ndarray, StraightLineMotion,
                           tuple[np.ndarray, np.ndarray]], list[MovingObstacle] | None]
"""(rng, q_start, q_goal, naive motion, (start, goal) arm capsules) -> the obstacles, or None
to redraw the start and goal."""


def generate(rng: np.random.Generator, arm: RedArm, config: ScenarioConfig,
             collision_free: CollisionFree, place: ObstaclePlacer | None = None) -> Scenario:
    """A scenario drawn from ``rng`` (see the module docstring for the recipe); ``place``
    replaces step 3 (the v1 tiers' obstacles, ``redarm_gym.envs.tier_scenarios``)."""
    for _ in range(_MAX_ATTEMPTS):
        q_start = _sample_start(rng, arm)
        goal = _sample_goal(rng, arm, q_start, arm.fk(q_start)[:3, 3], config)
        if goal is None:
            continue
        q_goal, p_goal = goal
        if not np.all(collision_free(np.stack([q_start, q_goal]), [], None)):
            continue
        motion = StraightLineMotion(q_start, q_goal, arm.max_velocity, arm.max_acceleration)
        arms = (_arm_capsules(q_start), _arm_capsules(q_goal))
        if place is not None:
            placed = place(rng, q_start, q_goal, motion, arms)
            if placed is None:
                continue
            return Scenario(q_start=q_start, q_goal=q_goal, goal_position=p_goal,
                            obstacles=tuple(placed), naive_motion=motion)
        obstacles = []
        for k in range(config.n_obstacles):
            ob = _place_obstacle(rng, arm, config, motion, q_start, q_goal, arms, k,
                                 collision_free)
            if ob is None:
                break
            obstacles.append(ob)
        if len(obstacles) < config.n_obstacles:
            continue
        return Scenario(q_start=q_start, q_goal=q_goal, goal_position=p_goal,
                        obstacles=tuple(obstacles), naive_motion=motion)
    raise ScenarioGenerationError(
        f"no valid scenario in {_MAX_ATTEMPTS} attempts (obstacles could not be placed clear of "
        f"the start and goal postures); use fewer or smaller obstacles than {config}")
