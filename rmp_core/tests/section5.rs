//! Section 5: the paper's simulation. From the initial state of Section 5 (leg 48.6°
//! from upright, NOTES.md errata 4–5), Theorem 1's laws with the paper's gains bring
//! the RMP to the set `S_L` of eq. (31): upright (`R_L = E2`), `ρ = ρ_e`, `s = s_e`,
//! at rest. The run is `scenario::paper_scenario()` (120 s, RKMK4, `h = 1 ms`,
//! `Φ(x) = x`); it is computed once for this test binary, as is a check run at
//! `h = 0.5 ms`.
//!
//! # Values and tolerances
//! Measured at `h = 1 ms` (the constants below):
//!
//! | quantity      | 60 s               | 120 s                       |
//! |---------------|--------------------|-----------------------------|
//! | tilt          | 2.2532080e-5 °     | 6.926979e-9 °               |
//! | `|ρ − ρ_e|`   | 1.3357690e-7 m     | 3.9e-14 m (round-off)       |
//! | `|Ω_L|`       | 1.2346865e-7 rad/s | 4.8048646e-11 rad/s         |
//! | `|Ω_P|`       | 7.2410055e-5 rad/s | 2.7726052e-8 rad/s          |
//! | `|s − s_e|`   | 3.2527143e-10 m    | 4.4e-15 m (round-off)       |
//! | `V`           | 6.00985e-10 J      | 4.6e-13 J (round-off)       |
//!
//! `|Ω_P|` decays slowest: the PMA spin is braked only by the hip damper (rate ≈
//! `D/J_P` ≈ 0.13 s⁻¹). Each value must match within `1e-6 · |value| + floor`:
//!
//! * `1e-6` relative covers the integrator: halving the step changes these values
//!   by at most 1.2e-7 relative (4e-9 for all but `|s − s_e|`), and classical RK4 at
//!   1 ms agrees to 2.2e-7.
//! * The floors are the round-off accumulated over 1.2e5 steps. The attitude
//!   drifts off SO(3) by up to 1e-12 (random walk `√n · 4ε ≈ 3e-13`, see `so3.rs`),
//!   so angles carry 1e-12 rad (5.7e-11°) and `V`, through `Σ a_i (1 − Q_ii)`,
//!   `Σ a_i · 1e-12 ≈ 5e-12 J`; `ρ` and `s` accumulate `√n ε ρ ≈ 3e-14 m`, floor 1e-13 m;
//!   the rates 1e-14 rad/s. At 120 s `|ρ − ρ_e|`, `|s − s_e|` and `V` are at their
//!   floors and are asserted only to be below them.
//!
//! The check run at 0.5 ms must meet the same tolerances, which shows that they
//! cover the integrator's error.

use rmp_core::scenario::{Sample, ScenarioConfig, paper_initial_state, paper_scenario, run_closed_loop};
use rmp_core::{Gains, Params, Targets};
use std::sync::OnceLock;

fn paper_run() -> &'static [Sample] {
    static RUN: OnceLock<Vec<Sample>> = OnceLock::new();
    RUN.get_or_init(paper_scenario)
}

fn half_step_run() -> &'static [Sample] {
    static RUN: OnceLock<Vec<Sample>> = OnceLock::new();
    RUN.get_or_init(|| {
        let cfg = ScenarioConfig { h: 5e-4, ..ScenarioConfig::default() };
        run_closed_loop(
            &Params::default(),
            &Gains::default(),
            &Targets::default(),
            &paper_initial_state(),
            &cfg,
        )
    })
}

/// The recorded sample at time `t` (100 Hz recording).
fn at(run: &[Sample], t: f64) -> &Sample {
    let s = &run[(t * 100.0).round() as usize];
    assert!((s.t - t).abs() < 1e-9, "sample at {} instead of {t}", s.t);
    s
}

/// Tilt (°), `|ρ − ρ_e|` (m), `|Ω_L|`, `|Ω_P|` (rad/s), `|s − s_e|` (m), `V` (J).
fn values(s: &Sample) -> [f64; 6] {
    let (x, tg) = (&s.state, Targets::default());
    [
        x.tilt().to_degrees(),
        (x.rho - tg.rho_e).abs(),
        x.omega_l.norm(),
        x.omega_p().norm(),
        (x.s - tg.s_e).norm(),
        s.lyapunov,
    ]
}

const NAMES: [&str; 6] = ["tilt (deg)", "|rho - rho_e|", "|Omega_L|", "|Omega_P|", "|s - s_e|", "V"];
/// Relative tolerance for the integrator's error.
const RELATIVE: f64 = 1e-6;
/// Round-off floors, in the units of [`values`].
const FLOORS: [f64; 6] = [5.7e-11, 1e-13, 1e-14, 1e-14, 1e-13, 5e-12];

/// Measured at 60 s.
const AT_60: [f64; 6] = [2.2532080e-5, 1.3357690e-7, 1.2346865e-7, 7.2410055e-5, 3.2527143e-10, 6.00985e-10];
/// Measured at 120 s; `None` where the value is at its round-off floor.
const AT_120: [Option<f64>; 6] =
    [Some(6.926979e-9), None, Some(4.8048646e-11), Some(2.7726052e-8), None, None];

fn check(run: &[Sample], label: &str) {
    let (v60, v120) = (values(at(run, 60.0)), values(at(run, 120.0)));
    for i in 0..6 {
        println!("{label}: {:<14} at 60 s {:.7e}, at 120 s {:.7e}", NAMES[i], v60[i], v120[i]);
        // The pinned constants carry 7–8 digits: their own rounding is within RELATIVE.
        let tol60 = RELATIVE * AT_60[i] + FLOORS[i];
        assert!(
            (v60[i] - AT_60[i]).abs() <= tol60,
            "{label}: {} at 60 s = {:.9e}, expected {:.9e} ± {tol60:.1e}",
            NAMES[i],
            v60[i],
            AT_60[i]
        );
        match AT_120[i] {
            Some(expected) => {
                let tol = RELATIVE * expected + FLOORS[i];
                assert!(
                    (v120[i] - expected).abs() <= tol,
                    "{label}: {} at 120 s = {:.9e}, expected {expected:.9e} ± {tol:.1e}",
                    NAMES[i],
                    v120[i]
                );
            }
            None => assert!(
                v120[i] <= FLOORS[i],
                "{label}: {} at 120 s = {:.3e} above its round-off floor {:.1e}",
                NAMES[i],
                v120[i],
                FLOORS[i]
            ),
        }
    }
}

#[test]
fn initial_tilt_is_48_6_degrees() {
    let phi0 = paper_initial_state().tilt().to_degrees();
    println!("Φ(0) = {phi0:.5}°");
    assert!((phi0 - 48.6).abs() < 0.05, "Φ(0) = {phi0}°");
    assert_eq!(paper_run()[0].state, paper_initial_state());
}

#[test]
fn paper_run_reaches_s_l() {
    let run = paper_run();
    assert_eq!(run.len(), 12_001);
    check(run, "h = 1 ms");
}

#[test]
fn tolerances_cover_the_integrator() {
    check(half_step_run(), "h = 0.5 ms");
}
