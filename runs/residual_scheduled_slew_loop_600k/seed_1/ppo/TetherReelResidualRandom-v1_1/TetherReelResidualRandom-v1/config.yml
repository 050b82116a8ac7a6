!!python/object/apply:collections.OrderedDict
- - - batch_size
    - 64
  - - clip_range
    - 0.2
  - - ent_coef
    - 2.8075629719310095e-06
  - - env_kwargs
    - n_beads: 25
      observation: privileged
      passive_law: taper:scheduled
  - - env_wrapper
    - tether_env.wrappers.LogObjectiveReward
  - - eval_env_kwargs
    - n_beads: 100
  - - gae_lambda
    - 0.9980077319721189
  - - gamma
    - 0.9997063853489193
  - - learning_rate
    - 0.00010206066140557383
  - - max_grad_norm
    - 0.6257711108397873
  - - n_envs
    - 1
  - - n_epochs
    - 20
  - - n_steps
    - 2048
  - - n_timesteps
    - 600000
  - - normalize
    - '{''norm_obs'': True, ''norm_reward'': False}'
  - - policy
    - MlpPolicy
  - - policy_kwargs
    - dict(net_arch=dict(pi=[64], vf=[64]), activation_fn=nn.ReLU, log_std_init=-2.106749013097406)
  - - vec_env_wrapper
    - agents.slew_env.SlewLimitVecEnv:
        max_change: 0.02
