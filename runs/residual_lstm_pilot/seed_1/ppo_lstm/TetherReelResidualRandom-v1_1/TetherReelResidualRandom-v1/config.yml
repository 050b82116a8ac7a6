!!python/object/apply:collections.OrderedDict
- - - batch_size
    - 64
  - - ent_coef
    - 2.8075629719310095e-06
  - - env_kwargs
    - n_beads: 25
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
    - 200000
  - - normalize
    - '{''norm_obs'': True, ''norm_reward'': False}'
  - - policy
    - MlpLstmPolicy
  - - policy_kwargs
    - activation_fn: !!python/name:torch.nn.modules.activation.ReLU ''
      log_std_init: -2.106749013097406
      lstm_hidden_size: 64
      net_arch:
        pi:
        - 64
        vf:
        - 64
