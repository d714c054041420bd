"""The seeded v0 episodes whose observations ``data/v0_reference.npz`` recorded at the commit
before the v1 tiers (f2752ec); ``python -m tests.envs.v0_reference`` re-records them."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np

import redarm_gym  # noqa: F401 (registers the ids)

REFERENCE = Path(__file__).with_name("data") / "v0_reference.npz"
EPISODES = (("redarm_gym/Avoid-v0", 3), ("redarm_gym/Avoid-v0", 11), ("redarm_gym/Reach-v0", 5))
STEPS = 80


def rollout(env_id: str, seed: int) -> dict[str, np.ndarray]:
    """Observations, rewards and flags of ``STEPS`` seeded random actions (or until the end)."""
    env = gym.make(env_id)
    try:
        obs, info = env.reset(seed=seed)
        actions = np.random.default_rng(seed).uniform(-1.0, 1.0, (STEPS, 6)).astype(np.float32)
        rows = [np.concatenate([obs["observation"], obs["achieved_goal"], obs["desired_goal"]])]
        rewards, flags = [], []
        for a in actions:
            obs, reward, terminated, truncated, info = env.step(a)
            rows.append(np.concatenate([obs["observation"], obs["achieved_goal"],
                                        obs["desired_goal"]]))
            rewards.append(reward)
            flags.append((info["is_success"], info["collision"], terminated, truncated))
            if terminated or truncated:
                break
        return {"observations": np.stack(rows), "rewards": np.array(rewards),
                "flags": np.array(flags, dtype=bool)}
    finally:
        env.close()


def key(env_id: str, seed: int, field: str) -> str:
    return f"{env_id.split('/')[1]}_{seed}_{field}"


def record() -> None:
    data = {key(env_id, seed, field): value for env_id, seed in EPISODES
            for field, value in rollout(env_id, seed).items()}
    REFERENCE.parent.mkdir(exist_ok=True)
    np.savez_compressed(REFERENCE, **data)


if __name__ == "__main__":
    record()
