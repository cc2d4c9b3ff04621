# rl-baselines3-zoo hyperparameters for TD3 on RMPBalance-v0 (zoo's format): zoo's usual
# settings, not tuned for this task. Zoo's own recipe, written by hand: the other files
# here are generated from training/configs/ (python -m training.zoo_hyperparams), and
# training.train has no TD3.
RMPBalance-v0:
  n_envs: 4
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  vec_env_wrapper: rmp_gym.zoo.native_vec_env
  normalize: "{'norm_obs': True, 'norm_reward': False, 'clip_obs': 10.0}"
  learning_rate: !!float 1e-3
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 10000
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  noise_type: 'normal'
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[400, 300])"
