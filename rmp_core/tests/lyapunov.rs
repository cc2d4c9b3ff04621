//! Theorem 1's Morse–Lyapunov function decreases along the closed loop: with the
//! laws (28)–(30), `V = V_L + V_P` of eqs. (32), (34) obeys eq. (39),
//!
//! `dV/dt = −(γ ρ̇² + Ω_Lᵀ L_Ω Ω_L + Ω_PLᵀ D Ω_PL + ṡᵀ G ṡ) ≤ 0`,
//!
//! checked along the paper's Section 5 run (its initial state, gains, `D = 0.03 I`,
//! `h = 1 ms`), over the whole 120 s, for both choices of `Φ`.
//!
//! # Tolerances
//! As in `power_balance.rs`: `dV/dt` is the 6th-order central difference `D₆V` of
//! the sampled `V`; the residual `r_k = D₆V − V̇₃₉` is, to leading order, the
//! integrator's local error of `V` per unit time, `ε_k`, which the test measures at
//! each sample by step doubling (at 1 ms it peaks near 1.5e-10 W; at 2 ms 2.5e-9 W,
//! order 4). The test requires `|r_k − ε_k| ≤ ¼ max|ε| + floor`, the floor being the
//! round-off `(110/60 + 32/15) · 16 ε V_abs / h` with `V_abs = V + Σ a_i` (the
//! attitude term `Σ a_i (1 − Q_ii)` loses its leading digits; ≈1e-10 W here).
//! Measured, `|r_k − ε_k|` stays below 2.2e-12 W (5.5e-12 W with `Φ(x) = x²/2`, whose
//! local error peaks at 4.4e-10 W).
//!
//! "V never increases beyond integrator error": over one step,
//! `V_{k+1} − V_k = ∫ (V̇₃₉ + ε) dt ≤ h max(ε)` because `V̇₃₉ ≤ 0`, so every step
//! must satisfy `V_{k+1} − V_k ≤ h (|ε_k| + ¼ max|ε|) + 2 · 16 ε V_abs`. Measured,
//! `V` in fact decreases at every one of the 120 000 steps, for both `Φ`: from
//! 1.960 J to 6.0e-10 J at 60 s and 4.6e-13 J at 120 s with `Φ(x) = x`; from 1.918 J
//! to 5.8e-5 J and 1.6e-5 J with `Φ(x) = x²/2` (slow, NOTES.md erratum 13).
//!
//! Negative controls: dropping the `Ω_PLᵀ D Ω_PL` or the `ṡᵀ G ṡ` term of eq. (39)
//! must fail the check.

mod common;

use common::*;
use rmp_core::scenario::paper_initial_state;
use rmp_core::{Gains, Integrator, Model, Params, Phi, State, Targets, lyapunov, lyapunov_rate, theorem1};

const H: f64 = 1e-3;
const STEPS: usize = 120_000;

/// What one run measured.
#[derive(Debug)]
struct Decay {
    /// `max |D₆V − V̇|` (W).
    residual: f64,
    /// `max |D₆V − V̇ − ε_k|` (W).
    unexplained: f64,
    /// `max |ε_k|` (W).
    local: f64,
    /// Round-off floor of `D₆V` (W).
    floor: f64,
    /// `max_k (V_{k+1} − V_k − h (|ε_k| + ¼ max|ε|) − 2·16 ε V_abs)`: must be ≤ 0 (J).
    excess_increase: f64,
    /// `max_k (V_{k+1} − V_k)` over the first 60 s, where `V` is above round-off (J).
    largest_step_change: f64,
    /// The first time at which `V` increased over a step, and `V` then (s, J).
    first_increase: Option<(f64, f64)>,
    /// `V(0)`, `V(60 s)`, `V(120 s)` (J).
    v: [f64; 3],
    /// `max |V̇₃₉|` (W).
    rate: f64,
}

impl Decay {
    fn tolerance(&self) -> f64 {
        0.25 * self.local + self.floor
    }
}

