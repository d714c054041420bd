"""``train(config)``: one SB3 training run with checkpoints, evaluation, Ctrl-C and resume.

What the agent is given: exactly the env's observation dict (``observation``,
``achieved_goal``, ``desired_goal``) as any user of ``gym.make`` gets it; it never reads
``env.unwrapped`` (no obstacle list, no goal configuration, no checker). The training reward
is the env's (``reward="env"``) or the progress reward of ``rewards`` (``"progress"``); HER
relabels goals with the ``compute_reward`` of that reward. Evaluation always uses the env.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import torch
from stable_baselines3.common.base_class import BaseAlgorithm

import redarm_gym
from planners.evaluation import make_env
from planners.rl.algorithms import Algorithm, build_model
from planners.rl.callbacks import CheckpointEvery, FrozenActorWarmup, StopOnSigint, SuccessEval
from planners.rl.checkpoints import REPLAY_BUFFER, latest_checkpoint, save_checkpoint, save_model
from planners.rl.demo_bc import QFilteredBC
from planners.rl.demo_replay import DemoReplayStats, add_expert_episodes
from planners.rl.envs import make_vec_env
from planners.rl.errors import EnvMismatchError, RLError
from planners.rl.metadata import ModelMetadata, command_line, jsonable
from planners.rl.policy import model_zip
from planners.rl.rewards import RewardChoice


@dataclass(frozen=True)
class TrainConfig:
    """A training run; ``hyperparams`` override the SB3 defaults of ``algorithms``."""

    algo: Algorithm
    out_dir: Path
    total_timesteps: int
    env_id: str = redarm_gym.DEFAULT_ENV_ID
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    her: bool = False
    reward: RewardChoice = RewardChoice.ENV  # training reward (see ``rewards``)
    reward_kwargs: dict[str, Any] = field(default_factory=dict)
    n_envs: int = 1
    seed: int = 0
    net_arch: tuple[int, ...] = (256, 256)
    features: str = "goal"  # algorithms.FEATURES key: the networks' feature extractor
    init_actor: Path | None = None  # a SAC/TD3 model whose actor weights start the run's
    init_model: Path | None = None  # a model of the same algo whose networks all start the run's
    demo_episodes: int = 0  # expert episodes added to the replay buffer before RL (demo_replay)
    demo_seed: int = 0  # their seeds: demo_seed, demo_seed + 1, ...
    expert_options: dict[str, Any] = field(default_factory=dict)  # make_expert options
    demo_bc_lr: float = 0.0  # > 0: Q-filtered BC on those episodes at this rate (demo_bc)
    actor_warmup: int = 0  # env steps of this run with the actor frozen (critic warm-up)
    hyperparams: dict[str, Any] = field(default_factory=dict)
    eval_freq: int = 5_000  # env steps between evaluations (0: none)
    eval_episodes: int = 20
    eval_seed: int = 1_000_000  # evaluation episodes use seeds eval_seed, eval_seed + 1, ...
    checkpoint_freq: int = 10_000  # env steps between checkpoints (0: none)
    resume: bool = False
    progress_bar: bool = True
    tensorboard: bool = True
    torch_threads: int = 1
    verbose: int = 0

    def validate(self) -> None:
        if self.total_timesteps < 1:
            raise RLError(f"timesteps must be >= 1, got {self.total_timesteps}")
        if self.n_envs < 1:
            raise RLError(f"n_envs must be >= 1, got {self.n_envs}")
        if self.her and not self.algo.off_policy:
            raise RLError(f"--her needs an off-policy algorithm (sac, td3), not {self.algo.value}")
        if self.init_actor is not None and self.init_model is not None:
            raise RLError("--init-actor and --init-model exclude each other")
        if self.actor_warmup < 0:
            raise RLError(f"actor_warmup must be >= 0, got {self.actor_warmup}")
        if self.demo_episodes < 0:
            raise RLError(f"demo_episodes must be >= 0, got {self.demo_episodes}")
        if self.demo_episodes > 0 and (not self.algo.off_policy or self.n_envs != 1):
            raise RLError("--demo-episodes needs an off-policy algorithm and --n-envs 1")
        if self.demo_bc_lr < 0 or (self.demo_bc_lr > 0 and (
                self.demo_episodes == 0 or self.resume or self.algo is not Algorithm.SAC)):
            raise RLError("--demo-bc-lr needs SAC, --demo-episodes > 0 and a fresh run (no "
                          f"--resume), and a rate >= 0; got {self.demo_bc_lr}")
        if self.eval_freq > 0 and self.eval_episodes < 1:
            raise RLError(f"eval_episodes must be >= 1, got {self.eval_episodes}")


@dataclass(frozen=True)
class TrainResult:
    """Outcome of :func:`train`."""

    model_path: Path  # final model, or the Ctrl-C checkpoint
    num_timesteps: int
    wall_time: float  # [s] of this invocation
    steps_per_second: float  # env steps of this invocation / wall time
    interrupted: bool
    eval_history: list[dict[str, float]]
    model: BaseAlgorithm  # the trained model, in memory


def _run_json(config: TrainConfig) -> Path:
    return Path(config.out_dir) / "run.json"


def _check_resume_settings(config: TrainConfig) -> None:
    path = _run_json(config)
    if not path.is_file():
        return
    saved = json.loads(path.read_text())["config"]
    for key in ("algo", "env_id", "env_kwargs", "her", "reward", "reward_kwargs"):
        now = jsonable(asdict(config)[key])
        if saved.get(key) != now:
            raise EnvMismatchError(
                f"--resume: {key}={now!r} but the run in {config.out_dir} used {saved.get(key)!r}"
            )


def _write_run_json(config: TrainConfig, updates: dict[str, Any]) -> None:
    path = _run_json(config)
    data = json.loads(path.read_text()) if path.is_file() else {"invocations": []}
    data["config"] = jsonable(asdict(config))
    data["invocations"].append(jsonable(updates))
    data["total_wall_time_s"] = sum(i.get("wall_time_s", 0.0) for i in data["invocations"])
    path.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")


def _write_demo_json(config: TrainConfig, stats: DemoReplayStats) -> None:
    path = Path(config.out_dir) / "demo_replay.json"
    path.write_text(json.dumps(jsonable(asdict(stats)), indent=2, sort_keys=True) + "\n")


def _weights_of(model: BaseAlgorithm, path: Path) -> BaseAlgorithm:
    """The model at ``path``, of ``model``'s algorithm, loaded for its weights (no buffer)."""
    return type(model).load(path, device="cpu", custom_objects={
        "buffer_size": 1, "replay_buffer_class": None, "replay_buffer_kwargs": {}})


