//! Power balance: along any trajectory, whatever the inputs,
//!
//! `dE/dt = f_L ρ̇ + τ_Lᵀ Ω_L + u_sᵀ ṡ − Ω_PLᵀ D Ω_PL`  (NOTES.md, "Identities"),
//!
//! with `E = T + V` of the Lagrangian (8). The identity fails for almost any wrong
//! term of eqs. (9)–(12), so it is checked for the three mechanisms — Proposition 1
//! (`Full`), Corollary 1 (`FixedMasses`, `ṡ ≡ 0`) and the Cardan ankle
//! (`TwoDofAnkle`, whose constraint torque must do no work) — with a non-diagonal
//! hip damping `D`, every rate nonzero at the start, and inputs that are smooth sines
//! in all seven channels (1.3–7.1 rad/s) plus springs on `ρ` and `s` that keep the
//! swinging leg in range (the identity holds for any input, feedback included).
//!
//! # How the check works and where its tolerance comes from
//! The trajectory is integrated by RKMK4 with `h = 2 ms` for 2 s; `dE/dt` is taken
//! by the 6th-order central difference of the sampled `E` and compared with the
//! predicted power `P` at each sample. The residual `r_k = D₆E − P` has three parts:
//!
//! * **Integrator.** An order-4 method follows, to leading order, the exact flow of
//!   a modified vector field `f + h⁴g`, so along the numerical trajectory `dE/dt =
//!   P + h⁴ ∇E·g`. That term is the energy part of the local error per unit time,
//!   which the test measures at every sample by step doubling,
//!   `ε_k = (16/15)(E(Ψ_h x_k) − E(Ψ_{h/2}Ψ_{h/2} x_k))/h` (`common::local_rate_error`).
//!   At `h = 2 ms` it peaks near 8e-9 W (1e-7 W at 4 ms, 5e-10 W at 1 ms: order 4).
//! * **Finite difference.** `h⁶ E⁽⁷⁾/140`, a factor `(ωh)² · 30/140 < 10⁻³` below
//!   the 4th-order stencil's `h⁴E⁽⁵⁾/30` for the motion's rates `ω < 10 rad/s`.
//! * **Round-off.** Each `E` carries about `16 ε E_abs` (`E_abs = T + |V|`); the
//!   stencil's gain is `(110/60)/h` and the step-doubling estimate's `(2·16/15)/h`,
//!   so the floor is `(110/60 + 32/15) · 16 ε E_abs / h` (≈ 1e-10 W here).
//!
//! The test requires `|r_k − ε_k| ≤ ¼ max_j |ε_j| + floor` at every sample: the
//! residual is the integrator's own error to within a quarter of its size (the
//! next-order term is `O(ωh)` smaller; measured, it is 1/45 of it). A wrong term of
//! the equations or of `P` shifts `r_k` by its own power and fails the check as soon
//! as that power exceeds ~2e-9 W: the negative controls below drop each term of `P`
//! in turn, and add an unmodelled leg torque of 1e-6 N·m, and must fail.

mod common;

use common::*;
use nalgebra::{Matrix3, Vector3};
use rmp_core::model::cardan_attitude;
use rmp_core::model::{kinetic_energy, potential_energy};
use rmp_core::{Input, Integrator, Model, Params, State, energy, power};

const H: f64 = 2e-3;
const STEPS: usize = 1000;

/// A symmetric positive-definite, non-diagonal hip damping (N·m·s/rad).
fn params() -> Params {
    Params { d: Matrix3::new(0.03, 0.005, 0.0, 0.005, 0.04, 0.002, 0.0, 0.002, 0.05), ..Params::default() }
}

/// The test input: sines in all seven channels, plus springs that hold the leg near
/// `ρ₀` against gravity (bias `−m g`: the leg hangs) and the proof masses near `s₀`.
fn input(p: &Params, t: f64, x: &State) -> Input {
    add(&sines(t), &Springs::hanging(p).input(x))
}

/// What one run of the check measured.
#[derive(Debug)]
struct Balance {
    /// `max |D₆E − P|` (W).
    residual: f64,
    /// `max |D₆E − P − ε_k|`: what the integrator's local error does not explain (W).
    unexplained: f64,
    /// `max |ε_k|` (W).
    local: f64,
    /// The round-off floor (W).
    floor: f64,
    /// `max |Ω_PLᵀ D Ω_PL|`, the smallest term of `P` (W).
    dissipation: f64,
}

impl Balance {
    fn tolerance(&self) -> f64 {
        0.25 * self.local + self.floor
    }
    fn holds(&self) -> bool {
        self.unexplained <= self.tolerance()
    }
}

