"""``make_policy``: a planner as an SB3-style policy (``predict``), one ``PlanFollower`` per env.

The policy reads the live env(s) through ``env.unwrapped`` each step (``privileged_state``:
q, qd, sim_time, q_goal and the obstacles' motion models), not only the observation; see
``planners.control.follower`` for what it does each step.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from planners.control.config import FollowerConfig
from planners.control.follower import PlanFollower, StepStats
from planners.control.world import ControlSetup, privileged_state
from planners.errors import PlannerParameterError
from planners.registry import make

POLICY_OPTIONS: tuple[str, ...] = ("seed", "planner_params")  # make_policy's own options


def _envs(env: Any) -> list[Any]:
    """The env(s) behind a gymnasium env or an SB3 VecEnv."""
    if hasattr(env, "envs"):  # DummyVecEnv (SubprocVecEnv has no live envs to read)
        return list(env.envs)
    if hasattr(env, "num_envs") and not hasattr(env, "unwrapped"):
        raise PlannerParameterError("the scripted policy needs in-process envs (DummyVecEnv)")
    return [env]


class ScriptedPolicy:
    """SB3-style policy: ``predict(observation, state, episode_start, deterministic)``."""

    def __init__(self, name: str, env: Any, seed: int = 0, planner_params: dict | None = None,
                 **options: Any) -> None:
        self.name = name
        self.env = env
        unknown = sorted(set(options) - set(FollowerConfig.option_names()))
        if unknown:
            raise PlannerParameterError(
                f"unknown option(s) {', '.join(map(repr, unknown))} for make_policy; valid: "
                f"{', '.join((*POLICY_OPTIONS, *FollowerConfig.option_names()))}")
        self.config = FollowerConfig.from_options(**options)
        self._envs = _envs(env)
        planner = make(name, **(planner_params or {}))
        self.followers = [PlanFollower(planner, ControlSetup.from_env(e), self.config,
                                       seed=seed + i) for i, e in enumerate(self._envs)]

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """Actions for one observation or a batch of ``n_envs`` (from a VecEnv).

        The observation only decides the batch shape; the actions come from the live env(s).
        """
        first = observation["observation"] if isinstance(observation, dict) else observation
        first = np.asarray(first)
        batched = first.ndim == 2
        n = first.shape[0] if batched else 1
        if n != len(self._envs):
            raise PlannerParameterError(
                f"got {n} observations for {len(self._envs)} env(s); pass the same (Vec)Env to "
                "make_policy and evaluate_policy")
        if episode_start is not None:
            for f, start in zip(self.followers, np.atleast_1d(episode_start), strict=True):
                if start:
                    f.reset()
        actions = np.stack([f.act(privileged_state(e))
                            for f, e in zip(self.followers, self._envs, strict=True)])
        actions = actions.astype(np.float32)
        return (actions if batched else actions[0]), state

    @property
    def stats(self) -> list[StepStats]:
        """Per-env ``StepStats`` (step and replanning times, replans, safety overrides)."""
        return [f.stats for f in self.followers]


def make_policy(name: str, env: Any, **options: Any) -> ScriptedPolicy:
    """The scripted policy of planner ``name`` on ``env`` (gymnasium env or DummyVecEnv).

    ``options``: ``seed`` (of the follower's random choices; env i of a VecEnv gets seed + i),
    ``planner_params`` (dict of keywords for ``planners.make``), and any field of the
    follower's configs, documented in ``planners.control.config`` (``ReplanningConfig``:
    ``plan_budget``, ``max_iterations``, ...; ``SafetyConfig``; ``EvasionConfig``). Any other
    option raises ``PlannerParameterError`` listing the valid ones.
    """
    return ScriptedPolicy(name, env, **options)
