# ppo_robust: the fast recipe on a training distribution that contains the benchmark's
# disturbances (issue 9, section 2), drawn per episode:
# - masses and inertias ±20 % (the mismatch condition);
# - pushes of up to 1.5 N·s, 1 % chance per step (the pushes condition);
# - observation noise σ = 0.02 (the noise condition);
# - actuator limits scaled by 1 − U(0, 0.5), down to half (the saturation condition);
# and, against the chatter the single-seed policy showed under noise, the reward's
# action-rate term min(1, ‖a_k − a_{k−1}‖²/7) with weight 0.1 (taken from the tilt
# weight, 0.5 → 0.4, so that the weights still sum to 1 and the reward stays in [0, 1]).
# Precision: the success test asks for tilt ≤ 2°, |ρ − ρ_e| ≤ 2 cm and ‖Ω_L‖ ≤ 0.1 rad/s
# at the end, but the default reward charges a 1° tilt 0.4/90 and a 2.5 cm leg error
# 0.1 (2.5/5)² per step, too little to learn (the first version of this recipe balanced
# yet met the test in 5–26 % of episodes: its median leg error was 2.5 cm). The tilt
# cost reaches its full weight at 30° (tilt_scale_deg) and the leg's at 2 cm (rho_scale).
#   python -m training.train --config training/configs/ppo_robust.yml --seed 0 --ship ppo_robust
RMPBalance-v0:
  n_envs: 256
  n_timesteps: 10000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0}
  env_kwargs:
    randomization: {mass_frac: 0.2, inertia_frac: 0.2, actuator_frac: 0.5}
    pushes: {probability: 0.01, impulse: [0.0, 1.5]}
    obs_noise_std: 0.02
    reward: {tilt: 0.4, action_rate: 0.1, tilt_scale_deg: 30.0, rho_scale: 0.02}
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
