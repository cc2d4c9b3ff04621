env_id: RMPSwingUp-v0
seed: 0
config:
  n_envs: 16
  n_timesteps: 3000000
  policy: MlpPolicy
  normalize:
    norm_obs: true
    norm_reward: true
    clip_obs: 10.0
  env_kwargs: {}
  eval_freq: 250000
  n_eval_episodes: 16
  checkpoint_freq: 250000
  hyperparams:
    n_steps: 512
    batch_size: 1024
    n_epochs: 10
    learning_rate: 0.0003
    gamma: 0.99
    gae_lambda: 0.95
    clip_range: 0.2
    ent_coef: 0.0
    vf_coef: 0.5
    max_grad_norm: 0.5
    policy_kwargs:
      log_std_init: -1.0
      ortho_init: true
      net_arch:
        pi:
        - 64
        - 64
        vf:
        - 64
        - 64
      activation_fn: tanh
rmp_gym_version: 0.1.0
python: 3.11.7
torch: 2.15.0+cu132
command: python -m training.train --env RMPSwingUp-v0 --seed 0 --torch-threads 2 --run-dir
  runs/swingup_ppo_seed0
