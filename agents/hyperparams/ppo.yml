# PPO (Stable-Baselines3), keyed by env id. The RL Zoo's format: see its hyperparams/ folder.
hand-tuned: &hand_tuned      # the first residual's, tuned by hand; not an env id, so the Zoo never picks it
  n_timesteps: 300000
  policy: MlpPolicy
  n_envs: 1                  # 16 batched envs with a tail train faster but learned worse (docs/training.md)
  normalize: "{'norm_obs': True, 'norm_reward': False}"  # observations only (norm_reward false)
  env_wrapper: tether_env.wrappers.LogObjectiveReward # -J spans ten orders of magnitude; log J is bounded
  env_kwargs:
    n_beads: 25              # training at 25 beads: about four times cheaper than 100 (docs/training.md)
  eval_env_kwargs:
    n_beads: 100             # the bead count of every evaluation
  n_steps: 1024
  batch_size: 128
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  ent_coef: 0.0
  clip_range: 0.2
  policy_kwargs:
    net_arch: [64, 64]
    log_std_init: -1.5
TetherReelResidualRandom-v1: &residual  # trial 14 of the residual_25beads study (docs/training.md), mean J 0.255 at 100k steps
  <<: *hand_tuned
  n_timesteps: 600000        # five seeds at 600k beat those at 300k on validation scenarios 51-200 (docs/training.md)
  n_steps: 2048
  batch_size: 64
  n_epochs: 20
  gamma: 0.9997063853489193
  gae_lambda: 0.9980077319721189
  learning_rate: 0.00010206066140557383
  ent_coef: 2.8075629719310095e-06
  clip_range: 0.2
  max_grad_norm: 0.6257711108397873
  policy_kwargs: "dict(net_arch=dict(pi=[64], vf=[64]), activation_fn=nn.ReLU, log_std_init=-2.106749013097406)"  # the study's "tiny", relu
TetherReelResidual-v1:       # the design point only
  <<: *residual
  n_timesteps: 50000
TetherReelRateRandom-v1:     # trial 30 of the rate_25beads study (docs/training.md), mean J 12.7 at 100k steps
  <<: *hand_tuned
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.9961539098583856
  gae_lambda: 0.9861521512753325
  learning_rate: 0.00018538489097348734
  ent_coef: 1.0460101973166031e-07
  clip_range: 0.2
  max_grad_norm: 0.43341094761317234
  policy_kwargs:
    net_arch: [64, 64]       # the study's "small", tanh (SB3's default activation)
    log_std_init: -1.9853850960780077
TetherReelRandom-v1:         # the brake force from scratch, every 0.1 s: at 5 and 20 ms PPO did not learn (docs/training.md)
  <<: *hand_tuned
  n_timesteps: 1000000
default:
  <<: *residual