fn decay(phi: Phi, rate: &dyn Fn(&Params, &Gains, &State) -> f64) -> Decay {
    let (p, g, tg) = (Params::default(), Gains { phi, ..Gains::default() }, Targets::default());
    let mut u = |_: f64, x: &State| theorem1(&p, &g, &tg, x);
    let x0 = paper_initial_state();
    let mut xs = Vec::with_capacity(STEPS + 1);
    xs.push(x0);
    Integrator::Rkmk4.integrate(&p, Model::Full, &x0, 0.0, H, STEPS, &mut u, |_, x| xs.push(*x));
    let v_of = |x: &State| lyapunov(&p, &g, &tg, x);
    let v: Vec<f64> = xs.iter().map(v_of).collect();
    let v_abs = v.iter().fold(0.0_f64, |a, &b| a.max(b)) + g.a.sum();
    let eps: Vec<f64> = xs
        .iter()
        .enumerate()
        .take(STEPS)
        .map(|(k, x)| local_rate_error(Integrator::Rkmk4, &p, Model::Full, x, k as f64 * H, H, &mut u, v_of))
        .collect();
    let local = eps.iter().fold(0.0_f64, |a, &b| a.max(b.abs()));
    let mut d = Decay {
        residual: 0.0,
        unexplained: 0.0,
        local,
        floor: (CENTRAL6_GAIN + 32.0 / 15.0) * 16.0 * EPS * v_abs / H,
        excess_increase: f64::NEG_INFINITY,
        largest_step_change: f64::NEG_INFINITY,
        first_increase: None,
        v: [v[0], v[60_000], v[STEPS]],
        rate: 0.0,
    };
    for k in 3..STEPS - 3 {
        let predicted = rate(&p, &g, &xs[k]);
        let r = d1_central6(&v, k, H) - predicted;
        d.residual = d.residual.max(r.abs());
        d.unexplained = d.unexplained.max((r - eps[k]).abs());
        d.rate = d.rate.max(predicted.abs());
    }
    for k in 0..STEPS {
        let dv = v[k + 1] - v[k];
        let allowed = H * (eps[k].abs() + 0.25 * local) + 2.0 * 16.0 * EPS * v_abs;
        d.excess_increase = d.excess_increase.max(dv - allowed);
        if dv > 0.0 && d.first_increase.is_none() {
            d.first_increase = Some((k as f64 * H, v[k]));
        }
        if k < 60_000 {
            d.largest_step_change = d.largest_step_change.max(dv);
        }
    }
    d
}

fn check(phi: Phi) {
    let d = decay(phi, &lyapunov_rate);
    println!("Φ = {phi:?}: {d:?}, tolerance {:.3e}", d.tolerance());
    assert!(
        d.unexplained <= d.tolerance(),
        "dV/dt − eq. (39) − ε = {:.3e} > {:.3e}",
        d.unexplained,
        d.tolerance()
    );
    assert!(
        d.excess_increase <= 0.0,
        "V rose by {:.3e} J more than the integrator allows",
        d.excess_increase
    );
    // Not vacuous: the rate is many orders above the tolerance, and V falls a lot.
    assert!(d.rate > 1e6 * d.tolerance());
    assert!(d.v[1] < 1e-3 * d.v[0] && d.v[2] <= d.v[1]);
}

#[test]
fn lyapunov_rate_matches_eq39_and_v_decreases() {
    check(Phi::Linear);
}

#[test]
fn lyapunov_decreases_with_quadratic_phi() {
    check(Phi::Quadratic);
}

#[test]
fn negative_controls_fail() {
    type Rate = fn(&Params, &Gains, &State) -> f64;
    let drops: [(&str, Rate); 2] = [
        ("Ω_PLᵀ D Ω_PL", |p, g, x| lyapunov_rate(p, g, x) + x.omega_pl.dot(&(p.d * x.omega_pl))),
        ("ṡᵀ G ṡ", |p, g, x| lyapunov_rate(p, g, x) + x.s_dot.dot(&(g.g * x.s_dot))),
    ];
    for (name, rate) in drops {
        let d = decay(Phi::Linear, &rate);
        println!("without {name}: unexplained {:.3e} vs tolerance {:.3e}", d.unexplained, d.tolerance());
        assert!(d.unexplained > d.tolerance(), "dropping {name} from eq. (39) went unnoticed");
    }
}
