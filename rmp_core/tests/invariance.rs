//! Invariance under a change of heading: the dynamics depend on the leg attitude only
//! through `Γ_L = R_Lᵀ e3` (eqs. 9–12), so rotating the inertial frame about gravity
//! (`State::rotated_about_gravity`, `R_L ↦ Q R_L` with `Q = exp(θ e3^×)`) must leave
//! every other component of the trajectory unchanged and keep `R_L(t) ↦ Q R_L(t)`
//! (NOTES.md, "Identities").
//!
//! The trajectory: 5 s of RKMK4 at 1 ms from `common::moving_state` (every rate
//! nonzero, `D = 0.03 I`), driven by sines in all seven inputs plus springs on `ρ`
//! and `s`. Those inputs depend on time, `ρ` and `s` only, so they are themselves
//! invariant. Headings θ from −2.5 to π rad.
//!
//! # Tolerances
//! In exact arithmetic the differences vanish. In floating point, `Q`'s third row is
//! exactly `e3ᵀ` and `e3ᵀ (Q R_L) = e3ᵀ R_L` to the last bit, so with this
//! implementation they vanish too (measured: 0 exactly, and ≈ 1e-15 for `R_L` against
//! `Q R_L(t)`). The test does not rely on that: it allows round-off accumulating
//! linearly at `16 ε` per step relative to each component's scale, `n · 16 ε ≈ 1.8e-11`
//! after `n = 5000` steps. A genuine dependence on the heading would be `O(1)`; the
//! negative control tilts the frame by 1e-6 rad about a horizontal axis instead —
//! which changes `Γ_L` — and must exceed the tolerance.

mod common;

use common::*;
use nalgebra::Vector3;
use rmp_core::math::axis_angle;
use rmp_core::{Input, Integrator, Model, Params, State};

const H: f64 = 1e-3;
const STEPS: usize = 5000;

fn input(p: &Params, t: f64, x: &State) -> Input {
    add(&sines(t), &Springs::hanging(p).input(x))
}

fn trajectory(x0: &State) -> Vec<State> {
    let p = Params::default();
    let mut xs = vec![*x0];
    Integrator::Rkmk4
        .integrate(&p, Model::Full, x0, 0.0, H, STEPS, &mut |t, x| input(&p, t, x), |_, x| xs.push(*x));
    xs
}

/// The largest relative difference between the components other than `R_L`, and
/// the largest angle between `b.r_l` and `q a.r_l`, along two trajectories.
fn differences(a: &[State], b: &[State], q: &nalgebra::Matrix3<f64>) -> (f64, f64) {
    let rel = |x: f64, y: f64, scale: f64| (x - y).abs() / scale;
    let rel3 = |x: Vector3<f64>, y: Vector3<f64>, scale: f64| (x - y).norm() / scale;
    let mut others = 0.0_f64;
    let mut attitude = 0.0_f64;
    for (x, y) in a.iter().zip(b) {
        let d = [
            rel(x.rho, y.rho, 1.0),
            rel(x.rho_dot, y.rho_dot, 1.0),
            rel3(x.omega_l, y.omega_l, 1.0),
            rotation_angle(&x.r_pl, &y.r_pl),
            rel3(x.omega_pl, y.omega_pl, 1.0),
            rel3(x.s, y.s, 0.1),
            rel3(x.s_dot, y.s_dot, 0.1),
        ];
        others = d.iter().fold(others, |m, &v| m.max(v));
        attitude = attitude.max(rotation_angle(&(q * x.r_l), &y.r_l));
    }
    (others, attitude)
}

/// Round-off accumulating linearly at `16 ε` per step.
const TOLERANCE: f64 = STEPS as f64 * 16.0 * EPS;

#[test]
fn heading_changes_only_r_l() {
    let base = trajectory(&moving_state());
    for theta in [-2.5, 0.3, 1.0, std::f64::consts::FRAC_PI_2 + 0.1, std::f64::consts::PI] {
        let turned = trajectory(&moving_state().rotated_about_gravity(theta));
        let q = axis_angle(&Vector3::z(), theta);
        let (others, attitude) = differences(&base, &turned, &q);
        println!("θ = {theta:+.3}: others differ by {others:.1e}, R_L from Q R_L by {attitude:.1e} rad");
        assert!(others <= TOLERANCE, "θ = {theta}: a component other than R_L changed by {others:.3e}");
        assert!(attitude <= TOLERANCE, "θ = {theta}: R_L(t) left Q R_L(t) by {attitude:.3e} rad");
    }
}

#[test]
fn a_tilt_is_not_a_symmetry() {
    let base = trajectory(&moving_state());
    let q = axis_angle(&Vector3::new(1.0, 1.0, 0.0), 1e-6);
    let x0 = moving_state();
    let tilted = trajectory(&State { r_l: q * x0.r_l, ..x0 });
    let (others, _) = differences(&base, &tilted, &q);
    println!("tilt by 1e-6 rad: others differ by {others:.1e} (tolerance {TOLERANCE:.1e})");
    assert!(others > 1e3 * TOLERANCE, "a tilt of the frame went unnoticed");
}
