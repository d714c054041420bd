"""RL fine-tuning tools: the memoised clearance block, the clearance-shaped and stop-aware
training reward, expert episodes in the replay buffer, starting from every network of a model.

Tiny networks and few episodes of the short Reach env where a run is involved, so every
outcome asserted is deterministic.
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import SAC
from stable_baselines3.common.vec_env import DummyVecEnv

import planners.rl.clearance as clearance
from planners.evaluation import make_env
from planners.rl.algorithms import Algorithm, build_model
from planners.rl.bc import deterministic_actions
from planners.rl.callbacks import FrozenActorWarmup
from planners.rl.clearance import ClearanceFeatures
from planners.rl.demo_bc import QFilteredBC
from planners.rl.demo_replay import DemoReplayStats, add_expert_episodes
from planners.rl.demonstrations import DemonstrationError, Demonstrations
from planners.rl.errors import RLError
from planners.rl.rewards import ProgressReward, RewardChoice
from planners.rl.training import TrainConfig, start_from_model, train

REACH = "redarm_gym/Reach-v1"
AVOID = "redarm_gym/Avoid-v1"


def _avoid_observations(n_steps: int, seed: int) -> np.ndarray:
    env = gym.make(AVOID)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    rows = [obs["observation"]]
    for _ in range(n_steps):
        obs, _, terminated, truncated, _ = env.step(rng.uniform(-1, 1, 6).astype(np.float32))
        rows.append(obs["observation"])
        if terminated or truncated:
            obs, _ = env.reset(seed=seed + 1)
    env.close()
    return np.stack(rows).astype(np.float32)


def test_memoised_obstacle_block_is_the_computed_one(monkeypatch: pytest.MonkeyPatch) -> None:
    features = ClearanceFeatures(gym.make(AVOID).observation_space)
    rows = _avoid_observations(30, seed=3)
    monkeypatch.setattr(clearance, "_BLOCK_CACHE", {})
    monkeypatch.setattr(clearance, "CACHE_ROWS", 40)
    direct = features.obstacle_block(rows.astype(np.float64))
    first = features.cached_obstacle_block(rows)
    assert len(clearance._BLOCK_CACHE) == len({r.tobytes() for r in rows})
    np.testing.assert_array_equal(first, direct)
    # a shuffled batch of the same rows, all served from the cache
    order = np.random.default_rng(0).permutation(len(rows))
    clearance._BLOCK_CACHE[rows[0].tobytes()] = np.full_like(direct[0], 7.0)  # a marked entry
    again = features.cached_obstacle_block(rows[order])
    hit = int(np.flatnonzero(order == 0)[0])
    assert np.all(again[hit] == 7.0)  # read from the cache, not recomputed
    np.testing.assert_array_equal(np.delete(again, hit, 0), np.delete(direct[order], hit, 0))
    # more new rows than the cache holds: it is emptied, then refilled
    more = _avoid_observations(20, seed=11)
    np.testing.assert_array_equal(features.cached_obstacle_block(more),
                                  features.obstacle_block(more.astype(np.float64)))
    assert len(clearance._BLOCK_CACHE) <= 40
    # the forward pass uses it: the marked row comes out in the features
    clearance._BLOCK_CACHE.clear()
    clearance._BLOCK_CACHE[rows[0].tobytes()] = np.full_like(direct[0], 7.0)
    n = features.n_slots * features.per_obstacle
    goal = np.zeros((1, 3), dtype=np.float32)
    out = features({"observation": torch.as_tensor(rows[:1]), "achieved_goal":
                    torch.as_tensor(goal), "desired_goal": torch.as_tensor(goal)})
    assert torch.all(out[0, -n:] == 7.0)


def test_clearance_penalty_and_stop_aware_success() -> None:
    env = ProgressReward(gym.make(AVOID), collision_penalty=10.0, success_bonus=5.0,
                         clearance_penalty=0.5, clearance_margin=0.2, require_stop=True)
    assert env.stop_speed == env.unwrapped.success_speed
    ag = np.zeros((4, 3))
    dg = np.array([[0.01, 0, 0], [0.01, 0, 0], [1.0, 0, 0], [1.0, 0, 0]])
    prev = dg + np.array([0.0, 0.0, 0.1])
    infos = np.array([
        {"prev_achieved_goal": prev[0], "tool_speed": 0.01, "min_clearance": 1.0},  # stopped
        {"prev_achieved_goal": prev[1], "tool_speed": 0.5, "min_clearance": 1.0},  # passing
        {"prev_achieved_goal": prev[2], "tool_speed": 0.5, "min_clearance": 0.05},  # close
        {"prev_achieved_goal": prev[3], "tool_speed": 0.5, "min_clearance": 0.3},  # clear
    ])
    r = env.compute_reward(ag, dg, infos)
    progress = np.linalg.norm(prev - dg, axis=1) - np.linalg.norm(ag - dg, axis=1)
    want = progress + np.array([5.0, 0.0, -0.5 * (1.0 - 0.05 / 0.2), 0.0])
    np.testing.assert_allclose(r, want, atol=1e-5)
    # the step reports PyBullet's smallest clearance, the reward uses it
    env.reset(seed=9_000)
    obs, reward, _, _, info = env.step(np.zeros(6, dtype=np.float32))
    assert info["min_clearance"] == pytest.approx(
        float(np.min(env.unwrapped.obstacle_clearances())))
    assert reward == pytest.approx(float(env.compute_reward(
        obs["achieved_goal"], obs["desired_goal"], info)), abs=1e-5)
    with pytest.raises(RLError, match="clearance_margin must be a finite number > 0"):
        ProgressReward(gym.make(AVOID), clearance_margin=0.0)
    env.close()


def _tiny_her_model(seed: int = 0, reward: RewardChoice = RewardChoice.PROGRESS) -> SAC:
    def factory() -> gym.Env:
        env = make_env(REACH)
        return ProgressReward(env) if reward is RewardChoice.PROGRESS else env

    return build_model(Algorithm.SAC, DummyVecEnv([factory]), her=True, seed=seed,
                       net_arch=(16, 16), hyperparams={"buffer_size": 2_000,
                                                       "learning_starts": 0})


def test_expert_episodes_enter_the_replay_buffer() -> None:
    model = _tiny_her_model()
    demos = add_expert_episodes(model, REACH, {}, [0, 1], RewardChoice.PROGRESS)
    stats = DemoReplayStats.of(demos)
    buffer = model.replay_buffer
    assert stats.episodes == 2 and stats.successes == 2 and stats.collisions == 0
    assert buffer.size() == stats.transitions > 2
    ends = np.flatnonzero(buffer.dones[: stats.transitions, 0])
    first = int(buffer.ep_length[0, 0])  # HER's episode bookkeeping closed both episodes
    assert list(ends) == [first - 1, stats.transitions - 1]
    assert int(buffer.ep_length[first, 0]) == stats.transitions - first
    # the stored rewards are the training reward of the stored goals and infos
    n = stats.transitions
    # what was stored is what is returned: the states and the expert's actions
    np.testing.assert_array_equal(buffer.observations["observation"][:n, 0],
                                  demos.observations["observation"])
    np.testing.assert_array_equal(buffer.actions[:n, 0], demos.actions)
    relabel = model.env.envs[0].compute_reward(buffer.next_observations["achieved_goal"][:n, 0],
                                               buffer.next_observations["desired_goal"][:n, 0],
                                               buffer.infos[:n, 0])
    np.testing.assert_allclose(buffer.rewards[:n, 0], relabel, atol=1e-5)
    assert buffer.rewards[ends[0], 0] > 4.0  # the success bonus at the end of episode 1
    # HER samples them, and SB3 keeps learning from the same buffer
    batch = buffer.sample(32, env=model._vec_normalize_env)
    assert batch.actions.shape == (32, 6)
    model.learn(20)
    assert model.replay_buffer.size() == n + 20
    with pytest.raises(RLError, match="single-env"):
        add_expert_episodes(build_model(
            Algorithm.SAC, DummyVecEnv([lambda: make_env(REACH)] * 2), her=False, seed=0,
            net_arch=(8,), hyperparams={"buffer_size": 100}), REACH, {}, [0])


def test_start_from_model_copies_every_network(tmp_path: Path) -> None:
    source = _tiny_her_model(seed=1)
    add_expert_episodes(source, REACH, {}, [0], RewardChoice.PROGRESS)  # HER can sample at once
    source.learn(60)
    source.save(tmp_path / "source.zip")
    fresh = _tiny_her_model(seed=2)
    start_from_model(fresh, tmp_path / "source.zip")
    for a, b in zip(source.policy.parameters(), fresh.policy.parameters(), strict=True):
        torch.testing.assert_close(a, b)
    torch.testing.assert_close(source.log_ent_coef, fresh.log_ent_coef)
    other = build_model(Algorithm.SAC, DummyVecEnv([lambda: make_env(REACH)]), her=False,
                        seed=0, net_arch=(8,), hyperparams={"buffer_size": 100})
    with pytest.raises(RLError, match="do not fit"):
        start_from_model(other, tmp_path / "source.zip")


def test_a_run_from_a_model_with_expert_episodes(tmp_path: Path) -> None:
    source = _tiny_her_model(seed=1)
    source.save(tmp_path / "source.zip")
    config = TrainConfig(
        algo=Algorithm.SAC, out_dir=tmp_path / "run", total_timesteps=40, env_id=REACH,
        her=True, reward=RewardChoice.PROGRESS, net_arch=(16, 16),
        init_model=tmp_path / "source.zip", demo_episodes=1, demo_seed=5, demo_bc_lr=1e-3,
        hyperparams={"buffer_size": 2_000, "learning_starts": 0}, eval_freq=0,
        checkpoint_freq=0, progress_bar=False, tensorboard=False)
    result = train(config)
    assert result.num_timesteps == 40
    assert (tmp_path / "run" / "demo_replay.json").is_file()
    assert result.model.replay_buffer.size() > 40  # the expert's transitions and the run's
    for bad, match in (({"init_actor": tmp_path / "source.zip"}, "exclude each other"),
                       ({"n_envs": 2}, "--n-envs 1"), ({"demo_episodes": -1}, ">= 0"),
                       ({"demo_episodes": 0}, "--demo-bc-lr needs")):
        with pytest.raises(RLError, match=match):
            train(TrainConfig(**{**config.__dict__, **bad}))


def test_q_filtered_bc_moves_the_actor_towards_the_better_expert_actions() -> None:
    model = _tiny_her_model(seed=3)
    demos = add_expert_episodes(model, REACH, {}, [0], RewardChoice.PROGRESS)
    bc = QFilteredBC(demos, every=1, batch_size=64, learning_rate=1e-2, seed=0)
    bc.init_callback(model)
    bc.on_training_start({}, {})
    obs = {k: torch.as_tensor(v) for k, v in demos.observations.items()}
    target = torch.as_tensor(demos.actions)

    def error() -> float:
        with torch.no_grad():
            return float(torch.mean((deterministic_actions(model, obs) - target) ** 2))

    before = error()
    kept = [bc.step_once()[1] for _ in range(30)]
    assert error() < before  # the kept rows pull the actor towards the expert
    assert all(0.0 <= k <= 1.0 for k in kept)
    # a critic that prefers the actor's own actions everywhere keeps no row: no change
    model.critic.forward = lambda o, a: (-(a - deterministic_actions(model, o).detach()).pow(
        2).sum(1, keepdim=True),) * 2
    weights = [p.detach().clone() for p in model.actor.parameters()]
    loss, kept_none = bc.step_once()
    assert kept_none == 0.0 and loss == 0.0
    for a, b in zip(weights, model.actor.parameters(), strict=True):
        torch.testing.assert_close(a, b.detach())
    with pytest.raises(DemonstrationError, match="no demonstrations"):
        QFilteredBC(Demonstrations.empty(), every=1)


def test_frozen_actor_warmup_trains_only_the_critics(tmp_path: Path) -> None:
    source = _tiny_her_model(seed=1)
    source.save(tmp_path / "source.zip")
    base = dict(algo=Algorithm.SAC, total_timesteps=60, env_id=REACH, her=True,
                reward=RewardChoice.PROGRESS, net_arch=(16, 16),
                init_model=tmp_path / "source.zip", demo_episodes=1, demo_seed=5,
                hyperparams={"buffer_size": 2_000, "learning_starts": 0}, eval_freq=0,
                checkpoint_freq=0, progress_bar=False, tensorboard=False)
    frozen = train(TrainConfig(out_dir=tmp_path / "frozen", actor_warmup=1_000, **base)).model
    free = train(TrainConfig(out_dir=tmp_path / "free", actor_warmup=30, **base)).model
    for a, b in zip(source.actor.parameters(), frozen.actor.parameters(), strict=True):
        torch.testing.assert_close(a, b)
        assert b.requires_grad  # released at the end of the run
    assert any(not torch.equal(a, b) for a, b in zip(
        source.critic.parameters(), frozen.critic.parameters(), strict=True))
    assert any(not torch.equal(a, b) for a, b in zip(
        source.actor.parameters(), free.actor.parameters(), strict=True))
    # counted in the model's total steps: a run resumed past the warm-up is not frozen again
    warm = FrozenActorWarmup(50)
    free.num_timesteps = 100
    warm.init_callback(free)
    warm.on_training_start({}, {})
    assert not warm.frozen and all(p.requires_grad for p in free.actor.parameters())
    free.num_timesteps = 10
    warm.on_training_start({}, {})
    assert warm.frozen and not any(p.requires_grad for p in free.actor.parameters())
    with pytest.raises(RLError, match="actor_warmup must be >= 0"):
        TrainConfig(out_dir=tmp_path / "bad", actor_warmup=-1, **base).validate()
