# rl-baselines3-zoo hyperparameters for SAC on RMPBalance-v0 (zoo's format):
#   python -m rl_zoo3.train --algo sac --env RMPBalance-v0 --gym-packages rmp_gym \
#       --conf-file training/hyperparams/sac.yml
# Zoo's usual continuous-control settings with normalised observations, not tuned for
# this task (CI runs them for a few hundred steps only); the native batch as in ppo.yml.
RMPBalance-v0:
  n_envs: 4
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  vec_env_wrapper: rmp_gym.zoo.native_vec_env
  normalize: "{'norm_obs': True, 'norm_reward': False, 'clip_obs': 10.0}"
  learning_rate: !!float 3e-4
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 10000
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  policy_kwargs: "dict(net_arch=[256, 256])"
