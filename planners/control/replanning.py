"""Replanning: plan paths against obstacle sets, time them, score their timings in space-time.

A path planned by a geometric planner is timed once (``TimedPlan``) and then tried at each
slow-down and starting delay; ``score`` checks one timing against the obstacles' predicted
motion (a pure function of the candidate); ``search`` keeps the complete candidate arriving
first and the partial one that moves free the longest.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from planners.base import Planner
from planners.control.config import ReplanningConfig
from planners.control.timed_plan import TimedPlan, time_path
from planners.control.world import ControlSetup, Obstacles, WorldState
from planners.problem import Problem
from redarm_gym.collision import CollisionChecker

CHECKS_PER_PERIOD = 4  # space-time samples per control period
ARRIVAL_SLACK = 0.5  # [s] checked after a plan arrives (the arm stays at its goal)


def free_time(plan: TimedPlan, now: float, horizon: float, checker: CollisionChecker,
              obstacles: Obstacles, control_dt: float) -> float:
    """Seconds from ``now`` until ``plan``'s first predicted collision (inf: none within
    ``horizon`` [s] or until ``ARRIVAL_SLACK`` after it arrives), checked every control_dt /
    ``CHECKS_PER_PERIOD``."""
    end = min(plan.end_time + ARRIVAL_SLACK, now + horizon)
    times = np.arange(now, end + 1e-9, control_dt / CHECKS_PER_PERIOD)
    q = plan.reference(times).reshape(-1, 6)
    first = obstacles.first_collision(checker, q, times)
    return np.inf if first is None else float(times[first] - now)


class Candidate(NamedTuple):
    """One timing of a planned path: started after ``delay`` [s], first predicted collision
    ``free`` [s] from now (inf: complete), checked with ``checker``."""

    plan: TimedPlan
    checker: CollisionChecker
    delay: float
    free: float

    @property
    def complete(self) -> bool:
        """No predicted collision before the plan arrives."""
        return self.free == np.inf

    @property
    def arrival(self) -> float:
        """[s] from now until the plan arrives."""
        return self.delay + self.plan.trajectory.duration * self.plan.scale

    @property
    def moving_free(self) -> float:
        """[s] of collision-free motion it offers (waiting longer must not look better)."""
        return self.free - self.delay


def score(plan: TimedPlan, delay: float, scale: float, now: float, checker: CollisionChecker,
          state: WorldState, config: ReplanningConfig, control_dt: float) -> Candidate:
    """``plan`` started ``delay`` [s] from ``now`` and run ``scale`` times slower, checked
    over ``check_horizon``."""
    timed = plan.started(now + delay, scale)
    free = free_time(timed, now, config.check_horizon, checker, state.obstacles, control_dt)
    return Candidate(timed, checker, delay, free)


def obstacle_sets(obstacles: Obstacles, now: float, config: ReplanningConfig) -> list[tuple]:
    """Static obstacle sets to plan against: the obstacles at ``now``, swept over the first
    half of ``sweep_times`` and over all of them, and swept densely over ``long_sweep`` [s]
    (consecutive copies overlap)."""
    sweep = config.sweep_times
    half = sweep[: max(1, (len(sweep) + 1) // 2)]
    return [obstacles.snapshots(now, (0.0,)), obstacles.snapshots(now, half),
            obstacles.snapshots(now, sweep), obstacles.dense_sweep(now, config.long_sweep)]


def search(planner: Planner, setup: ControlSetup, state: WorldState, start: np.ndarray,
           checkers: Sequence[CollisionChecker], config: ReplanningConfig,
           rng: np.random.Generator) -> tuple[Candidate | None, Candidate | None]:
    """The complete candidate arriving first and the partial one moving free the longest.

    Paths are planned for each checker and obstacle set in turn (one seed from ``rng`` per
    planning call), each timed and scored at every slow-down x delay; the search stops early
    once a path runs free right away at full speed.
    """
    arm, now, dt = setup.arm, state.time, setup.control_dt
    full: Candidate | None = None
    best: Candidate | None = None
    for checker in checkers:
        for obstacles in obstacle_sets(state.obstacles, now, config):
            problem = Problem(arm.lower, arm.upper, start, state.q_goal, checker, obstacles,
                              now)
            seed = int(rng.integers(2**31))
            result = planner.plan(problem, time_budget=config.plan_budget,
                                  max_iterations=config.max_iterations, seed=seed)
            if not result.success:
                continue
            traj = time_path(result.waypoints, arm)
            if traj is None:
                continue
            plan = TimedPlan.sample(traj, dt)
            for scale in config.slowdowns:
                for delay in config.delays:
                    cand = score(plan, delay, scale, now, checker, state, config, dt)
                    if cand.complete:
                        if full is None or cand.arrival < full.arrival:
                            full = cand
                        break  # longer delays only arrive later
                    if best is None or cand.moving_free > best.moving_free:
                        best = cand
            if full is not None and full.plan.t0 == now and full.plan.scale == config.slowdowns[0]:
                return full, best  # this path runs free right away at full speed
    return full, best
