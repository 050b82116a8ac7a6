# PPO (Stable-Baselines3), keyed by env id. See agents/train.py for the special keys.
TetherReelRandom-v0: &random
  n_timesteps: 300000
  policy: MlpPolicy
  n_envs: 1                  # at 100 beads one env steps faster than two on 2 cores
  normalize: true            # observations only (norm_reward false)
  env_wrapper: log_objective # -J spans ten orders of magnitude; log J is bounded
  env_kwargs:
    n_beads: 100             # the LLM spring's optimum moves with the bead count (J 0.11 at 25 beads)
    action: taper_spring     # the policy scales the deceleration of the strongest fixed law (the
    passive_law: "taper:distribution+llm:design_point"  # distribution-wide taper) and engages the
    taper_range: 8           # design-point LLM's spring; 8-fold looser, the taper lets the spring act alone
    observation: privileged  # the four conditions, known before release, beside the sensors
    design_point_fraction: 0.2   # a fifth of the episodes fly the design point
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
  n_envs: 2
  env_kwargs: {n_beads: 25, action: taper, passive_law: "taper:design_point"}
default:
  <<: *random
