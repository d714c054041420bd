"""Static planning runs of the paper reproduction: one planner on one seeded scenario.

Scenario ``s`` is ``redarm_gym/Avoid-v0`` reset with seed ``s``, obstacles frozen where they are
at reset (``Problem.from_env(env, frozen=True)``), as in the paper's static experiments. Each
(scenario, planner) pair runs once with the largest budget; success at a smaller budget b is
read from the same run as "a collision-free path was found before b" (``cost_history``), which
is what Fig. 7 measures, since the planners' search does not depend on the budget apart from
stopping (``tests/planners/test_benchmark.py`` checks this for the non-OMPL planners).
"""

from __future__ import annotations

import functools
import warnings
from dataclasses import asdict, dataclass

import gymnasium as gym
import numpy as np

import planners
import redarm_gym
from planners.evaluation import make_env
from planners.paths import densify
from planners.reproduction.motion_time import joint_motion_times
from trajectory import time_parameterize

CLEARANCE_RESOLUTION = 0.01  # [m] most tool sweep between two clearance samples of a path


@dataclass(frozen=True)
class StaticRun:
    """What one plan call produced (JSON-friendly)."""

    scenario_seed: int
    planner: str
    success: bool
    planning_time: float  # [s] wall clock of the whole call
    first_solution_time: float  # [s] inf if none
    cost: float  # joint-space path length (planners.path_cost), inf if none
    cost_history: list[tuple[float, float]]  # (time [s], best cost so far)
    n_collision_checks: int
    joint_motion_time: list[float]  # [s] per joint, time-optimal alone (Eq. (16) made exact)
    trajectory_duration: float  # [s] TOPP-RA time-optimal duration of the whole path, nan if none
    min_clearance: float  # [m] smallest checker clearance along the path, nan if none

    def to_dict(self) -> dict:
        return asdict(self)


@functools.lru_cache(maxsize=2)
def _env(env_id: str, env_kwargs_key: tuple) -> gym.Env:
    """One env per worker process, reused across scenarios (reset only resets state). The
    paper's scenes are v0 on purpose: gymnasium's "out of date" warning is not shown."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*is out of date", category=DeprecationWarning)
        return make_env(env_id, dict(env_kwargs_key))


@functools.lru_cache(maxsize=2)
def _warm(env_id: str, env_kwargs_key: tuple) -> None:
    """Compile the checker's and the trajectory's kernels once per worker process, unmeasured,
    so that no timed run spends its budget in the compiler (a cold numba cache takes minutes)."""
    env = _env(env_id, env_kwargs_key)
    env.reset(seed=0)
    problem = planners.Problem.from_env(env, frozen=True)
    result = planners.make("hs").plan(problem, time_budget=600.0, max_iterations=5, seed=0)
    if result.success:
        arm = env.unwrapped.arm
        time_parameterize(result.waypoints, arm.max_velocity, arm.max_acceleration)


def run_static(scenario_seed: int, planner_name: str, time_budget: float,
               planner_params: dict | None = None, env_kwargs: dict | None = None,
               env_id: str = redarm_gym.DEFAULT_ENV_ID, max_iterations: int | None = None
               ) -> StaticRun:
    """Plan once on scenario ``scenario_seed`` with planner seed = scenario seed, stopping at
    ``time_budget`` [s] or after ``max_iterations`` (if given; then the search, and so every
    field but the wall-clock times, is the same on every machine and under any load)."""
    key = tuple(sorted((env_kwargs or {}).items()))
    _warm(env_id, key)
    env = _env(env_id, key)
    env.reset(seed=scenario_seed)
    problem = planners.Problem.from_env(env, frozen=True)
    planner = planners.make(planner_name, **(planner_params or {}))
    result = planner.plan(problem, time_budget=time_budget, max_iterations=max_iterations,
                          seed=scenario_seed)
    arm = env.unwrapped.arm
    if result.success:
        motion = joint_motion_times(result.waypoints, arm.max_velocity, arm.max_acceleration)
        duration = time_parameterize(result.waypoints, arm.max_velocity,
                                     arm.max_acceleration).duration
        static = problem.frozen()
        clearance = float(np.min(static.checker.clearance(
            densify(result.waypoints, CLEARANCE_RESOLUTION), static.obstacles)))
    else:
        motion, duration, clearance = np.full(6, np.nan), float("nan"), float("nan")
    return StaticRun(
        scenario_seed=scenario_seed, planner=planner_name, success=bool(result.success),
        planning_time=float(result.planning_time),
        first_solution_time=float(result.first_solution_time), cost=float(result.cost),
        cost_history=[(float(t), float(c)) for t, c in result.cost_history],
        n_collision_checks=int(result.n_collision_checks),
        joint_motion_time=[float(x) for x in motion], trajectory_duration=float(duration),
        min_clearance=clearance,
    )
