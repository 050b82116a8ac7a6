# RecurrentPPO (sb3-contrib), keyed by env id: an LSTM can identify the follower's mass and drag.
TetherReelResidualRandom-v1: &random
  n_timesteps: 200000
  policy: MlpLstmPolicy
  n_envs: 2
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  env_wrapper: tether_env.wrappers.LogObjectiveReward
  env_kwargs: {n_beads: 25}
  eval_env_kwargs: {n_beads: 100}  # every evaluation at 100 beads
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64], lstm_hidden_size: 64, log_std_init: -1.5}
TetherReelResidual-v1:       # the design point only
  <<: *random
  n_timesteps: 50000
default:
  <<: *random
