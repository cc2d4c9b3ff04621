//! Proposition 2: the linearisation at the equilibria (eqs. 19–23). At rest with the
//! leg along gravity and `f_L = ±m g`, the leg's tilt obeys
//! `J_L,ii δΘ̈_i = ± m g ρ_e δΘ_i` (i = 1, 2): a real pair `±√(m g ρ_e / J_L,ii)` at
//! the inverted equilibrium, an imaginary pair at the hanging one. Spin about the leg
//! axis, `ρ`, the free PMA and the proof masses add only zero eigenvalues when
//! `D = 0`. With the paper's hip damping `D = 0.03 I` the PMA drags on the leg and
//! the unstable pair moves a little (NOTES.md, erratum 12).
//!
//! The Jacobian is `analysis::jacobian` (central differences, local coordinates
//! `(δρ, δρ̇, Θ_L, δΩ_L, Θ_PL, δΩ_PL, δs, δṡ)`), its spectrum nalgebra's
//! `complex_eigenvalues` (real Schur form).
//!
//! # Tolerances
//! The central differences of step 6e-6 leave errors near 1e-11 in each entry
//! (`analysis::JACOBIAN_STEP`). A simple eigenvalue moves by that times its
//! condition number, ~1 for this nearly normal leg block: the test allows 1e-8
//! (measured: 1e-11). The zero eigenvalues belong to 2×2 Jordan blocks (`δΘ̇ = δΩ`,
//! `δΩ̇ = 0`), which split under a perturbation δ as `±√δ`: the test allows 1e-4
//! (`√1e-11 ≈ 3e-6`, with margin; measured: 1.1e-8).
//!
//! With damping, one axis of the leg and the PMA form `J λ² + λ D J_P λ/(J_P λ + D) −
//! m g ρ_e = 0` (a leg damped against a free PMA of inertia `J_P`, in the same axes
//! since `R_PL = I`): the unstable root falls by about `D/(2J)(1 − D/(J_P λ))`, 0.5%.
//! The test solves that cubic per axis and requires the full Jacobian's unstable
//! eigenvalues to be real and to match the roots within 1e-3 of the shift: the
//! off-diagonal entries of `J_P0` (≤ 0.5% of its diagonal) couple the axes, at
//! second order, ≈ 2e-5 of the shift. Measured: D = 0 gives 3.397944 and
//! 3.471638 s⁻¹; D = 0.03 I gives 3.380695 and 3.453641 s⁻¹ (shifts 0.01725 and
//! 0.01800, 0.5%), and the cubic's roots agree to 3e-9 and 2e-8.

mod common;

use common::*;
use nalgebra::{Complex, DMatrix, Matrix3};
use rmp_core::analysis::{jacobian, proposition2_rates};
use rmp_core::{Input, Model, Params, State, Targets};

/// Simple eigenvalues: error allowed.
const SIMPLE_TOL: f64 = 1e-8;
/// Eigenvalues of 2×2 Jordan blocks at zero: error allowed.
const ZERO_TOL: f64 = 1e-4;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Equilibrium {
    Inverted,
    Hanging,
}

/// The state and input of an equilibrium at the paper's `ρ_e`, `s_e`, `R_PL = I`.
fn equilibrium(p: &Params, which: Equilibrium) -> (State, Input) {
    let tg = Targets::default();
    let (r_l, sign) = match which {
        Equilibrium::Inverted => (tg.e2, 1.0),
        Equilibrium::Hanging => (Matrix3::identity(), -1.0),
    };
    let x = State::at_rest(tg.rho_e, r_l, Matrix3::identity(), tg.s_e);
    (x, Input { f_l: sign * p.total_mass() * p.g, ..Input::ZERO })
}

fn spectrum(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let mut ev: Vec<Complex<f64>> = a.complex_eigenvalues().iter().copied().collect();
    ev.sort_by(|x, y| y.norm().total_cmp(&x.norm()));
    ev
}

/// Remove from `ev` the eigenvalue nearest to `target`, returning its distance.
fn take_nearest(ev: &mut Vec<Complex<f64>>, target: Complex<f64>) -> f64 {
    let (i, d) = ev
        .iter()
        .enumerate()
        .map(|(i, z)| (i, (z - target).norm()))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("non-empty spectrum");
    ev.swap_remove(i);
    d
}

/// The predicted leg eigenvalues `±√(±m g ρ_e / J_L,ii)`.
fn predicted(p: &Params, which: Equilibrium) -> Vec<Complex<f64>> {
    let rho_e = Targets::default().rho_e;
    let mut out = vec![];
    for r in proposition2_rates(p, rho_e) {
        let z = match which {
            Equilibrium::Inverted => Complex::new(r.sqrt(), 0.0),
            Equilibrium::Hanging => Complex::new(0.0, r.sqrt()),
        };
        out.extend([z, -z]);
    }
    out
}

/// Check that `ev` is the predicted pairs plus zeros; `dim` is the matrix size.
fn check_undamped_spectrum(p: &Params, which: Equilibrium, mut ev: Vec<Complex<f64>>, dim: usize) {
    assert_eq!(ev.len(), dim);
    for z in predicted(p, which) {
        let d = take_nearest(&mut ev, z);
        println!("  {which:?}: predicted {z:.9}, error {d:.1e}");
        assert!(d < SIMPLE_TOL, "{which:?}: eigenvalue {z} missed by {d:.3e}");
    }
    let largest_rest = ev.iter().map(|z| z.norm()).fold(0.0, f64::max);
    println!("  {which:?}: the other {} eigenvalues have |λ| ≤ {largest_rest:.1e}", ev.len());
    assert!(largest_rest < ZERO_TOL, "{which:?}: a further nonzero eigenvalue, |λ| = {largest_rest:.3e}");
}

