name: sac
algo: sac
env_id: RMPBalance-v0
seed: 2
n_envs: 128
hyperparams: &id002
  learning_rate: 0.00073
  buffer_size: 1000000
  learning_starts: 10000
  batch_size: 256
  tau: 0.01
  gamma: 0.99
  train_freq: 1
  gradient_steps: 4
  ent_coef: auto
  policy_kwargs:
    net_arch:
    - 128
    - 128
env_kwargs: &id001
  reward:
    tilt: 0.3
    rho: 0.1
    s: 0.05
    velocity: 0.15
    effort: 0.1
    success: 0.3
config:
  algo: sac
  n_envs: 128
  n_timesteps: 400000
  policy: MlpPolicy
  normalize:
    norm_obs: true
    norm_reward: false
    clip_obs: 10.0
  env_kwargs: *id001
  eval_freq: 50000
  n_eval_episodes: 32
  checkpoint_freq: 0
  hyperparams: *id002
rmp_gym_version: 0.2.0
python: 3.11.7
torch: 2.15.0+cu132
command: python -m training.train --config training/configs/sac.yml --seed 2 --torch-threads
  1 --no-progress --run-dir /tmp/runs/final/sac_seed2
