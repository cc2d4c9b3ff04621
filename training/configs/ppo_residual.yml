# ppo_residual: the fast recipe on the residual-expert env (issue 9, section 3): the
# env applies clip(a_T1(o) + 0.25 a, −1, 1), Theorem 1 with the tuned gains of
# training/configs/theorem1_tuned.yml on the observation, plus a quarter of the agent's
# action (with half, five seeds met 83.5–97.5 % nominal success, losing episodes to the
# proof-mass limit that the expert alone balances; with a quarter, 98–100 % on the two
# seeds probed, the worst of them included: ±0.25 of the f_L range still covers ±20 %
# of m g);
# on a robust training distribution (masses and inertias ±20 %, pushes up to 1.5 N·s,
# actuator limits down to half, observation noise σ uniform in [0, 0.02]). A zero policy
# is the tuned expert, so training starts from Theorem 1's success and learns a
# correction. The reward is ppo_robust's (the success term, 0.3) but for the tilt cost,
# which reaches its weight at 1° (tilt_scale_deg): the expert already brings the RMP up
# from large tilts, so the agent's tilt cost shapes the last degree only, which is where
# the expert's correction was settling (0.45° with a 90° scale, 0.36° with 10°, 0.12°
# with 1°, on seed 1). With σ = 0.02 in every episode instead of drawn, a seed settled
# 2° tilted on clean sensors (50 % nominal success, 98 % under noise).
#   python -m training.train --config training/configs/ppo_residual.yml --seed 0 --ship ppo_residual
RMPBalance-v0:
  n_envs: 256
  n_timesteps: 8000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0}
  env_kwargs:
    residual: {enabled: true, scale: 0.25}
    gains:
      k: 45.5
      gamma: 9.899494936611665
      l_omega: [[7.84, 0.0, 0.0], [0.0, 11.76, 0.0], [0.0, 0.0, 15.68]]
      a: [19.2, 24.0, 28.8]
      p: [[4.4, -0.8, 0.4], [-0.8, 4.8, 1.2], [0.4, 1.2, 5.2]]
      g: [[0.84, 0.0, 0.0], [0.0, 0.84, 0.0], [0.0, 0.0, 0.84]]
      phi: linear
    randomization: {mass_frac: 0.2, inertia_frac: 0.2, actuator_frac: 0.5, noise_frac: 1.0}
    pushes: {probability: 0.01, impulse: [0.0, 1.5]}
    obs_noise_std: 0.02
    reward: {tilt: 0.3, rho: 0.1, s: 0.05, velocity: 0.1, effort: 0.1, action_rate: 0.05, success: 0.3, tilt_scale_deg: 1.0}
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
      log_std_init: -2.0
      ortho_init: true
      net_arch: {pi: [64, 64], vf: [64, 64]}
      activation_fn: tanh