#[test]
fn undamped_spectra_are_proposition_2() {
    let p = undamped();
    for which in [Equilibrium::Inverted, Equilibrium::Hanging] {
        let (x, u) = equilibrium(&p, which);
        let (a, _) = jacobian(&p, Model::Full, &x, &u);
        check_undamped_spectrum(&p, which, spectrum(&a), 20);
        if which == Equilibrium::Hanging {
            // Purely imaginary or zero: no growth, no decay.
            let re = spectrum(&a).iter().map(|z| z.re.abs()).fold(0.0, f64::max);
            assert!(re < ZERO_TOL, "hanging: an eigenvalue with real part {re:.3e}");
        }
    }
}

/// The leg block `(Θ_L, δΩ_L)` is eqs. (22)–(23) exactly: `δΘ̇ = δΩ`,
/// `δΩ̇_i = ± (m g ρ_e / J_L,ii) δΘ_i` for i = 1, 2 and 0 for the spin; it does not
/// involve `D`, and its spectrum is the prediction.
#[test]
fn leg_block_is_eqs_22_23() {
    let rates = proposition2_rates(&Params::default(), Targets::default().rho_e);
    for p in [undamped(), Params::default()] {
        for which in [Equilibrium::Inverted, Equilibrium::Hanging] {
            let (x, u) = equilibrium(&p, which);
            let (a, _) = jacobian(&p, Model::Full, &x, &u);
            let leg = a.view((2, 2), (6, 6)).clone_owned();
            let sign = if which == Equilibrium::Inverted { 1.0 } else { -1.0 };
            let mut expected = DMatrix::<f64>::zeros(6, 6);
            for i in 0..3 {
                expected[(i, 3 + i)] = 1.0;
            }
            expected[(3, 0)] = sign * rates[0];
            expected[(4, 1)] = sign * rates[1];
            let err = (&leg - &expected).abs().max();
            println!("D = {:.2}, {which:?}: leg block differs from eqs. (22)-(23) by {err:.1e}", p.d[(0, 0)]);
            assert!(err < SIMPLE_TOL, "leg block off by {err:.3e}");
            check_undamped_spectrum(&p, which, spectrum(&leg), 6);
        }
    }
}

/// The unstable root of `(J λ² − m g ρ)(J_P λ + D) + D J_P λ² = 0` near `λ0`, by Newton.
fn damped_root(j: f64, j_p: f64, d: f64, mgr: f64, lambda0: f64) -> f64 {
    let f = |l: f64| (j * l * l - mgr) * (j_p * l + d) + d * j_p * l * l;
    let df = |l: f64| 2.0 * j * l * (j_p * l + d) + (j * l * l - mgr) * j_p + 2.0 * d * j_p * l;
    let mut l = lambda0;
    for _ in 0..50 {
        l -= f(l) / df(l);
    }
    assert!(f(l).abs() < 1e-12);
    l
}

#[test]
fn damping_moves_the_unstable_pair_slightly() {
    let damped = Params::default();
    let tg = Targets::default();
    let (x, u) = equilibrium(&damped, Equilibrium::Inverted);
    let (a, _) = jacobian(&damped, Model::Full, &x, &u);
    let ev = spectrum(&a);
    let mut unstable: Vec<Complex<f64>> = ev.iter().copied().filter(|z| z.re > ZERO_TOL).collect();
    unstable.sort_by(|x, y| x.re.total_cmp(&y.re));
    println!("D = 0.03 I, inverted: unstable eigenvalues {unstable:.9?}");
    println!("  all: {:.6?}", ev);
    assert_eq!(unstable.len(), 2, "expected one unstable pair, got {unstable:?}");

    let rates = proposition2_rates(&damped, tg.rho_e);
    let j_l = damped.j_l(tg.rho_e);
    let j_p = damped.j_p(&tg.s_e);
    let mgr = damped.total_mass() * damped.g * tg.rho_e;
    for (i, z) in unstable.iter().enumerate() {
        let undamped_value = rates[i].sqrt();
        let shift = undamped_value - z.re;
        let model = damped_root(j_l[(i, i)], j_p[(i, i)], damped.d[(i, i)], mgr, undamped_value);
        println!(
            "  axis {}: λ = {:.9} (D = 0: {undamped_value:.9}), shift {shift:.5} = {:.2}%; \
             one-axis model {model:.9}, off by {:.1e}",
            i + 1,
            z.re,
            100.0 * shift / undamped_value,
            (z.re - model).abs()
        );
        assert!(z.im.abs() < SIMPLE_TOL, "the unstable eigenvalue {z} is not real");
        assert!(z.re > 0.0);
        assert!(
            shift > 1e3 * SIMPLE_TOL && shift < 0.01 * undamped_value,
            "shift {shift:.3e} not small and nonzero"
        );
        assert!(
            (z.re - model).abs() < 1e-3 * shift,
            "the one-axis damped model misses by {:.3e}",
            (z.re - model).abs()
        );
    }
}

#[test]
fn damping_makes_the_hanging_swing_decay() {
    let p = Params::default();
    let (x, u) = equilibrium(&p, Equilibrium::Hanging);
    let (a, _) = jacobian(&p, Model::Full, &x, &u);
    let ev = spectrum(&a);
    let swings: Vec<Complex<f64>> = ev.iter().copied().filter(|z| z.im.abs() > 1.0).collect();
    println!("D = 0.03 I, hanging: swing eigenvalues {swings:.6?}");
    assert_eq!(swings.len(), 4);
    assert!(swings.iter().all(|z| z.re < -1e-3), "the swing does not decay");
    let max_re = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    assert!(max_re < ZERO_TOL, "an unstable eigenvalue at the hanging equilibrium: {max_re:.3e}");
}
