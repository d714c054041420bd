"""Cost of ``ClearanceFeatures``' obstacle block per SAC gradient step, memoised or not, as JSON.

A random-action rollout of ``redarm_gym/Avoid-v1`` fills a pool of observations (the replay
buffer's stand-in). A "gradient step" samples a batch of 256 pool rows and asks for the block
five times, as SB3's SAC does per step (actor and two critic passes on the observations, the
actor and the target critic on the next observations, here the following rows): once with
``obstacle_block`` computed every time (the peer), once with ``cached_obstacle_block``, the
two alternated over the repeats in the same process, the cache warmed by one pass over the
pool first (in training every stored row is seen again and again). Prints the median time per
gradient step of each, their ratio and the load average. torch and numpy on one thread.

Run: ``.venv/bin/python benchmarks/bench_clearance_cache.py [--pool 3000] [--steps 40]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import gymnasium as gym
import numpy as np

import planners.rl.clearance as clearance
import redarm_gym  # noqa: F401
from planners.rl.clearance import ClearanceFeatures


def pool_of_observations(n: int, seed: int) -> np.ndarray:
    env = gym.make("redarm_gym/Avoid-v1")
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    rows = []
    while len(rows) < n:
        rows.append(obs["observation"])
        obs, _, terminated, truncated, _ = env.step(rng.uniform(-1, 1, 6).astype(np.float32))
        if terminated or truncated:
            obs, _ = env.reset(seed=seed + len(rows))
    env.close()
    return np.stack(rows).astype(np.float32)


def per_step(features: ClearanceFeatures, pool: np.ndarray, steps: int, cached: bool,
             seed: int) -> float:
    rng = np.random.default_rng(seed)
    block = features.cached_obstacle_block if cached else (
        lambda rows: features.obstacle_block(rows.astype(np.float64)))
    t0 = time.perf_counter()
    for _ in range(steps):
        idx = rng.integers(0, len(pool) - 1, 256)
        for rows in (pool[idx], pool[idx], pool[idx], pool[idx + 1], pool[idx + 1]):
            block(rows)
    return (time.perf_counter() - t0) / steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--pool", type=int, default=3000)
    parser.add_argument("--steps", type=int, default=40)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    import torch

    torch.set_num_threads(1)
    load_before = os.getloadavg()
    pool = pool_of_observations(args.pool, args.seed)
    features = ClearanceFeatures(gym.make("redarm_gym/Avoid-v1").observation_space)
    clearance._BLOCK_CACHE.clear()
    features.cached_obstacle_block(pool)  # warm: every row seen once, as in a long run
    times: dict[str, list[float]] = {"computed": [], "memoised": []}
    for r in range(args.repeats):
        order = ("computed", "memoised") if r % 2 == 0 else ("memoised", "computed")
        for name in order:
            times[name].append(per_step(features, pool, args.steps, name == "memoised",
                                        args.seed + r))
    med = {k: statistics.median(v) for k, v in times.items()}
    print(json.dumps({
        "what": "obstacle block time per SAC gradient step (5 batches of 256)",
        "pool_rows": args.pool, "steps": args.steps, "repeats": args.repeats,
        "seconds_per_step": times, "median_s": med,
        "ratio_computed_over_memoised": med["computed"] / med["memoised"],
        "load_before": load_before, "load_after": os.getloadavg(),
    }, indent=2))


if __name__ == "__main__":
    main()
