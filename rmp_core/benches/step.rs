//! Criterion benches of the integrator step: one RKMK4 step and one classical RK4
//! step of a single state under Theorem 1's feedback (four evaluations of the
//! equations of motion and of the control law each), one evaluation of the
//! equations of motion alone, and the whole Section 5 run (120 s at 1 ms: 120 000
//! RKMK4 steps, recorded at 100 Hz).
//!
//! ```text
//! cargo bench -p rmp_core --bench step
//! ```

use criterion::{Criterion, criterion_group, criterion_main};
use rmp_core::scenario::{paper_initial_state, paper_scenario};
use rmp_core::{Gains, Integrator, Model, Params, State, Targets, derivative, theorem1};
use std::hint::black_box;

/// The paper's initial state, set in motion so that every term is exercised.
fn moving() -> State {
    State {
        rho_dot: 0.05,
        omega_l: nalgebra::Vector3::new(0.4, -0.3, 0.2),
        omega_pl: nalgebra::Vector3::new(-0.5, 0.8, 0.6),
        s_dot: nalgebra::Vector3::new(0.02, -0.03, 0.01),
        ..paper_initial_state()
    }
}

fn steps(c: &mut Criterion) {
    let (p, g, tg) = (Params::default(), Gains::default(), Targets::default());
    let x = moving();
    for (integrator, name) in
        [(Integrator::Rkmk4, "RKMK4 step, Theorem 1 input"), (Integrator::Rk4, "RK4 step, Theorem 1 input")]
    {
        c.bench_function(name, |b| {
            b.iter(|| {
                integrator
                    .step(&p, Model::Full, black_box(&x), 0.0, 1e-3, &mut |_, y| theorem1(&p, &g, &tg, y))
            })
        });
    }
    let u = theorem1(&p, &g, &tg, &x);
    c.bench_function("derivative (eqs. 9-12)", |b| {
        b.iter(|| derivative(&p, Model::Full, black_box(&x), black_box(&u)))
    });
}

fn scenario(c: &mut Criterion) {
    let mut group = c.benchmark_group("section 5");
    group.sample_size(10);
    group.bench_function("paper_scenario (120 s at 1 ms)", |b| b.iter(paper_scenario));
    group.finish();
}

criterion_group!(benches, steps, scenario);
criterion_main!(benches);
