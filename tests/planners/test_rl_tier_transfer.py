"""An agent trained on one v1 tier driving another through its nearest obstacle slots."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

import redarm_gym
from planners.cli import main
from planners.rl.clearance import slot_clearances
from planners.rl.errors import EnvMismatchError
from planners.rl.metadata import ModelMetadata
from planners.rl.policy import load_sb3_policy
from planners.rl.shipped import OBSERVATION_DAGGER_MODEL, SHIPPED_MODEL
from planners.rl.tier_transfer import NearestSlots, TierTransferError, transfer_slots
from redarm_gym.collision.arm_geometry import arm_geometry
from redarm_gym.envs import observation as layout
from redarm_gym.robot import RedArm

CROWDED = "redarm_gym/AvoidCrowded-v1"


def _slots(flat: np.ndarray) -> np.ndarray:
    return flat[layout.N_ROBOT:].reshape(-1, layout.SLOT_SIZE)


def _naive_states(env_id: str, seed: int, steps: int) -> list[tuple[dict, np.ndarray]]:
    """(observation, PyBullet clearance of each obstacle) along the straight motion to the
    goal at full speed, which the scenarios make cross the obstacles."""
    env = gym.make(env_id)
    obs, _ = env.reset(seed=seed)
    u, out = env.unwrapped, []
    for _ in range(steps):
        out.append((obs, u.obstacle_clearances()))
        step = np.clip((u.q_goal - u.q) / (u.arm.max_velocity * 0.05), -1, 1)
        obs, _, terminated, _, _ = env.step(step.astype(np.float32))
        if terminated:
            break
    env.close()
    return out


def test_slot_clearances_are_pybullets_distances() -> None:
    arm, geometry, near = RedArm(), arm_geometry(), []
    for obs, truth in _naive_states(CROWDED, 9_001, 60):
        clear = slot_clearances(obs["observation"][None].astype(np.float64), arm, geometry)[0]
        present = np.isfinite(clear)
        assert present.sum() == len(truth) >= 4 and np.all(present[: len(truth)])
        clear, box = clear[: len(truth)], _slots(obs["observation"])[: len(truth), 1] > 0.5
        close = truth < 0.5
        # exact for spheres; for a box the distance from the capsule point nearest its centre,
        # so never below the true distance
        np.testing.assert_allclose(clear[close & ~box], truth[close & ~box], atol=0.005)
        assert np.all(clear[close & box] >= truth[close & box] - 0.005)
        assert np.all(clear[close & box] <= truth[close & box] + 0.1)
        near += list(truth[close])
    assert len(near) > 5 and min(near) < 0.15  # the comparison came close to contact


def test_nearest_slots_keep_the_nearest_obstacles_nearest_first() -> None:
    arm, geometry, adapter, checked = RedArm(), arm_geometry(), NearestSlots(3), 0
    for obs, truth in _naive_states(CROWDED, 9_001, 60):
        mapped = adapter(obs)
        assert mapped["observation"].shape == (layout.observation_size(3),)
        np.testing.assert_array_equal(mapped["observation"][: layout.N_ROBOT],
                                      obs["observation"][: layout.N_ROBOT])
        np.testing.assert_array_equal(mapped["desired_goal"], obs["desired_goal"])
        clear = slot_clearances(obs["observation"][None].astype(np.float64), arm, geometry)[0]
        nearest = np.argsort(clear)[:3]
        np.testing.assert_array_equal(_slots(mapped["observation"]),
                                      _slots(obs["observation"])[nearest])
        order = np.sort(truth)
        if order[1] - order[0] > 0.1:  # PyBullet's nearest, clearly
            np.testing.assert_array_equal(_slots(mapped["observation"])[0],
                                          _slots(obs["observation"])[np.argmin(truth)])
            checked += 1
    assert checked > 3
    batch = {k: np.stack([v, v]) for k, v in obs.items()}  # a batch maps row by row
    np.testing.assert_array_equal(adapter(batch)["observation"][1], mapped["observation"])


def test_fewer_obstacles_than_slots_leave_empty_slots() -> None:
    env = gym.make("redarm_gym/Reach-v1")  # no obstacle slot at all
    obs, _ = env.reset(seed=9_000)
    env.close()
    mapped = NearestSlots(3)(obs)["observation"]
    assert mapped.shape == (layout.observation_size(3),)
    assert not mapped[layout.N_ROBOT:].any()


def test_an_avoid_agent_drives_every_v1_tier_only_when_asked() -> None:
    meta = ModelMetadata.load(OBSERVATION_DAGGER_MODEL)
    for env_id in redarm_gym.V1_TIERS:
        env = gym.make(env_id)
        assert transfer_slots(meta, env) == 3
        if env_id != meta.env_id:
            with pytest.raises(EnvMismatchError):
                load_sb3_policy(OBSERVATION_DAGGER_MODEL, env)
        policy = load_sb3_policy(OBSERVATION_DAGGER_MODEL, env, other_tiers=True)
        assert (policy.adapter is None) == (env_id == meta.env_id)
        obs, _ = env.reset(seed=9_000)
        action, _ = policy.predict(obs)
        expected = policy.model.predict(policy.adapter(obs) if policy.adapter else obs,
                                        deterministic=True)[0]
        np.testing.assert_array_equal(action, expected)
        assert action.shape == (6,) and np.all(np.abs(action) <= 1.0)
        env.close()


@pytest.mark.parametrize(("env_id", "kwargs", "what"), [
    ("redarm_gym/Avoid-v0", {}, "is not a v1 tier"),
    (CROWDED, {"max_episode_steps": 100}, "max_episode_steps=100"),
    (CROWDED, {"control_freq": 10.0}, "control_freq=10.0"),
])
def test_other_env_settings_are_refused(env_id: str, kwargs: dict, what: str) -> None:
    env = gym.make(env_id, **kwargs)
    with pytest.raises(TierTransferError, match=what):
        load_sb3_policy(OBSERVATION_DAGGER_MODEL, env, other_tiers=True)
    env.close()
    with pytest.raises(TierTransferError, match="training env id"):  # a v0 agent
        transfer_slots(ModelMetadata.load(SHIPPED_MODEL), gym.make("redarm_gym/Reach-v1"))


def test_bench_runs_a_v1_agent_on_another_tier_and_says_so(tmp_path) -> None:
    out = tmp_path / "bench"
    agent = f"sb3:{OBSERVATION_DAGGER_MODEL}"
    assert main(["bench", "--scenarios", "1", "--planners", "pso", "--max-iterations", "20",
                 "--tiers", "redarm_gym/Reach-v1", "--policies", agent, "--modes",
                 "paused", "--episodes", "1", "--workers", "1", "--out", str(out),
                 "--no-progress"]) == 0
    results = json.loads((out / "results.json").read_text())
    assert [(r["policy"], r["episodes"]) for r in results["dynamic_matrix"]] == [(agent, 1)]
    assert results["dynamic_skipped"] == []
    (moved,) = results["dynamic_transferred"]
    assert (moved["env_id"], moved["trained_on"], moved["slots"]) == (
        "redarm_gym/Reach-v1", "redarm_gym/Avoid-v1", 3)
    assert ("sb3:avoid_obs_dagger.zip on Reach-v1: trained on Avoid-v1, sees the 3 obstacles"
            in (out / "results.md").read_text())


def test_eval_runs_an_agent_on_another_tier_only_with_other_tiers(tmp_path, capsys) -> None:
    args = ["eval", "--policy", f"sb3:{OBSERVATION_DAGGER_MODEL}", "--env",
            "redarm_gym/Reach-v1", "--episodes", "1", "--seed", "9000", "--workers", "1",
            "--json", str(tmp_path / "eval.json"), "--no-progress"]
    assert main(args) == 2
    assert "trained on 'redarm_gym/Avoid-v1'" in capsys.readouterr().out
    assert main([*args, "--other-tiers", "--json", str(tmp_path / "other.json")]) == 0
    report = json.loads((tmp_path / "other.json").read_text())
    assert report["policies"][0]["episodes"] == 1
