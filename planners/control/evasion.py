"""Evasion: a sub-goal plan when no plan reaches the goal.

The arm moves straight to a nearby configuration (about one of ``evade_reach`` seconds of
full-speed motion away) that stays clear while it waits there for ``evade_hold`` seconds.
Random sub-goals are scored by their worst predicted clearance while held there; the best few
are timed and checked in space-time; the first free one is the plan.
"""

from __future__ import annotations

import numpy as np

from planners.control.config import EvasionConfig
from planners.control.replanning import free_time
from planners.control.timed_plan import TimedPlan, time_path
from planners.control.world import ControlSetup, WorldState
from redarm_gym.collision import CollisionChecker

HOLD_SAMPLES = 12  # clearance samples over the holding time
TIMED_PER_REACH = 4  # best-scored sub-goals timed and checked per reach


def evasion_plan(setup: ControlSetup, state: WorldState, start: np.ndarray,
                 checker: CollisionChecker, config: EvasionConfig, rng: np.random.Generator
                 ) -> TimedPlan | None:
    """A plan from ``start`` to a sub-goal, free (by ``checker``) until ``evade_hold`` [s]
    after it arrives, or None. Draws the sub-goals from ``rng``."""
    arm, now, dt = setup.arm, state.time, setup.control_dt
    for reach_time in config.evade_reach:
        reach = arm.max_velocity * reach_time
        subs = np.clip(start + rng.uniform(-1.0, 1.0, (config.n_evade, 6)) * reach,
                       arm.lower, arm.upper)
        times = now + reach_time + np.linspace(0.0, config.evade_hold, HOLD_SAMPLES)
        clear = state.obstacles.clearance(checker, np.repeat(subs, len(times), axis=0),
                                          np.tile(times, len(subs))).reshape(len(subs), -1)
        worst = clear.min(axis=1)
        for i in np.argsort(-worst)[:TIMED_PER_REACH]:
            if worst[i] <= 0.0:
                break
            traj = time_path(np.stack([start, subs[i]]), arm)
            if traj is None:
                continue
            plan = TimedPlan.sample(traj, dt).started(now)
            horizon = traj.duration + config.evade_hold
            if free_time(plan, now, horizon, checker, state.obstacles, dt) == np.inf:
                return plan
    return None
