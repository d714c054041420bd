"""``redarm train``: train a Stable-Baselines3 agent on a redarm env (see ``planners.rl``)."""

from __future__ import annotations

import argparse

import redarm_gym
from planners.cli.arguments import json_dict

NAME = "train"
HELP = ("train an SB3 agent (SAC/TD3 with optional HER, or PPO) on a redarm env, by RL or by "
        "imitation of the scripted expert (--imitate: behaviour cloning + DAgger)")
RL_EVAL_SEED = 1_000_000
IMITATION_EVAL_SEED = 9_000  # in the tuning range: the rounds are selected on these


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
    parser.add_argument("--timesteps", type=int, default=None,
                        help="total env steps of RL (required without --imitate)")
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
    parser.add_argument("--features", choices=("goal", "ik", "clearance"), default="goal",
                        help="the networks' feature extractor (planners.rl.algorithms.FEATURES)")
    parser.add_argument("--init-actor", default=None,
                        help="start from the actor of this SB3 model (e.g. an --imitate run's)")
    parser.add_argument("--init-model", default=None,
                        help="start from all networks of this SB3 model (fresh replay buffer)")
    parser.add_argument("--demo-replay-episodes", type=int, default=0,
                        help="expert (hs, --expert-options) episodes put in the replay buffer "
                        "before RL (off-policy, --n-envs 1)")
    parser.add_argument("--demo-replay-seed", type=int, default=0,
                        help="first seed of those episodes")
    parser.add_argument("--actor-warmup", type=int, default=0,
                        help="env steps with the actor frozen while the critics learn")
    parser.add_argument("--demo-bc-lr", type=float, default=0.0,
                        help="> 0: Q-filtered behaviour cloning of those episodes during SAC, "
                        "at this Adam rate (planners.rl.demo_bc)")
    parser.add_argument("--eval-freq", type=int, default=5000, help="env steps between evals")
    parser.add_argument("--eval-episodes", type=int, default=20)
    parser.add_argument("--eval-seed", type=int, default=None,
                        help=f"first evaluation seed (default {RL_EVAL_SEED}; with --imitate "
                        f"{IMITATION_EVAL_SEED})")
    parser.add_argument("--checkpoint-freq", type=int, default=10000)
    parser.add_argument("--resume", action="store_true", help="continue from the last checkpoint")
    parser.add_argument("--no-progress-bar", action="store_true")
    parser.add_argument("--no-tensorboard", action="store_true")
    parser.add_argument("--torch-threads", type=int, default=1)
    parser.add_argument("--verbose", type=int, default=0)
    imitation = parser.add_argument_group(
        "imitation (--imitate): behaviour cloning from the scripted expert, then DAgger")
    imitation.add_argument("--imitate", action="store_true",
                           help="train the actor (sac/td3) on the expert's labels instead of RL")
    imitation.add_argument("--demo-episodes", type=int, default=100,
                           help="episodes driven by the expert for behaviour cloning")
    imitation.add_argument("--ik-features", action="store_true",
                           help="network features include the IK joint offset to the target "
                           "(planners.rl.features.IKGoalFeatures; computed from the observation)")
    imitation.add_argument("--clearance-features", action="store_true",
                           help="network features add the arm's clearance to each observed "
                           "obstacle (planners.rl.clearance.ClearanceFeatures; implies the IK "
                           "offset; computed from the observation)")
    imitation.add_argument("--observation-only-expert", action="store_true",
                           help="label with the observation-only scripted policy instead of "
                           "the privileged oracle")
    imitation.add_argument("--memoryless-expert", action="store_true",
                           help="reset the expert before every label: it plans afresh from "
                           "each observation, so its label depends on the observation alone")
    imitation.add_argument("--expert-options", type=json_dict, default={},
                           help="JSON object of planners.make_policy options for the expert, "
                           'e.g. \'{"safety_margin": 0.3, "min_clearance": 0.1}\' [m]')
    imitation.add_argument("--demo-noise", type=float, default=0.0,
                           help="std of Gaussian noise on the expert's executed actions "
                           "(DART; normalised action units)")
    imitation.add_argument("--dagger-rounds", type=int, default=4,
                           help="DAgger rounds after cloning (0: behaviour cloning only)")
    imitation.add_argument("--dagger-episodes", type=int, default=50,
                           help="episodes per DAgger round, driven by the student")
    imitation.add_argument("--dagger-beta", type=float, default=0.5,
                           help="probability of executing the expert's action in round 1")
    imitation.add_argument("--dagger-beta-decay", type=float, default=0.5,
                           help="factor on that probability per further round")
    imitation.add_argument("--bc-epochs", type=int, default=20, help="passes per round")
    imitation.add_argument("--bc-batch-size", type=int, default=256)
    imitation.add_argument("--bc-lr", type=float, default=1e-3)
    imitation.add_argument("--bc-weight-decay", type=float, default=0.0,
                           help="AdamW weight decay of the cloning fits (0: Adam)")
    imitation.add_argument("--validation-episodes", type=int, default=0,
                           help="held-out expert episodes; every fit keeps its epoch with the "
                           "lowest loss on them (early stopping)")
    imitation.add_argument("--curriculum", default="",
                           help="comma-separated env ids whose expert episodes come first, "
                           "e.g. redarm_gym/Reach-v1")
    imitation.add_argument("--curriculum-episodes", type=int, default=0,
                           help="expert episodes per curriculum env")
    imitation.add_argument("--workers", type=int, default=2,
                           help="processes collecting and evaluating episodes")


