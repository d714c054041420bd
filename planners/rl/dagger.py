"""``run_dagger(config)``: behaviour cloning from the scripted expert, then DAgger rounds.

Round 0: the expert drives ``demo_episodes`` episodes (on the ``curriculum`` envs first, then
on the target env); the SB3 actor is cloned on them (``bc.clone``). Round r >= 1: episodes are
driven by the student, each step by the expert with probability ``beta * beta_decay**(r-1)``;
every visited state is labelled with the expert's action, added to the aggregate, and the
actor is trained further on the whole aggregate. After each round the student is evaluated on
``eval_episodes`` seeded episodes of the target env (``eval.csv``: success against the env steps
collected so far); ``best_model.zip`` is the best round (success, then fewer collisions, then
return), ``model.zip`` the last; ``demonstrations.npz`` (and ``validation.npz``, the held-out
expert episodes) hold the labels so far, rewritten after every round.

Seeds: collection episodes use ``seed, seed + 1, ...`` (one seed per episode, never reused) and
must stay below ``eval_seed``; evaluation uses ``eval_seed, eval_seed + 1, ...``. Defaults keep
both in the tuning range (0-9,999); report figures on seeds >= 1,000,000 with ``redarm eval``.
"""

from __future__ import annotations

import json
import multiprocessing
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.vec_env import DummyVecEnv

import redarm_gym
from planners.evaluation import EpisodeResult, evaluate, make_env, summarize
from planners.rl.algorithms import Algorithm, build_model
from planners.rl.bc import bc_loss, clone
from planners.rl.callbacks import append_csv_row
from planners.rl.checkpoints import save_model
from planners.rl.clearance import ClearanceFeatures
from planners.rl.demonstrations import DemonstrationError, Demonstrations, collect_parallel
from planners.rl.features import IKGoalFeatures
from planners.rl.metadata import ModelMetadata, command_line, jsonable

DAGGER_FIELDS = ("round", "timesteps", "success_rate", "collision_rate", "mean_return",
                 "mean_length", "beta", "dataset", "train_loss", "validation_loss",
                 "expert_success_rate", "wall_time_s")


