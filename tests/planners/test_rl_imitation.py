"""Imitation of the scripted expert: behaviour cloning, DAgger's labelled aggregate, IK features.

Tiny networks, few episodes of the short Reach env (no obstacles, a near target) and one
worker process, so every outcome asserted is deterministic.
"""

from __future__ import annotations

import csv
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import SAC
from stable_baselines3.common.vec_env import DummyVecEnv

from planners.evaluation import make_env
from planners.rl.algorithms import Algorithm, build_model
from planners.rl.bc import bc_loss, clone, deterministic_actions
from planners.rl.clearance import ClearanceFeatures
from planners.rl.dagger import DaggerConfig, run_dagger
from planners.rl.demonstrations import (
    DemonstrationError,
    Demonstrations,
    collect,
    make_expert,
)
from planners.rl.errors import RLError
from planners.rl.features import IKGoalFeatures
from planners.rl.policy import load_sb3_policy
from planners.rl.training import start_from_actor

REACH = "redarm_gym/Reach-v1"
AVOID = "redarm_gym/Avoid-v1"


def _tiny_model(env_id: str = REACH, seed: int = 0) -> SAC:
    vec = DummyVecEnv([lambda: make_env(env_id)])
    return build_model(Algorithm.SAC, vec, her=False, seed=seed, net_arch=(16, 16),
                       hyperparams={"buffer_size": 100})


def _synthetic(model: SAC, n: int, seed: int) -> Demonstrations:
    """Observations sampled from the env's space, labels a fixed smooth function of them."""
    space = model.observation_space
    space.seed(seed)
    rows = [space.sample() for _ in range(n)]
    obs = {k: np.stack([r[k] for r in rows]).astype(np.float32) for k in rows[0]}
    w = np.random.default_rng(seed).normal(size=(obs["observation"].shape[1], 6))
    actions = np.tanh(0.3 * obs["observation"] @ w).astype(np.float32)
    return Demonstrations(obs, actions)


def _weights(model: SAC) -> list[np.ndarray]:
    return [p.detach().numpy().copy() for p in model.actor.parameters()]


def test_bc_loss_decreases_on_a_fixed_dataset() -> None:
    model = _tiny_model()
    demos = _synthetic(model, 256, seed=3)
    before = bc_loss(model, demos)
    losses = clone(model, demos, epochs=20, batch_size=64, learning_rate=3e-3, seed=0)
    after = bc_loss(model, demos)
    assert after < 0.3 * before, (before, after)
    assert losses[-1] < losses[0]
    # the loss clone reports is the one the actor's deterministic action has
    assert after == pytest.approx(losses[-1], rel=0.5)


def test_bc_is_deterministic_for_a_seed() -> None:
    runs = []
    for _ in range(2):
        model = _tiny_model()
        demos = _synthetic(model, 256, seed=1)
        runs.append((clone(model, demos, epochs=3, batch_size=32, seed=5), _weights(model)))
    assert runs[0][0] == runs[1][0]
    for a, b in zip(runs[0][1], runs[1][1], strict=True):
        np.testing.assert_array_equal(a, b)


def test_early_stopping_keeps_the_epoch_best_on_held_out_demonstrations() -> None:
    model = _tiny_model()
    train, held = _synthetic(model, 256, seed=4), _synthetic(model, 64, seed=5)
    curve: list[float] = []
    clone(model, train, epochs=8, batch_size=32, learning_rate=3e-2, seed=0,
          validation=held, validation_losses=curve)
    assert len(curve) == 8
    assert bc_loss(model, held) == pytest.approx(min(curve), rel=1e-5)


def test_weight_decay_shrinks_the_actors_weights() -> None:
    norms = []
    for decay in (0.0, 0.5):
        model = _tiny_model()
        clone(model, _synthetic(model, 256, seed=6), epochs=10, batch_size=32, seed=0,
              weight_decay=decay)
        norms.append(sum(float(np.sum(w ** 2)) for w in _weights(model)))
    assert norms[1] < norms[0]


def test_expert_options_reach_the_scripted_policy() -> None:
    env = make_env(REACH)
    expert = make_expert(env, options={"safety_margin": 0.3, "min_clearance": 0.1})
    assert expert.config.replanning.safety_margin == 0.3
    assert expert.config.safety.min_clearance == 0.1
    env.close()


def test_deterministic_actions_are_what_predict_returns() -> None:
    model = _tiny_model()
    demos = _synthetic(model, 8, seed=2)
    with torch.no_grad():
        ours = deterministic_actions(model, {k: torch.as_tensor(v)
                                             for k, v in demos.observations.items()}).numpy()
    sb3, _ = model.predict(demos.observations, deterministic=True)
    np.testing.assert_allclose(ours, sb3, atol=1e-6)


