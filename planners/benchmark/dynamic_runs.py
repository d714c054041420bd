"""Dynamic episodes of the paper reproduction: each policy in the env with moving obstacles."""

from __future__ import annotations

import gymnasium as gym

ENV_ID = "redarm_gym/Avoid-v0"


def make_any_policy(spec: str, env: gym.Env, plan_budget: float | None = None):
    """A scripted policy by planner name, or a learned one as ``sb3:PATH``."""
    if spec.startswith("sb3:"):
        from planners.rl import load_sb3_policy

        return load_sb3_policy(spec[4:], env)
    import planners

    params = {} if plan_budget is None else {"plan_budget": plan_budget}
    return planners.make_policy(spec, env, **params)


def run_episodes(policy_spec: str, seeds: list[int],
                 plan_budget: float | None = None) -> list[dict]:
    """Episodes reset with ``seeds`` of one policy; returns ``EpisodeResult`` dicts."""
    from dataclasses import asdict

    import redarm_gym  # noqa: F401 - registers the env ids
    from planners.rl.evaluation import run_episode

    env = gym.make(ENV_ID)
    try:
        policy = make_any_policy(policy_spec, env, plan_budget)
        return [asdict(run_episode(env, policy, s)) | {"policy": policy_spec} for s in seeds]
    finally:
        env.close()
