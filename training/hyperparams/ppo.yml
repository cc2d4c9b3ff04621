# rl-baselines3-zoo hyperparameters (zoo's format: one entry per env id). The project's
# PPO recipe, as training/configs/ppo.yml:
#   python -m rl_zoo3.train --algo ppo --env RMPBalance-v0 --gym-packages rmp_gym \
#       --conf-file training/hyperparams/ppo.yml
# `vec_env_wrapper` swaps zoo's DummyVecEnv of single envs for the native batch
# (rmp_gym.zoo.native_vec_env: same envs and seeds, one Rust call per step).
RMPBalance-v0:
  n_envs: 16
  n_timesteps: !!float 4e6
  policy: 'MlpPolicy'
  vec_env_wrapper: rmp_gym.zoo.native_vec_env
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0}"
  n_steps: 512
  batch_size: 1024
  n_epochs: 10
  learning_rate: !!float 3e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(log_std_init=-1.0, ortho_init=True, net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh)"
