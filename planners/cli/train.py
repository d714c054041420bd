"""``redarm train``: train a Stable-Baselines3 agent on a redarm env (see ``planners.rl``)."""

from __future__ import annotations

import argparse

import redarm_gym
from planners.cli.arguments import json_dict

NAME = "train"
HELP = "train an SB3 agent (SAC/TD3 with optional HER, or PPO) on a redarm env"


def _net_arch(text: str) -> tuple[int, ...]:
    try:
        sizes = tuple(int(s) for s in text.split(","))
    except ValueError as err:
        raise argparse.ArgumentTypeError("expected layer sizes like 256,256") from err
    if not sizes or min(sizes) < 1:
        raise argparse.ArgumentTypeError("layer sizes must be positive integers")
    return sizes


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--algo", choices=("sac", "td3", "ppo"), default="sac")
    parser.add_argument("--her", action="store_true", help="HerReplayBuffer (sac/td3 only)")
    parser.add_argument("--timesteps", type=int, required=True, help="total env steps")
    parser.add_argument("--n-envs", type=int, default=1, help="parallel envs (>1: subprocesses)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", required=True, help="output folder (model, logs, checkpoints)")
    parser.add_argument("--env", default=redarm_gym.DEFAULT_ENV_ID, help="a registered env id")
    parser.add_argument("--env-kwargs", type=json_dict, default={}, help="JSON object")
    parser.add_argument("--reward", choices=("env", "progress"), default="env",
                        help="training reward: the env's, or progress + collision penalty "
                        "+ success bonus (planners.rl.rewards)")
    parser.add_argument("--reward-kwargs", type=json_dict, default={},
                        help="JSON object for the progress reward (collision_penalty, ...)")
    parser.add_argument("--hyperparams", type=json_dict, default={},
                        help="JSON object overriding SB3 keyword arguments")
    parser.add_argument("--net-arch", type=_net_arch, default=(256, 256), help="e.g. 256,256")
    parser.add_argument("--eval-freq", type=int, default=5000, help="env steps between evals")
    parser.add_argument("--eval-episodes", type=int, default=20)
    parser.add_argument("--eval-seed", type=int, default=1_000_000)
    parser.add_argument("--checkpoint-freq", type=int, default=10000)
    parser.add_argument("--resume", action="store_true", help="continue from the last checkpoint")
    parser.add_argument("--no-progress-bar", action="store_true")
    parser.add_argument("--no-tensorboard", action="store_true")
    parser.add_argument("--torch-threads", type=int, default=1)
    parser.add_argument("--verbose", type=int, default=0)


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from planners.rl import Algorithm, RLError, TrainConfig, train
    from planners.rl.rewards import RewardChoice

    config = TrainConfig(
        algo=Algorithm.parse(args.algo), out_dir=Path(args.out), total_timesteps=args.timesteps,
        env_id=args.env, env_kwargs=args.env_kwargs, her=args.her, n_envs=args.n_envs,
        reward=RewardChoice(args.reward), reward_kwargs=args.reward_kwargs,
        seed=args.seed, net_arch=args.net_arch, hyperparams=args.hyperparams,
        eval_freq=args.eval_freq, eval_episodes=args.eval_episodes, eval_seed=args.eval_seed,
        checkpoint_freq=args.checkpoint_freq, resume=args.resume,
        progress_bar=not args.no_progress_bar, tensorboard=not args.no_tensorboard,
        torch_threads=args.torch_threads, verbose=args.verbose,
    )
    try:
        result = train(config)
    except RLError as err:
        print(f"redarm train: error: {err}")
        return 2
    for row in result.eval_history[-5:]:
        print(f"eval @ {int(row['timesteps'])} steps: success {row['success_rate']:.1%}, "
              f"collision {row['collision_rate']:.1%}, return {row['mean_return']:.2f}")
    print(f"{result.num_timesteps} env steps in total; this run {result.wall_time:.1f} s, "
          f"{result.steps_per_second:.1f} env steps/s")
    if result.interrupted:
        print(f"interrupted: checkpoint saved to {result.model_path}; continue with --resume")
        return 130
    print(f"model saved to {result.model_path}")
    return 0
