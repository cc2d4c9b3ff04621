name: ppo_fast
algo: ppo
env_id: RMPBalance-v0
seed: 0
n_envs: 512
hyperparams: &id002
  n_steps: 64
  batch_size: 8192
  n_epochs: 4
  learning_rate: 0.0005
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
env_kwargs: &id001
  reward:
    tilt: 0.3
    rho: 0.1
    s: 0.05
    velocity: 0.15
    effort: 0.1
    success: 0.3
config:
  n_envs: 512
  n_timesteps: 8000000
  policy: MlpPolicy
  normalize:
    norm_obs: true
    norm_reward: true
    clip_obs: 10.0
  env_kwargs: *id001
  eval_freq: 327680
  n_eval_episodes: 32
  checkpoint_freq: 0
  hyperparams: *id002
rmp_gym_version: 0.2.0
python: 3.11.7
torch: 2.15.0+cu132
command: python -m training.train --config training/configs/ppo_fast.yml --seed 0
  --torch-threads 1 --no-progress --run-dir /tmp/runs/fast/ppo_fast_seed0
