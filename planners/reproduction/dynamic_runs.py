"""Dynamic episodes of the paper reproduction: each policy in the env with moving obstacles."""

from __future__ import annotations

import redarm_gym
from planners.evaluation import make_env, run_episode
from planners.reproduction.policies import make_any_policy


def run_episodes(policy_spec: str, seeds: list[int], plan_budget: float | None = None,
                 env_id: str = redarm_gym.DEFAULT_ENV_ID, realtime: bool = False
                 ) -> list[dict]:
    """Episodes reset with ``seeds`` of one policy; returns ``EpisodeResult`` records with the
    policy's name under ``"policy"``."""
    env = make_env(env_id)
    try:
        params = {} if plan_budget is None or policy_spec.startswith("sb3:") else {
            "plan_budget": plan_budget}
        policy = make_any_policy(policy_spec, env, **params)
        return [run_episode(env, policy, s, realtime).to_record() | {"policy": policy_spec}
                for s in seeds]
    finally:
        env.close()
