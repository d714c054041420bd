"""``make_policy``: a planner as an SB3-style policy (``predict``), one follower per env.

Observation-only (the default): each ``predict(observation)`` uses the observation and what
was read once at construction: the arm model, the control period and servo substeps, the
action mode (``ControlSetup``) and the obstacle bounds of the env's tier
(``env.unwrapped.tier``: ``obstacle_max_speed`` [m/s], ``obstacle_max_acceleration``
[m/s^2]). ``Observer`` decodes the observation; the obstacles' future is the reachable set of
each observed obstacle under those bounds (``planners.control.prediction.ReachableSets``).

What is guaranteed, under these assumptions: every obstacle's motion since the observation
kept its speed <= ``obstacle_max_speed`` and its acceleration <= ``obstacle_max_acceleration``,
starting from the observed position and velocity (within ``observation_tolerance``); the
env's servo moves the arm as ``redarm_gym.envs.servo`` says from the observed joint state
(exact up to the observation's float32 precision); the obstacles' observed entries are inside
the observation's bounds. Clearance means: every point of the arm keeps at least
``min_clearance`` from every such obstacle and from the floor at every instant, and from
itself at the servo's substep instants.

- The speed follower (default): an action on the path is accepted only when the servo's motion
  for it over the next period, then braking to rest and resting ``rest_time``, keeps
  clearance; so while the arm moves along its path it can always still brake to rest clear
  (passive safety: a resting arm can be reached by an obstacle within the bounds).
- The plan follower: an accepted plan action keeps clearance over the next period only (a
  later step may find no safe action).
- Either one's evasive action (``fallback``) keeps clearance over the next period and a few
  braking periods when one of its candidates is predicted to; when none is, the candidate with
  the largest predicted clearance is taken and nothing is guaranteed (an obstacle within the
  bounds can reach the arm whatever it does). With both bounds infinite nothing is predicted
  beyond the observation: every check fails and the arm takes the fallback.

``privileged=True``: the oracle. Each step reads the live env(s) through ``env.unwrapped`` (q,
qd, sim_time, q_goal and the obstacles' motion models: their true future) instead of the
observation; its figures are the upper bound of the observation-only policy's.

What the policy does each step: ``planners.control.speed_follower`` (observation-only
default) or ``planners.control.follower`` (privileged default); ``follower=`` picks either.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from planners.control.config import OBSERVATION_DEFAULTS, FollowerConfig
from planners.control.follower import PlanFollower, StepStats
from planners.control.observer import Observer, boxes_axis_aligned, tier_bounds
from planners.control.speed_follower import SpeedFollower
from planners.control.world import ControlSetup, privileged_state
from planners.errors import PlannerParameterError
from planners.registry import make

POLICY_OPTIONS: tuple[str, ...] = ("privileged", "seed", "planner_params", "follower")
FOLLOWERS = {"speed": SpeedFollower, "plan": PlanFollower}


def _envs(env: Any) -> list[Any]:
    """The env(s) behind a gymnasium env or an SB3 VecEnv."""
    if hasattr(env, "envs"):  # DummyVecEnv (SubprocVecEnv has no live envs to read)
        return list(env.envs)
    if hasattr(env, "num_envs") and not hasattr(env, "unwrapped"):
        raise PlannerParameterError("the scripted policy needs in-process envs (DummyVecEnv)")
    return [env]


def _row(observation: Any, i: int, batched: bool) -> Any:
    if not batched:
        return observation
    return {k: np.asarray(v)[i] for k, v in observation.items()}


class ScriptedPolicy:
    """SB3-style policy: ``predict(observation, state, episode_start, deterministic)``."""

    def __init__(self, name: str, env: Any, privileged: bool = False, seed: int = 0,
                 planner_params: dict | None = None, follower: str | None = None,
                 **options: Any) -> None:
        self.name = name
        self.privileged = bool(privileged)
        kind = ("plan" if self.privileged else "speed") if follower is None else follower
        if kind not in FOLLOWERS:
            raise PlannerParameterError(
                f"follower must be one of {sorted(FOLLOWERS)} (or None), got {follower!r}")
        self.follower_kind = kind
        self.last_worlds: list = []  # the WorldState of each env at the last predict
        unknown = sorted(set(options) - set(FollowerConfig.option_names()))
        if unknown:
            raise PlannerParameterError(
                f"unknown option(s) {', '.join(map(repr, unknown))} for make_policy; valid: "
                f"{', '.join((*POLICY_OPTIONS, *FollowerConfig.option_names()))}")
        defaults = {} if self.privileged else OBSERVATION_DEFAULTS
        self.config = FollowerConfig.from_options(**{**defaults, **options})
        envs = _envs(env)
        planner = make(name, **(planner_params or {}))
        setups = [ControlSetup.from_env(e) for e in envs]
        self.followers = [FOLLOWERS[kind](planner, s, self.config, seed=seed + i,
                                          between_substeps=not self.privileged)
                          for i, s in enumerate(setups)]
        # privileged: the live envs, read every step; else observers built from them once
        self._live = envs if self.privileged else []
        self.observers = [] if self.privileged else [
            Observer(s, tier_bounds(e, self.config.prediction), self.config.prediction,
                     boxes_axis_aligned(e))
            for s, e in zip(setups, envs, strict=True)]

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """Actions for one observation or a batch of ``n_envs`` (from a VecEnv)."""
        first = observation["observation"] if isinstance(observation, dict) else observation
        first = np.asarray(first)
        batched = first.ndim == 2
        n = first.shape[0] if batched else 1
        if n != len(self.followers):
            raise PlannerParameterError(
                f"got {n} observations for {len(self.followers)} env(s); pass the same (Vec)Env "
                "to make_policy and evaluate_policy")
        starts = (np.zeros(n, dtype=bool) if episode_start is None
                  else np.broadcast_to(np.asarray(episode_start, dtype=bool), (n,)))
        actions, self.last_worlds = [], []
        for i, follower in enumerate(self.followers):
            if starts[i]:
                follower.reset()
            if self.privileged:
                world = privileged_state(self._live[i])
            else:
                world = self.observers[i].observe(_row(observation, i, batched), starts[i])
            self.last_worlds.append(world)
            actions.append(follower.act(world))
        out = np.stack(actions).astype(np.float32)
        return (out if batched else out[0]), state

    def beliefs(self, horizon: float, env_index: int = 0) -> list[tuple[np.ndarray, float]]:
        """What the policy believed at its last ``predict``: for each observed obstacle, a ball
        (centre [m], radius [m]) covering where it can be within ``horizon`` [s] (empty when
        privileged: the oracle knows the future, it predicts nothing)."""
        if self.privileged or not self.last_worlds:
            return []
        sets = self.last_worlds[env_index].obstacles
        centers, growth = sets.reach(0.0, float(horizon))
        half = np.where(sets.is_box[:, None], sets.half_extents, 0.0)
        radii = np.where(sets.is_box, np.linalg.norm(half, axis=1), sets.radii) + growth
        return [(c, float(r)) for c, r in zip(centers, radii, strict=True)]

    @property
    def stats(self) -> list[StepStats]:
        """Per-env ``StepStats`` (step and replanning times, replans, safety overrides)."""
        return [f.stats for f in self.followers]


def make_policy(name: str, env: Any, **options: Any) -> ScriptedPolicy:
    """The scripted policy of planner ``name`` on ``env`` (gymnasium env or DummyVecEnv).

    Observation-only unless ``privileged=True`` (the oracle); see the module docstring for what
    each reads and what the safety filter guarantees. ``options``: ``privileged``, ``seed``
    (of the follower's random choices; env i of a VecEnv gets seed + i), ``planner_params``
    (dict of keywords for ``planners.make``), and any field of the policy's configs,
    documented in ``planners.control.config`` (``ReplanningConfig``: ``plan_budget``,
    ``max_iterations``, ...; ``SafetyConfig``; ``EvasionConfig``; ``PredictionConfig``;
    ``PathSpeedConfig``), and ``follower``: ``"speed"`` (``SpeedFollower``: one path, its
    speed checked every step; the observation-only default) or ``"plan"``
    (``PlanFollower``: timed plans checked in space-time; the privileged default). Any other
    option raises ``PlannerParameterError`` listing the valid ones.
    """
    return ScriptedPolicy(name, env, **options)
