//! The two-DOF (Cardan) ankle of the Remark after Proposition 1: `R_L = exp(α e1^×)
//! exp(β e2^×)`, so the allowed rates are `Ω_L = β̇ e2 + α̇ c(β)`, `c = (cos β, 0,
//! sin β)`, and the joint holds `nᵀ Ω_L = 0` along `n(β) = (−sin β, 0, cos β)` with a
//! constraint torque `λ n` (NOTES.md, erratum 10). Checked along two trajectories
//! (no hip damping, springs on `ρ` and `s`, `τ_L = 0`, 20 s at 1 ms): a swing about
//! the hanging position, and a fall from 45° off upright through the joint's
//! singular configuration (`β → ±π/2`, the leg horizontal along the fixed axis e1):
//!
//! 1. the constraint holds: `c(x) = n(β)ᵀ Ω_L` stays ~0, and `R_L` stays in the
//!    Cardan family, whose members are exactly the rotations with `(R_L)₁₂ = 0`
//!    (first row `(cos β, 0, sin β)`);
//! 2. the constraint torque does no work: it is along `n`, normal to both allowed
//!    rates, and the energy is conserved although the torque is large;
//! 3. the `n` component of a commanded `τ_L` is discarded.
//!
//! # Tolerances
//! Along the exact flow `c` and `(R_L)₁₂` are invariant (`d(R_L)₁₂/dt = −c` on the
//! family), and `E` is conserved. Along the numerical flow each changes at the rate
//! of the integrator's local error of that quantity per unit time, `ε_q`, measured at
//! every step by step doubling (`common::local_rate_error`). So after time `t`:
//! `|c(t)| ≤ 2 t max|ε_c|`, `|(R_L)₁₂(t)| ≤ 2 t (max|ε_R| + max|c|)`,
//! `|E(t) − E(0)| ≤ 2 t max|ε_E|`, each plus its round-off floor (`√n · 16 ε` times
//! the quantity's scale) — the factor 2 covers the next order of the local error.
//! The constraint torque's power is `λ nᵀΩ_L = λ c`: pointwise at most `|λ| (|c| +
//! 4ε |Ω_L|)`.
//!
//! Measured, swing: `|c| ≤ 4.4e-12 rad/s`, `|(R_L)₁₂| ≤ 4.1e-12`, relative energy
//! drift 2.0e-11, constraint torque up to 0.93 N·m (1.6 W if it worked; its power
//! stays below 3e-12 W). Fall: `|c| ≤ 1.9e-9 rad/s`, `|(R_L)₁₂| ≤ 3.1e-10`, energy
//! drift 1.9e-9, torque up to 35 N·m (209 W if it worked; 3.7e-8 W actual). Each is 30–47% of its
//! bound.

mod common;

use common::*;
use nalgebra::Vector3;
use rmp_core::model::{cardan_angles, cardan_attitude, cardan_beta, kinetic_energy, potential_energy};
use rmp_core::{Input, Integrator, Model, Params, State, derivative, energy};

const H: f64 = 1e-3;
const STEPS: usize = 20_000;

/// The constraint function `n(β)ᵀ Ω_L` (rad/s).
fn constraint(x: &State) -> f64 {
    let beta = cardan_beta(&x.r_l);
    Vector3::new(-beta.sin(), 0.0, beta.cos()).dot(&x.omega_l)
}

/// Distance from the Cardan family, `(R_L)₁₂`.
fn off_family(x: &State) -> f64 {
    x.r_l[(0, 1)]
}

/// A Cardan attitude with allowed rates.
fn cardan_state(alpha: f64, beta: f64, alpha_dot: f64, beta_dot: f64) -> State {
    let omega_l = Vector3::new(alpha_dot * beta.cos(), beta_dot, alpha_dot * beta.sin());
    State { r_l: cardan_attitude(alpha, beta), omega_l, ..moving_state() }
}

#[derive(Debug, Default)]
struct Report {
    /// `max_t |c| / bound`: must be ≤ 1.
    constraint: f64,
    /// `max_t |(R_L)₁₂| / bound`.
    family: f64,
    /// `max_t |E − E0| / bound`.
    energy: f64,
    /// Raw values: `max |c|`, `max |(R_L)₁₂|`, `max |E − E0| / |E0|`.
    raw: [f64; 3],
    /// `max |λ|` (N·m) and `max |λ| |Ω_L|` (W): the power it would have if it worked.
    torque: f64,
    would_be_power: f64,
    /// `max |λ · Ω_L|`, the constraint torque's power (W).
    power: f64,
    /// `max |λ · Ω_L| / (|λ| (|c| + 4ε |Ω_L|))`: the power is the constraint's drift
    /// times the torque, at most; must be ≤ 1.
    power_ratio: f64,
    /// Ranges of α and β (rad).
    alpha_range: f64,
    beta_range: f64,
}

