//! Domain randomisation draws one parameter set per episode, and every quantity of that
//! episode uses exactly that set: the reset's info (energy, Lyapunov value) and every
//! step's physics. A second construction of the parameters from other data (ratios of
//! matrix entries, say) would differ in the last bits and fail these equalities.

use rmp_core::env::{AutoresetMode, BatchEnv, DomainRandomization, EnvConfig};
use rmp_core::{Integrator, energy, lyapunov};

#[test]
fn reset_info_and_steps_use_the_episode_parameters() {
    let config = EnvConfig {
        randomization: DomainRandomization {
            mass_frac: 0.2,
            inertia_frac: 0.2,
            ..DomainRandomization::default()
        },
        ..EnvConfig::default()
    };
    let n = 64;
    let mut env = BatchEnv::new(config, n, 11, AutoresetMode::Disabled, 1).unwrap();
    let nominal = config.params;
    let mut differs = 0;
    for i in 0..n {
        let p = env.episode_params(i);
        differs += (p != nominal) as usize;
        let x = env.state(i);
        let info = env.outputs()[i].info;
        assert_eq!(info.energy, energy(&p, x), "env {i}: reset energy");
        assert_eq!(info.lyapunov, lyapunov(&p, &config.gains, &config.targets, x), "env {i}: reset V");
    }
    assert_eq!(differs, n, "every episode draws its own parameters");
    // One step equals integrating with those parameters under the held (zero) action.
    let before: Vec<_> = (0..n).map(|i| (*env.state(i), env.episode_params(i))).collect();
    let actions = vec![0.0f32; n * 7];
    env.step(&actions).unwrap();
    for (i, (x0, p)) in before.iter().enumerate() {
        let mut a = [0f32; 7];
        let u = rmp_core::env::action_to_input(&config, &mut a);
        let h = config.h();
        let mut x = *x0;
        for k in 0..config.substeps {
            x = Integrator::Rkmk4.step(p, config.model, &x, k as f64 * h, h, &mut |_, _| u);
        }
        assert_eq!(*env.state(i), x, "env {i}: step");
        assert_eq!(env.outputs()[i].info.energy, energy(p, &x));
    }
}
