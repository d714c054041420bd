"""Run any policy on seeded episodes and summarise them: ``redarm eval``, ``redarm bench``.

Every policy (scripted or learned) is driven through the same loop: episode ``i`` is
``env.reset(seed=seed + i)``, then ``predict(obs, state, episode_start, deterministic=True)``
until the episode terminates or is truncated. So all policies see identical episodes.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass
from typing import Any, Protocol

import gymnasium as gym
import numpy as np


def make_any_policy(spec: str, env: gym.Env, **params: Any) -> Policy:
    """A scripted policy by planner name (``planners.make_policy(spec, env, **params)``) or a
    learned one as ``"sb3:PATH"`` (``planners.rl.load_sb3_policy``; ``params`` must be empty)."""
    if spec.startswith("sb3:"):
        if params:
            raise ValueError(f"sb3 policies take no parameters, got {sorted(params)}")
        from planners.rl import load_sb3_policy

        return load_sb3_policy(spec[4:], env)
    import planners

    return planners.make_policy(spec, env, **params)


class Policy(Protocol):
    """SB3-style policy: ``predict(observation, state, episode_start, deterministic)``."""

    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]: ...


@dataclass(frozen=True)
class EpisodeResult:
    """One evaluated episode."""

    seed: int
    success: bool
    collision: bool
    length: int  # control steps
    sim_time: float  # [s] simulated
    wall_time: float  # [s] wall clock, policy + env
    path_length: float  # info["path_length"] at the end of the episode
    episode_return: float
    final_ee_error: float  # [m]


@dataclass(frozen=True)
class EvalSummary:
    """Aggregate of a list of :class:`EpisodeResult` (rates in [0, 1])."""

    policy: str
    episodes: int
    success_rate: float
    collision_rate: float
    mean_length: float  # control steps
    mean_sim_time: float  # [s]
    mean_wall_time: float  # [s] per episode
    mean_path_length: float  # over successful episodes (NaN if none)
    mean_return: float

    def to_dict(self) -> dict[str, Any]:
        return {k: (None if isinstance(v, float) and math.isnan(v) else v)
                for k, v in asdict(self).items()}


def run_episode(env: gym.Env, policy: Policy, seed: int) -> EpisodeResult:
    """One episode of ``policy`` on ``env`` reset with ``seed``."""
    obs, info = env.reset(seed=seed)
    start, state, ret, steps = time.perf_counter(), None, 0.0, 0
    collided, done = bool(info.get("collision", False)), False
    episode_start = np.ones((1,), dtype=bool)
    while not done:
        action, state = policy.predict(
            obs, state=state, episode_start=episode_start, deterministic=True
        )
        episode_start = np.zeros((1,), dtype=bool)
        obs, reward, terminated, truncated, info = env.step(action)
        ret += float(reward)
        steps += 1
        collided = collided or bool(info.get("collision", False))
        done = terminated or truncated
    control_dt = float(getattr(env.unwrapped, "control_dt", math.nan))
    return EpisodeResult(
        seed=seed,
        success=bool(info.get("is_success", False)) and not collided,
        collision=collided,
        length=steps,
        sim_time=float(getattr(env.unwrapped, "sim_time", steps * control_dt)),
        wall_time=time.perf_counter() - start,
        path_length=float(info.get("path_length", math.nan)),
        episode_return=ret,
        final_ee_error=float(info.get("ee_error", math.nan)),
    )


def evaluate(
    env: gym.Env, policy: Policy, episodes: int, seed: int = 0
) -> list[EpisodeResult]:
    """Episodes ``seed, seed + 1, ..., seed + episodes - 1`` of ``policy`` on ``env``."""
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    return [run_episode(env, policy, seed + i) for i in range(episodes)]


def summarize(name: str, results: list[EpisodeResult]) -> EvalSummary:
    """Rates and means of ``results``; path length is averaged over successes only."""
    n = len(results)
    succ = [r for r in results if r.success]
    return EvalSummary(
        policy=name,
        episodes=n,
        success_rate=len(succ) / n,
        collision_rate=sum(r.collision for r in results) / n,
        mean_length=float(np.mean([r.length for r in results])),
        mean_sim_time=float(np.mean([r.sim_time for r in results])),
        mean_wall_time=float(np.mean([r.wall_time for r in results])),
        mean_path_length=float(np.mean([r.path_length for r in succ])) if succ else math.nan,
        mean_return=float(np.mean([r.episode_return for r in results])),
    )


_COLUMNS = (
    ("policy", "policy", "{}"),
    ("episodes", "episodes", "{:d}"),
    ("success_rate", "success", "{:.1%}"),
    ("collision_rate", "collision", "{:.1%}"),
    ("mean_length", "steps", "{:.1f}"),
    ("mean_sim_time", "sim time [s]", "{:.2f}"),
    ("mean_wall_time", "wall [s]", "{:.3f}"),
    ("mean_path_length", "path (succ.)", "{:.3f}"),
    ("mean_return", "return", "{:.2f}"),
)


def format_table(summaries: list[EvalSummary]) -> str:
    """A Markdown table of ``summaries``, one row per policy."""
    rows = [[head for _, head, _ in _COLUMNS]]
    for s in summaries:
        row = []
        for key, _, fmt in _COLUMNS:
            v = getattr(s, key)
            row.append("n/a" if isinstance(v, float) and math.isnan(v) else fmt.format(v))
        rows.append(row)
    widths = [max(len(r[i]) for r in rows) for i in range(len(_COLUMNS))]
    lines = ["| " + " | ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) + " |"
             for r in rows]
    lines.insert(1, "|" + "|".join("-" * (w + 2) for w in widths) + "|")
    return "\n".join(lines)
