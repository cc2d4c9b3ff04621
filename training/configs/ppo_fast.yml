# The fast PPO recipe: many envs, large batches, few epochs (issue 9, section 1). The env
# steps at millions of env-steps/s, so the pace of PPO is set by its gradient work: 256
# envs × 64 steps = 16,384 frames per rollout, 5 epochs of 4 minibatches of 4,096
# (20 gradient steps per rollout, against 80 per 8,192 frames in ppo.yml), with a larger
# learning rate for the fewer, less noisy steps. (512 envs, batches of 8,192 and 4 epochs
# ran faster but reached 95 % success in 1 of 3 seeds within 4 M frames.) Measured side by
# side with ppo.yml by
#   python -m benchmarks.ppo_recipes fps
#   python -m benchmarks.ppo_recipes time-to --seeds 0 1 2 3 4
# A training run is this file plus a seed:
#   python -m training.train --config training/configs/ppo_fast.yml --seed 0 --torch-threads 2
RMPBalance-v0:
  n_envs: 256
  n_timesteps: 8000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0}
  env_kwargs: {}
  eval_freq: 327680       # environment steps between evaluations (20 rollouts)
  n_eval_episodes: 32
  checkpoint_freq: 0      # none: the run keeps its final and best models
  hyperparams:
    n_steps: 64
    batch_size: 4096
    n_epochs: 5
    learning_rate: 5.0e-4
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
