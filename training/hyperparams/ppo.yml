# rl-baselines3-zoo hyperparameters, generated from training/configs/ppo.yml by
# `python -m training.zoo_hyperparams` (do not edit: edit the config, then rerun it).
#   python -m rl_zoo3.train --algo ppo --env RMPBalance-v0 --gym-packages rmp_gym \
#       --conf-file training/hyperparams/ppo.yml
RMPBalance-v0:
  n_envs: 16
  n_timesteps: 4000000
  policy: MlpPolicy
  normalize:
    norm_obs: true
    norm_reward: true
    clip_obs: 10.0
  vec_env_wrapper: rmp_gym.zoo.native_vec_env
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
  policy_kwargs: dict(log_std_init=-1.0, ortho_init=True, net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh)
RMPSwingUp-v0:
  n_envs: 16
  n_timesteps: 3000000
  policy: MlpPolicy
  normalize:
    norm_obs: true
    norm_reward: true
    clip_obs: 10.0
  vec_env_wrapper: rmp_gym.zoo.native_vec_env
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
  policy_kwargs: dict(log_std_init=-1.0, ortho_init=True, net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh)
