# rl-baselines3-zoo hyperparameters, generated from training/configs/ppo_fast.yml by
# `python -m training.zoo_hyperparams` (do not edit: edit the config, then rerun it).
#   python -m rl_zoo3.train --algo ppo --env RMPBalance-v0 --gym-packages rmp_gym \
#       --conf-file training/hyperparams/ppo_fast.yml
RMPBalance-v0:
  n_envs: 512
  n_timesteps: 8000000
  policy: MlpPolicy
  normalize:
    norm_obs: true
    norm_reward: true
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
  policy_kwargs: dict(log_std_init=-1.0, ortho_init=True, net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh)
