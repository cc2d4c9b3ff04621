//! A state that goes non-finite ends its episode with the reason `NonFinite`, keeps the
//! last finite state (the state at the start of the step, after its push), and never lets NaN reach an
//! observation, a reward or an info, whichever kernel integrates it and wherever the env
//! sits in the batch (in a group of SIMD lanes beside healthy envs, or in the tail).

use nalgebra::Vector3;
use rmp_core::env::{
    ACT_DIM, ActionLimits, AutoresetMode, BatchEnv, EnvConfig, Kernel, OBS_DIM, Pushes, Termination,
};

/// Ankle torques of 1e9 N·m (`bounds::MAX_INPUT`: valid limits, absurd values) overflow the rates
/// within a step: `exp` then meets an infinite angle and the state turns NaN.
fn blow_up_config() -> EnvConfig {
    EnvConfig {
        action: ActionLimits { tau_l: Vector3::repeat(1e9), ..ActionLimits::default() },
        ..EnvConfig::default()
    }
}

#[test]
fn non_finite_states_end_the_episode_and_never_reach_the_outputs() {
    let n = 6; // one group of four lanes and a tail of two
    let blown = [0usize, 5]; // one in the lanes, one in the tail
    for kernel in Kernel::supported() {
        for mode in [AutoresetMode::NextStep, AutoresetMode::SameStep] {
            let mut env = BatchEnv::new(blow_up_config(), n, 11, mode, 1).unwrap();
            let mut calm = BatchEnv::new(blow_up_config(), n, 11, mode, 1).unwrap();
            env.set_kernel(kernel).unwrap();
            let before: Vec<_> = (0..n).map(|i| *env.state(i)).collect();
            let mut actions = vec![0f32; n * ACT_DIM];
            for &i in &blown {
                actions[i * ACT_DIM + 1] = 1.0;
            }
            env.step(&actions).unwrap();
            let mut calm_actions = actions.clone();
            for &i in &blown {
                calm_actions[i * ACT_DIM + 1] = 0.0;
            }
            calm.step(&calm_actions).unwrap();
            for (i, start) in before.iter().enumerate() {
                let o = &env.outputs()[i];
                let what = format!("{kernel:?} {mode:?} env {i}");
                assert!(o.obs.iter().chain(o.final_obs.iter()).all(|v| v.is_finite()), "{what}: NaN obs");
                assert!(o.reward.is_finite(), "{what}");
                let info = if o.has_final { o.final_info } else { o.info };
                assert!([info.tilt_deg, info.lyapunov, info.energy].iter().all(|v| v.is_finite()), "{what}");
                if blown.contains(&i) {
                    assert!(o.terminated && !o.truncated, "{what}");
                    assert_eq!(info.reason, Termination::NonFinite, "{what}");
                    assert_eq!(o.reward, 0.0, "{what}");
                    if mode == AutoresetMode::NextStep {
                        // The last finite state is kept and observed (noise is off).
                        assert_eq!(env.state(i), start, "{what}");
                        let mut obs = [0f32; OBS_DIM];
                        rmp_core::env::encode(env.config(), start, &mut obs);
                        assert_eq!(o.obs, obs, "{what}");
                    } else {
                        assert!(o.has_final && o.final_obs.iter().all(|v| v.is_finite()), "{what}");
                    }
                } else {
                    // Its neighbours in the lanes step exactly as if nothing happened.
                    assert_eq!(o, &calm.outputs()[i], "{what}");
                    assert_eq!(env.state(i), calm.state(i), "{what}");
                    assert_eq!(info.reason, Termination::None, "{what}");
                }
            }
            if mode == AutoresetMode::NextStep {
                // The next step resets the ended envs to fresh finite episodes.
                env.step(&vec![0f32; n * ACT_DIM]).unwrap();
                for &i in &blown {
                    assert!(env.state(i).is_finite() && env.episode_steps(i) == 0);
                }
            }
        }
    }
}

/// A push so large that the step overflows: the env keeps the pushed state, which is
/// finite (an overflowing push would not be applied), and ends as non-finite; the
/// observation stays finite and inside its box whatever the kernel.
#[test]
fn an_overflowing_push_ends_the_episode_with_finite_observations() {
    let config =
        EnvConfig { pushes: Pushes { probability: 1.0, impulse: [1e300, 1e300] }, ..EnvConfig::default() };
    let n = 6;
    let mut reference: Option<Vec<_>> = None;
    for kernel in Kernel::supported() {
        let mut env = BatchEnv::new(config, n, 4, AutoresetMode::Disabled, 1).unwrap();
        env.set_kernel(kernel).unwrap();
        env.step(&vec![0f32; n * ACT_DIM]).unwrap();
        for (i, o) in env.outputs().iter().enumerate() {
            assert_eq!(o.info.reason, Termination::NonFinite, "{kernel:?} env {i}");
            assert!(o.terminated && o.reward == 0.0, "{kernel:?} env {i}");
            assert!(o.obs.iter().all(|v| v.is_finite()), "{kernel:?} env {i}");
            assert!(env.state(i).is_finite() && env.state(i).omega_l.amax() > 1e290, "{kernel:?} env {i}");
        }
        let outputs = env.outputs().to_vec();
        match &reference {
            None => reference = Some(outputs),
            Some(r) => assert_eq!(&outputs, r, "{kernel:?}"),
        }
    }
}
