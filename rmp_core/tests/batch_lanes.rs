//! The batch integrates envs in groups of SIMD lanes and a ragged tail one by one; a
//! single env (`N = 1`) is integrated alone. Env `i` of any batch must equal a single
//! env seeded with `seed + i`, bit for bit, whatever the model and the kernel (scalar,
//! baseline lanes, AVX2 lanes), with domain randomisation, pushes, observation noise and
//! both autoreset modes, and with the residual expert (which acts on each env's last
//! observation).

use rmp_core::Model;
use rmp_core::env::{
    ACT_DIM, AutoresetMode, BatchEnv, DomainRandomization, EnvConfig, Kernel, Pushes, ResidualExpert,
    RewardWeights,
};

#[test]
fn batch_lanes_equal_single_envs_bit_for_bit() {
    let kernels: Vec<Kernel> = Kernel::supported().collect();
    println!("kernels on this CPU: {kernels:?}");
    let residual = ResidualExpert { enabled: true, scale: 0.5 };
    for (model, residual) in [
        (Model::Full, ResidualExpert::default()),
        (Model::FixedMasses, ResidualExpert::default()),
        (Model::TwoDofAnkle, ResidualExpert::default()),
        (Model::Full, residual),
        (Model::TwoDofAnkle, residual),
    ] {
        for (mode, &kernel) in [AutoresetMode::NextStep, AutoresetMode::SameStep]
            .into_iter()
            .flat_map(|m| kernels.iter().map(move |k| (m, k)))
        {
            let config = EnvConfig {
                model,
                residual,
                max_episode_steps: 60,
                pushes: Pushes { probability: 0.1, impulse: [0.5, 2.0] },
                obs_noise_std: 0.01,
                // With the residual expert, also the per-episode actuator limits and noise,
                // the action-rate term, which carries the previous action from step to
                // step, and the success term.
                randomization: DomainRandomization {
                    mass_frac: 0.2,
                    inertia_frac: 0.2,
                    actuator_frac: if residual.enabled { 0.5 } else { 0.0 },
                    noise_frac: if residual.enabled { 1.0 } else { 0.0 },
                },
                reward: RewardWeights {
                    tilt: if residual.enabled { 0.2 } else { 0.4 },
                    action_rate: if residual.enabled { 0.1 } else { 0.0 },
                    success: if residual.enabled { 0.2 } else { 0.0 },
                    ..RewardWeights::default()
                },
                ..EnvConfig::default()
            };
            let n = 11; // two groups of lanes and a tail of three
            let mut batch = BatchEnv::new(config, n, 5, mode, 1).unwrap();
            batch.set_kernel(kernel).unwrap();
            let mut singles: Vec<BatchEnv> =
                (0..n).map(|i| BatchEnv::new(config, 1, 5 + i as u64, mode, 1).unwrap()).collect();
            for k in 0..200 {
                let actions: Vec<f32> =
                    (0..n * ACT_DIM).map(|j| (((j * 7 + k * 13) % 17) as f32 / 8.0 - 1.0) * 0.9).collect();
                batch.step(&actions).unwrap();
                for (i, s) in singles.iter_mut().enumerate() {
                    s.step(&actions[i * ACT_DIM..(i + 1) * ACT_DIM]).unwrap();
                    assert_eq!(batch.state(i), s.state(0), "{model:?} {mode:?} {kernel:?} env {i} step {k}");
                    assert_eq!(
                        batch.outputs()[i],
                        s.outputs()[0],
                        "{model:?} {mode:?} {kernel:?} env {i} step {k}"
                    );
                }
            }
        }
    }
}
