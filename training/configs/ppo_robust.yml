# ppo_robust: the fast recipe on a training distribution that contains the benchmark's
# disturbances (issue 9, section 2), drawn per episode:
# - masses and inertias ±20 % (the mismatch condition);
# - pushes of up to 1.5 N·s, 1 % chance per step (the pushes condition);
# - observation noise with σ uniform in [0, 0.02] (noise_frac 1: the noise condition at
#   one end, the clean sensors of every other condition at the other; with σ = 0.02 in
#   every episode the clean conditions lay outside the distribution);
# - actuator limits scaled by 1 − U(0, 0.6), down to 40 % (actuator_frac 0.6: the
#   saturation condition, halved limits, lies inside the distribution, not at its edge;
#   on one seed, 82 % under saturation against 75 % with 0.5).
# The reward pays for the success test (tilt ≤ 2°, |ρ − ρ_e| ≤ 2 cm, ‖Ω_L‖ ≤ 0.1 rad/s)
# at every step: the success term (0.3) costs 0.3 at each step that fails it. Without it
# (the default reward charges a 1° tilt 0.5/90 per step; a version whose leg cost
# saturated at 2 cm had no gradient beyond) four of five seeds balanced but met the test
# in 0–20 % of episodes, settled with their legs 8.5 cm off. The tilt cost reaches its
# weight at 10° (tilt_scale_deg): at 30° the seeds settled 0.6° tilted, at 10° 0.4°, at 1°
# 0.2° but lost the large-tilt recoveries it no longer shaped. The action-rate term
# (0.05) charges chatter.
#   python -m training.train --config training/configs/ppo_robust.yml --seed 0 --ship ppo_robust
RMPBalance-v0:
  n_envs: 256
  n_timesteps: 15000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0}
  env_kwargs:
    randomization: {mass_frac: 0.2, inertia_frac: 0.2, actuator_frac: 0.6, noise_frac: 1.0}
    pushes: {probability: 0.01, impulse: [0.0, 1.5]}
    obs_noise_std: 0.02
    reward: {tilt: 0.3, rho: 0.1, s: 0.05, velocity: 0.1, effort: 0.1, action_rate: 0.05, success: 0.3, tilt_scale_deg: 10.0}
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