@dataclass(frozen=True)
class DaggerConfig:
    """An imitation run (see module docstring); sizes in episodes, rates in [0, 1]."""

    out_dir: Path
    env_id: str = redarm_gym.DEFAULT_ENV_ID
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    curriculum: tuple[str, ...] = ()  # env ids whose expert episodes come before the target's
    curriculum_episodes: int = 0  # expert episodes per curriculum env
    algo: Algorithm = Algorithm.SAC
    seed: int = 0
    net_arch: tuple[int, ...] = (256, 256)
    ik_features: bool = False  # features.IKGoalFeatures instead of GoalFeatures
    clearance_features: bool = False  # clearance.ClearanceFeatures (IK + obstacle clearances)
    demo_episodes: int = 100
    privileged_expert: bool = True  # False: the observation-only scripted policy labels
    expert_options: dict[str, Any] = field(default_factory=dict)  # make_policy options
    memoryless_expert: bool = False  # the expert is reset before every label (demonstrations)
    demo_noise: float = 0.0  # DART perturbation of the expert's executed actions (all rounds)
    rounds: int = 4
    episodes_per_round: int = 50
    beta: float = 0.5
    beta_decay: float = 0.5
    epochs: int = 20
    batch_size: int = 256
    learning_rate: float = 1e-3
    weight_decay: float = 0.0  # AdamW's decoupled weight decay (0: Adam)
    validation_episodes: int = 0  # held-out expert episodes: early stopping of every fit
    eval_episodes: int = 50
    eval_seed: int = 9_000
    n_workers: int = 2
    torch_threads: int = 1

    def validate(self) -> None:
        if self.algo not in (Algorithm.SAC, Algorithm.TD3):
            raise DemonstrationError(f"imitation needs sac or td3, not {self.algo.value}")
        for name in ("demo_episodes", "epochs", "batch_size", "n_workers", "eval_episodes"):
            if getattr(self, name) < 1:
                raise DemonstrationError(f"{name} must be >= 1, got {getattr(self, name)}")
        if min(self.rounds, self.episodes_per_round, self.curriculum_episodes,
               self.validation_episodes) < 0:
            raise DemonstrationError("rounds, episodes_per_round, curriculum_episodes and "
                                     "validation_episodes must be >= 0")
        if not 0.0 <= self.demo_noise < np.inf:
            raise DemonstrationError(f"demo_noise must be >= 0, got {self.demo_noise}")
        for name in ("beta", "beta_decay"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise DemonstrationError(f"{name} must be in [0, 1], got {getattr(self, name)}")
        last = self.seed + self.total_collection_episodes
        if self.seed < 0 or last > self.eval_seed:
            raise DemonstrationError(
                f"collection seeds {self.seed}..{last - 1} must be >= 0 and below the "
                f"evaluation seeds (eval_seed={self.eval_seed})")

    @property
    def total_collection_episodes(self) -> int:
        return (len(self.curriculum) * self.curriculum_episodes + self.demo_episodes
                + self.validation_episodes + self.rounds * self.episodes_per_round)


@dataclass(frozen=True)
class DaggerResult:
    model_path: Path  # best round's model
    history: list[dict[str, float]]
    wall_time: float  # [s]
    model: BaseAlgorithm  # last round's model, in memory


def _eval_worker(args: tuple) -> list[EpisodeResult]:
    env_id, env_kwargs, policy, seeds = args
    torch.set_num_threads(1)
    env = make_env(env_id, env_kwargs)
    try:
        return [r for s in seeds for r in evaluate(env, policy, 1, int(s))]
    finally:
        env.close()


def evaluate_parallel(env_id: str, env_kwargs: dict[str, Any], policy: Any, episodes: int,
                      seed: int, n_workers: int) -> list[EpisodeResult]:
    """``evaluate`` on seeds ``seed .. seed + episodes - 1`` split over ``n_workers``."""
    seeds = np.arange(seed, seed + episodes)
    if n_workers == 1:
        return _eval_worker((env_id, env_kwargs, policy, seeds))
    jobs = [(env_id, env_kwargs, policy, c) for c in np.array_split(seeds, n_workers) if len(c)]
    with ProcessPoolExecutor(len(jobs), mp_context=multiprocessing.get_context("forkserver")) \
            as pool:
        return [r for part in pool.map(_eval_worker, jobs) for r in part]


def _rank(row: dict[str, float]) -> tuple[float, float, float]:
    return (row["success_rate"], -row["collision_rate"], row["mean_return"])


def build_student(config: DaggerConfig) -> BaseAlgorithm:
    """A fresh SB3 model on the target env whose actor will be trained by imitation."""
    vec = DummyVecEnv([lambda: make_env(config.env_id, config.env_kwargs)])
    vec.seed(config.seed)
    hyperparams: dict[str, Any] = {"buffer_size": 1_000}
    if config.clearance_features:
        hyperparams["policy_kwargs"] = {"features_extractor_class": ClearanceFeatures}
    elif config.ik_features:
        hyperparams["policy_kwargs"] = {"features_extractor_class": IKGoalFeatures}
    return build_model(config.algo, vec, her=False, seed=config.seed, net_arch=config.net_arch,
                       hyperparams=hyperparams)


def run_dagger(config: DaggerConfig) -> DaggerResult:
    """Run the imitation pipeline of the module docstring; writes into ``config.out_dir``."""
    config.validate()
    out = Path(config.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    csv_path = out / "eval.csv"
    if csv_path.exists():
        csv_path.unlink()
    torch.set_num_threads(config.torch_threads)
    probe = make_env(config.env_id, config.env_kwargs)
    template = ModelMetadata.from_env(
        probe, algo=config.algo.value, her=False, num_timesteps=0, seed=config.seed,
        command_line=command_line(), extra={"method": "bc+dagger",
                                            "dagger": jsonable(asdict(config))})
    probe.close()
    model = build_student(config)
    t0 = time.perf_counter()
    next_seed = config.seed
    demos = Demonstrations.empty()
    validation: Demonstrations | None = None

    def seeds(n: int) -> range:
        nonlocal next_seed
        out_seeds = range(next_seed, next_seed + n)
        next_seed += n
        return out_seeds

    history: list[dict[str, float]] = []
    best: tuple[float, float, float] | None = None
    for r in range(config.rounds + 1):
        if r == 0:
            new = Demonstrations.empty()
            for env_id in config.curriculum:
                new = new + collect_parallel(env_id, {}, seeds(config.curriculum_episodes),
                                             rng_seed=config.seed, n_workers=config.n_workers,
                                             noise=config.demo_noise,
                                   privileged=config.privileged_expert,
                                   expert_options=config.expert_options,
                                   memoryless=config.memoryless_expert)
            new = new + collect_parallel(config.env_id, config.env_kwargs,
                                         seeds(config.demo_episodes), rng_seed=config.seed,
                                         n_workers=config.n_workers, noise=config.demo_noise,
                                   privileged=config.privileged_expert,
                                   expert_options=config.expert_options,
                                   memoryless=config.memoryless_expert)
            if config.validation_episodes:
                validation = collect_parallel(
                    config.env_id, config.env_kwargs, seeds(config.validation_episodes),
                    rng_seed=config.seed, n_workers=config.n_workers,
                    privileged=config.privileged_expert,
                    expert_options=config.expert_options,
                    memoryless=config.memoryless_expert)
            beta = 1.0
        else:
            beta = config.beta * config.beta_decay ** (r - 1)
            new = collect_parallel(config.env_id, config.env_kwargs,
                                   seeds(config.episodes_per_round), student=model.policy,
                                   beta=beta, rng_seed=config.seed + 1000 * r,
                                   n_workers=config.n_workers, noise=config.demo_noise,
                                   privileged=config.privileged_expert,
                                   expert_options=config.expert_options,
                                   memoryless=config.memoryless_expert)
        demos = demos + new
        val_losses: list[float] = []
        losses = clone(model, demos, config.epochs, config.batch_size, config.learning_rate,
                       seed=config.seed + r, weight_decay=config.weight_decay,
                       validation=validation, validation_losses=val_losses)
        model.num_timesteps = demos.env_steps
        s = summarize("student", evaluate_parallel(
            config.env_id, config.env_kwargs, model.policy, config.eval_episodes,
            config.eval_seed, config.n_workers))
        row = {
            "round": float(r), "timesteps": float(demos.env_steps),
            "success_rate": s.success_rate, "collision_rate": s.collision_rate,
            "mean_return": s.mean_return, "mean_length": s.mean_length, "beta": beta,
            "dataset": float(len(demos)), "train_loss": losses[-1],
            "validation_loss": min(val_losses) if val_losses else float("nan"),
            "expert_success_rate": float(np.mean([e["success"] for e in new.episodes]))
            if new.episodes else float("nan"),
            "wall_time_s": time.perf_counter() - t0,
        }
        history.append(row)
        append_csv_row(csv_path, DAGGER_FIELDS, row)
        save_model(model, out / "model.zip", template)
        demos.save(out / "demonstrations.npz")  # every round: a stopped run keeps its labels
        if validation is not None:
            validation.save(out / "validation.npz")
        if best is None or _rank(row) > best:
            best = _rank(row)
            save_model(model, out / "best_model.zip", template)
    wall = time.perf_counter() - t0
    (out / "run.json").write_text(json.dumps(jsonable({
        "config": asdict(config), "command_line": template.command_line,
        "wall_time_s": wall, "final_bc_loss": bc_loss(model, demos),
        "versions": template.versions, "git_commit": template.git_commit,
    }), indent=2, sort_keys=True) + "\n")
    return DaggerResult(out / "best_model.zip", history, wall, model)
