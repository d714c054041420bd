# rl-baselines3-zoo hyper-parameters for the redarm envs (the zoo's own format: one entry per
# env id, the keys of the SB3 / sb3-contrib constructor plus n_timesteps and policy).
#
#   python -m rl_zoo3.train --algo tqc --env redarm_gym/Avoid-v1 --gym-packages redarm_gym \
#       -conf planners/rl/zoo/hyperparams.yml --seed 0
#
# The settings follow the zoo's goal-conditioned robotics entries (panda-gym, TQC + HER:
# future strategy, 4 relabelled goals, gamma 0.95, tau 0.05), with the 256-256 networks of the
# project's own SAC agent. They are a starting point for pure RL with the env's reward; the
# agent the project ships is trained by imitation (`redarm train --imitate`, see
# planners/rl/models/README.md).
redarm_gym/Avoid-v1: &avoid
  n_timesteps: !!float 1e6
  policy: 'MultiInputPolicy'
  buffer_size: 300000
  batch_size: 256
  gamma: 0.95
  learning_rate: !!float 1e-3
  tau: 0.05
  learning_starts: 2000
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: "dict(goal_selection_strategy='future', n_sampled_goal=4)"
  policy_kwargs: "dict(net_arch=[256, 256], n_critics=2)"

redarm_gym/AvoidSurprise-v1: *avoid
redarm_gym/AvoidCrowded-v1: *avoid
redarm_gym/AvoidAdversarial-v1: *avoid
redarm_gym/Avoid-v0: *avoid

redarm_gym/Reach-v1: &reach
  <<: *avoid
  n_timesteps: !!float 2e5

redarm_gym/Reach-v0: *reach
