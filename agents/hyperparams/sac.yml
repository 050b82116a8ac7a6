# SAC (off-policy), keyed by env id.
TetherReelResidualRandom-v1: &random
  n_timesteps: 20000
  policy: MlpPolicy
  n_envs: 1
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  env_wrapper: tether_env.wrappers.LogObjectiveReward
  env_kwargs: {n_beads: 25}
  eval_env_kwargs: {n_beads: 100}  # every evaluation at 100 beads
  learning_rate: 3.0e-4
  buffer_size: 100000
  batch_size: 256
  learning_starts: 1000
  gamma: 0.999
  train_freq: 1
  gradient_steps: 1
  policy_kwargs: {net_arch: [64, 64]}
TetherReelResidual-v1:       # the design point only
  <<: *random
  n_timesteps: 10000
default:
  <<: *random
