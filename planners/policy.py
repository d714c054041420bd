"""``make_policy``: a planner as an SB3-style policy (``predict``) for ``evaluate_policy``.

The scripted policy is privileged: it reads the live env(s) through ``env.unwrapped`` (the
obstacles' motion models, q, sim_time, q_goal), not only the observation; see
``planners.follower`` for what it does each step.
"""

from __future__ import annotations

import inspect
from typing import Any

import numpy as np

from planners.errors import PlannerParameterError
from planners.follower import PlanFollower
from planners.registry import make


def _unwrapped_envs(env: Any) -> list[Any]:
    """The unwrapped env(s) behind a gymnasium env or an SB3 VecEnv."""
    if hasattr(env, "envs"):  # DummyVecEnv (SubprocVecEnv has no live envs to read)
        return [e.unwrapped for e in env.envs]
    if hasattr(env, "num_envs") and not hasattr(env, "unwrapped"):
        raise PlannerParameterError("the scripted policy needs in-process envs (DummyVecEnv)")
    return [env.unwrapped]


# PlanFollower's keyword options (plan_budget and seed are make_policy's own).
FOLLOWER_OPTIONS: tuple[str, ...] = tuple(
    name for name in inspect.signature(PlanFollower).parameters
    if name not in ("planner", "plan_budget", "seed"))


class ScriptedPolicy:
    """SB3-style policy: ``predict(observation, state, episode_start, deterministic)``."""

    def __init__(self, name: str, env: Any, plan_budget: float = 0.1, seed: int = 0,
                 planner_params: dict | None = None, **follower_params: Any) -> None:
        self.name = name
        self.env = env
        unknown = sorted(set(follower_params) - set(FOLLOWER_OPTIONS))
        if unknown:
            raise PlannerParameterError(
                f"unknown option(s) {', '.join(map(repr, unknown))} for make_policy; valid: "
                f"plan_budget, seed, planner_params, {', '.join(FOLLOWER_OPTIONS)}")
        # The unwrapped envs, read once: the followers read their live state every step.
        self._envs = _unwrapped_envs(env)
        planner = make(name, **(planner_params or {}))
        self.followers = [PlanFollower(planner, plan_budget=plan_budget, seed=seed + i,
                                       **follower_params) for i in range(len(self._envs))]

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """Actions for one observation or a batch of ``n_envs`` (from a VecEnv).

        The observation only decides the batch shape; the actions come from the live env(s).
        """
        first = observation["observation"] if isinstance(observation, dict) else observation
        first = np.asarray(first)
        batched = first.ndim == 2
        n = first.shape[0] if batched else 1
        envs = self._envs
        if n != len(envs):
            raise PlannerParameterError(
                f"got {n} observations for {len(envs)} env(s); pass the same (Vec)Env to "
                "make_policy and evaluate_policy")
        if episode_start is not None:
            for f, start in zip(self.followers, np.atleast_1d(episode_start), strict=True):
                if start:
                    f.reset()
        actions = np.stack([f.act(u) for f, u in zip(self.followers, envs, strict=True)])
        actions = actions.astype(np.float32)
        return (actions if batched else actions[0]), state

    @property
    def stats(self) -> list:
        """Per-env ``StepStats`` (step and replanning times, replans, safety overrides)."""
        return [f.stats for f in self.followers]


def make_policy(name: str, env: Any, **params: Any) -> ScriptedPolicy:
    """The scripted policy of planner ``name`` on ``env`` (gymnasium env or DummyVecEnv).

    ``params``: ``plan_budget`` [s] (per planning call), ``seed``, ``planner_params`` (dict for
    ``make``) and the ``PlanFollower`` options (``FOLLOWER_OPTIONS``; see its module docstring):
    ``sweep_times``, ``delays``, ``check_horizon``, ``max_lag``, ``safety_margin``,
    ``tight_margin``, ``min_clearance``, ``safety_steps``, ``n_candidates``, ``retry_steps``,
    ``escape_steps``, ``comfortable_clearance``, ``long_sweep``, ``slowdowns``,
    ``min_horizon``, ``evade_reach``, ``evade_hold``, ``n_evade``. Any other option raises
    ``PlannerParameterError`` listing the valid ones.
    """
    return ScriptedPolicy(name, env, **params)
