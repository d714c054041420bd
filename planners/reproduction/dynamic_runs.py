"""Dynamic episodes: one policy on one seeded episode of an env, as a picklable work item.

Used by ``redarm bench`` (the tier x policy x mode matrix) and ``redarm eval``. Each worker
process keeps the env and the policy of its last item and reuses them while the next item asks
for the same ones: episodes do not depend on what ran before them (``run_episode`` resets the
env with the episode's seed, the policy restarts at ``episode_start``), so how items are spread
over processes changes no seeded result.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from planners.evaluation import make_env, run_episode
from planners.reproduction.policies import STRAIGHT_LINE, make_any_policy

_cache: dict[str, Any] = {}  # this process's last (key, env, policy)


def _env_and_policy(env_id: str, env_kwargs: dict, spec: str, params: dict) -> tuple:
    key = json.dumps([env_id, env_kwargs, spec, params], sort_keys=True)
    if _cache.get("key") != key:
        if "env" in _cache:
            _cache.pop("env").close()
            _cache.clear()
        env = make_env(env_id, env_kwargs)
        try:
            policy = make_any_policy(spec, env, **params)
        except BaseException:
            env.close()
            raise
        _cache.update(key=key, env=env, policy=policy)
        _warm_up(env, policy)
    return _cache["env"], _cache["policy"]


def _warm_up(env: Any, policy: Any) -> None:
    """One reset (tuning seed 0) and one ``predict``, unmeasured: a new process loads its
    compiled kernels here, not in the first measured step of an episode."""
    obs, _ = env.reset(seed=0)
    policy.predict(obs, state=None, episode_start=np.ones((1,), dtype=bool), deterministic=True)


def policy_params(spec: str, privileged: bool = False, params: dict | None = None) -> dict:
    """The keyword arguments ``make_any_policy`` gets: ``params`` for scripted policies plus
    ``privileged=True`` if asked; none for ``sb3:`` agents (they read the observation only) and
    the straight line (it ignores the obstacles)."""
    if spec.startswith("sb3:") or spec == STRAIGHT_LINE:
        return {}
    return {**(params or {}), **({"privileged": True} if privileged else {})}


def run_dynamic_episode(env_id: str, spec: str, params: dict, seed: int,
                        realtime: bool = False, env_kwargs: dict | None = None
                        ) -> dict[str, Any]:
    """One episode of policy ``spec`` (built with ``params``) on ``env_id`` reset with
    ``seed``: the ``EpisodeResult`` record."""
    env, policy = _env_and_policy(env_id, env_kwargs or {}, spec, params)
    return run_episode(env, policy, seed, realtime).to_record()

