# PPO hyperparameters keyed by env id, in the manner of rl-baselines3-zoo.
# A training run is this file plus a seed:
#   python -m training.train --config training/configs/ppo.yml --env RMPBalance-v0 --seed 0
RMPBalance-v0:
  n_envs: 16
  n_timesteps: 4000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0}
  env_kwargs: {}
  eval_freq: 50000        # environment steps between evaluations
  n_eval_episodes: 32
  checkpoint_freq: 250000
  hyperparams:
    n_steps: 512
    batch_size: 1024
    n_epochs: 10
    learning_rate: 3.0e-4
    gamma: 0.99
    gae_lambda: 0.95
    clip_range: 0.2
    ent_coef: 0.0
    vf_coef: 0.5
    max_grad_norm: 0.5
    policy_kwargs:
      log_std_init: -1.0
      ortho_init: true
      net_arch: {pi: [64, 64], vf: [64, 64]}
      activation_fn: tanh
# The almost-global task: the current recipe, with the balance's hyperparameters. The task
# (RMPSwingUp-v0's core preset, rmp_gym.TASKS) is the base that env_kwargs are merged into.
# Evaluations are sparser: an episode is 2000 steps.
RMPSwingUp-v0:
  n_envs: 16
  n_timesteps: 3000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0}
  env_kwargs: {}
  eval_freq: 250000
  n_eval_episodes: 16
  checkpoint_freq: 250000
  hyperparams:
    n_steps: 512
    batch_size: 1024
    n_epochs: 10
    learning_rate: 3.0e-4
    gamma: 0.99
    gae_lambda: 0.95
    clip_range: 0.2
    ent_coef: 0.0
    vf_coef: 0.5
    max_grad_norm: 0.5
    policy_kwargs:
      log_std_init: -1.0
      ortho_init: true
      net_arch: {pi: [64, 64], vf: [64, 64]}
      activation_fn: tanh
