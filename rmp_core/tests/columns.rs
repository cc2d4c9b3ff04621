//! `BatchEnv::step_columns` writes each run of envs' outputs on the thread that stepped
//! it; the columns must be exactly the per-env records, whatever the thread count, the
//! ragged last run, and the autoreset mode (with the final observations of SameStep).

use rmp_core::env::{ACT_DIM, AutoresetMode, BatchEnv, EnvConfig, OBS_DIM, OutputColumns};

#[test]
fn step_columns_are_the_outputs() {
    let config = EnvConfig { max_episode_steps: 20, obs_noise_std: 0.01, ..EnvConfig::default() };
    let n = 100; // runs of 32, 32, 32 and 4 on two threads
    for mode in [AutoresetMode::NextStep, AutoresetMode::SameStep, AutoresetMode::Disabled] {
        for threads in [1, 2] {
            let finals = mode == AutoresetMode::SameStep;
            let mut env = BatchEnv::new(config, n, 9, mode, threads).unwrap();
            let mut twin = env.clone();
            let (mut ended, mut with_final) = (0, 0);
            for k in 0..60 {
                let actions: Vec<f32> =
                    (0..n * ACT_DIM).map(|j| (((j * 5 + k * 11) % 13) as f32 / 6.0 - 1.0) * 0.8).collect();
                let c = env.step_columns(&actions, finals).unwrap();
                twin.step(&actions).unwrap();
                assert_eq!(env.outputs(), twin.outputs(), "{mode:?} {threads} step {k}");
                assert_eq!(
                    c,
                    OutputColumns::gather(env.outputs(), finals).unwrap(),
                    "{mode:?} {threads} step {k}"
                );
                assert_eq!((c.len(), c.obs.len()), (n, n * OBS_DIM));
                // Field by field against the records (gather shares the writer).
                for (i, o) in env.outputs().iter().enumerate() {
                    assert_eq!(c.obs[i * OBS_DIM..(i + 1) * OBS_DIM], o.obs);
                    assert_eq!(
                        (c.reward[i], c.terminated[i], c.truncated[i]),
                        (o.reward, o.terminated, o.truncated)
                    );
                    let info = &c.info;
                    assert_eq!(
                        (
                            info.tilt_deg[i],
                            info.lyapunov[i],
                            info.energy[i],
                            info.is_success[i],
                            info.reason[i]
                        ),
                        (
                            o.info.tilt_deg,
                            o.info.lyapunov,
                            o.info.energy,
                            o.info.is_success,
                            o.info.reason as u8
                        )
                    );
                    for (k, column) in info.reward_terms.iter().enumerate() {
                        assert_eq!(column[i], o.info.reward_terms.values()[k]);
                    }
                    // The terms sum to the reward: that of the step, or, after a
                    // same-step reset, of the ended episode's last step.
                    let terms = if o.has_final { o.final_info.reward_terms } else { o.info.reward_terms };
                    assert_eq!(terms.total() as f32, o.reward, "{mode:?} {threads} step {k}");
                    if let Some(f) = &c.finals {
                        assert_eq!(f.has_final[i], o.has_final);
                        assert_eq!(f.obs[i * OBS_DIM..(i + 1) * OBS_DIM], o.final_obs);
                        assert_eq!(
                            (f.info.lyapunov[i], f.info.energy[i]),
                            (o.final_info.lyapunov, o.final_info.energy)
                        );
                    }
                }
                ended += c.terminated.iter().zip(&c.truncated).filter(|(a, b)| **a || **b).count();
                if let Some(f) = &c.finals {
                    with_final += f.has_final.iter().filter(|h| **h).count();
                }
                if mode == AutoresetMode::Disabled {
                    let done: Vec<bool> =
                        c.terminated.iter().zip(&c.truncated).map(|(a, b)| *a || *b).collect();
                    env.reset(None, Some(&done)).unwrap();
                    twin.reset(None, Some(&done)).unwrap();
                }
            }
            assert!(ended > n, "{mode:?}: only {ended} episode ends");
            assert_eq!(with_final, if finals { ended } else { 0 }, "{mode:?}");
        }
    }
    // Bad actions: an error, and nothing changes.
    let mut env = BatchEnv::new(config, 8, 0, AutoresetMode::NextStep, 1).unwrap();
    let before = env.snapshot();
    assert!(env.step_columns(&[f32::NAN; 8 * ACT_DIM], false).is_err());
    assert!(env.step_columns(&[0.0; 3], false).is_err());
    assert_eq!(env.snapshot(), before);
}
