!!python/object/apply:collections.OrderedDict
- - - algo
    - ppo_lstm
  - - conf_file
    - /work/main/agents/hyperparams/ppo_lstm.yml
  - - device
    - cpu
  - - env
    - TetherReelResidualRandom-v1
  - - env_kwargs
    - null
  - - eval_env_kwargs
    - n_beads: 100
  - - eval_episodes
    - 20
  - - eval_freq
    - 20000
  - - gym_packages
    - - tether_env
  - - hyperparams
    - batch_size: 64
      ent_coef: 2.8075629719310095e-06
      gae_lambda: 0.9980077319721189
      gamma: 0.9997063853489193
      learning_rate: 0.00010206066140557383
      max_grad_norm: 0.6257711108397873
      n_envs: 1
      n_epochs: 20
      n_steps: 2048
      policy_kwargs:
        activation_fn: !!python/name:torch.nn.modules.activation.ReLU ''
        log_std_init: -2.106749013097406
        lstm_hidden_size: 64
        net_arch:
          pi:
          - 64
          vf:
          - 64
  - - log_folder
    - /work/main/logs/seeds/residual_lstm_pilot/seed_0
  - - log_interval
    - -1
  - - max_total_trials
    - null
  - - n_eval_envs
    - 1
  - - n_evaluations
    - null
  - - n_jobs
    - 1
  - - n_startup_trials
    - 10
  - - n_timesteps
    - 100000
  - - n_trials
    - 500
  - - no_optim_plots
    - false
  - - num_threads
    - 1
  - - optimization_log_path
    - null
  - - optimize_hyperparameters
    - false
  - - progress
    - false
  - - pruner
    - median
  - - sampler
    - tpe
  - - save_freq
    - 20000
  - - save_replay_buffer
    - false
  - - seed
    - 0
  - - storage
    - null
  - - study_name
    - null
  - - tensorboard_log
    - ''
  - - track
    - false
  - - trained_agent
    - ''
  - - trial_id
    - null
  - - truncate_last_trajectory
    - true
  - - uuid
    - false
  - - vec_env
    - dummy
  - - verbose
    - 1
  - - wandb_entity
    - null
  - - wandb_group
    - null
  - - wandb_project_name
    - sb3
  - - wandb_tags
    - []