def start_from_actor(model: BaseAlgorithm, path: Path) -> None:
    """Copy the actor (and TD3's target actor) of the SB3 model at ``path`` into ``model``
    (same algorithm, spaces, features and net_arch; e.g. a behaviour-cloned one), so RL
    fine-tunes it. Raises ``RLError`` when the networks differ."""
    source = _weights_of(model, path)
    try:
        model.actor.load_state_dict(source.actor.state_dict())
    except RuntimeError as err:
        raise RLError(f"the actor of {path} does not fit this model: {err}") from None
    if hasattr(model, "actor_target"):
        model.actor_target.load_state_dict(source.actor.state_dict())


def start_from_model(model: BaseAlgorithm, path: Path) -> None:
    """Copy every network of the SB3 model at ``path`` (actor, critics and their targets; SAC's
    entropy coefficient) into ``model`` (same algorithm, spaces, features and net_arch), so RL
    continues from it with a new buffer, reward or settings. Raises ``RLError`` when the
    networks differ."""
    source = _weights_of(model, path)
    try:
        model.policy.load_state_dict(source.policy.state_dict())
    except RuntimeError as err:
        raise RLError(f"the networks of {path} do not fit this model: {err}") from None
    source_coef = getattr(source, "log_ent_coef", None)
    target_coef = getattr(model, "log_ent_coef", None)
    if source_coef is not None and target_coef is not None:
        with torch.no_grad():
            target_coef.copy_(source_coef)


