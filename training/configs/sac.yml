# SAC on the native vec env (issue 9, section 4), keyed by env id as ppo.yml. Start:
# rl-baselines3-zoo's SAC settings for continuous control (training/hyperparams/sac.yml;
# zoo's LunarLanderContinuous/BipedalWalker: lr 7.3e-4, tau 0.01-0.02, buffer 3e5-1e6,
# learning_starts 1e4, batch 256, ent_coef auto, observations normalised and rewards
# not), adapted to a vectorised env and to 2 cores, with the reward of ppo_fast.yml (the
# success term). The gradient work sets SAC's pace as it sets PPO's: zoo's 256×256 nets
# with batches of 512 made ~20 updates/s on this shared machine (≈ 150 env steps/s), so
# the nets are 128×128 (the task's observation is 32 numbers, its action 7; PPO's are
# 64×64), and 128 envs give 128 transitions per vec step (train_freq: 1) for 4 updates
# (one per 32 transitions; zoo's is one per transition). 400 k frames is about what SAC
# trains in the few minutes ppo_fast.yml takes to reach 95 %. Not tuned; a training run
# is this file plus a seed:
#   python -m training.train --config training/configs/sac.yml --seed 0 --ship sac
RMPBalance-v0:
  algo: sac
  n_envs: 128
  n_timesteps: 400000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false, clip_obs: 10.0}
  env_kwargs:
    reward: {tilt: 0.3, rho: 0.1, s: 0.05, velocity: 0.15, effort: 0.1, success: 0.3}
  eval_freq: 50000        # environment steps between evaluations
  n_eval_episodes: 32
  checkpoint_freq: 0      # none: the run keeps its final and best models
  hyperparams:
    learning_rate: 7.3e-4
    buffer_size: 1000000  # transitions over all envs (SB3 splits it per env)
    learning_starts: 10000
    batch_size: 256
    tau: 0.01
    gamma: 0.99
    train_freq: 1         # every vec step (128 transitions)
    gradient_steps: 4
    ent_coef: auto
    policy_kwargs:
      net_arch: [128, 128]
