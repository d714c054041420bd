"""Where the observation-only policy's contacts come from: per episode (JSON on stdout), the step
of the PyBullet contact, the last step whose action was an accepted path action, and the steps
at which the safety filter's fallback acted with no candidate predicted safe (outside the
policy's guarantee).

    python benchmarks/contact_causes.py --env redarm_gym/AvoidSurprise-v1 --seeds 1000020,1000039

The episodes run paused (the world waits for each step), as ``redarm eval`` without
``--realtime``; the planner's wall-clock budget can make a rerun differ from an earlier one.
"""

from __future__ import annotations

import argparse
import json

import gymnasium as gym
import numpy as np

import redarm_gym  # noqa: F401 - registers the env ids
from planners import make_policy


def episode(env: gym.Env, policy, seed: int) -> dict:
    """One episode's record (see the module docstring), read from the follower's
    ``StepStats`` (``n_safety_overrides``: the fallback acted; ``unguarded_times``: with no
    candidate predicted safe)."""
    stats = policy.followers[0].stats
    flags: list[tuple[bool, bool]] = []  # (fallback acted, its action predicted safe)
    obs, _ = env.reset(seed=seed)
    start, info = True, {}
    while True:
        overrides, unguarded = stats.n_safety_overrides, len(stats.unguarded_times)
        action, _ = policy.predict(obs, episode_start=np.array([start]))
        flags.append((stats.n_safety_overrides > overrides,
                      len(stats.unguarded_times) == unguarded))
        start = False
        obs, _, term, trunc, info = env.step(action)
        if term or trunc:
            break
    unsafe = [i for i, (acted, ok) in enumerate(flags) if acted and not ok]
    return {"seed": seed, "collision": bool(info["collision"]),
            "success": bool(info["is_success"]), "steps": len(flags),
            "last_path_step": max((i for i, (acted, _) in enumerate(flags) if not acted),
                                  default=None),
            "unsafe_fallback_steps": len(unsafe),
            "unsafe_fallback_in_last_20": sum(i >= len(flags) - 20 for i in unsafe)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="redarm_gym/AvoidSurprise-v1")
    parser.add_argument("--seeds", required=True, help="comma-separated env seeds")
    parser.add_argument("--planner", default="hs")
    args = parser.parse_args()
    env = gym.make(args.env)
    policy = make_policy(args.planner, env)
    records = [episode(env, policy, int(s)) for s in args.seeds.split(",")]
    print(json.dumps({"env": args.env, "planner": args.planner, "episodes": records}, indent=1))


if __name__ == "__main__":
    main()
