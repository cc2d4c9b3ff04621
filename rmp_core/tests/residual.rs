//! The residual-expert option (`EnvConfig::residual`): the applied action is Theorem 1's
//! on the agent's observation plus `scale` times the agent's, clipped. A zero action
//! reproduces the expert policy bit for bit; results do not depend on the thread count;
//! the scale is bounded.

use rmp_core::env::{
    ACT_DIM, AutoresetMode, BatchEnv, DomainRandomization, EnvConfig, OBS_DIM, Pushes, ResidualExpert,
    applied_action, expert_actions,
};

fn noisy(residual: ResidualExpert) -> EnvConfig {
    EnvConfig {
        max_episode_steps: 80,
        pushes: Pushes { probability: 0.05, impulse: [0.5, 2.0] },
        obs_noise_std: 0.01,
        randomization: DomainRandomization {
            mass_frac: 0.2,
            inertia_frac: 0.2,
            ..DomainRandomization::default()
        },
        residual,
        ..EnvConfig::default()
    }
}

fn observations(env: &BatchEnv) -> Vec<f32> {
    env.outputs().iter().flat_map(|o| o.obs).collect()
}

#[test]
fn zero_residual_is_the_expert_policy_bit_for_bit() {
    let on = ResidualExpert { enabled: true, scale: 1.0 };
    let n = 13;
    for mode in [AutoresetMode::NextStep, AutoresetMode::SameStep] {
        let mut residual = BatchEnv::new(noisy(on), n, 3, mode, 1).unwrap();
        let plain_cfg = noisy(ResidualExpert::default());
        let mut plain = BatchEnv::new(plain_cfg, n, 3, mode, 1).unwrap();
        let mut expert = vec![0f32; n * ACT_DIM];
        for k in 0..200 {
            expert_actions(&plain_cfg, &plain_cfg.gains, &observations(&plain), &mut expert);
            plain.step(&expert).unwrap();
            residual.step(&vec![0.0; n * ACT_DIM]).unwrap();
            for i in 0..n {
                assert_eq!(residual.state(i), plain.state(i), "{mode:?} env {i} step {k}");
                assert_eq!(residual.outputs()[i], plain.outputs()[i], "{mode:?} env {i} step {k}");
            }
        }
    }
}

#[test]
fn the_agent_action_is_added_before_clipping() {
    let obs = {
        let env = BatchEnv::new(EnvConfig::default(), 1, 9, AutoresetMode::NextStep, 1).unwrap();
        env.outputs()[0].obs
    };
    let agent = [0.3f32, -0.2, 0.1, 0.0, 2.0, -2.0, 0.05];
    let off = EnvConfig::default();
    assert_eq!(applied_action(&off, &obs, &agent), agent, "off: the agent's own action");
    for scale in [0.0, 0.5, 1.0, 2.0] {
        let config = EnvConfig { residual: ResidualExpert { enabled: true, scale }, ..EnvConfig::default() };
        let mut expert = [0f32; ACT_DIM];
        expert_actions(&config, &config.gains, &obs, &mut expert);
        let a = applied_action(&config, &obs, &agent);
        for j in 0..ACT_DIM {
            let want = (f64::from(expert[j]) + scale * f64::from(agent[j])) as f32;
            assert_eq!(a[j], want, "scale {scale} component {j}");
        }
        // The env clips the sum (the box is applied after the addition).
        let mut clipped = a;
        rmp_core::env::action_to_input(&config, &mut clipped);
        assert!(clipped.iter().all(|v| (-1.0..=1.0).contains(v)));
        if scale == 2.0 {
            assert_eq!(clipped[4], 1.0);
            assert_eq!(clipped[5], -1.0);
        }
    }
    assert_eq!(obs.len(), OBS_DIM);
}

#[test]
fn residual_runs_do_not_depend_on_threads() {
    let config = noisy(ResidualExpert { enabled: true, scale: 0.7 });
    let n = 200; // above the parallel threshold: runs go to the workers
    let mut one = BatchEnv::new(config, n, 11, AutoresetMode::SameStep, 1).unwrap();
    let mut two = BatchEnv::new(config, n, 11, AutoresetMode::SameStep, 2).unwrap();
    for k in 0..120 {
        let actions: Vec<f32> =
            (0..n * ACT_DIM).map(|j| (((j * 5 + k * 11) % 23) as f32 / 11.0 - 1.0) * 0.6).collect();
        one.step(&actions).unwrap();
        two.step(&actions).unwrap();
        assert_eq!(one.outputs(), two.outputs(), "step {k}");
    }
}

#[test]
fn residual_scale_is_bounded() {
    for bad in [-0.1, 2.5, f64::NAN, f64::INFINITY] {
        let config =
            EnvConfig { residual: ResidualExpert { enabled: true, scale: bad }, ..EnvConfig::default() };
        let err = config.validate().unwrap_err().to_string();
        assert!(err.contains("residual.scale"), "{bad}: {err}");
    }
    // Missing fields take their defaults; a misspelt one is refused.
    let c: EnvConfig = rmp_core::error::from_json("", r#"{"residual": {"enabled": true}}"#).unwrap();
    c.validate().unwrap();
    assert!(c.residual.enabled && c.residual.scale == 1.0);
    assert!(rmp_core::error::from_json::<EnvConfig>("", r#"{"residual": {"enable": true}}"#).is_err());
}
