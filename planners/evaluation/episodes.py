"""The one episode loop: any policy (scripted or learned) on seeded episodes of an env.

Episode ``i`` of :func:`evaluate` is ``env.reset(seed=seed + i)``, then
``predict(obs, state, episode_start, deterministic=True)`` until the episode terminates or is
truncated, so every policy sees identical episodes. The wall-clock time of every ``predict``
call is recorded. With ``realtime=True`` that time passes in simulation: for each whole control
period the policy computed, the env steps once more with the previous command held (the
observations of those steps are not shown to the policy), so slow thinking costs what it would
cost on a robot. A ``predict`` that returns within one control period costs nothing extra: the
env's step already models a command applied for one period.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, fields
from typing import Any, Protocol

import gymnasium as gym
import numpy as np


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
    """One evaluated episode (times in s unless the name says ms, distances in m)."""

    seed: int
    success: bool  # info["is_success"] at the end and no collision during the episode
    collision: bool  # PyBullet contact at any step (the env's ground truth)
    timeout: bool  # neither: truncated by the time limit
    length: int  # control steps, held ones included
    held_steps: int  # control steps the previous command was held while the policy computed
    sim_time: float  # [s] simulated
    wall_time: float  # [s] wall clock, policy + env
    path_length: float  # info["path_length"] at the end of the episode
    episode_return: float
    final_ee_error: float  # [m] tool-target distance at the end
    min_clearance: float  # [m] smallest info["min_clearance"] over the episode
    step_times_ms: tuple[float, ...]  # wall-clock time of each predict call [ms]

    def to_record(self) -> dict[str, Any]:
        """A JSON-ready dict (non-finite floats as None); :meth:`from_record` inverts it."""
        out = asdict(self)
        out["step_times_ms"] = list(self.step_times_ms)
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                for k, v in out.items()}

    @classmethod
    def from_record(cls, record: dict[str, Any]) -> EpisodeResult:
        """The result a :meth:`to_record` dict describes (None floats back to NaN)."""
        values = {}
        for f in fields(cls):
            v = record[f.name]
            values[f.name] = math.nan if v is None else v
        values["step_times_ms"] = tuple(float(x) for x in record["step_times_ms"])
        return cls(**values)


Observer = Callable[[gym.Env, dict[str, Any]], None]
"""Called as ``observe(env, info)`` after the reset and after every env step (held ones too)."""


def run_episode(env: gym.Env, policy: Policy, seed: int, realtime: bool = False,
                observe: Observer | None = None) -> EpisodeResult:
    """One episode of ``policy`` on ``env`` reset with ``seed`` (see the module docstring);
    ``observe`` sees the env after every step (for rendering or logging)."""
    obs, info = env.reset(seed=seed)
    if observe is not None:
        observe(env, info)
    control_dt = float(env.unwrapped.control_dt) if realtime else math.inf
    held_action = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
    start, state, ret, steps, held = time.perf_counter(), None, 0.0, 0, 0
    step_times: list[float] = []
    collided, done = bool(info.get("collision", False)), False
    min_clearance = float(info.get("min_clearance", math.inf))
    episode_start = np.ones((1,), dtype=bool)

    def advance(action: np.ndarray) -> None:
        nonlocal obs, info, ret, steps, collided, done, min_clearance
        obs, reward, terminated, truncated, info = env.step(action)
        ret += float(reward)
        steps += 1
        collided = collided or bool(info.get("collision", False))
        min_clearance = min(min_clearance, float(info.get("min_clearance", math.inf)))
        done = bool(terminated or truncated)
        if observe is not None:
            observe(env, info)

    while not done:
        t0 = time.perf_counter()
        action, state = policy.predict(
            obs, state=state, episode_start=episode_start, deterministic=True
        )
        compute = time.perf_counter() - t0
        step_times.append(compute * 1e3)
        episode_start = np.zeros((1,), dtype=bool)
        for _ in range(int(compute // control_dt) if realtime else 0):
            advance(held_action)
            held += 1
            if done:
                break
        if not done:
            advance(action)
            held_action = np.asarray(action)
    success = bool(info.get("is_success", False)) and not collided
    return EpisodeResult(
        seed=seed,
        success=success,
        collision=collided,
        timeout=not success and not collided,
        length=steps,
        held_steps=held,
        sim_time=float(getattr(env.unwrapped, "sim_time", math.nan)),
        wall_time=time.perf_counter() - start,
        path_length=float(info.get("path_length", math.nan)),
        episode_return=ret,
        final_ee_error=float(info.get("ee_error", math.nan)),
        min_clearance=min_clearance,
        step_times_ms=tuple(step_times),
    )


def evaluate(env: gym.Env, policy: Policy, episodes: int, seed: int = 0,
             realtime: bool = False) -> list[EpisodeResult]:
    """Episodes ``seed, seed + 1, ..., seed + episodes - 1`` of ``policy`` on ``env``."""
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    return [run_episode(env, policy, seed + i, realtime) for i in range(episodes)]
