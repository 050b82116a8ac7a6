# A2C (Stable-Baselines3), keyed by env id.
TetherReelResidualRandom-v1: &random
  n_timesteps: 200000
  policy: MlpPolicy
  n_envs: 2
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  env_wrapper: tether_env.wrappers.LogObjectiveReward
  env_kwargs: {n_beads: 25}
  eval_env_kwargs: {n_beads: 100}  # every evaluation at 100 beads
  n_steps: 32
  gamma: 0.999
  gae_lambda: 0.95
  learning_rate: 7.0e-4
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.5}
TetherReelResidual-v1:       # the design point only
  <<: *random
  n_timesteps: 50000
default:
  <<: *random
