# rl-baselines3-zoo hyperparameters, generated from training/configs/sac.yml by
# `python -m training.zoo_hyperparams` (do not edit: edit the config, then rerun it).
#   python -m rl_zoo3.train --algo sac --env RMPBalance-v0 --gym-packages rmp_gym \
#       --conf-file training/hyperparams/sac.yml
RMPBalance-v0:
  n_envs: 128
  n_timesteps: 400000
  policy: MlpPolicy
  normalize:
    norm_obs: true
    norm_reward: false
    clip_obs: 10.0
  env_kwargs:
    reward:
      tilt: 0.3
      rho: 0.1
      s: 0.05
      velocity: 0.15
      effort: 0.1
      success: 0.3
  vec_env_wrapper: rmp_gym.zoo.native_vec_env
  learning_rate: 0.00073
  buffer_size: 1000000
  learning_starts: 10000
  batch_size: 256
  tau: 0.01
  gamma: 0.99
  train_freq: 1
  gradient_steps: 4
  ent_coef: auto
  policy_kwargs: dict(net_arch=[128, 128])
