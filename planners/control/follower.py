"""``PlanFollower``: plans, times and follows a path in one env, checking it in space-time.

Per control step (``act``), given the ``WorldState``:

1. The current plan (a ``TimedPlan``) is checked against the obstacles' predicted motion at
   the coming instants (``replanning.free_time``, with a checker of the arm inflated by
   ``safety_margin`` because the check is sampled). It is dropped when it is predicted to
   collide within its horizon, or when the arm lags it by more than ``max_lag`` seconds of
   full-speed motion.
2. Without a valid plan, or with a partial one (free only part of the way, or an evasion),
   the planner plans from the current configuration (``replanning.search``): against the
   obstacles where they are now, then against their predicted swept volumes; each path is
   time-parameterised (TOPP-RA, then Ruckig jerk limits) and scored at every slow-down and
   starting delay. The complete candidate arriving first becomes the plan; else the partial
   one moving free the longest, if it offers ``min_horizon``; else an evasion sub-goal
   (``evasion.evasion_plan``). A failed or partial plan is re-planned ``retry_steps`` control
   periods later (a failed replan keeps the partial plan it replaces; with
   ``keep_valid_partial`` only a complete plan, or a partial one checked free over a longer
   horizon, replaces a still-valid partial one).
3. The action is the one whose servo command moves towards the plan's next sample
   (``redarm_gym.envs.servo.action_for_target``).
4. The safety filter (``safety.SafetyFilter``) rolls the env's servo out for that action; if
   it predicts a clearance below ``min_clearance`` over the next period, the plan is dropped
   and the action replaced by an evasive one. Without a plan the fallback action is taken.

The options are ``planners.control.config.FollowerConfig``'s; ``between_substeps`` is the
safety filter's (``SafetyFilter``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planners.base import Planner
from planners.control.config import FollowerConfig
from planners.control.evasion import evasion_plan
from planners.control.replanning import free_time, search
from planners.control.safety import SafetyFilter
from planners.control.timed_plan import TimedPlan
from planners.control.world import ControlSetup, WorldState
from redarm_gym.collision import CollisionChecker
from redarm_gym.envs.servo import action_for_target


@dataclass
class StepStats:
    """Wall-clock costs of the follower [s] and event counts."""

    step_times: list[float] = field(default_factory=list)
    replan_times: list[float] = field(default_factory=list)  # per step that planned
    search_steps: list[int] = field(default_factory=list)  # steps of each sliced search
    n_replans: int = 0
    n_failed_replans: int = 0
    n_safety_overrides: int = 0
    n_evasions: int = 0
    unguarded_times: list[float] = field(default_factory=list)  # [s] of steps no check passed
    tracking_errors: list[float] = field(default_factory=list)  # max |q - q_ref| [rad|m]
    tool_errors: list[float] = field(default_factory=list)  # |fk(q) - fk(q_ref)| [m]


@dataclass(frozen=True)
class ActivePlan:
    """The plan being followed, the checker it was accepted with, how far ahead [s] it is kept
    checked, and whether it is an evasion (towards a sub-goal, not the goal)."""

    plan: TimedPlan
    checker: CollisionChecker
    horizon: float
    evading: bool = False


class FollowerBase:
    """What every follower holds: the planner, the env's setup, the options, a seed, the safety
    filter, step statistics, and a random generator reseeded per scenario."""

    def __init__(self, planner: Planner, setup: ControlSetup,
                 config: FollowerConfig | None = None, seed: int = 0,
                 between_substeps: bool = False) -> None:
        self.planner = planner
        self.setup = setup
        self.config = FollowerConfig() if config is None else config
        self.seed = int(seed)
        self.between_substeps = bool(between_substeps)
        self.safety = SafetyFilter(setup, self.config.safety, between_substeps)
        self.stats = StepStats()
        self.rng = np.random.default_rng(seed)

    def reset(self) -> None:
        """Forget the episode."""

    def _new_episode(self, state: WorldState) -> None:
        self.reset()
        self.goal = state.q_goal.copy()
        # Reproducible per scenario, whatever the order of the episodes.
        self.rng = np.random.default_rng(
            [self.seed, *np.frombuffer(self.goal.tobytes(), dtype=np.uint32).tolist()])


class PlanFollower(FollowerBase):
    """Executes plans of ``planner`` in one env (see module docstring)."""

    def __init__(self, planner: Planner, setup: ControlSetup,
                 config: FollowerConfig | None = None, seed: int = 0,
                 between_substeps: bool = False) -> None:
        super().__init__(planner, setup, config, seed, between_substeps)
        rep = self.config.replanning
        self.checkers = (CollisionChecker(setup.arm, margin=rep.safety_margin),
                         CollisionChecker(setup.arm, margin=rep.tight_margin))
        self.active: ActivePlan | None = None
        self.goal: np.ndarray | None = None
        self.last_time = -np.inf
        self.last_action = np.zeros(6)
        self.next_replan_time = -np.inf

    def reset(self) -> None:
        """Forget the current plan (new episode)."""
        self.active = None
        self.goal = None
        self.last_time = -np.inf
        self.last_action = np.zeros(6)
        self.next_replan_time = -np.inf

    @property
    def trajectory(self) -> Any:
        """The trajectory being followed (a ``trajectory`` package trajectory) or None."""
        return None if self.active is None else self.active.plan.trajectory

    # -- one control step ------------------------------------------------------------------
    def act(self, state: WorldState) -> np.ndarray:
        """The action (6,) in [-1, 1] for ``state``."""
        t_start = time.perf_counter()
        t, q, dt = state.time, state.q, self.setup.control_dt
        if t < self.last_time or self.goal is None or not np.allclose(self.goal, state.q_goal):
            self._new_episode(state)
        self.last_time = t
        rep = self.config.replanning
        if self.active is not None:
            self._record_tracking(self.active.plan.reference(t), q)
            if not self._still_valid(self.active, state):
                self.active = None
        partial = self.active is not None and self._is_partial(self.active)
        if (self.active is None or partial) and t >= self.next_replan_time:
            kept = self.active
            self.active = self._replan(state)
            if self.active is None:  # failed: keep a partial plan, retry a little later
                if partial:
                    self.active = kept
                self.next_replan_time = t + rep.retry_steps * dt - 1e-9
            elif (partial and rep.keep_valid_partial and self._is_partial(self.active)
                  and self.active.horizon <= kept.horizon):
                self.active = kept  # a valid partial plan stays unless a better one is found
        if self.active is not None:
            q_next = self.active.plan.reference(t + dt)
            action = action_for_target(q_next, q, dt, self.setup.arm.max_velocity)
            # The plan is valid over the horizon; the servo's motion over the next period
            # (which deviates a little from the plan) must be free as well.
            if not self.safety.is_safe(state, action):
                self.stats.n_safety_overrides += 1
                action = self.safety.fallback(state, self.last_action, self.rng)
                self.active = None  # the plan led into danger: plan afresh next step
        else:
            action = self.safety.fallback(state, self.last_action, self.rng)
        self.last_action = action
        self.stats.step_times.append(time.perf_counter() - t_start)
        return action

    def _is_partial(self, active: ActivePlan) -> bool:
        return active.horizon < self.config.replanning.check_horizon or active.evading

    def _record_tracking(self, q_ref: np.ndarray, q: np.ndarray) -> None:
        self.stats.tracking_errors.append(float(np.max(np.abs(q_ref - q))))
        tools = self.setup.arm.fk(np.stack([q_ref, q]))[:, :3, 3]
        self.stats.tool_errors.append(float(np.linalg.norm(tools[0] - tools[1])))

    def _still_valid(self, active: ActivePlan, state: WorldState) -> bool:
        arm = self.setup.arm
        lag = np.max(np.abs(active.plan.reference(state.time) - state.q) / arm.max_velocity)
        if lag > self.config.replanning.max_lag:
            return False
        return free_time(active.plan, state.time, active.horizon, active.checker,
                         state.obstacles, self.setup.control_dt) == np.inf

    # -- replanning ------------------------------------------------------------------------
    def _replan(self, state: WorldState) -> ActivePlan | None:
        """A plan to the goal (complete, or partial if it moves free ``min_horizon``), else an
        evasion, else None."""
        t_start = time.perf_counter()
        self.stats.n_replans += 1
        rep, arm, t = self.config.replanning, self.setup.arm, state.time
        start = np.clip(state.q, arm.lower, arm.upper)
        full, best = search(self.planner, self.setup, state, start, self.checkers, rep,
                            self.rng)
        retry_time = t + rep.retry_steps * self.setup.control_dt - 1e-9
        chosen: ActivePlan | None = None
        if full is not None:
            chosen = ActivePlan(full.plan, full.checker, rep.check_horizon)
        elif best is not None and best.moving_free >= rep.min_horizon:
            # partial: kept while it is free, re-planned for a complete one soon
            horizon = 0.8 * (best.moving_free + best.plan.t0 - t)
            chosen = ActivePlan(best.plan, best.checker, horizon)
            self.next_replan_time = retry_time
        else:
            checker = self.checkers[-1]
            plan = evasion_plan(self.setup, state, start, checker, self.config.evasion,
                                self.rng)
            if plan is not None:
                self.stats.n_evasions += 1
                chosen = ActivePlan(plan, checker,
                                    plan.trajectory.duration + self.config.evasion.evade_hold,
                                    evading=True)
                self.next_replan_time = retry_time
            else:
                self.stats.n_failed_replans += 1
        self.stats.replan_times.append(time.perf_counter() - t_start)
        return chosen