fn run(x0: &State, springs: Springs) -> Report {
    let p = undamped();
    let model = Model::TwoDofAnkle;
    let mut u = |_: f64, x: &State| springs.input(x);
    let total = |x: &State| energy(&p, x) + springs.energy(x);
    let e0 = total(x0);
    let (mut eps_c, mut eps_r, mut eps_e, mut c_max) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    let mut rep = Report::default();
    let (mut a_lo, mut a_hi, mut b_lo, mut b_hi) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    let mut x = *x0;
    for k in 0..STEPS {
        let t = k as f64 * H;
        eps_c = eps_c.max(local_rate_error(Integrator::Rkmk4, &p, model, &x, t, H, &mut u, constraint).abs());
        eps_r = eps_r.max(local_rate_error(Integrator::Rkmk4, &p, model, &x, t, H, &mut u, off_family).abs());
        eps_e = eps_e.max(local_rate_error(Integrator::Rkmk4, &p, model, &x, t, H, &mut u, total).abs());
        x = Integrator::Rkmk4.step(&p, model, &x, t, H, &mut u);
        let elapsed = t + H;
        let roundoff = ((k + 1) as f64).sqrt() * 16.0 * EPS;
        let w = x.omega_l.norm();
        let c = constraint(&x).abs();
        c_max = c_max.max(c);
        rep.constraint = rep.constraint.max(c / (2.0 * elapsed * eps_c + roundoff * w));
        let f = off_family(&x).abs();
        rep.family = rep.family.max(f / (2.0 * elapsed * (eps_r + c_max) + roundoff));
        let e_abs = kinetic_energy(&p, &x) + potential_energy(&p, &x).abs() + springs.energy(&x).abs();
        let de = (total(&x) - e0).abs();
        rep.energy = rep.energy.max(de / (2.0 * elapsed * eps_e + roundoff * e_abs));
        rep.raw = [rep.raw[0].max(c), rep.raw[1].max(f), rep.raw[2].max(de / e0.abs())];
        let lambda = derivative(&p, model, &x, &u(elapsed, &x)).constraint_torque;
        rep.torque = rep.torque.max(lambda.norm());
        rep.would_be_power = rep.would_be_power.max(lambda.norm() * w);
        let power = lambda.dot(&x.omega_l).abs();
        rep.power = rep.power.max(power);
        if power > 0.0 {
            rep.power_ratio = rep.power_ratio.max(power / (lambda.norm() * (c + 4.0 * EPS * w)));
        }
        let (alpha, beta) = cardan_angles(&x.r_l);
        (a_lo, a_hi, b_lo, b_hi) = (a_lo.min(alpha), a_hi.max(alpha), b_lo.min(beta), b_hi.max(beta));
    }
    rep.alpha_range = a_hi - a_lo;
    rep.beta_range = b_hi - b_lo;
    rep
}

fn check(label: &str, rep: &Report) {
    println!("{label}: {rep:#?}");
    assert!(rep.constraint <= 1.0, "{label}: nᵀΩ_L drifted beyond the integrator's error: {rep:?}");
    assert!(rep.family <= 1.0, "{label}: R_L left the Cardan family beyond the integrator's error: {rep:?}");
    assert!(rep.energy <= 1.0, "{label}: the energy drifted beyond the integrator's error: {rep:?}");
    // No work: the torque's power is at most the torque times the constraint's drift...
    assert!(rep.power_ratio <= 1.0, "{label}: the constraint torque does work: {rep:?}");
    // ... while it is large and the motion uses both degrees of freedom.
    assert!(rep.torque > 0.5 && rep.would_be_power > 1.0, "{label}: the constraint is hardly active");
    assert!(rep.alpha_range > 0.5 && rep.beta_range > 0.5, "{label}: the motion does not use both angles");
}

#[test]
fn swing_holds_the_constraint_without_work() {
    let p = undamped();
    let rep = run(&cardan_state(0.5, -0.4, 0.7, -0.6), Springs::hanging(&p));
    check("swing", &rep);
}

#[test]
fn fall_through_the_singular_configuration() {
    let springs = Springs { k_rho: 1000.0, k_s: 20.0, f_bias: 0.0 };
    let rep = run(&cardan_state(2.4, 0.3, 0.7, -0.6), springs);
    check("fall", &rep);
}

/// The constraint torque is along `n`, and `n` is normal to both allowed rates.
#[test]
fn constraint_torque_is_normal_to_the_allowed_rates() {
    let p = Params::default();
    for (alpha, beta) in [(0.5, -0.4), (2.4, 0.3), (-1.0, 1.5), (0.1, 3.0)] {
        let x = cardan_state(alpha, beta, 0.7, -0.6);
        let d = derivative(&p, Model::TwoDofAnkle, &x, &sines(0.3));
        let n = Vector3::new(-f64::sin(beta), 0.0, f64::cos(beta));
        let c = Vector3::new(f64::cos(beta), 0.0, f64::sin(beta));
        assert!(d.constraint_torque.cross(&n).norm() <= 4.0 * EPS * d.constraint_torque.norm());
        assert!(n.dot(&c).abs() < 4.0 * EPS && n.y == 0.0);
        assert!(d.constraint_torque.norm() > 1e-3, "the constraint is inactive at ({alpha}, {beta})");
    }
}

/// A commanded torque along `n` is discarded: the joint takes it.
#[test]
fn torque_along_n_is_discarded() {
    let p = Params::default();
    let x = cardan_state(0.5, -0.4, 0.7, -0.6);
    let n = Vector3::new(-f64::sin(-0.4), 0.0, f64::cos(-0.4));
    let u = sines(0.3);
    let with_n = Input { tau_l: u.tau_l + n * 5.0, ..u };
    let (a, b) =
        (derivative(&p, Model::TwoDofAnkle, &x, &u), derivative(&p, Model::TwoDofAnkle, &x, &with_n));
    let diff = (a.omega_l_dot - b.omega_l_dot).norm() + (a.omega_pl_dot - b.omega_pl_dot).norm();
    println!("adding 5 N·m along n changes Ω̇ by {diff:.1e}");
    assert!(diff < 1e-13, "a torque along n moved the leg: {diff:.3e}");
    // Not vacuous: in the full model the same torque does move it.
    let full = derivative(&p, Model::Full, &x, &u).omega_l_dot
        - derivative(&p, Model::Full, &x, &with_n).omega_l_dot;
    assert!(full.norm() > 1.0);
}