def _run_imitation(args: argparse.Namespace) -> int:
    from pathlib import Path

    from planners.rl import Algorithm, RLError
    from planners.rl.dagger import DaggerConfig, run_dagger

    try:
        config = DaggerConfig(
            out_dir=Path(args.out), env_id=args.env, env_kwargs=args.env_kwargs,
            curriculum=tuple(e for e in args.curriculum.split(",") if e),
            curriculum_episodes=args.curriculum_episodes, algo=Algorithm.parse(args.algo),
            seed=args.seed, net_arch=args.net_arch, demo_episodes=args.demo_episodes,
            demo_noise=args.demo_noise, ik_features=args.ik_features,
            clearance_features=args.clearance_features,
            privileged_expert=not args.observation_only_expert,
            expert_options=args.expert_options, memoryless_expert=args.memoryless_expert,
            rounds=args.dagger_rounds, episodes_per_round=args.dagger_episodes,
            beta=args.dagger_beta, beta_decay=args.dagger_beta_decay, epochs=args.bc_epochs,
            batch_size=args.bc_batch_size, learning_rate=args.bc_lr,
            weight_decay=args.bc_weight_decay, validation_episodes=args.validation_episodes,
            eval_episodes=args.eval_episodes,
            eval_seed=IMITATION_EVAL_SEED if args.eval_seed is None else args.eval_seed,
            n_workers=args.workers, torch_threads=args.torch_threads,
        )
        result = run_dagger(config)
    except RLError as err:
        print(f"redarm train: error: {err}")
        return 2
    for row in result.history:
        print(f"round {int(row['round'])} @ {int(row['timesteps'])} labelled steps: success "
              f"{row['success_rate']:.1%}, collision {row['collision_rate']:.1%}, "
              f"loss {row['train_loss']:.4f}, {row['wall_time_s']:.0f} s")
    print(f"wall time {result.wall_time:.1f} s; best round saved to {result.model_path}")
    return 0


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from planners.rl import Algorithm, RLError, TrainConfig, train
    from planners.rl.rewards import RewardChoice

    if args.imitate:
        return _run_imitation(args)
    if args.timesteps is None:
        print("redarm train: error: --timesteps is required (or use --imitate)")
        return 2
    config = TrainConfig(
        algo=Algorithm.parse(args.algo), out_dir=Path(args.out), total_timesteps=args.timesteps,
        env_id=args.env, env_kwargs=args.env_kwargs, her=args.her, n_envs=args.n_envs,
        reward=RewardChoice(args.reward), reward_kwargs=args.reward_kwargs,
        seed=args.seed, net_arch=args.net_arch, hyperparams=args.hyperparams,
        features=args.features,
        init_actor=None if args.init_actor is None else Path(args.init_actor),
        init_model=None if args.init_model is None else Path(args.init_model),
        demo_episodes=args.demo_replay_episodes, demo_seed=args.demo_replay_seed,
        expert_options=args.expert_options, demo_bc_lr=args.demo_bc_lr,
        actor_warmup=args.actor_warmup,
        eval_freq=args.eval_freq, eval_episodes=args.eval_episodes,
        eval_seed=RL_EVAL_SEED if args.eval_seed is None else args.eval_seed,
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