def test_bad_demonstrations_are_refused() -> None:
    with pytest.raises(DemonstrationError, match="rows"):
        Demonstrations({"observation": np.zeros((3, 2))}, np.zeros((2, 6)))
    with pytest.raises(DemonstrationError, match="beta"):
        collect(REACH, {}, [0], student=None, beta=0.5)
    with pytest.raises(DemonstrationError, match="no demonstrations"):
        clone(_tiny_model(), Demonstrations.empty(), epochs=1)


class _Still:
    """A student that never moves (action 0): the states it visits are its own."""

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return np.zeros(6, dtype=np.float32), state


def test_dagger_labels_the_students_states_with_the_experts_actions() -> None:
    env_kwargs = {"max_episode_steps": 15}
    demos = collect(REACH, env_kwargs, [7], student=_Still(), beta=0.0, rng_seed=0)
    assert len(demos) == 15
    joints = demos.observations["observation"][:, :6]
    # the student drove: the arm stayed where it started
    np.testing.assert_allclose(joints, np.broadcast_to(joints[0], joints.shape), atol=1e-6)
    # ... while the labels are the expert's wish to move, the first one exactly what a fresh
    # expert (same seed) answers on that reset state
    wish = np.abs(demos.actions).max(axis=1)
    assert np.all(wish > 0) and wish.max() > 0.5
    env = make_env(REACH, env_kwargs)
    obs, _ = env.reset(seed=7)
    label, _ = make_expert(env, seed=0).predict(obs, episode_start=np.array([True]))
    np.testing.assert_allclose(demos.actions[0], label, atol=1e-6)
    env.close()
    # aggregation keeps every labelled state of both sets, in order
    expert_driven = collect(REACH, env_kwargs, [7], rng_seed=0)
    both = expert_driven + demos
    assert len(both) == len(expert_driven) + len(demos)
    np.testing.assert_array_equal(both.actions[len(expert_driven):], demos.actions)
    assert not np.allclose(expert_driven.observations["observation"][-1, :6], joints[-1])


def _tiny_dagger(out: Path) -> DaggerConfig:
    return DaggerConfig(out_dir=out, env_id=REACH, env_kwargs={"max_episode_steps": 40},
                        net_arch=(16, 16), demo_episodes=2, rounds=1, episodes_per_round=1,
                        epochs=3, batch_size=32, eval_episodes=2, n_workers=1)


@pytest.fixture(scope="module")
def dagger_runs(tmp_path_factory: pytest.TempPathFactory):
    return [run_dagger(_tiny_dagger(tmp_path_factory.mktemp(f"dagger{i}"))) for i in range(2)]


def test_dagger_round_aggregates_and_records_the_curve(dagger_runs) -> None:
    result = dagger_runs[0]
    rows = result.history
    assert [r["round"] for r in rows] == [0.0, 1.0]
    # round 0: 2 expert episodes; round 1 adds one student-driven episode to the aggregate
    assert 0 < rows[0]["dataset"] < rows[1]["dataset"] <= rows[0]["dataset"] + 40
    assert rows[1]["beta"] == 0.5
    with (result.model_path.parent / "eval.csv").open() as f:
        assert [float(r["dataset"]) for r in csv.DictReader(f)] == [r["dataset"] for r in rows]
    demos = Demonstrations.load(result.model_path.parent / "demonstrations.npz")
    assert len(demos) == rows[1]["dataset"]


def test_seeded_dagger_run_is_reproducible(dagger_runs) -> None:
    a, b = dagger_runs
    drop = ("wall_time_s", "validation_loss")  # no held-out episodes: validation_loss is nan
    assert all(np.isnan(r["validation_loss"]) for r in a.history + b.history)
    assert [{k: v for k, v in r.items() if k not in drop} for r in a.history] == \
        [{k: v for k, v in r.items() if k not in drop} for r in b.history]
    for x, y in zip(_weights(a.model), _weights(b.model), strict=True):
        np.testing.assert_array_equal(x, y)


def test_imitation_model_loads_with_sb3_and_as_a_policy(dagger_runs) -> None:
    path = dagger_runs[0].model_path
    model = SAC.load(path, device="cpu", custom_objects={"buffer_size": 1})
    env = make_env(REACH, {"max_episode_steps": 40})
    obs, _ = env.reset(seed=9_000)
    policy = load_sb3_policy(path, env)
    np.testing.assert_array_equal(policy.predict(obs)[0], model.predict(obs, deterministic=True)[0])
    env.close()


