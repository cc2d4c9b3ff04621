# The fast PPO recipe: many envs, large batches, few epochs (issue 9, section 1). The env
# steps at millions of env-steps/s, so the pace of PPO is set by its gradient work: 512
# envs × 64 steps = 32,768 frames per rollout, 4 epochs of 4 minibatches of 8,192
# (16 gradient steps per rollout, against 80 per 8,192 frames in ppo.yml), with a larger
# learning rate for the fewer, less noisy steps.
# The reward adds the success term (reward.success, 0.3): with the default reward, whose
# costs near the target are small (a 1° tilt costs 0.5/90 per step), 0 of 5 seeds of the
# 256-env version of this recipe reached 95 % within 4 M frames; with the success term,
# which pays at every step for what the evaluation counts, 5 of 5 did, and so do 5 of 5
# of this 512-env one (more frames, fewer seconds per frame: results/ppo_recipes.md). Its
# weight comes from the tilt (0.5 → 0.3), the proof masses (0.1 → 0.05) and the effort
# (0.15 → 0.1). Measured side by side with ppo.yml by
#   python -m benchmarks.ppo_recipes fps
#   python -m benchmarks.ppo_recipes time-to --seeds 0 1 2 3 4 --timesteps 4000000
# A training run is this file plus a seed:
#   python -m training.train --config training/configs/ppo_fast.yml --seed 0 --torch-threads 2
RMPBalance-v0:
  n_envs: 512
  n_timesteps: 8000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0}
  env_kwargs:
    reward: {tilt: 0.3, rho: 0.1, s: 0.05, velocity: 0.15, effort: 0.1, success: 0.3}
  eval_freq: 327680       # environment steps between evaluations (10 rollouts)
  n_eval_episodes: 32
  checkpoint_freq: 0      # none: the run keeps its final and best models
  hyperparams:
    n_steps: 64
    batch_size: 8192
    n_epochs: 4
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
