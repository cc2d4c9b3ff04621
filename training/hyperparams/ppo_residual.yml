# rl-baselines3-zoo hyperparameters, generated from training/configs/ppo_residual.yml by
# `python -m training.zoo_hyperparams` (do not edit: edit the config, then rerun it).
#   python -m rl_zoo3.train --algo ppo --env RMPBalance-v0 --gym-packages rmp_gym \
#       --conf-file training/hyperparams/ppo_residual.yml
RMPBalance-v0:
  n_envs: 256
  n_timesteps: 8000000
  policy: MlpPolicy
  normalize:
    norm_obs: true
    norm_reward: true
    clip_obs: 10.0
  env_kwargs:
    residual:
      enabled: true
      scale: 0.25
    gains:
      k: 45.5
      gamma: 9.899494936611665
      l_omega:
      - - 11.76
        - 0.0
        - 0.0
      - - 0.0
        - 17.64
        - 0.0
      - - 0.0
        - 0.0
        - 23.52
      a:
      - 7.199999999999999
      - 9.0
      - 10.8
      p:
      - - 4.4
        - -0.8
        - 0.4
      - - -0.8
        - 4.8
        - 1.2
      - - 0.4
        - 1.2
        - 5.2
      g:
      - - 0.84
        - 0.0
        - 0.0
      - - 0.0
        - 0.84
        - 0.0
      - - 0.0
        - 0.0
        - 0.84
      phi: linear
    randomization:
      mass_frac: 0.2
      inertia_frac: 0.2
      actuator_frac: 0.5
      noise_frac: 1.0
    pushes:
      probability: 0.01
      impulse:
      - 0.0
      - 1.5
    obs_noise_std: 0.02
    reward:
      tilt: 0.25
      rho: 0.1
      s: 0.1
      velocity: 0.1
      effort: 0.1
      action_rate: 0.05
      success: 0.3
      tilt_scale_deg: 0.5
  vec_env_wrapper: rmp_gym.zoo.native_vec_env
  n_steps: 64
  batch_size: 4096
  n_epochs: 5
  learning_rate: 0.0005
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: dict(log_std_init=-2.0, ortho_init=True, net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh)