def test_ik_features_give_the_generators_goal_configuration_at_reset() -> None:
    env = gym.make(AVOID)
    features = IKGoalFeatures(env.observation_space)
    for seed in (0, 1, 2):
        obs, _ = env.reset(seed=seed)
        u = env.unwrapped
        batch = {k: torch.as_tensor(v[None]) for k, v in obs.items()}
        out = features(batch)[0].numpy()
        assert out.shape == (features.features_dim,)
        span = u.arm.upper - u.arm.lower
        # at reset q is q_start, and the generator's q_goal is ik(target, q_prev=q_start)
        expected = 2.0 * (u.q_goal - u.q) / span
        np.testing.assert_allclose(out[-7:-1], expected, atol=1e-4)
        assert out[-1] == 1.0
    env.close()


def test_clearance_features_match_pybullets_distances_along_a_colliding_motion() -> None:
    """The nearest obstacle's clearance, decoded from the features, is PyBullet's signed
    distance (``obstacle_clearances``) at every step of the naive motion into an obstacle."""
    env = gym.make(AVOID)
    features = ClearanceFeatures(env.observation_space)
    obs, _ = env.reset(seed=9_000)
    u = env.unwrapped
    seen = []
    for _ in range(40):
        batch = {k: torch.as_tensor(v[None]) for k, v in obs.items()}
        block = features(batch)[0, -features.n_slots * features.per_obstacle:].numpy()
        block = block.reshape(features.n_slots, features.per_obstacle)
        nearest = 0.5 * np.arctanh(np.clip(block[0, 1], -1 + 1e-6, 1 - 1e-6))
        truth = float(np.min(u.obstacle_clearances()))
        if truth < 1.0:  # tanh(d / 0.5) resolves well below 1 m
            assert nearest == pytest.approx(truth, abs=0.02)
            seen.append(truth)
        assert np.all(np.diff(block[:, 1]) >= 0)  # nearest obstacle first
        step = np.clip((u.q_goal - u.q) / (u.arm.max_velocity * 0.05), -1, 1)
        obs, _, terminated, _, info = env.step(step.astype(np.float32))
        if terminated:
            break
    assert info["collision"] and min(seen) < 0.1  # the comparison reached contact
    env.close()


def test_clearance_rate_says_which_way_a_joint_opens_the_gap() -> None:
    """Moving the joint with the largest clearance rate (feature) along its sign leaves more
    PyBullet clearance than moving it the other way, from the same state."""
    env = gym.make(AVOID)
    features = ClearanceFeatures(env.observation_space)
    for seed in (9_001, 9_002):
        obs, _ = env.reset(seed=seed)
        batch = {k: torch.as_tensor(v[None]) for k, v in obs.items()}
        block = features(batch)[0, -features.n_slots * features.per_obstacle:].numpy()
        rates = block[9:15]  # nearest obstacle's clearance rate per joint
        j = int(np.argmax(np.abs(rates)))
        after = {}
        for sign in (1.0, -1.0):
            env.reset(seed=seed)
            action = np.zeros(6, dtype=np.float32)
            action[j] = sign * np.sign(rates[j])
            for _ in range(10):
                env.step(action)
            after[sign] = float(np.min(env.unwrapped.obstacle_clearances()))
        assert after[1.0] > after[-1.0]
    env.close()


def test_rl_starts_from_a_cloned_actor(tmp_path: Path) -> None:
    cloned = _tiny_model(seed=1)
    demos = _synthetic(cloned, 128, seed=7)
    clone(cloned, demos, epochs=3, batch_size=32, seed=0)
    cloned.save(tmp_path / "cloned.zip")
    fresh = _tiny_model(seed=2)
    start_from_actor(fresh, tmp_path / "cloned.zip")
    ours, _ = fresh.predict(demos.observations, deterministic=True)
    theirs, _ = cloned.predict(demos.observations, deterministic=True)
    np.testing.assert_array_equal(ours, theirs)
    other = build_model(Algorithm.SAC, DummyVecEnv([lambda: make_env(REACH)]), her=False,
                        seed=0, net_arch=(8,), hyperparams={"buffer_size": 100})
    with pytest.raises(RLError, match="does not fit"):
        start_from_actor(other, tmp_path / "cloned.zip")


def test_unknown_features_are_refused() -> None:
    with pytest.raises(RLError, match="unknown features"):
        build_model(Algorithm.SAC, DummyVecEnv([lambda: make_env(REACH)]), her=False, seed=0,
                    features="pixels")
