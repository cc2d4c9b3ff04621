//! Convergence order: RKMK4 is a fourth-order method, so its global error at a fixed
//! time falls as `h⁴` — by 16 when the step halves.
//!
//! The trajectory is Theorem 1's closed loop from the paper's initial attitude with
//! every rate nonzero (`common::moving_state`), over 4 s, during which the leg turns
//! through most of its 48.6° and every component moves. The error is measured
//! against a reference run with a 16 times smaller step than the finest tested, in
//! the metric of `SO(3) × SO(3) × ℝ¹⁴` of `common::state_distance` (geodesic angles
//! of `R_L` and `R_PL`, Euclidean distance of the rest, SI units, in quadrature).
//!
//! # Tolerances
//! In the asymptotic regime the error is `C h⁴ (1 + O(ωh))`, so the observed order
//! `log₂(e(2h)/e(h))` is `4 + O(ωh)/ln 2`; with the loop's fastest rates
//! `ω ≲ 5 rad/s` and `h ≤ 20 ms`, `ωh ≤ 0.1`, and the test asks for 4 ± 0.25 on each
//! halving from 20 ms to 2.5 ms. The reference's truncation error is `16⁴ ≈ 6.6e4`
//! times below the finest run's; its error, measured against a run with half its
//! step, is round-off (2.7e-14) and must be below 1% of the finest run's.
//! Measured: errors 6.5e-7, 3.9e-8, 2.3e-9, 1.4e-10; orders 4.08, 4.04, 4.02.
//! Classical RK4, also of order 4, is run for comparison (errors 7.1e-7 … 1.6e-10,
//! orders 4.08, 4.04, 4.02).

mod common;

use common::*;
use rmp_core::scenario::paper_initial_state;
use rmp_core::{Gains, Integrator, Model, Params, State, Targets, theorem1};

const DURATION: f64 = 4.0;
const STEPS: [f64; 4] = [0.02, 0.01, 0.005, 0.0025];

fn run(integrator: Integrator, h: f64) -> State {
    let (p, g, tg) = (Params::default(), Gains::default(), Targets::default());
    let x0 = State { r_l: paper_initial_state().r_l, ..moving_state() };
    let n = (DURATION / h).round() as usize;
    assert!((n as f64 * h - DURATION).abs() < 1e-12, "h must divide the duration");
    integrator.integrate(&p, Model::Full, &x0, 0.0, h, n, &mut |_, x| theorem1(&p, &g, &tg, x), |_, _| {})
}

fn observed_orders(integrator: Integrator) -> Vec<f64> {
    let h_ref = STEPS[3] / 16.0;
    let reference = run(Integrator::Rkmk4, h_ref);
    let errors: Vec<f64> = STEPS.iter().map(|&h| state_distance(&run(integrator, h), &reference)).collect();
    let reference_error = state_distance(&run(Integrator::Rkmk4, h_ref / 2.0), &reference);
    let shown: Vec<String> = errors.iter().map(|e| format!("{e:.2e}")).collect();
    println!("{integrator:?}: errors {shown:?} at h = {STEPS:?} s; reference error {reference_error:.1e}");
    assert!(reference_error < 0.01 * errors[3], "the reference is not accurate enough");
    let orders: Vec<f64> = errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
    println!("{integrator:?}: observed orders {orders:.3?}");
    orders
}

#[test]
fn rkmk4_is_fourth_order() {
    for p in observed_orders(Integrator::Rkmk4) {
        assert!((p - 4.0).abs() < 0.25, "observed order {p:.3}, expected 4 ± 0.25");
    }
}

#[test]
fn rk4_is_fourth_order_too() {
    for p in observed_orders(Integrator::Rk4) {
        assert!((p - 4.0).abs() < 0.25, "observed order {p:.3}, expected 4 ± 0.25");
    }
}
