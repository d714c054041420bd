"""Expert episodes written into an off-policy model's replay buffer before RL starts.

RL from demonstrations in its simplest form: the scripted expert (``demonstrations.make_expert``)
drives whole episodes of the training env (the same training reward wrapper as the RL run),
and each transition (observation, executed action, training reward, next observation, done,
info) is added to ``model.replay_buffer`` exactly as SB3's own rollouts add theirs, so HER
relabels them too and uniform batches mix them with the agent's own experience for the rest of
the run (the buffer is sized not to evict them). The agent still sees only observations; the
expert's privileged reads never enter the buffer.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

from planners.evaluation import make_env
from planners.rl.demonstrations import Demonstrations, make_expert
from planners.rl.errors import RLError
from planners.rl.rewards import ProgressReward, RewardChoice


@dataclass(frozen=True)
class DemoReplayStats:
    """What :func:`add_expert_episodes` added."""

    episodes: int
    transitions: int
    successes: int
    collisions: int

    @classmethod
    def of(cls, demos: Demonstrations) -> DemoReplayStats:
        return cls(len(demos.episodes), len(demos),
                   int(sum(e["success"] for e in demos.episodes)),
                   int(sum(e["collision"] for e in demos.episodes)))


def _batched(obs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    return {k: np.asarray(v, dtype=np.float32)[None] for k, v in obs.items()}


def add_expert_episodes(
    model: OffPolicyAlgorithm,
    env_id: str,
    env_kwargs: dict[str, Any],
    seeds: Sequence[int],
    reward: RewardChoice = RewardChoice.ENV,
    reward_kwargs: dict[str, Any] | None = None,
    privileged: bool = True,
    expert_options: dict[str, Any] | None = None,
    expert_seed: int = 0,
) -> Demonstrations:
    """One expert episode per seed of ``env_id``, each transition added to ``model``'s buffer
    (single-env models only). ``reward``/``reward_kwargs``: the run's training reward.
    Returns the same states with the expert's actions (and per-episode outcomes)."""
    if getattr(model, "n_envs", 1) != 1:
        raise RLError(f"expert episodes go into single-env buffers only, got {model.n_envs} envs")
    env = make_env(env_id, env_kwargs)
    if reward is RewardChoice.PROGRESS:
        env = ProgressReward(env, **(reward_kwargs or {}))
    expert = make_expert(env, seed=expert_seed, privileged=privileged, options=expert_options)
    buffer = model.replay_buffer
    rows: list[dict[str, np.ndarray]] = []
    actions: list[np.ndarray] = []
    episodes: list[dict[str, float]] = []
    try:
        for seed in seeds:
            obs, _ = env.reset(seed=int(seed))
            start, done, steps = True, False, 0
            while not done:
                action, _ = expert.predict(obs, episode_start=np.array([start]))
                start = False
                action = np.clip(np.asarray(action, dtype=np.float32), -1.0, 1.0)
                next_obs, r, terminated, truncated, info = env.step(action)
                done = bool(terminated or truncated)
                info = {**info, "TimeLimit.truncated": bool(truncated and not terminated)}
                buffer.add(_batched(obs), _batched(next_obs), action[None],
                           np.array([r], dtype=np.float32), np.array([done]), [info])
                rows.append({k: np.asarray(v, dtype=np.float32) for k, v in obs.items()})
                actions.append(action)
                steps += 1
                obs = next_obs
            episodes.append({"seed": float(seed), "steps": float(steps),
                             "success": float(bool(info.get("is_success", False))),
                             "collision": float(bool(info.get("collision", False)))})
    finally:
        env.close()
    if not rows:
        return Demonstrations.empty()
    obs_arrays = {k: np.stack([r[k] for r in rows]) for k in rows[0]}
    return Demonstrations(obs_arrays, np.stack(actions), episodes)
