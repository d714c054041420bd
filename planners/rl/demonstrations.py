"""Demonstrations: observations paired with the scripted expert's action, from any driver.

``collect`` runs episodes in which, every step, the expert (``make_expert``: the ``hs``
scripted policy; by default the privileged oracle, which reads the live env) is asked for its
action on the current state, and the action actually executed is the expert's with probability
``beta`` and the student's otherwise (the DAgger mixture; ``student=None``: the expert drives). With
``noise`` > 0 the executed expert action is perturbed by Gaussian noise of that standard
deviation (in the normalised action box, then clipped; DART, Laskey et al. 2017): the expert
then shows how it corrects small deviations from its own plan. Every visited state is stored
with the expert's clean label, whoever drove. The student is an SB3 policy and sees
only the observation dict; the expert's privileged reads never enter the dataset.

With ``memoryless=True`` the expert is reset before every label (``episode_start`` at every
step): it plans afresh from the current observation and keeps no path between steps, so its
label is a function of the observation alone (its random generator is reseeded from the goal
at each reset), which a feed-forward student can represent; by default one expert is reset at
each episode's start only and keeps its path through the episode.

``collect_parallel`` spreads the episodes over worker processes (one per core).
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from planners.evaluation import make_env
from planners.rl.errors import RLError

EXPERT = "hs"  # the scripted planner that labels demonstrations


class DemonstrationError(RLError):
    """Malformed demonstrations or collection settings."""


@dataclass
class Demonstrations:
    """Labelled states: ``observations[key]`` (N, ...) float32, ``actions`` (N, act_dim)."""

    observations: dict[str, np.ndarray]
    actions: np.ndarray
    episodes: list[dict[str, float]] = field(default_factory=list)  # per-episode outcomes

    def __post_init__(self) -> None:
        n = len(self.actions)
        for key, value in self.observations.items():
            if len(value) != n:
                raise DemonstrationError(
                    f"observations[{key!r}] has {len(value)} rows, actions {n}")

    def __len__(self) -> int:
        return len(self.actions)

    @property
    def env_steps(self) -> int:
        """Env steps taken to collect these (one label per step)."""
        return len(self)

    def __add__(self, other: Demonstrations) -> Demonstrations:
        """The aggregate of both datasets (DAgger's union)."""
        if len(self) == 0:
            return other
        if len(other) == 0:
            return self
        if set(self.observations) != set(other.observations):
            raise DemonstrationError(
                f"observation keys differ: {sorted(self.observations)} vs "
                f"{sorted(other.observations)}")
        obs = {k: np.concatenate([v, other.observations[k]]) for k, v in self.observations.items()}
        return Demonstrations(obs, np.concatenate([self.actions, other.actions]),
                              self.episodes + other.episodes)

    @classmethod
    def empty(cls) -> Demonstrations:
        return cls({}, np.zeros((0, 0), dtype=np.float32))

    def save(self, path: Path) -> None:
        """``path`` (.npz): arrays only (no pickled objects)."""
        arrays = {f"obs_{k}": v for k, v in self.observations.items()}
        np.savez_compressed(path, actions=self.actions, **arrays)

    @classmethod
    def load(cls, path: Path) -> Demonstrations:
        with np.load(path, allow_pickle=False) as data:
            obs = {k[4:]: data[k] for k in data.files if k.startswith("obs_")}
            return cls(obs, data["actions"])


def make_expert(env: Any, seed: int = 0, privileged: bool = True,
                options: dict[str, Any] | None = None) -> Any:
    """The scripted expert on ``env`` (``planners.make_policy``): the oracle that reads the
    obstacles' true motion (``privileged=True``) or the observation-only one; ``options``:
    more ``make_policy`` options (e.g. ``safety_margin`` [m], ``min_clearance`` [m])."""
    from planners import make_policy

    return make_policy(EXPERT, env, seed=seed, privileged=privileged, **(options or {}))


def _stack(rows: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    return {k: np.stack([r[k] for r in rows]).astype(np.float32) for k in rows[0]}


def collect(
    env_id: str,
    env_kwargs: dict[str, Any],
    seeds: Sequence[int],
    student: Any = None,
    beta: float = 1.0,
    rng_seed: int = 0,
    noise: float = 0.0,
    privileged: bool = True,
    expert_options: dict[str, Any] | None = None,
    memoryless: bool = False,
) -> Demonstrations:
    """One episode per seed; every step labelled with the expert's action (module docstring).

    ``student``: anything with SB3's ``predict`` (deterministic actions are used), or None.
    ``beta`` in [0, 1]: probability that the expert's action is executed at a step; ``noise``
    >= 0: standard deviation of the perturbation of executed expert actions;
    ``expert_options``: passed to :func:`make_expert`; ``memoryless``: the expert is reset
    before every label (module docstring).
    """
    if not 0.0 <= beta <= 1.0:
        raise DemonstrationError(f"beta must be in [0, 1], got {beta!r}")
    if not 0.0 <= noise < np.inf:
        raise DemonstrationError(f"noise must be a finite number >= 0, got {noise!r}")
    if student is None and beta < 1.0:
        raise DemonstrationError("beta < 1 needs a student policy to drive the other steps")
    rng = np.random.default_rng(rng_seed)
    env = make_env(env_id, env_kwargs)
    expert = make_expert(env, seed=rng_seed, privileged=privileged, options=expert_options)
    rows: list[dict[str, np.ndarray]] = []
    labels: list[np.ndarray] = []
    episodes: list[dict[str, float]] = []
    try:
        for seed in seeds:
            obs, info = env.reset(seed=int(seed))
            start, done, steps, collided = True, False, 0, False
            while not done:
                label, _ = expert.predict(obs, episode_start=np.array([start or memoryless]))
                start = False
                action = label
                if student is not None and rng.random() >= beta:
                    action, _ = student.predict(obs, deterministic=True)
                elif noise > 0.0:
                    action = np.clip(label + rng.normal(0.0, noise, np.shape(label)), -1.0, 1.0)
                rows.append({k: np.asarray(v, dtype=np.float32) for k, v in obs.items()})
                labels.append(np.asarray(label, dtype=np.float32))
                obs, _, terminated, truncated, info = env.step(action)
                collided = collided or bool(info.get("collision", False))
                steps += 1
                done = bool(terminated or truncated)
            episodes.append({"seed": float(seed), "steps": float(steps),
                             "success": float(bool(info.get("is_success", False))),
                             "collision": float(collided)})
    finally:
        env.close()
    if not rows:
        return Demonstrations.empty()
    return Demonstrations(_stack(rows), np.stack(labels), episodes)


def _collect_worker(args: tuple) -> Demonstrations:
    import torch

    torch.set_num_threads(1)
    return collect(*args)


def collect_parallel(
    env_id: str,
    env_kwargs: dict[str, Any],
    seeds: Sequence[int],
    student: Any = None,
    beta: float = 1.0,
    rng_seed: int = 0,
    n_workers: int = 2,
    noise: float = 0.0,
    privileged: bool = True,
    expert_options: dict[str, Any] | None = None,
    memoryless: bool = False,
) -> Demonstrations:
    """:func:`collect` with the seeds split into ``n_workers`` contiguous chunks, one process
    each (``n_workers=1``: in this process). Worker ``i`` mixes with rng seed ``rng_seed + i``;
    the result is in seed order, so it does not depend on scheduling."""
    if n_workers < 1:
        raise DemonstrationError(f"n_workers must be >= 1, got {n_workers}")
    seeds = list(seeds)
    if n_workers == 1 or len(seeds) < 2:
        return collect(env_id, env_kwargs, seeds, student, beta, rng_seed, noise, privileged,
                       expert_options, memoryless)
    chunks = [list(c) for c in np.array_split(np.asarray(seeds), n_workers) if len(c)]
    jobs = [(env_id, env_kwargs, c, student, beta, rng_seed + i, noise, privileged,
             expert_options, memoryless)
            for i, c in enumerate(chunks)]
    ctx = multiprocessing.get_context("forkserver")
    with ProcessPoolExecutor(max_workers=len(jobs), mp_context=ctx) as pool:
        parts = list(pool.map(_collect_worker, jobs))
    total = Demonstrations.empty()
    for part in parts:
        total = total + part
    return total
