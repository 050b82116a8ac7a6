!!python/object/apply:collections.OrderedDict
- - - algo
    - ppo
  - - conf_file
    - /tmp/work/train_clone/agents/hyperparams/ppo.yml
  - - device
    - cpu
  - - env
    - TetherReelRandom-v1
  - - env_kwargs
    - n_beads: 100
      tail_beads: 10
  - - eval_env_kwargs
    - n_beads: 100
  - - eval_episodes
    - 20
  - - eval_freq
    - 20000
  - - gym_packages
    - - tether_env
  - - hyperparams
    - batch_size: 128
      clip_range: 0.2
      ent_coef: 0.0
      env_kwargs:
        n_beads: 100
        tail_beads: 10
      env_wrapper: tether_env.wrappers.LogObjectiveReward
      eval_env_kwargs:
        n_beads: 100
      gae_lambda: 0.95
      gamma: 0.999
      learning_rate: lin_0.0003
      n_envs: 1
      n_epochs: 10
      n_steps: 1024
      n_timesteps: 1000000
      normalize: '{''norm_obs'': True, ''norm_reward'': False}'
      policy: MlpPolicy
      policy_kwargs:
        log_std_init: -1.5
        net_arch:
        - 64
        - 64
  - - log_folder
    - /tmp/work/train_clone/logs/seeds/force_100b/seed_4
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
    - 1000000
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
    - 50000
  - - save_replay_buffer
    - false
  - - seed
    - 4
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
