"""Dynamic episodes of the paper reproduction: each policy in the env with moving obstacles."""

from __future__ import annotations

import gymnasium as gym

from planners.benchmark.static_runs import ENV_ID


def run_episodes(policy_spec: str, seeds: list[int],
                 plan_budget: float | None = None) -> list[dict]:
    """Episodes reset with ``seeds`` of one policy; returns ``EpisodeResult`` dicts."""
    from dataclasses import asdict

    import redarm_gym  # noqa: F401 - registers the env ids
    from planners.evaluation import make_any_policy, run_episode

    env = gym.make(ENV_ID)
    try:
        params = {} if plan_budget is None or policy_spec.startswith("sb3:") else {
            "plan_budget": plan_budget}
        policy = make_any_policy(policy_spec, env, **params)
        return [asdict(run_episode(env, policy, s)) | {"policy": policy_spec} for s in seeds]
    finally:
        env.close()
