"""``Tier``: what an env's obstacles may do, as a documented, validated spec.

Every ``AvoidEnv`` exposes one as ``env.unwrapped.tier``. A policy that sees only the
observation may rely on ``obstacle_max_speed`` [m/s] and ``obstacle_max_acceleration``
[m/s^2]: every obstacle centre of the tier keeps both at every instant (and on nothing else
about the obstacles' future). The v0 tiers (``Tier.for_v0``) keep the v0 generator, whose
patrols and reflections turn instantly: their ``obstacle_max_acceleration`` is ``math.inf``.

The v1 tiers (``TIERS``) draw their scenarios with ``redarm_gym.envs.tier_scenarios``:

- ``avoid``: today's standard scene (3 obstacles timed to cross the naive motion, start and
  goal postures kept clear), patrols turning with bounded acceleration.
- ``surprise``: the same crossings, made by random walks, stop-and-go obstacles and walkers
  (``redarm_gym.collision.behaviours``).
- ``crowded``: 8-12 faster obstacles of every behaviour.
- ``adversarial``: the start and goal postures are not kept clear (only the start, for the
  first ``start_clear_time``), and ``start_walkers`` obstacles walk straight through a
  point of the arm's start posture at a time in ``start_walker_time``, ``goal_walkers``
  through its goal posture at a time in ``goal_walker_time``: holding still gets hit.
- ``reach``: a near target, no obstacles.

Success in every v1 tier: the tool within ``success_tolerance`` of the target and slower than
``success_speed`` [m/s] (arrive and stop); ``success_speed=None`` is v0's rule (within reach).

Parameters of the v1 tiers (``TIERS``; speeds [m/s], accelerations [m/s^2], sizes [m]):

===========  =========  =====  =====  =========  =========  ==============================
tier         obstacles  v_max  a_max  speeds     sizes      behaviours
===========  =========  =====  =====  =========  =========  ==============================
avoid        3          0.6    1.0    0.2-0.6    0.3-0.6    patrol
surprise     3-4        1.0    1.5    0.3-0.8    0.3-0.6    random walk, stop-and-go, walker
crowded      8-12       1.2    2.0    0.5-1.2    0.3-0.5    all four
adversarial  3-5 + 1-3  1.0    1.5    0.4-1.0    0.3-0.6    surprise's + walkers at the arm
reach        0          -      -      -          -          -
===========  =========  =====  =====  =========  =========  ==============================

(adversarial: 1-2 walkers through the start posture at 3-10 s, 0-1 through the goal posture at
4-14 s; the start posture is clear for the first 1.5 s, the goal posture is not kept clear.)

Why a solution exists. In avoid, surprise and crowded the start and goal postures stay clear
of every obstacle (by the clearance margin) for the whole 15 s episode: a policy that waits is
never hit, and one that reaches the goal can stop there; what remains is a route between them,
which exists whenever the obstacles leave a gap in space or in time (every obstacle crosses the
naive motion once near a point of it and moves on at a bounded speed; the offline check of
``redarm_gym.envs.solvability`` finds routes around the swept volumes of v0-like scenes). In
adversarial nothing is guaranteed: a walker is visible approaching on a straight line for 2-4 s
before it crosses the start posture, at most ``obstacle_max_speed``, so an arm that starts
moving within the first seconds can leave its posture; the share of its episodes that the
privileged planner solves is measured by ``benchmarks/bench_tiers.py --policies hs``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from redarm_gym.envs.errors import EnvConfigError
from redarm_gym.envs.scenarios import ObstacleMotion, ObstacleShape, ScenarioConfig


class TierError(EnvConfigError):
    """A tier parameter out of its allowed range; the message names it and what is allowed."""


class Behaviour(str, Enum):
    """What a v1 obstacle does (``redarm_gym.collision.behaviours``)."""

    PATROL = "patrol"  # back and forth along a line, turning with bounded acceleration
    RANDOM_WALK = "random_walk"
    STOP_AND_GO = "stop_and_go"
    WALKER = "walker"  # straight through its crossing point, wandering before and after


def _number(value: object, name: str, low: float = 0.0, allow_inf: bool = False) -> float:
    ok = isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool)
    v = float(value) if ok else math.nan  # type: ignore[arg-type]
    if not ok or math.isnan(v) or v < low or (math.isinf(v) and not allow_inf):
        kind = "a number" if allow_inf else "a finite number"
        raise TierError(f"{name} must be {kind} >= {low}, got {value!r}")
    return v


def _pair(value: object, name: str, low: float, integer: bool = False) -> tuple:
    try:
        lo, hi = value  # type: ignore[misc]
    except (TypeError, ValueError):
        raise TierError(f"{name} must be a pair (low, high), got {value!r}") from None
    if integer:
        if not all(isinstance(x, int | np.integer) and not isinstance(x, bool) for x in (lo, hi)) \
                or not low <= lo <= hi:
            raise TierError(f"{name} must be integers {low} <= low <= high, got {value!r}")
        return int(lo), int(hi)
    lo, hi = _number(lo, f"{name}[0]", low), _number(hi, f"{name}[1]", low)
    if hi < lo:
        raise TierError(f"{name} must satisfy low <= high, got {value!r}")
    return lo, hi


@dataclass(frozen=True)
class Tier:
    """One tier's spec (SI units); the constructor validates it and raises ``TierError``.

    ``obstacle_max_speed`` [m/s] and ``obstacle_max_acceleration`` [m/s^2] bound every
    obstacle centre at every instant; ``speed_range`` [m/s] is the speed at which an obstacle
    crosses its point (of the naive motion, or of the start or goal posture for walkers);
    ``n_obstacles`` (low, high) obstacles cross the naive motion (the observation has room for
    ``max_obstacles``); ``size_range`` [m] sphere radii / box half extents; boxes are
    axis-aligned in v1 (``yawed_boxes=False``), so the observation describes them exactly.
    ``start_clear_time`` / ``goal_clear_time`` [s]: no obstacle comes within the scenario
    generator's clearance margin of the start / goal posture before then (walkers included
    for the start). ``motion_horizon`` [s]: the behaviours are sampled that long, then brake to
    rest.
    """

    name: str
    obstacle_max_speed: float
    obstacle_max_acceleration: float
    n_obstacles: tuple[int, int] = (3, 3)
    behaviours: tuple[Behaviour | str, ...] = (Behaviour.PATROL,)
    speed_range: tuple[float, float] = (0.2, 0.6)
    size_range: tuple[float, float] = (0.3, 0.6)
    obstacle_shape: ObstacleShape | str = ObstacleShape.MIXED
    start_clear_time: float = 15.0
    goal_clear_time: float = 15.0
    start_walkers: tuple[int, int] = (0, 0)
    start_walker_time: tuple[float, float] = (3.0, 10.0)
    goal_walkers: tuple[int, int] = (0, 0)
    goal_walker_time: tuple[float, float] = (4.0, 14.0)
    success_speed: float | None = 0.05
    near_goal: bool = False
    yawed_boxes: bool = False
    motion_horizon: float = 20.0
    v0_motion: ObstacleMotion | str | None = field(default=None)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise TierError(f"name must be a non-empty string, got {self.name!r}")
        legacy = self.v0_motion is not None
        if legacy:
            try:
                object.__setattr__(self, "v0_motion", ObstacleMotion(self.v0_motion))
            except ValueError:
                raise TierError(f"v0_motion must be one of {[m.value for m in ObstacleMotion]}"
                                f", got {self.v0_motion!r}") from None
        v_max = _number(self.obstacle_max_speed, "obstacle_max_speed")
        a_max = _number(self.obstacle_max_acceleration, "obstacle_max_acceleration",
                        allow_inf=legacy)
        object.__setattr__(self, "obstacle_max_speed", v_max)
        object.__setattr__(self, "obstacle_max_acceleration", a_max)
        for name in ("n_obstacles", "start_walkers", "goal_walkers"):
            object.__setattr__(self, name, _pair(getattr(self, name), name, 0, integer=True))
        for name, low in (("speed_range", 0.0), ("size_range", 0.05),
                          ("start_walker_time", 0.0), ("goal_walker_time", 0.0)):
            object.__setattr__(self, name, _pair(getattr(self, name), name, low))
        if self.max_obstacles > 16:
            raise TierError(f"at most 16 obstacles in all, got up to {self.max_obstacles}")
        if self.speed_range[1] > v_max:
            raise TierError(f"speed_range {self.speed_range} exceeds obstacle_max_speed "
                            f"{v_max} m/s")
        moving = self.max_obstacles > 0 and self.speed_range[1] > 0
        if moving and not legacy and not (v_max > 0 and a_max > 0):
            raise TierError("moving obstacles need obstacle_max_speed > 0 and "
                            f"obstacle_max_acceleration > 0, got {v_max} and {a_max}")
        try:
            behaviours = tuple(Behaviour(b) for b in self.behaviours)
        except ValueError:
            raise TierError(f"behaviours must be among {[b.value for b in Behaviour]}, got "
                            f"{self.behaviours!r}") from None
        if not behaviours:
            raise TierError("behaviours must name at least one behaviour")
        object.__setattr__(self, "behaviours", behaviours)
        try:
            object.__setattr__(self, "obstacle_shape", ObstacleShape(self.obstacle_shape))
        except ValueError:
            raise TierError(f"obstacle_shape must be one of {[s.value for s in ObstacleShape]}"
                            f", got {self.obstacle_shape!r}") from None
        for name in ("near_goal", "yawed_boxes"):
            if not isinstance(getattr(self, name), bool):
                raise TierError(f"{name} must be True or False, got {getattr(self, name)!r}")
        for name in ("start_clear_time", "goal_clear_time"):
            object.__setattr__(self, name, _number(getattr(self, name), name))
        horizon = _number(self.motion_horizon, "motion_horizon", 1.0)
        object.__setattr__(self, "motion_horizon", horizon)
        if self.start_walker_time[1] > horizon or self.goal_walker_time[1] > horizon:
            raise TierError(f"walker times must end within motion_horizon = {horizon} s")
        if self.start_walkers[1] > 0 and self.start_walker_time[0] <= self.start_clear_time:
            raise TierError(
                f"start walkers cross the start posture, so start_walker_time "
                f"{self.start_walker_time} must begin after start_clear_time = "
                f"{self.start_clear_time} s")
        if self.success_speed is not None:
            object.__setattr__(self, "success_speed", _number(self.success_speed,
                                                              "success_speed"))
            if self.success_speed <= 0:
                raise TierError(f"success_speed must be > 0 [m/s] (or None), got "
                                f"{self.success_speed!r}")

    @property
    def max_obstacles(self) -> int:
        """The most obstacles an episode can have (the observation's slot count)."""
        return self.n_obstacles[1] + self.start_walkers[1] + self.goal_walkers[1]

    @property
    def is_v0(self) -> bool:
        """True for a tier that keeps the v0 generator (``v0_motion`` set)."""
        return self.v0_motion is not None

    @classmethod
    def for_v0(cls, config: ScenarioConfig) -> Tier:
        """The tier of a v0 env: its scenario config's counts, speeds and sizes; instant turns
        (``obstacle_max_acceleration = inf``), yawed boxes, v0's success rule."""
        moving = config.obstacle_motion is not ObstacleMotion.STATIC and config.n_obstacles > 0
        return cls(name="v0", obstacle_max_speed=config.speed_range[1] if moving else 0.0,
                   obstacle_max_acceleration=math.inf if moving else 0.0,
                   n_obstacles=(config.n_obstacles, config.n_obstacles),
                   speed_range=config.speed_range if moving else (0.0, 0.0),
                   size_range=config.size_range, obstacle_shape=config.obstacle_shape,
                   start_clear_time=config.start_clear_time,
                   goal_clear_time=config.horizon, success_speed=None,
                   near_goal=config.near_goal, yawed_boxes=True,
                   motion_horizon=max(config.horizon, 1.0), v0_motion=config.obstacle_motion)


_SURPRISING = (Behaviour.RANDOM_WALK, Behaviour.STOP_AND_GO, Behaviour.WALKER)

TIERS: dict[str, Tier] = {
    "avoid": Tier(name="avoid", obstacle_max_speed=0.6, obstacle_max_acceleration=1.0),
    "surprise": Tier(name="surprise", obstacle_max_speed=1.0, obstacle_max_acceleration=1.5,
                     n_obstacles=(3, 4), behaviours=_SURPRISING, speed_range=(0.3, 0.8)),
    "crowded": Tier(name="crowded", obstacle_max_speed=1.2, obstacle_max_acceleration=2.0,
                    n_obstacles=(8, 12), behaviours=(Behaviour.PATROL, *_SURPRISING),
                    speed_range=(0.5, 1.2), size_range=(0.3, 0.5)),
    "adversarial": Tier(name="adversarial", obstacle_max_speed=1.0,
                        obstacle_max_acceleration=1.5, n_obstacles=(3, 5),
                        behaviours=_SURPRISING, speed_range=(0.4, 1.0),
                        start_clear_time=1.5, goal_clear_time=0.0,
                        start_walkers=(1, 2), goal_walkers=(0, 1)),
    "reach": Tier(name="reach", obstacle_max_speed=0.0, obstacle_max_acceleration=0.0,
                  n_obstacles=(0, 0), speed_range=(0.0, 0.0), near_goal=True),
}
"""The v1 tiers by name (the ``tier`` argument of ``AvoidEnv``)."""