/// Integrate `steps` steps of `h` from `x0` under `input + unmodelled` and compare
/// `dE/dt` with `predicted`.
fn balance(
    model: Model,
    x0: &State,
    h: f64,
    steps: usize,
    unmodelled: Input,
    predicted: &dyn Fn(&Params, &State, &Input) -> f64,
) -> Balance {
    let p = params();
    let mut u = |t: f64, x: &State| add(&input(&p, t, x), &unmodelled);
    let mut xs = vec![*x0];
    Integrator::Rkmk4.integrate(&p, model, x0, 0.0, h, steps, &mut u, |_, x| xs.push(*x));
    let e: Vec<f64> = xs.iter().map(|x| energy(&p, x)).collect();
    let e_abs = xs.iter().map(|x| kinetic_energy(&p, x) + potential_energy(&p, x).abs()).fold(0.0, f64::max);
    let floor = (CENTRAL6_GAIN + 32.0 / 15.0) * 16.0 * EPS * e_abs / h;
    let mut b = Balance { residual: 0.0, unexplained: 0.0, local: 0.0, floor, dissipation: 0.0 };
    for (k, x) in xs.iter().enumerate().take(steps - 3).skip(3) {
        let t = k as f64 * h;
        let eps_k = local_rate_error(Integrator::Rkmk4, &p, model, x, t, h, &mut u, |y| energy(&p, y));
        let r = d1_central6(&e, k, h) - predicted(&p, x, &input(&p, t, x));
        b.residual = b.residual.max(r.abs());
        b.unexplained = b.unexplained.max((r - eps_k).abs());
        b.local = b.local.max(eps_k.abs());
        b.dissipation = b.dissipation.max(x.omega_pl.dot(&(p.d * x.omega_pl)));
    }
    b
}

fn full_state() -> State {
    moving_state()
}

/// Corollary 1 keeps `ṡ` at its initial value, which must then be zero.
fn fixed_masses_state() -> State {
    State { s_dot: Vector3::zeros(), ..moving_state() }
}

/// A Cardan attitude `exp(α e1^×) exp(β e2^×)` with an allowed rate
/// `Ω_L = β̇ e2 + α̇ (cos β e1 + sin β e3)`.
fn two_dof_state() -> State {
    let (alpha, beta, alpha_dot, beta_dot) = (0.5_f64, -0.4_f64, 0.7, -0.6);
    let omega_l = Vector3::new(alpha_dot * beta.cos(), beta_dot, alpha_dot * beta.sin());
    State { r_l: cardan_attitude(alpha, beta), omega_l, ..moving_state() }
}

fn check(model: Model, x0: &State) {
    let p = |p: &Params, x: &State, u: &Input| power(p, model, x, u);
    let b = balance(model, x0, H, STEPS, Input::ZERO, &p);
    println!("{model:?}: {b:?}, tolerance {:.3e}", b.tolerance());
    assert!(b.holds(), "{model:?}: dE/dt − P − ε = {:.3e} > {:.3e}", b.unexplained, b.tolerance());
    // The check is not vacuous: the smallest term of P is far above the tolerance.
    assert!(b.dissipation > 1e4 * b.tolerance(), "{b:?}");
}

#[test]
fn power_balance_full() {
    check(Model::Full, &full_state());
}

#[test]
fn power_balance_fixed_masses() {
    check(Model::FixedMasses, &fixed_masses_state());
}

#[test]
fn power_balance_two_dof_ankle() {
    check(Model::TwoDofAnkle, &two_dof_state());
}

/// The residual is the integrator's: it is of order 4 in `h`, falling by ~16 per
/// halving of the step (a model error would not shrink). Checked on the full model.
#[test]
fn residual_is_fourth_order() {
    let pw = |p: &Params, x: &State, u: &Input| power(p, Model::Full, x, u);
    let coarse = balance(Model::Full, &full_state(), 2.0 * H, STEPS / 2, Input::ZERO, &pw).residual;
    let fine = balance(Model::Full, &full_state(), H, STEPS, Input::ZERO, &pw).residual;
    println!("max |D₆E − P| = {coarse:.3e} W at h = {:.0e} s, {fine:.3e} W at h = {H:.0e} s", 2.0 * H);
    let ratio = coarse / fine;
    assert!((10.0..25.0).contains(&ratio), "residual ratio {ratio:.2} per halving, expected ~16");
}

/// Negative controls: each term of `P` is needed, and an unmodelled torque is seen.
#[test]
fn negative_controls_fail() {
    let x0 = full_state();
    type Pw = fn(&Params, &State, &Input) -> f64;
    let all = |p: &Params, x: &State, u: &Input| power(p, Model::Full, x, u);
    let drops: [(&str, Pw); 4] = [
        ("f_L ρ̇", |p, x, u| power(p, Model::Full, x, u) - u.f_l * x.rho_dot),
        ("τ_Lᵀ Ω_L", |p, x, u| power(p, Model::Full, x, u) - u.tau_l.dot(&x.omega_l)),
        ("u_sᵀ ṡ", |p, x, u| power(p, Model::Full, x, u) - u.u_s.dot(&x.s_dot)),
        ("−Ω_PLᵀ D Ω_PL", |p, x, u| power(p, Model::Full, x, u) + x.omega_pl.dot(&(p.d * x.omega_pl))),
    ];
    for (name, pw) in drops {
        let b = balance(Model::Full, &x0, H, STEPS, Input::ZERO, &pw);
        println!("without {name}: unexplained {:.3e} vs tolerance {:.3e}", b.unexplained, b.tolerance());
        assert!(!b.holds(), "dropping {name} went unnoticed");
    }
    let torque = Input { tau_l: Vector3::new(1e-6, 0.0, 0.0), ..Input::ZERO };
    let b = balance(Model::Full, &x0, H, STEPS, torque, &all);
    println!("unmodelled 1e-6 N·m: unexplained {:.3e} vs tolerance {:.3e}", b.unexplained, b.tolerance());
    assert!(!b.holds(), "an unmodelled torque of 1e-6 N·m went unnoticed");
}
