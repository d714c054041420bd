"""The agent ``redarm bench`` runs: a plain SB3 file, labelled by the memoryless expert."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3", reason="needs the rl extra (stable-baselines3)")

from stable_baselines3 import SAC

import redarm_gym
from planners.rl.clearance import ClearanceFeatures
from planners.rl.digest import check_digest
from planners.rl.policy import load_sb3_policy
from planners.rl.shipped import (
    MEMORYLESS_DAGGER_MODEL,
    curve_path,
    shipped_agent_policy,
    shipped_agents,
)


def test_the_bench_runs_the_memoryless_dagger_agent() -> None:
    assert shipped_agent_policy() == f"sb3:{MEMORYLESS_DAGGER_MODEL}"
    assert shipped_agents()["memoryless_dagger"] == MEMORYLESS_DAGGER_MODEL
    assert check_digest(MEMORYLESS_DAGGER_MODEL) is True
    meta = json.loads(MEMORYLESS_DAGGER_MODEL.with_suffix(".json").read_text())
    assert meta["env_id"] == redarm_gym.DEFAULT_ENV_ID
    dagger = meta["extra"]["dagger"]
    assert dagger["memoryless_expert"] and not dagger["privileged_expert"]
    rows = curve_path(MEMORYLESS_DAGGER_MODEL).read_text().splitlines()
    assert rows[0].startswith("round,timesteps,success_rate") and len(rows) == 8


def test_it_loads_with_sb3s_own_load_and_acts_as_its_actor() -> None:
    model = SAC.load(MEMORYLESS_DAGGER_MODEL, device="cpu", custom_objects={
        "buffer_size": 1, "replay_buffer_class": None, "replay_buffer_kwargs": {}})
    assert isinstance(model.actor.features_extractor, ClearanceFeatures)
    env = gym.make(redarm_gym.DEFAULT_ENV_ID)
    obs, _ = env.reset(seed=9_000)
    policy = load_sb3_policy(MEMORYLESS_DAGGER_MODEL, env)
    env.close()
    assert policy.adapter is None  # its own tier: the observation as the env gives it
    action, _ = policy.predict(obs)
    np.testing.assert_array_equal(action, model.predict(obs, deterministic=True)[0])
    assert np.abs(action).max() <= 1.0
