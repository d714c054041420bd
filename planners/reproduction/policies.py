"""Policies by name: a scripted planner name, ``"straight-line"`` (the naive baseline) or
``"sb3:PATH"`` for a saved SB3 model."""

from __future__ import annotations

from typing import Any

import gymnasium as gym

import planners
from planners.control import StraightLinePolicy
from planners.errors import PlannerParameterError
from planners.evaluation import Policy

STRAIGHT_LINE = "straight-line"  # the straight joint-space line to the goal at full speed


def make_any_policy(spec: str, env: gym.Env, **params: Any) -> Policy:
    """A scripted policy by planner name (``planners.make_policy(spec, env, **params)``),
    ``"straight-line"`` (``planners.control.StraightLinePolicy(env, **params)``) or a learned
    one as ``"sb3:PATH"`` (``planners.rl.load_sb3_policy``; its one parameter is
    ``other_tiers``: also on a v1 tier it was not trained on, see ``planners.rl.tier_transfer``)."""
    if spec == STRAIGHT_LINE:
        try:
            return StraightLinePolicy(env, **params)
        except TypeError as err:
            raise PlannerParameterError(f"bad parameters for {spec}: {err}") from err
    if spec.startswith("sb3:"):
        if set(params) - {"other_tiers"}:
            raise ValueError(f"sb3 policies take only other_tiers, got {sorted(params)}")
        # SB3 and torch are the optional `rl` extra: imported only when an agent is asked for
        from planners.rl.policy import load_sb3_policy

        return load_sb3_policy(spec[4:], env, other_tiers=bool(params.get("other_tiers")))
    return planners.make_policy(spec, env, **params)
