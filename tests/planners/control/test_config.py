"""The follower's configs: frozen, validated, documented in one place, built from options."""

from __future__ import annotations

import dataclasses
import time

import pytest

import planners
from planners.control.config import (
    EvasionConfig,
    FollowerConfig,
    PathSpeedConfig,
    PredictionConfig,
    ReplanningConfig,
    SafetyConfig,
)

GROUPS = (ReplanningConfig, SafetyConfig, EvasionConfig, PredictionConfig, PathSpeedConfig)


def test_every_option_is_documented_in_its_config_class():
    for cls in GROUPS:
        for f in dataclasses.fields(cls):
            assert f"``{f.name}``" in cls.__doc__, (cls.__name__, f.name)
    assert "planners.control.config" in planners.make_policy.__doc__


def test_option_names_are_unique_across_groups():
    names = FollowerConfig.option_names()
    assert len(names) == len(set(names))
    assert set(names) == {f.name for cls in GROUPS for f in dataclasses.fields(cls)}


def test_configs_are_frozen():
    c = ReplanningConfig()
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.plan_budget = 1.0  # type: ignore[misc]


def test_from_options_normalises_and_routes():
    c = FollowerConfig.from_options(delays=[0, 2], retry_steps=2.0, escape_steps=3,
                                    evade_hold=1)
    assert c.replanning.delays == (0.0, 2.0) and isinstance(c.replanning.delays[0], float)
    assert c.replanning.retry_steps == 2 and isinstance(c.replanning.retry_steps, int)
    assert c.safety.escape_steps == 3
    assert c.evasion.evade_hold == 1.0
    assert FollowerConfig.from_options() == FollowerConfig()


def test_unknown_option_names_the_valid_ones():
    with pytest.raises(planners.PlannerParameterError, match="'nope'") as info:
        FollowerConfig.from_options(nope=1)
    assert "min_clearance" in str(info.value) and "evade_reach" in str(info.value)


@pytest.mark.parametrize(("cls", "kwargs", "match"), [
    (ReplanningConfig, {"slowdowns": (1.0, 0.9)}, "slowdowns"),
    (ReplanningConfig, {"sweep_times": "ab"}, "sweep_times"),
    (ReplanningConfig, {"retry_steps": 0}, "retry_steps"),
    (PathSpeedConfig, {"step_budget": 0.0}, "step_budget"),
    (ReplanningConfig, {"check_horizon": float("inf")}, "check_horizon"),
    (SafetyConfig, {"safety_steps": -1}, "safety_steps"),
    (EvasionConfig, {"evade_reach": (-1.0,)}, "evade_reach"),
])
def test_bad_values_raise(cls, kwargs, match):
    with pytest.raises(planners.PlannerParameterError, match=match):
        cls(**kwargs)



def test_call_budget_shares_the_step_budget_unless_iterations_bound_it():
    """A planning call gets what is left before the deadline, at most ``plan_budget``, and
    nothing with less than a quarter of ``plan_budget`` left; with ``max_iterations`` it
    always gets its whole ``plan_budget``."""
    config = ReplanningConfig(plan_budget=0.1)
    assert config.call_budget(time.perf_counter() + 1.0) == 0.1
    assert 0.025 <= config.call_budget(time.perf_counter() + 0.05) <= 0.05
    assert config.call_budget(time.perf_counter() + 0.02) is None
    assert ReplanningConfig(max_iterations=5).call_budget(time.perf_counter() - 1.0) == 0.1
