# PPO (Stable-Baselines3), keyed by env id. See agents/train.py for the special keys.
TetherReelRandom-v0: &random
  n_timesteps: 300000
  policy: MlpPolicy
  n_envs: 2
  normalize: true            # observations only (norm_reward false)
  env_wrapper: log_objective # -J spans ten orders of magnitude; log J is bounded
  env_kwargs:
    n_beads: 25              # 16 times cheaper than 100; evaluated at 100 beads on the held-out set
    action: taper            # the policy scales the deceleration of ...
    passive_law: "taper:distribution"  # ... the strongest fixed law, acting at the physics step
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
TetherReel-v0:               # the design point only, from the taper designed there
  <<: *random
  n_timesteps: 50000
  env_kwargs: {n_beads: 25, action: taper, passive_law: "taper:design_point"}
default:
  <<: *random
