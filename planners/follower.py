"""``PlanFollower``: plans, times and follows a path in one env, checking it in space-time.

Per control step (``act``):

1. The current plan (a timed trajectory starting at time t0) is checked against the
   obstacles' predicted motion: its configurations at the coming control instants t_k are
   passed with their times to ``checker.in_collision(Q, obstacles, times=t_k)`` (a checker
   with ``safety_margin``, because the check is sampled). The plan is also dropped when the
   arm lags it by more than ``max_lag`` seconds of full-speed motion.
2. Without a valid plan the planner plans from the current configuration, first against the
   obstacles where they are now, then against their predicted swept volume over
   ``sweep_times`` (as static primitives). Each path is time-parameterised by
   ``trajectory.time_parameterize`` (TOPP-RA, then Ruckig jerk limits) with the arm's limits
   and checked in space-time as in 1, starting now or after holding still for one of the
   ``delays`` (letting an obstacle pass). The first free combination becomes the plan; when
   none is free the arm holds (subject to 4.) and replanning is retried ``retry_steps``
   control periods later.
3. The action is the position increment to the plan's next sample,
   (q_next - q) / (max_velocity control_dt), clipped to [-1, 1].
4. Safety filter (``planners.safety.SafetyFilter``): the env's servo (velocity ramps within
   the acceleration limits) is rolled out for the plan's action over the next period; if the
   checker predicts a clearance below ``min_clearance`` there, the plan is dropped and the
   action replaced by an evasive one. Without a plan the follower holds still while holding
   keeps ``comfortable_clearance`` over the escape horizon, and otherwise takes the evasive
   action: the candidate (hold, reversal, unit joint moves, clearance ascent, random) whose
   rollout, held for ``escape_steps`` periods then braking, keeps the largest predicted
   clearance among those safe over the next period and braking (``safety_steps``).

The follower is privileged: it reads the live env (``env.unwrapped``: q, qd, sim_time, q_goal
and the obstacles with their motion models), not only the observation.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planners.base import Planner
from planners.problem import Problem
from planners.safety import SafetyFilter
from redarm_gym.collision import CollisionChecker


@dataclass
class StepStats:
    """Wall-clock costs of the follower [s] and event counts."""

    step_times: list[float] = field(default_factory=list)
    replan_times: list[float] = field(default_factory=list)
    n_replans: int = 0
    n_failed_replans: int = 0
    n_safety_overrides: int = 0
    n_evasions: int = 0
    tracking_errors: list[float] = field(default_factory=list)  # max |q - q_ref| [rad|m]
    tool_errors: list[float] = field(default_factory=list)  # |fk(q) - fk(q_ref)| [m]


NO_MOTION = 1e-6  # [rad|m] a path whose waypoints all lie this close to its start: no motion


def time_path(waypoints: np.ndarray, arm: Any) -> Any:
    """The jerk-limited timing of ``waypoints`` (K, 6) within the arm's limits, or None.

    None when the path has no motion (every waypoint within ``NO_MOTION`` of the first: the
    arm is already there) or when ``trajectory.time_parameterize`` finds no trajectory within
    the limits (``InfeasibleTrajectoryError``). Any other error (malformed waypoints or
    limits) is a bug and propagates.
    """
    import trajectory as trj

    w = np.asarray(waypoints, dtype=np.float64)
    if np.max(np.abs(w - w[:1]), initial=0.0) <= NO_MOTION:
        return None
    try:
        return trj.time_parameterize(w, arm.max_velocity, arm.max_acceleration,
                                     max_jerk=arm.max_jerk)
    except trj.InfeasibleTrajectoryError:
        return None


class PlanFollower:
    """Executes plans of ``planner`` in one env (see module docstring)."""

    def __init__(self, planner: Planner, plan_budget: float = 0.1,
                 sweep_times: tuple[float, ...] = (0.0, 0.5, 1.0, 1.5, 2.0),
                 delays: tuple[float, ...] = (0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0),
                 check_horizon: float = 8.0, max_lag: float = 0.25,
                 safety_margin: float = 0.1, tight_margin: float = 0.03,
                 min_clearance: float = 0.03,
                 safety_steps: int = 4, n_candidates: int = 24,
                 retry_steps: int = 4, escape_steps: int = 20,
                 comfortable_clearance: float = 0.3, long_sweep: float = 6.0,
                 slowdowns: tuple[float, ...] = (1.0, 1.5, 2.5), min_horizon: float = 2.0,
                 evade_reach: tuple[float, ...] = (1.5, 3.0), evade_hold: float = 3.0,
                 n_evade: int = 64, seed: int = 0) -> None:
        self.planner = planner
        self.plan_budget = float(plan_budget)
        self.sweep_times = tuple(float(t) for t in sweep_times)
        self.delays = tuple(float(d) for d in delays)
        self.check_horizon = float(check_horizon)
        self.max_lag = float(max_lag)
        self.safety_margin = float(safety_margin)
        self.tight_margin = float(tight_margin)
        self.safety = SafetyFilter(min_clearance=min_clearance, safety_steps=safety_steps,
                                   n_candidates=n_candidates, escape_steps=escape_steps,
                                   comfortable_clearance=comfortable_clearance)
        self.retry_steps = int(retry_steps)
        self.long_sweep = float(long_sweep)
        self.slowdowns = tuple(float(x) for x in slowdowns)
        self.min_horizon = float(min_horizon)
        self.evade_reach = tuple(float(x) for x in evade_reach)
        self.evade_hold = float(evade_hold)
        self.n_evade = int(n_evade)
        self.seed = int(seed)
        self.rng = np.random.default_rng(seed)
        self.stats = StepStats()
        self._checkers: dict[float, CollisionChecker] = {}
        self.reset()

    def reset(self) -> None:
        """Forget the current plan (new episode)."""
        self.trajectory: Any = None
        self.plan_checker: CollisionChecker | None = None
        self.plan_horizon = self.check_horizon
        self.evading = False
        self.scale = 1.0
        self.t0 = 0.0
        self.q_plan_start = np.zeros(6)
        self.goal: np.ndarray | None = None
        self.last_time = -np.inf
        self.last_action = np.zeros(6)
        self.next_replan_time = -np.inf

    def _margin_checker(self, u: Any, margin: float | None = None) -> CollisionChecker:
        """A checker of the env's arm inflated by ``margin`` [m] (default safety_margin)."""
        margin = self.safety_margin if margin is None else margin
        checker = self._checkers.get(margin)
        if checker is None or checker.arm is not u.arm:
            checker = self._checkers[margin] = CollisionChecker(u.arm, margin=margin)
        return checker

    # -- one control step ------------------------------------------------------------------
    def act(self, u: Any) -> np.ndarray:
        """The action (6,) in [-1, 1] for the env whose unwrapped env is ``u``."""
        t_start = time.perf_counter()
        t = float(u.sim_time)
        if t < self.last_time or self.goal is None or not np.allclose(self.goal, u.q_goal):
            self.reset()
            self.goal = np.array(u.q_goal, dtype=np.float64)
            # Reproducible per scenario, whatever the order of the episodes.
            self.rng = np.random.default_rng(
                [self.seed, *np.frombuffer(self.goal.tobytes(), dtype=np.uint32).tolist()])
        self.last_time = t
        q = np.asarray(u.q, dtype=np.float64)
        dt = float(u.control_dt)
        if self.trajectory is not None:
            q_ref = self._reference(t)
            self.stats.tracking_errors.append(float(np.max(np.abs(q_ref - q))))
            tools = u.arm.fk(np.stack([q_ref, q]))[:, :3, 3]
            self.stats.tool_errors.append(float(np.linalg.norm(tools[0] - tools[1])))
        if self.trajectory is not None and not self._still_valid(u, q, t):
            self.trajectory = None
        partial = self.trajectory is not None and (
            self.plan_horizon < self.check_horizon or self.evading)
        if (self.trajectory is None or partial) and t >= self.next_replan_time:
            kept = self._plan_state()
            self._replan(u, q, t)
            if self.trajectory is None:  # failed: keep a partial plan, retry a little later
                if partial:
                    self._restore_plan(kept)
                self.next_replan_time = t + self.retry_steps * dt - 1e-9
        if self.trajectory is not None:
            q_next = self._reference(t + dt)
            action = np.clip((q_next - q) / (u.arm.max_velocity * dt), -1.0, 1.0)
            # The plan is valid over the horizon; the servo's motion over the next period
            # (which deviates a little from the plan) must be free as well.
            if not self.safety.is_safe(u, q, action, t):
                self.stats.n_safety_overrides += 1
                action = self.safety.fallback(u, q, t, self.last_action, self.rng)
                self.trajectory = None  # the plan led into danger: plan afresh next step
        else:
            action = self.safety.fallback(u, q, t, self.last_action, self.rng)
        self.last_action = action
        self.stats.step_times.append(time.perf_counter() - t_start)
        return action

    def _reference(self, t: float | np.ndarray) -> np.ndarray:
        """Plan configuration(s) at absolute time(s) t: the start before t0, the goal after.

        The plan runs ``scale`` times slower than its timing (scale >= 1 keeps every limit);
        interpolated linearly in the plan's samples (``_grid_q``, every control_dt / 4).
        """
        x = (np.asarray(t, dtype=np.float64) - self.t0) / (self._grid_h * self.scale)
        x = np.clip(x, 0.0, len(self._grid_q) - 1.0)
        i = np.minimum(x.astype(np.int64), len(self._grid_q) - 2)
        w = (x - i)[..., None]
        return (1.0 - w) * self._grid_q[i] + w * self._grid_q[i + 1]

    def _plan_state(self) -> tuple:
        return (self.trajectory, getattr(self, "_grid_q", None), getattr(self, "_grid_h", 1.0),
                self.t0, self.scale, self.plan_checker, self.plan_horizon)

    def _restore_plan(self, state: tuple) -> None:
        (self.trajectory, self._grid_q, self._grid_h, self.t0, self.scale, self.plan_checker,
         self.plan_horizon) = state

    def _set_plan(self, traj: Any, dt: float) -> None:
        """Adopt a timed trajectory and sample it once, every dt / 4."""
        self.trajectory = traj
        self._grid_h = dt / 4.0
        n = max(2, int(np.ceil(traj.duration / self._grid_h)) + 1)
        taus = np.minimum(np.arange(n) * self._grid_h, traj.duration)
        self._grid_q = np.asarray(traj.sample(taus).positions).reshape(n, -1)

    # -- plan checks -----------------------------------------------------------------------
    def _free_time(self, u: Any, t: float, checker: CollisionChecker, horizon: float
                   ) -> float:
        """Seconds from t until the plan's first predicted collision (inf: none in horizon)."""
        dt = float(u.control_dt)
        end = min(self.t0 + self.trajectory.duration * self.scale + 0.5, t + horizon)
        times = np.arange(t, end + 1e-9, 0.25 * dt)
        q = self._reference(times).reshape(-1, 6)
        hit = checker.in_collision(q, u.obstacles, times=times)
        return float(times[np.argmax(hit)] - t) if np.any(hit) else np.inf

    def _still_valid(self, u: Any, q: np.ndarray, t: float) -> bool:
        lag = np.max(np.abs(self._reference(t) - q) / u.arm.max_velocity)
        if lag > self.max_lag:
            return False
        return self._free_time(u, t, self.plan_checker, self.plan_horizon) == np.inf

    # -- replanning ------------------------------------------------------------------------
    def _obstacle_sets(self, u: Any, t: float) -> list[tuple]:
        """The obstacles now, swept over the first half and all of ``sweep_times``, and
        swept densely over ``long_sweep`` seconds (consecutive copies overlap)."""
        sets = []
        half = self.sweep_times[: max(1, (len(self.sweep_times) + 1) // 2)]
        for times in ((0.0,), half, self.sweep_times, None):
            shapes = []
            for o in u.obstacles:
                speed = float(getattr(o, "max_speed", 0.0))
                if speed == 0.0:
                    shapes.append(o.state_at(t))
                    continue
                if times is None:
                    shape = o.shape
                    size = shape.radius if hasattr(shape, "radius") else float(
                        np.min(shape.half_extents))
                    n = int(np.ceil(speed * self.long_sweep / size)) + 1
                    ts = np.linspace(0.0, self.long_sweep, n)
                else:
                    ts = times
                shapes.extend(o.state_at(t + float(s)) for s in ts)
            sets.append(tuple(shapes))
        return sets

    def _replan(self, u: Any, q: np.ndarray, t: float) -> None:
        """Plan, time and space-time check candidates (paths x slow-downs x delays); adopt the
        complete free one arriving first, else the one that moves free the longest (free time
        minus its delay) if that is at least ``min_horizon`` (re-planned for soon), else a
        sub-goal (``_evade``)."""
        t_start = time.perf_counter()
        self.trajectory = None
        self.stats.n_replans += 1
        arm = u.arm
        start = np.clip(q, arm.lower, arm.upper)
        checkers = (self._margin_checker(u), self._margin_checker(u, self.tight_margin))
        best: tuple | None = None  # partial: (moving free time, traj, t0, scale, checker)
        full: tuple | None = None  # complete: (arrival time, traj, t0, scale, checker)
        self.evading = False
        done = False
        for checker in checkers:
            for obstacles in self._obstacle_sets(u, t):
                problem = Problem(arm.lower, arm.upper, start, u.q_goal, checker, obstacles, t)
                seed = int(self.rng.integers(2**31))
                result = self.planner.plan(problem, time_budget=self.plan_budget, seed=seed)
                if not result.success:
                    continue
                traj = time_path(result.waypoints, arm)
                if traj is None:
                    continue
                self._set_plan(traj, float(u.control_dt))
                for scale in self.slowdowns:
                    for delay in self.delays:
                        self.t0, self.scale = t + delay, scale
                        free = self._free_time(u, t, checker, self.check_horizon)
                        if free == np.inf:  # complete: rank by arrival time
                            arrival = delay + traj.duration * scale
                            if full is None or arrival < full[0]:
                                full = (arrival, traj, self.t0, scale, checker)
                            break  # longer delays only arrive later
                        moving = free - delay  # waiting longer must not look better
                        if best is None or moving > best[0]:
                            best = (moving, traj, self.t0, scale, checker)
                if full is not None and full[2] == t and full[3] == self.slowdowns[0]:
                    done = True  # this path runs free right away at full speed
                    break
            if done:
                break
        if full is not None:
            best = (np.inf, *full[1:])
        self.trajectory = None
        if best is not None and best[0] >= self.min_horizon:
            free, traj, self.t0, self.scale, self.plan_checker = best
            self._set_plan(traj, float(u.control_dt))
            self.plan_horizon = (self.check_horizon if free == np.inf
                                 else 0.8 * (free + self.t0 - t))
            if free < np.inf:  # partial plan: look for a complete one again soon
                self.next_replan_time = t + self.retry_steps * float(u.control_dt) - 1e-9
        elif not self._evade(u, start, t, checkers[-1]):
            self.stats.n_failed_replans += 1
        self.stats.replan_times.append(time.perf_counter() - t_start)

    def _evade(self, u: Any, q: np.ndarray, t: float, checker: CollisionChecker) -> bool:
        """Sub-goal when no plan reaches the goal: move straight to a nearby configuration
        (reachable in about one of ``evade_reach`` s) that stays clear while the arm waits
        there for ``evade_hold`` s.

        Candidates are scored by their worst clearance while held there; the best few are
        timed and space-time checked. The result is a partial plan, so the goal is re-planned
        for again after ``retry_steps``.
        """
        arm, dt = u.arm, float(u.control_dt)
        for reach_time in self.evade_reach:
            reach = arm.max_velocity * reach_time
            subs = np.clip(q + self.rng.uniform(-1.0, 1.0, (self.n_evade, 6)) * reach,
                           arm.lower, arm.upper)
            times = t + reach_time + np.linspace(0.0, self.evade_hold, 12)
            clear = checker.clearance(np.repeat(subs, len(times), axis=0), u.obstacles,
                                      times=np.tile(times, len(subs))).reshape(len(subs), -1)
            score = clear.min(axis=1)
            for i in np.argsort(-score)[:4]:
                if score[i] <= 0.0:
                    break
                traj = time_path(np.stack([q, subs[i]]), arm)
                if traj is None:
                    continue
                self._set_plan(traj, dt)
                self.t0, self.scale = t, 1.0
                free = self._free_time(u, t, checker, traj.duration + self.evade_hold)
                if free == np.inf:
                    self.plan_checker = checker
                    self.plan_horizon = traj.duration + self.evade_hold
                    self.stats.n_evasions += 1
                    self.evading = True
                    self.next_replan_time = t + self.retry_steps * dt - 1e-9
                    return True
        self.trajectory = None
        return False
