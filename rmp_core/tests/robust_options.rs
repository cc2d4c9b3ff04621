//! The options of a robust training distribution: actuator limits drawn per episode
//! (`randomization.actuator_frac`) and the action-rate term of the reward
//! (`reward.action_rate`), observation noise drawn per episode
//! (`randomization.noise_frac`), and the success term (`reward.success`). All leave every other configuration's draws and rewards as
//! they were.

use rmp_core::env::{
    ACT_DIM, AutoresetMode, BatchEnv, DomainRandomization, EnvConfig, RewardWeights, action_rate_cost,
    is_success,
};

fn limits_config(frac: f64) -> EnvConfig {
    EnvConfig {
        randomization: DomainRandomization { actuator_frac: frac, ..DomainRandomization::default() },
        ..EnvConfig::default()
    }
}

#[test]
fn episode_limits_are_drawn_down_to_half_about_the_midpoint() {
    let config = limits_config(0.5);
    let nominal = config.action;
    let n = 64;
    let env = BatchEnv::new(config, n, 1, AutoresetMode::NextStep, 1).unwrap();
    let mut scales = Vec::new();
    for i in 0..n {
        let lim = env.episode_limits(i);
        let c = lim.tau_l[0] / nominal.tau_l[0];
        assert!((0.5..=1.0).contains(&c), "env {i}: scale {c}");
        for k in 0..3 {
            assert!((lim.tau_l[k] / nominal.tau_l[k] - c).abs() < 1e-15);
            assert!((lim.u_s[k] / nominal.u_s[k] - c).abs() < 1e-15);
        }
        let mid = 0.5 * (nominal.f_l[0] + nominal.f_l[1]);
        assert!((0.5 * (lim.f_l[0] + lim.f_l[1]) - mid).abs() < 1e-12);
        let half = 0.5 * (nominal.f_l[1] - nominal.f_l[0]);
        assert!((0.5 * (lim.f_l[1] - lim.f_l[0]) - c * half).abs() < 1e-12);
        scales.push(c);
    }
    let (lo, hi) = scales.iter().fold((1.0f64, 0.0f64), |(l, h), &c| (l.min(c), h.max(c)));
    assert!(lo < 0.6 && hi > 0.9, "draws span the range: {lo} – {hi}");
    // Without the option every episode has the configured limits, and the draws (start
    // states) are those of before: no extra random number is taken.
    let plain = BatchEnv::new(limits_config(0.0), 4, 1, AutoresetMode::NextStep, 1).unwrap();
    assert!((0..4).all(|i| plain.episode_limits(i) == nominal));
    let default = BatchEnv::new(EnvConfig::default(), 4, 1, AutoresetMode::NextStep, 1).unwrap();
    assert!((0..4).all(|i| plain.state(i) == default.state(i)));
}

#[test]
fn an_episode_acts_as_an_env_configured_with_its_limits() {
    let config = limits_config(0.5);
    let mut drawn = BatchEnv::new(config, 1, 7, AutoresetMode::NextStep, 1).unwrap();
    let lim = drawn.episode_limits(0);
    assert!(lim != config.action);
    let fixed_cfg = EnvConfig { action: lim, ..EnvConfig::default() };
    let mut fixed = BatchEnv::new(fixed_cfg, 1, 0, AutoresetMode::NextStep, 1).unwrap();
    fixed.reset_to_state(0, &drawn.state(0).clone()).unwrap();
    for k in 0..100 {
        let a: Vec<f32> = (0..ACT_DIM).map(|j| (((j * 3 + k * 5) % 11) as f32 / 5.0 - 1.0) * 0.8).collect();
        drawn.step(&a).unwrap();
        fixed.step(&a).unwrap();
        assert_eq!(drawn.state(0), fixed.state(0), "step {k}");
        assert_eq!(drawn.outputs()[0], fixed.outputs()[0], "step {k}");
        if drawn.outputs()[0].terminated {
            assert!(k > 5, "the episode lasted a few steps");
            break; // the next step starts a new episode, from a new draw
        }
    }
}