def train(config: TrainConfig) -> TrainResult:
    """Train (or, with ``resume``, continue) until ``total_timesteps`` env steps in total."""
    config.validate()
    out = Path(config.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(config.torch_threads)
    if config.resume:
        _check_resume_settings(config)
    probe = make_env(config.env_id, config.env_kwargs)
    template = ModelMetadata.from_env(
        probe, algo=config.algo.value, her=config.her, num_timesteps=0, seed=config.seed,
        command_line=command_line(),
        extra={"reward": config.reward.value, "reward_kwargs": jsonable(config.reward_kwargs)},
    )
    probe.close()
    vec = make_vec_env(config.env_id, config.env_kwargs, config.n_envs, config.seed,
                       config.reward, config.reward_kwargs)
    tb = out / "tb" if config.tensorboard else None
    try:
        if config.resume:
            ckpt = model_zip(latest_checkpoint(out))
            ModelMetadata.load(ckpt).check_env(make_env(config.env_id, config.env_kwargs))
            model = config.algo.sb3_class.load(ckpt, env=vec, device="cpu",
                tensorboard_log=None if tb is None else str(tb),
            )
            buffer = ckpt.parent / REPLAY_BUFFER
            if config.algo.off_policy and buffer.is_file():
                model.load_replay_buffer(buffer)
        else:
            model = build_model(
                config.algo, vec, her=config.her, seed=config.seed, net_arch=config.net_arch,
                hyperparams=config.hyperparams, tensorboard_log=tb, verbose=config.verbose,
                features=config.features,
            )
            if config.init_actor is not None:
                start_from_actor(model, Path(config.init_actor))
            if config.init_model is not None:
                start_from_model(model, Path(config.init_model))
            if config.demo_episodes > 0:
                demos = add_expert_episodes(
                    model, config.env_id, config.env_kwargs,
                    range(config.demo_seed, config.demo_seed + config.demo_episodes),
                    config.reward, config.reward_kwargs, expert_options=config.expert_options,
                    expert_seed=config.seed)
                _write_demo_json(config, DemoReplayStats.of(demos))
        start_steps = int(model.num_timesteps)
        remaining = max(config.total_timesteps - start_steps, 0)
        stopper = StopOnSigint()
        evaluator = SuccessEval(
            lambda: make_env(config.env_id, config.env_kwargs), config.eval_freq,
            config.eval_episodes, config.eval_seed, out, template,
        )
        callbacks = [stopper, CheckpointEvery(config.checkpoint_freq, out, template), evaluator]
        if config.actor_warmup > 0:
            callbacks.insert(0, FrozenActorWarmup(config.actor_warmup))
        if config.demo_bc_lr > 0:
            callbacks.append(QFilteredBC(demos, every=model.train_freq.frequency,
                                         learning_starts=max(model.learning_starts,
                                                             config.actor_warmup),
                                         learning_rate=config.demo_bc_lr, seed=config.seed))
        t0 = time.perf_counter()
        if remaining > 0:
            model.learn(
                remaining, callback=callbacks, reset_num_timesteps=not config.resume,
                progress_bar=config.progress_bar, tb_log_name="run",
            )
        wall = time.perf_counter() - t0
        steps = int(model.num_timesteps) - start_steps
        if stopper.interrupted:
            path = save_checkpoint(model, out, template)
        else:
            path = save_model(model, out / "model.zip", template)
            save_checkpoint(model, out, template)
        rate = steps / wall if wall > 0 else 0.0
        _write_run_json(config, {
            "command_line": template.command_line, "start_timesteps": start_steps,
            "end_timesteps": int(model.num_timesteps), "wall_time_s": wall,
            "env_steps_per_s": rate, "interrupted": stopper.interrupted,
            "versions": template.versions, "git_commit": template.git_commit,
        })
        return TrainResult(path, int(model.num_timesteps), wall, rate, stopper.interrupted,
                           evaluator.history, model)
    finally:
        vec.close()
