"""Training throughput of the SB3 baseline, printed as JSON.

1. Raw env steps/s of ``redarm_gym/Avoid-v0`` with random actions (the peer: what training
   would reach if learning cost nothing).
2. SAC + HER training env steps/s with K = 1 (``DummyVecEnv``) and K = 2 (``SubprocVecEnv``)
   envs, measured after ``learning_starts`` so gradient steps are included (one gradient step
   per vector step, SB3's ``train_freq=1``), torch on 1 thread. With K = 2 a vector step is
   2 env steps, so K = 2 also does half the gradient steps per env step: its gain is mostly that.

Run: ``.venv/bin/python benchmarks/bench_rl.py [--seed 0] [--steps 1500] [--env ID]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np
import torch

import redarm_gym
from planners.evaluation import make_env
from planners.rl.algorithms import Algorithm, build_model
from planners.rl.envs import make_vec_env


def env_rate(env_id: str, steps: int, seed: int) -> float:
    """Env steps/s with uniform random actions (resets included)."""
    env = make_env(env_id)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, term, trunc, _ = env.step(rng.uniform(-1, 1, 6).astype(np.float32))
        if term or trunc:
            env.reset()
    rate = steps / (time.perf_counter() - t0)
    env.close()
    return rate


def train_rate(env_id: str, n_envs: int, steps: int, seed: int, net: tuple[int, ...]) -> float:
    """SAC+HER env steps/s with ``n_envs`` envs, after a 500-step warm-up."""
    vec = make_vec_env(env_id, {}, n_envs, seed)
    model = build_model(Algorithm.SAC, vec, her=True, seed=seed, net_arch=net,
                        hyperparams={"learning_starts": 400})
    model.learn(500)  # HER samples only after the first episode (<= 300 steps) ends
    t0 = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    rate = steps / (time.perf_counter() - t0)
    vec.close()
    return rate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--steps", type=int, default=1500)
    parser.add_argument("--env", default=redarm_gym.DEFAULT_ENV_ID)
    parser.add_argument("--net-arch", default="256,256")
    args = parser.parse_args()
    torch.set_num_threads(1)
    net = tuple(int(s) for s in args.net_arch.split(","))
    raw = env_rate(args.env, args.steps, args.seed)
    k1 = train_rate(args.env, 1, args.steps, args.seed, net)
    k2 = train_rate(args.env, 2, args.steps, args.seed, net)
    print(json.dumps({
        "env_id": args.env, "seed": args.seed, "steps": args.steps, "net_arch": net,
        "env_random_steps_per_s": raw,
        "sac_her_train_steps_per_s": {"K=1": k1, "K=2": k2},
        "ratio_K2_over_K1": k2 / k1,
        "ratio_train_over_raw_env_K1": k1 / raw,
        "machine": {"python": platform.python_version(), "cpu_count": os.cpu_count(),
                    "torch_threads": torch.get_num_threads()},
    }, indent=2))


if __name__ == "__main__":
    main()
