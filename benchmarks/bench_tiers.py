"""Outcome shares of reference policies on each tier; prints one JSON document.

Per env id and policy, over seeds ``--seed .. --seed + --episodes - 1``: the success, collision
and timeout shares (PyBullet ground truth, the env's own success rule), through the one episode
loop of ``planners.evaluation``.
Policies:

- ``hold``: the zero action in the default ``position_increment`` mode (the arm holds its start
  posture): the adversarial tier must collide in at least half of the episodes.
- ``straight``: ``StraightLinePolicy`` (the naive full-speed joint-space line the obstacles
  are timed to cross): it should succeed in at most 10 % of the avoidance tiers.
- ``hs``: ``planners.make_policy("hs", env)``, observation-only; ``--privileged`` makes it the
  oracle that reads the obstacles' motion models (the upper bound).

``--predictability``: per env id (Avoid-v0 is the peer), how wrong a constant-velocity
extrapolation p(t) + v(t) tau of each obstacle is at tau = 1 s and 2 s (t every 0.5 s of the
first 12 s): median and 90th percentile of the error [m], and the share above 0.5 m.

Tune on seeds 0-9,999; report figures on seeds from 1,000,000 up.

    .venv/bin/python benchmarks/bench_tiers.py [--ids ID ...] [--policies hold straight hs]
        [--episodes 20] [--seed 0] [--privileged]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
from typing import Any

import gymnasium as gym
import numpy as np

import planners
import redarm_gym
from planners.control import StraightLinePolicy
from planners.evaluation import Policy, evaluate, summarize


class HoldStill:
    """The zero action in ``position_increment`` mode: the arm holds its start posture."""

    def __init__(self, env: gym.Env) -> None:
        self.zero = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        return self.zero, state


def make_reference(name: str, env: gym.Env, privileged: bool) -> Policy:
    """``hold``, ``straight`` or ``hs`` (``privileged`` selects the oracle)."""
    if name == "hold":
        return HoldStill(env)
    if name == "straight":
        return StraightLinePolicy(env)
    return planners.make_policy("hs", env, privileged=privileged)


def run(env_id: str, name: str, privileged: bool, episodes: int, seed: int) -> dict:
    """Outcome shares of one reference policy over seeded episodes (the one episode loop)."""
    env = gym.make(env_id)
    results = evaluate(env, make_reference(name, env, privileged), episodes, seed)
    env.close()
    summary = summarize(name, results).to_dict()
    return {**{k: summary[k] for k in ("success_rate", "collision_rate", "timeout_rate",
                                       "step_time_ms")},
            "episodes": [{"seed": r.seed, "success": r.success, "collision": r.collision,
                          "steps": r.length, "sim_time": r.sim_time} for r in results]}


def predictability(env_id: str, episodes: int, seed: int) -> dict:
    env = gym.make(env_id)
    t = np.arange(0.0, 12.0, 0.5)
    errors: dict[float, list[np.ndarray]] = {1.0: [], 2.0: []}
    for s in range(seed, seed + episodes):
        env.reset(seed=s)
        for ob in env.unwrapped.obstacles:
            p, v = ob.position_at(t), ob.velocity_at(t)
            for tau, out in errors.items():
                out.append(np.linalg.norm(ob.position_at(t + tau) - (p + v * tau), axis=1))
    env.close()
    result = {}
    for tau, chunks in errors.items():
        e = np.concatenate(chunks) if chunks else np.zeros(0)
        result[f"tau_{tau:g}s"] = {"median_m": float(np.median(e)) if e.size else None,
                                   "p90_m": float(np.quantile(e, 0.9)) if e.size else None,
                                   "share_over_0.5m": float(np.mean(e > 0.5)) if e.size else None}
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ids", nargs="+", default=list(redarm_gym.V1_TIERS))
    parser.add_argument("--policies", nargs="+", default=["hold", "straight"],
                        choices=["hold", "straight", "hs"])
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--privileged", action="store_true")
    parser.add_argument("--predictability", action="store_true")
    args = parser.parse_args()
    out: dict[str, Any] = {"command": vars(args), "machine": platform.node(),
                           "cpus": os.cpu_count(), "load_avg": os.getloadavg(), "results": {}}
    if args.predictability:
        for env_id in ["redarm_gym/Avoid-v0", *args.ids]:
            out["results"][env_id] = predictability(env_id, args.episodes, args.seed)
        args.policies = []
    for env_id in args.ids if args.policies else []:
        out["results"][env_id] = {p: run(env_id, p, args.privileged, args.episodes, args.seed)
                                  for p in args.policies}
    out["load_avg_end"] = os.getloadavg()
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
