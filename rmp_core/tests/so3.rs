//! The geometric integrator keeps the attitudes on SO(3): RKMK4 advances each
//! rotation by `R ← R exp(Θ^×)`, a product of rotations, so `R_L` and `R_PL` leave
//! SO(3) only by round-off; classical RK4 on the matrix entries does not, and its
//! `‖RᵀR − I‖` grows with its truncation error.
//!
//! The trajectory is cheap and never settles: no hip damping, `τ_L = 0`, the leg
//! swinging about the hanging position on springs (`common::Springs::hanging`), the
//! PMA spinning freely and the proof masses oscillating, for 10⁶ steps of
//! `h = 10 ms` (10⁴ s of motion).
//!
//! # Tolerances
//! Each RKMK4 step multiplies `R` by a rotation computed to a few ulp, adding a few
//! `ε` of non-orthogonality in a random direction; after `n` steps the error is a
//! random walk of about `√n · 4ε ≈ 1e-12` for `n = 10⁶` — the bound,
//! asserted for both rotations (measured: ≈ 2e-13 and 3e-13). RK4's error is
//! truncation, which accumulates linearly: the test asserts it is at least 10⁴ times
//! RKMK4's (measured: ≈ 3e-6 and 2e-5, seven orders of magnitude above RKMK4's).

mod common;

use common::*;
use rmp_core::math::orthogonality_error;
use rmp_core::{Integrator, Model, State};

const STEPS: usize = 1_000_000;
const H: f64 = 1e-2;

/// `‖RᵀR − I‖_F` of `R_L` and `R_PL` after [`STEPS`] steps, and the largest on the way.
fn drift(integrator: Integrator) -> ([f64; 2], [f64; 2]) {
    let p = undamped();
    let springs = Springs::hanging(&p);
    let mut worst = [0.0_f64; 2];
    let x = integrator.integrate(
        &p,
        Model::Full,
        &moving_state(),
        0.0,
        H,
        STEPS,
        &mut |_, x: &State| springs.input(x),
        |_, x| {
            worst[0] = worst[0].max(orthogonality_error(&x.r_l));
            worst[1] = worst[1].max(orthogonality_error(&x.r_pl));
        },
    );
    assert!(x.is_finite() && (0.3..0.55).contains(&x.rho), "the trajectory left its range: ρ = {}", x.rho);
    ([orthogonality_error(&x.r_l), orthogonality_error(&x.r_pl)], worst)
}

#[test]
fn rkmk4_stays_on_so3_and_rk4_drifts() {
    let (rkmk4, rkmk4_worst) = drift(Integrator::Rkmk4);
    let (rk4, _) = drift(Integrator::Rk4);
    println!("after {STEPS} steps of {H} s, ‖RᵀR − I‖ for (R_L, R_PL):");
    println!(
        "  RKMK4: {:.3e}, {:.3e} (largest on the way {:.3e}, {:.3e})",
        rkmk4[0], rkmk4[1], rkmk4_worst[0], rkmk4_worst[1]
    );
    println!(
        "  RK4:   {:.3e}, {:.3e} (ratio {:.1e}, {:.1e})",
        rk4[0],
        rk4[1],
        rk4[0] / rkmk4[0],
        rk4[1] / rkmk4[1]
    );
    for i in 0..2 {
        assert!(rkmk4_worst[i] < 1e-12, "RKMK4 left SO(3): {:.3e}", rkmk4_worst[i]);
        assert!(rk4[i] > 1e4 * rkmk4[i].max(EPS), "RK4: {:.3e}, not ≫ RKMK4's {:.3e}", rk4[i], rkmk4[i]);
    }
}