#[test]
fn action_rate_term_charges_the_change_of_action() {
    let w = RewardWeights { tilt: 0.4, ..RewardWeights::default() };
    let with = EnvConfig { reward: RewardWeights { action_rate: 0.1, ..w }, ..EnvConfig::default() };
    let without = EnvConfig { reward: w, ..EnvConfig::default() };
    let mut a = BatchEnv::new(with, 1, 3, AutoresetMode::NextStep, 1).unwrap();
    let mut b = BatchEnv::new(without, 1, 3, AutoresetMode::NextStep, 1).unwrap();
    let mut prev: Option<[f32; ACT_DIM]> = None;
    for k in 0..50 {
        let mut act = [0f32; ACT_DIM];
        for (j, v) in act.iter_mut().enumerate() {
            *v = if (k + j) % 2 == 0 { 0.3 } else { -0.4 };
        }
        a.step(&act).unwrap();
        b.step(&act).unwrap();
        assert_eq!(a.state(0), b.state(0));
        let (ra, rb) = (f64::from(a.outputs()[0].reward), f64::from(b.outputs()[0].reward));
        let want = prev.map_or(0.0, |p| 0.1 * action_rate_cost(&p, &act));
        assert!((rb - ra - want).abs() < 1e-6, "step {k}: {rb} − {ra} vs {want}");
        if k == 0 {
            assert_eq!(ra, rb, "no previous action at the first step");
        } else {
            assert!(want > 0.0);
        }
        prev = Some(act);
        if a.outputs()[0].terminated {
            assert!(k > 5, "the episode lasted a few steps");
            break;
        }
    }
    // The cost is bounded by 1 and symmetric.
    assert_eq!(action_rate_cost(&[1.0; 7], &[-1.0; 7]), 1.0);
    assert_eq!(action_rate_cost(&[0.2; 7], &[0.1; 7]), action_rate_cost(&[0.1; 7], &[0.2; 7]));
}

#[test]
fn success_term_charges_the_steps_that_fail_the_success_test() {
    let w = RewardWeights { tilt: 0.2, ..RewardWeights::default() };
    let with = EnvConfig { reward: RewardWeights { success: 0.3, ..w }, ..EnvConfig::default() };
    let without = EnvConfig { reward: w, ..EnvConfig::default() };
    // From the upright target itself, at rest: balanced, then pushed out of it.
    let x = with.targets.equilibrium();
    let mut a = BatchEnv::new(with, 1, 3, AutoresetMode::NextStep, 1).unwrap();
    let mut b = BatchEnv::new(without, 1, 3, AutoresetMode::NextStep, 1).unwrap();
    a.reset_to_state(0, &x).unwrap();
    b.reset_to_state(0, &x).unwrap();
    let mut seen = [false; 2];
    for k in 0..40 {
        let push = if k < 20 { 0.0 } else { 1.0 };
        let act = [0.0, push, 0.0, 0.0, 0.0, 0.0, 0.0];
        a.step(&act).unwrap();
        b.step(&act).unwrap();
        assert_eq!(a.state(0), b.state(0), "the term changes no dynamics");
        let out = &a.outputs()[0];
        let want = if is_success(&with, a.state(0)) { 0.0 } else { -0.3 };
        assert_eq!(out.info.reward_terms.success, want, "step {k}");
        assert_eq!(b.outputs()[0].info.reward_terms.success, 0.0);
        let gap = f64::from(out.reward) - f64::from(b.outputs()[0].reward);
        assert!((gap - want).abs() < 1e-6, "step {k}: {gap} vs {want}");
        seen[usize::from(want == 0.0)] = true;
        if out.terminated {
            break;
        }
    }
    assert_eq!(seen, [true, true], "both inside and outside the success set");
}

