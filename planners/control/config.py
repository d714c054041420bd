"""The policy's options, grouped by concern: replanning, the safety filter, evasion, prediction,
the speed follower.

This module is the one place the options of ``planners.make_policy`` are documented: each is a
field of ``ReplanningConfig``, ``SafetyConfig``, ``EvasionConfig``, ``PredictionConfig`` or
``PathSpeedConfig`` (documented in its class),
and ``FollowerConfig.from_options`` maps ``make_policy``'s flat keywords onto them. The values
are checked when a config is built; a bad one raises ``PlannerParameterError``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, fields
from typing import Any

from planners.base import check_non_negative, check_positive
from planners.errors import PlannerParameterError

MIN_BUDGET_SHARE = 0.25  # a planning call starts only with this share of plan_budget left


def _times(name: str, values: Any, at_least: float = 0.0) -> tuple[float, ...]:
    """``values`` as a non-empty tuple of finite floats >= ``at_least``."""
    try:
        out = tuple(float(v) for v in values)
    except (TypeError, ValueError) as exc:
        raise PlannerParameterError(f"{name} must be a sequence of numbers, got {values!r}"
                                    ) from exc
    if not out or not all(math.isfinite(v) and v >= at_least for v in out):
        raise PlannerParameterError(
            f"{name} must be a non-empty sequence of finite numbers >= {at_least}, got {values!r}")
    return out


def _set(config: object, name: str, value: object) -> None:
    object.__setattr__(config, name, value)  # normalising a frozen dataclass's own field


@dataclass(frozen=True)
class ReplanningConfig:
    """How the follower plans, times and checks its plans.

    - ``plan_budget`` [s]: wall-clock budget of each planning call.
    - ``max_iterations``: iteration budget of each planning call (None: ``plan_budget`` alone
      bounds it). With an iteration budget and a ``plan_budget`` the calls never reach, the
      actions depend only on the seed and the episode, not on the machine's speed.
    - ``sweep_times`` [s]: offsets at which the obstacles are copied for the swept-volume
      plans (the first half of them, then all).
    - ``long_sweep`` [s]: the last obstacle set sweeps each obstacle densely over this long.
    - ``delays`` [s]: holding times before a plan starts, tried in order.
    - ``slowdowns``: time scalings of a plan (>= 1 keeps every limit), tried in order.
    - ``check_horizon`` [s]: how far ahead a plan is checked in space-time.
    - ``min_horizon`` [s]: the least collision-free motion a partial plan must offer.
    - ``max_lag`` [s]: the plan is dropped when the arm lags it by more than this much
      full-speed motion.
    - ``safety_margin`` [m]: inflation of the arm for the space-time check (it is sampled);
      ``tight_margin`` [m]: the smaller inflation tried when ``safety_margin`` finds nothing.
    - ``retry_steps``: control periods until a failed or partial plan is re-planned.
    - ``keep_valid_partial``: a replan replaces a partial plan that is still valid only by a
      complete one or a partial one free over a longer horizon (a plan starts at rest:
      replacing a moving plan by another partial one every few periods would hardly move the
      arm).

    The observation-only policy's defaults differ where ``OBSERVATION_DEFAULTS`` says: its
    predicted obstacles grow with the horizon, so holding before a plan starts never helps,
    plans are re-checked against every new observation, and a plan counts as complete when
    it is free over a short ``check_horizon`` (a receding horizon: re-checked each step, it is
    dropped and re-planned once a new observation predicts a collision within it).
    """

    plan_budget: float = 0.1
    max_iterations: int | None = None
    sweep_times: tuple[float, ...] = (0.0, 0.5, 1.0, 1.5, 2.0)
    long_sweep: float = 6.0
    delays: tuple[float, ...] = (0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0)
    slowdowns: tuple[float, ...] = (1.0, 1.5, 2.5)
    check_horizon: float = 8.0
    min_horizon: float = 2.0
    max_lag: float = 0.25
    safety_margin: float = 0.1
    tight_margin: float = 0.03
    retry_steps: int = 4
    keep_valid_partial: bool = False

    def __post_init__(self) -> None:
        _set(self, "plan_budget", check_positive("plan_budget", self.plan_budget))
        if self.max_iterations is not None:
            _set(self, "max_iterations",
                 int(check_positive("max_iterations", self.max_iterations, integer=True)))
        _set(self, "sweep_times", _times("sweep_times", self.sweep_times))
        _set(self, "delays", _times("delays", self.delays))
        _set(self, "slowdowns", _times("slowdowns", self.slowdowns, at_least=1.0))
        for name in ("long_sweep", "check_horizon", "max_lag"):
            _set(self, name, check_positive(name, getattr(self, name)))
        for name in ("min_horizon", "safety_margin", "tight_margin"):
            _set(self, name, check_non_negative(name, getattr(self, name)))
        _set(self, "retry_steps", int(check_positive("retry_steps", self.retry_steps, True)))
        if not isinstance(self.keep_valid_partial, bool):
            raise PlannerParameterError(
                f"keep_valid_partial must be True or False, got {self.keep_valid_partial!r}")

    def call_budget(self, deadline: float) -> float | None:
        """[s] of wall-clock time for the next planning call of a step that ends at
        ``deadline`` (a ``time.perf_counter`` instant), or None when too little is left; the
        whole ``plan_budget`` with a ``max_iterations`` bound."""
        if self.max_iterations is not None:
            return self.plan_budget
        left = deadline - time.perf_counter()
        return min(self.plan_budget, left) if left >= MIN_BUDGET_SHARE * self.plan_budget else None


@dataclass(frozen=True)
class SafetyConfig:
    """The safety filter's last check of each action and its evasive fallback.

    - ``min_clearance`` [m]: the least predicted clearance an action may keep over the next
      control period (and, for evasive candidates, braking after it).
    - ``safety_steps``: braking control periods after an evasive candidate's first period.
    - ``escape_steps``: control periods an evasive candidate is held in its longer rollout.
    - ``n_candidates``: random evasive candidates (besides the scripted ones).
    - ``comfortable_clearance`` [m]: holding still wins when it keeps this much clearance.
    - ``held_periods``: control periods over which a plan's action is checked held (the env
      holds the last command while the policy computes: with ``held_periods`` k the check
      still holds when the next action comes up to k - 1 periods late).
    """

    min_clearance: float = 0.03
    safety_steps: int = 4
    escape_steps: int = 20
    n_candidates: int = 24
    comfortable_clearance: float = 0.3
    held_periods: int = 1

    def __post_init__(self) -> None:
        for name in ("min_clearance", "comfortable_clearance"):
            _set(self, name, check_non_negative(name, getattr(self, name)))
        for name in ("safety_steps", "escape_steps", "n_candidates"):
            _set(self, name, int(check_non_negative(name, getattr(self, name), integer=True)))
        _set(self, "held_periods", int(check_positive("held_periods", self.held_periods, True)))


@dataclass(frozen=True)
class EvasionConfig:
    """Sub-goals when no plan reaches the goal.

    - ``evade_reach`` [s]: the sub-goals lie about this much full-speed motion away, tried in
      order.
    - ``evade_hold`` [s]: a sub-goal must stay clear while the arm waits there this long.
    - ``n_evade``: random sub-goals drawn per reach.
    """

    evade_reach: tuple[float, ...] = (1.5, 3.0)
    evade_hold: float = 3.0
    n_evade: int = 64

    def __post_init__(self) -> None:
        _set(self, "evade_reach", _times("evade_reach", self.evade_reach))
        _set(self, "evade_hold", check_non_negative("evade_hold", self.evade_hold))
        _set(self, "n_evade", int(check_positive("n_evade", self.n_evade, integer=True)))


@dataclass(frozen=True)
class PredictionConfig:
    """How the observation-only policy predicts the obstacles (unused with ``privileged``).

    - ``obstacle_max_speed`` [m/s], ``obstacle_max_acceleration`` [m/s^2]: the bounds the
      reachable sets assume (None: the env tier's documented bounds, ``env.unwrapped.tier``).
    - ``observation_tolerance`` [m]: added to every observed obstacle's covering radius (the
      observation is float32).
    - ``fine_slice_until`` [s], ``coarse_slice`` [s]: the reachable sets are sliced every
      control period up to ``fine_slice_until`` after the observation, then every
      ``coarse_slice``.
    """

    obstacle_max_speed: float | None = None
    obstacle_max_acceleration: float | None = None
    observation_tolerance: float = 0.01
    fine_slice_until: float = 1.0
    coarse_slice: float = 0.25

    def __post_init__(self) -> None:
        for name in ("obstacle_max_speed", "obstacle_max_acceleration"):
            value = getattr(self, name)
            if value is not None:
                v = float(value)
                if math.isnan(v) or v < 0.0:
                    raise PlannerParameterError(
                        f"{name} must be >= 0 [SI] or None (the tier's), got {value!r}")
                _set(self, name, v)
        _set(self, "observation_tolerance",
             check_non_negative("observation_tolerance", self.observation_tolerance))
        for name in ("fine_slice_until", "coarse_slice"):
            _set(self, name, check_positive(name, getattr(self, name)))


@dataclass(frozen=True)
class PathSpeedConfig:
    """The speed follower (``planners.control.speed_follower``): one path, its speed checked.

    - ``rates``: path rates tried in order each step (1: full speed forwards, 0: hold the place
      on the path, < 0: back along it); the first whose rollout stays clear is taken.
    - ``rest_time`` [s]: a rollout brakes to rest and must stay clear this long after.
    - ``lead_max`` [s]: the path point leads the arm by at most this much full-speed motion.
    - ``stall_time`` [s]: the path is re-planned after this long without progress along it.
    - ``off_path`` [s]: the path is re-planned when the arm is farther from it than this much
      full-speed motion (after an evasive action).
    - ``plan_sweep`` [s]: paths are planned around where the obstacles can be within this long
      (0: where they are now).
    - ``nominal_sweep`` [s]: paths are also planned around where the obstacles would be within
      this long if they kept their observed velocities (a guess, not a bound; 0: not).
    - ``detour`` [s]: a path re-planned because an obstacle blocks the current one replaces it
      only if it is at most this much longer (full-speed time) than what remains of it.
    - ``retry_backoff``: after consecutive failed replans the wait before the next one
      (``ReplanningConfig.retry_steps``) doubles with each failure, up to this many times
      ``retry_steps`` (1: no backoff); a found path resets it. Fewer futile planning calls,
      but a blocked or stalled arm waits longer for its next path.
    - ``step_budget`` [s]: wall-clock budget of a step's planning: the planning calls of one
      step share it (``ReplanningConfig.call_budget``: each gets at most ``plan_budget``, and
      none starts with less than a quarter of ``plan_budget`` left; the rest waits for the
      next step). Not applied with a ``max_iterations`` bound.
    - ``search_budget`` [s]: with it > 0, each planning call is a search sliced over steps
      (``sliced_search``): it may run this long in all, a slice of each step's
      ``step_budget`` at a time, while the arm goes on under the safety filter; the path it
      finds is followed from where the arm is then. 0: each call within one step
      (``plan_budget``). Not applied with a ``max_iterations`` bound, nor to planners that
      cannot be sliced (OMPL's).
    """

    rates: tuple[float, ...] = (1.0, 0.6, 0.3, 0.0, -0.3, -0.6)
    rest_time: float = 0.1
    lead_max: float = 0.1
    stall_time: float = 1.0
    off_path: float = 0.3
    plan_sweep: float = 0.0
    nominal_sweep: float = 1.0
    detour: float = 1.0
    retry_backoff: int = 1
    step_budget: float = 0.04
    search_budget: float = 0.0

    def __post_init__(self) -> None:
        for name in ("plan_sweep", "nominal_sweep", "search_budget"):
            _set(self, name, check_non_negative(name, getattr(self, name)))
        detour = float(self.detour)
        if math.isnan(detour) or detour < 0.0:
            raise PlannerParameterError(f"detour must be >= 0 [s] (inf: any), got {self.detour!r}")
        _set(self, "detour", detour)
        rates = _times("rates", [abs(r) for r in self.rates])  # finite, non-empty
        if max(rates) > 1.0:
            raise PlannerParameterError(f"rates must lie in [-1, 1], got {self.rates!r}")
        _set(self, "rates", tuple(float(r) for r in self.rates))
        _set(self, "rest_time", check_non_negative("rest_time", self.rest_time))
        _set(self, "retry_backoff",
             int(check_positive("retry_backoff", self.retry_backoff, integer=True)))
        for name in ("lead_max", "stall_time", "off_path", "step_budget"):
            _set(self, name, check_positive(name, getattr(self, name)))


# The observation-only policy's defaults where they differ from the fields' (privileged) ones.
# Receding horizon: a plan is checked (and kept checked, against each new observation's
# reachable sets) only ``check_horizon`` ahead, since the sets grow by up to v_max per second
# and a plan free over the whole way is rare; the safety filter, sound one period ahead,
# guards each step. (These apply to the plan follower, ``follower="plan"``; the speed follower,
# the observation-only default, uses ``plan_budget``, ``max_iterations``, ``retry_steps`` and
# the margins of ``ReplanningConfig``.) A shorter ``plan_budget`` bounds a step's compute.
OBSERVATION_DEFAULTS: dict[str, Any] = {"delays": (0.0,), "slowdowns": (1.0,), "min_horizon": 0.5,
                                        "check_horizon": 2.0, "retry_steps": 2,
                                        "keep_valid_partial": True, "plan_budget": 0.04}

GROUPS: dict[str, type] = {"replanning": ReplanningConfig, "safety": SafetyConfig,
                           "evasion": EvasionConfig, "prediction": PredictionConfig,
                   "path_speed": PathSpeedConfig}


@dataclass(frozen=True)
class FollowerConfig:
    """All of the policy's options, one frozen config per concern."""

    replanning: ReplanningConfig = field(default_factory=ReplanningConfig)
    safety: SafetyConfig = field(default_factory=SafetyConfig)
    evasion: EvasionConfig = field(default_factory=EvasionConfig)
    prediction: PredictionConfig = field(default_factory=PredictionConfig)
    path_speed: PathSpeedConfig = field(default_factory=PathSpeedConfig)

    @staticmethod
    def option_names() -> tuple[str, ...]:
        """Every flat option name ``from_options`` accepts (the fields of every group)."""
        return tuple(f.name for cls in GROUPS.values() for f in fields(cls))

    @classmethod
    def from_options(cls, **options: Any) -> FollowerConfig:
        """The config with the named fields of any group set (``min_clearance=0.05``, ...)."""
        per_group: dict[str, dict[str, Any]] = {g: {} for g in GROUPS}
        owner = {f.name: g for g, c in GROUPS.items() for f in fields(c)}
        unknown = sorted(set(options) - set(owner))
        if unknown:
            raise PlannerParameterError(
                f"unknown option(s) {', '.join(map(repr, unknown))}; valid: "
                f"{', '.join(cls.option_names())}")
        for name, value in options.items():
            per_group[owner[name]][name] = value
        return cls(**{g: GROUPS[g](**per_group[g]) for g in GROUPS})
