//! Energy conservation: with no hip damping (`D = 0`) and only conservative inputs —
//! linear springs on the leg length and on the proof masses, no ankle torque — the
//! total energy `E + ½ k_ρ (ρ − ρ₀)² + ½ k_s |s − s₀|²` is a constant of the motion
//! (the power balance of NOTES.md with every input the gradient of a potential).
//!
//! The leg starts at the paper's attitude, 48.6° from upright, with every rate
//! nonzero; with `τ_L = 0` it falls and swings through the hanging position as a
//! spherical pendulum, the PMA spins freely, and the proof masses oscillate under the
//! springs and the centrifugal force of eq. (12). `k_ρ = 1000 N/m` carries the weight
//! and the centrifugal pull of the swing (`√(k_ρ/m) ≈ 19 rad/s`, the fastest rate of
//! the motion), and keeps `ρ` within 0.37–0.50 m.
//!
//! # Tolerances
//! RKMK4 is not symplectic, so the energy drifts, at the rate of the integrator's
//! error. The issue fixes the target: a relative drift `max_t |E(t) − E(0)| / |E(0)|`
//! below 1e-9 over 20 s at `h = 1 ms` (measured: 3.6e-10). The drift must shrink at
//! fourth order at least: by more than 10 per halving of `h` over 8, 4, 2, 1 ms
//! (≈16 expected for a generic order-4 error). Measured, the drifts are 1.1e-5,
//! 3.6e-7, 1.1e-8, 3.6e-10 — ratios 31.7, 31.6, 31.2, i.e. **order 5**: the
//! `O(h⁴)` part of `dE/dt` along the numerical flow (≈3e-9 W at 1 ms, order 4, the
//! quantity checked in `power_balance.rs`) oscillates with the swing and averages
//! out, and what accumulates over 20 s is the next order. The upper bound of 40 per
//! halving (order < 5.3) catches a drift that is dominated by round-off rather than
//! truncation, which would make the ratio meaningless; round-off alone accumulates to
//! about `√n · 16 ε ≈ 5e-13` relative here, far below the drifts measured.

mod common;

use common::*;
use rmp_core::{Integrator, Model, State, energy};

/// Simulated time (s).
const DURATION: f64 = 20.0;

/// The falling leg's springs: `f_bias = 0`, the leg spring alone carries the weight.
const SPRINGS: Springs = Springs { k_rho: 1000.0, k_s: 20.0, f_bias: 0.0 };

fn initial_state() -> State {
    State { r_l: rmp_core::scenario::paper_initial_state().r_l, ..moving_state() }
}

/// `max_t |E(t) − E(0)| / |E(0)|` over [`DURATION`] at step `h`, with the range of `ρ`.
fn relative_drift(model: Model, h: f64) -> (f64, f64, f64) {
    let p = undamped();
    let total = |x: &State| energy(&p, x) + SPRINGS.energy(x);
    let x0 = initial_state();
    let e0 = total(&x0);
    let (mut drift, mut rho_min, mut rho_max) = (0.0_f64, f64::INFINITY, f64::NEG_INFINITY);
    let n = (DURATION / h).round() as usize;
    Integrator::Rkmk4.integrate(&p, model, &x0, 0.0, h, n, &mut |_, x| SPRINGS.input(x), |_, x| {
        drift = drift.max((total(x) - e0).abs());
        rho_min = rho_min.min(x.rho);
        rho_max = rho_max.max(x.rho);
    });
    (drift / e0.abs(), rho_min, rho_max)
}

#[test]
fn energy_drift_below_1e9_at_1ms() {
    let (drift, rho_min, rho_max) = relative_drift(Model::Full, 1e-3);
    println!(
        "relative energy drift over {DURATION} s at h = 1 ms: {drift:.3e} (ρ in [{rho_min:.3}, {rho_max:.3}])"
    );
    assert!(drift < 1e-9, "relative drift {drift:.3e} ≥ 1e-9");
    // The motion is the intended one: a swing with the leg spring working.
    assert!(rho_min > 0.3 && rho_max < 0.55 && rho_max - rho_min > 0.05);
}

#[test]
fn energy_drift_is_at_least_fourth_order() {
    let steps = [8e-3, 4e-3, 2e-3, 1e-3];
    let drifts: Vec<f64> = steps.iter().map(|&h| relative_drift(Model::Full, h).0).collect();
    for (h, d) in steps.iter().zip(&drifts) {
        println!("h = {:.0} ms: relative drift {d:.3e}", h * 1e3);
    }
    // A fourth-order method's energy error per unit time is O(h⁴) or smaller (here the
    // h⁴ part averages out over the swing and the drift falls like h⁵: ratio ≈ 32).
    // Below 10 (order < 3.3) the method would not be fourth order, or round-off would
    // dominate (ratio → 1); above 40 (order > 5.3) the coarse step would lie outside the
    // asymptotic regime, where ratios are not meaningful.
    for w in drifts.windows(2) {
        let ratio = w[0] / w[1];
        println!("ratio per halving: {ratio:.2} (observed order {:.2})", ratio.log2());
        assert!(ratio > 10.0 && ratio < 40.0, "drift ratio {ratio:.2} per halving, outside (10, 40)");
    }
}

/// Corollary 1's model (masses held, `ṡ = 0`) and the Cardan ankle conserve energy
/// too; the same 1e-9 bound holds at 1 ms (from a state each accepts). The Cardan
/// leg starts 0.64 rad from hanging and swings; started instead 45° from upright
/// (α = 2.4, β = 0.3) it falls through the joint's singular configuration (β → ±π/2:
/// the leg horizontal along the joint's fixed axis e1, constraint torque up to
/// 24 N·m), where the motion is much faster and the drift is larger — measured
/// 1.9e-9 at 1 ms and 1.5e-10 at 0.5 ms — an accuracy limit, not a conservation
/// failure.
#[test]
fn energy_drift_of_the_variants() {
    use nalgebra::Vector3;
    let p = undamped();
    for model in [Model::FixedMasses, Model::TwoDofAnkle] {
        let x0 = match model {
            Model::FixedMasses => State { s_dot: Vector3::zeros(), ..initial_state() },
            _ => {
                let (alpha, beta, alpha_dot, beta_dot) = (0.5_f64, -0.4_f64, 0.7, -0.6);
                let omega_l = Vector3::new(alpha_dot * beta.cos(), beta_dot, alpha_dot * beta.sin());
                State { r_l: rmp_core::model::cardan_attitude(alpha, beta), omega_l, ..initial_state() }
            }
        };
        let total = |x: &State| energy(&p, x) + SPRINGS.energy(x);
        let e0 = total(&x0);
        let mut drift = 0.0_f64;
        let n = (DURATION / 1e-3) as usize;
        Integrator::Rkmk4.integrate(&p, model, &x0, 0.0, 1e-3, n, &mut |_, x| SPRINGS.input(x), |_, x| {
            drift = drift.max((total(x) - e0).abs())
        });
        let drift = drift / e0.abs();
        println!("{model:?}: relative energy drift over {DURATION} s at h = 1 ms: {drift:.3e}");
        assert!(drift < 1e-9, "{model:?}: relative drift {drift:.3e} ≥ 1e-9");
    }
}