#[test]
fn noise_is_drawn_per_episode_down_to_none() {
    let sigma = 0.02;
    let config = EnvConfig {
        obs_noise_std: sigma,
        randomization: DomainRandomization { noise_frac: 1.0, ..DomainRandomization::default() },
        ..EnvConfig::default()
    };
    let clean = EnvConfig { obs_noise_std: 0.0, ..config };
    let n = 64;
    let mut env = BatchEnv::new(config, n, 2, AutoresetMode::NextStep, 1).unwrap();
    let mut plain = BatchEnv::new(clean, n, 2, AutoresetMode::NextStep, 1).unwrap();
    let stds: Vec<f64> = (0..n).map(|i| env.episode_obs_noise_std(i)).collect();
    let (lo, hi) = stds.iter().fold((1.0f64, 0.0f64), |(l, h), &c| (l.min(c), h.max(c)));
    assert!(lo >= 0.0 && hi <= sigma, "σ within [0, {sigma}]: {lo} – {hi}");
    assert!(lo < 0.2 * sigma && hi > 0.8 * sigma, "draws span the range: {lo} – {hi}");
    // Each env's observations scatter about the clean ones by its own σ: the same
    // states (noise changes no dynamics), observed with and without noise.
    let zero = vec![0f32; n * ACT_DIM];
    let (mut sq, mut count) = (vec![0.0f64; n], vec![0usize; n]);
    let mut alive = vec![true; n];
    for _ in 0..20 {
        env.step(&zero).unwrap();
        plain.step(&zero).unwrap();
        for i in 0..n {
            if !alive[i] {
                continue;
            }
            assert_eq!(env.state(i), plain.state(i));
            let (a, b) = (&env.outputs()[i].obs, &plain.outputs()[i].obs);
            // The ρ̇, Ω and ṡ components: far from the box's bounds, so never clipped.
            for k in [1usize, 11, 12, 13, 23, 24, 25, 29, 30, 31] {
                sq[i] += (f64::from(a[k]) - f64::from(b[k])).powi(2);
                count[i] += 1;
            }
            // The next episode's start follows draws the noise took: compare no further.
            alive[i] = !env.outputs()[i].terminated;
        }
    }
    for i in (0..n).filter(|&i| count[i] >= 100) {
        let est = (sq[i] / count[i] as f64).sqrt();
        // ≥ 100 draws: the estimate is within ±25 % (≥ 3.5σ of its spread) of the truth.
        assert!((est - stds[i]).abs() <= 0.25 * stds[i] + 1e-6, "env {i}: {est} vs {}", stds[i]);
    }
    assert!(count.iter().filter(|&&c| c >= 100).count() > n / 2, "most envs compared");
    // Off, a fixed σ: every episode has it, and the draws are those of before.
    let fixed = EnvConfig { obs_noise_std: sigma, ..EnvConfig::default() };
    let env = BatchEnv::new(fixed, 4, 2, AutoresetMode::NextStep, 1).unwrap();
    assert!((0..4).all(|i| env.episode_obs_noise_std(i) == sigma));
}

#[test]
fn bounds_of_the_new_fields() {
    for bad in [-0.1, 0.91, f64::NAN] {
        let err = limits_config(bad).validate().unwrap_err().to_string();
        assert!(err.contains("randomization.actuator_frac"), "{bad}: {err}");
    }
    for bad in [-0.1, 1.01, f64::NAN] {
        let c = EnvConfig {
            randomization: DomainRandomization { noise_frac: bad, ..DomainRandomization::default() },
            ..EnvConfig::default()
        };
        let err = c.validate().unwrap_err().to_string();
        assert!(err.contains("randomization.noise_frac"), "{bad}: {err}");
    }
    let neg = EnvConfig {
        reward: RewardWeights { action_rate: -0.1, ..RewardWeights::default() },
        ..EnvConfig::default()
    };
    assert!(neg.validate().unwrap_err().to_string().contains("reward.action_rate"));
    let neg = EnvConfig {
        reward: RewardWeights { success: -0.1, ..RewardWeights::default() },
        ..EnvConfig::default()
    };
    assert!(neg.validate().unwrap_err().to_string().contains("reward.success"));
    // The default weights already sum to 1: the rate's weight must come from another.
    let over = EnvConfig {
        reward: RewardWeights { action_rate: 0.1, ..RewardWeights::default() },
        ..EnvConfig::default()
    };
    assert!(over.validate().unwrap_err().to_string().contains("reward"));
}

#[test]
fn snapshots_keep_the_episode_limits_and_previous_action() {
    let config = EnvConfig {
        randomization: DomainRandomization { actuator_frac: 0.5, ..DomainRandomization::default() },
        reward: RewardWeights { tilt: 0.4, action_rate: 0.1, ..RewardWeights::default() },
        ..EnvConfig::default()
    };
    let mut env = BatchEnv::new(config, 3, 5, AutoresetMode::SameStep, 1).unwrap();
    env.step(&[0.2; 3 * ACT_DIM]).unwrap();
    let mut copy = BatchEnv::from_snapshot(&env.snapshot()).unwrap();
    for i in 0..3 {
        assert_eq!(copy.episode_limits(i), env.episode_limits(i));
    }
    env.step(&[-0.3; 3 * ACT_DIM]).unwrap();
    copy.step(&[-0.3; 3 * ACT_DIM]).unwrap();
    assert_eq!(env.outputs(), copy.outputs());
}
