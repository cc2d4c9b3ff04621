# ppo_residual: the fast recipe on the residual-expert env (issue 9, section 3). The env
# applies clip(a_T1(o) + 0.25 a, −1, 1): Theorem 1 on the observation o, with the robust
# gains of rmp_gym/data/theorem1_robust.yml (python -m training.tune_expert --objective
# robust), plus a quarter of the agent's action. A zero policy is the expert, so training
# starts from Theorem 1's success and learns a correction. The training distribution:
# masses and inertias ±20 %, pushes up to 1.5 N·s, actuator limits down to half,
# observation noise σ uniform in [0, 0.02]. Each choice below was measured on one to five
# seeds, 200 benchmark episodes per condition:
# - the agent's scale, ¼: with ½, five seeds lost 2.5–16.5 % of nominal episodes to the
#   proof-mass limit that the expert alone balances; ±¼ of the f_L range still covers
#   ±20 % of m g (the mismatch condition);
# - noise drawn per episode (noise_frac 1): with σ = 0.02 in every episode, a seed settled
#   2° tilted on clean sensors (50 % nominal success, 98 % under noise);
# - the expert's gains: over the nominally tuned ones (theorem1_tuned.yml, attitude gain
#   A = 16× the paper's), five seeds met 91.5–94.5 % under noise, every failure a jitter
#   of Ω_L past the success test's 0.1 rad/s that A makes of the noise on R_L; three
#   stacked observations (SB3's VecFrameStack) did not help (92.5 and 88 % on seeds 1 and
#   2). The robust gains (A 6×, L_Ω 6×) meet 98 % under noise alone, and over them five
#   seeds met 92.5–96.5 %;
# - the proof-mass cost doubled (s 0.1, the tilt's weight 0.3 → 0.25): over the robust
#   gains one seed of five lost 11 of 200 nominal episodes to the proof-mass limit; with
#   s 0.1 it met 98.5 % (and 96 % under noise, from 92.5 %). 16 M frames instead of 8 M,
#   with s 0.05, took it to 90.5 %, more episodes at the limit;
# - the tilt cost's scale, ½° (tilt_scale_deg): the expert brings the RMP up from large
#   tilts, so the agent's tilt cost shapes the last degree only, where the correction
#   settles. Over the tuned gains the median final tilt was 0.45° at a 90° scale, 0.36° at
#   10°, 0.12° at 1° (seed 1); over the softer robust gains, at 1°, five seeds settled
#   0.17–0.23° (with s 0.1); at ½°, 0.15–0.18° (the five seeds shipped from).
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
      l_omega: [[11.76, 0.0, 0.0], [0.0, 17.64, 0.0], [0.0, 0.0, 23.52]]
      a: [7.199999999999999, 9.0, 10.8]
      p: [[4.4, -0.8, 0.4], [-0.8, 4.8, 1.2], [0.4, 1.2, 5.2]]
      g: [[0.84, 0.0, 0.0], [0.0, 0.84, 0.0], [0.0, 0.0, 0.84]]
      phi: linear
    randomization: {mass_frac: 0.2, inertia_frac: 0.2, actuator_frac: 0.5, noise_frac: 1.0}
    pushes: {probability: 0.01, impulse: [0.0, 1.5]}
    obs_noise_std: 0.02
    reward: {tilt: 0.25, rho: 0.1, s: 0.1, velocity: 0.1, effort: 0.1, action_rate: 0.05, success: 0.3, tilt_scale_deg: 0.5}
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
