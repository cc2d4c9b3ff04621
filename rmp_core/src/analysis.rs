//! Equilibria (eqs. 19–21) and linearisation (Proposition 2).

use crate::integrator::{TANGENT_DIM, Tangent, local_rate};
use crate::model::{Input, Model, Params, State};
use nalgebra::{DMatrix, SMatrix};
use serde::{Deserialize, Serialize};

/// Dimension of the local coordinates `(δρ, δρ̇, Θ_L, δΩ_L, Θ_PL, δΩ_PL, δs, δṡ)`.
pub const STATE_DIM: usize = TANGENT_DIM;
/// Number of inputs `(f_L, τ_L, u_s)`.
pub const INPUT_DIM: usize = 7;

/// Which equilibrium manifold a state is on (eqs. 20, 21).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Equilibrium {
    /// `E1`: at rest with `Γ_L = +e3` (hanging), held by `f_L = −m g`.
    Hanging,
    /// `E2`: at rest with `Γ_L = −e3` (inverted, upright), held by `f_L = m g`.
    Inverted,
    /// Not at rest, or not aligned with gravity.
    NotEquilibrium,
}

/// Classify `state`: at rest (all rates below `tol`) with `Γ_L = ±e3` to within `tol`.
///
/// # Example
/// ```
/// use rmp_core::analysis::{classify_equilibrium, Equilibrium};
/// use rmp_core::{State, Targets};
/// let t = Targets::default();
/// let x = State::at_rest(t.rho_e, t.e2, nalgebra::Matrix3::identity(), t.s_e);
/// assert_eq!(classify_equilibrium(&x, 1e-9), Equilibrium::Inverted);
/// ```
pub fn classify_equilibrium(state: &State, tol: f64) -> Equilibrium {
    let at_rest = state.rho_dot.abs() <= tol
        && state.omega_l.norm() <= tol
        && state.omega_pl.norm() <= tol
        && state.s_dot.norm() <= tol;
    let g = state.gamma_l();
    if !at_rest || g.x.hypot(g.y) > tol {
        Equilibrium::NotEquilibrium
    } else if g.z > 0.0 {
        Equilibrium::Hanging
    } else {
        Equilibrium::Inverted
    }
}

/// Step of the central differences in [`jacobian`]: `ε = 6e-6 ≈ ε_mach^{1/3}`, which
/// balances truncation `O(ε²)` against round-off `O(ε_mach/ε)` (both near 1e-11 here).
pub const JACOBIAN_STEP: f64 = 6e-6;

/// The linearisation `δẋ = A δx + B δu` of the dynamics at `(state, input)`, in the local
/// coordinates `x = x0 ⊕ δx` (`R = R0 exp(Θ^×)`), by central differences of step
/// [`JACOBIAN_STEP`] of [`local_rate`]. Returns `(A, B)`, 20×20 and 20×7.
///
/// # Example
/// ```
/// use rmp_core::{analysis::jacobian, Input, Model, Params, State, Targets};
/// let (p, t) = (Params::default(), Targets::default());
/// let x = State::at_rest(t.rho_e, t.e2, nalgebra::Matrix3::identity(), t.s_e);
/// let (a, b) = jacobian(&p, Model::Full, &x, &Input { f_l: p.total_mass() * p.g, ..Input::ZERO });
/// assert!((a[(0, 1)] - 1.0).abs() < 1e-9); // d(δρ)/dt = δρ̇
/// assert!((b[(1, 0)] - 1.0 / p.total_mass()).abs() < 1e-9); // ∂ρ̈/∂f_L = 1/m
/// ```
pub fn jacobian(params: &Params, model: Model, state: &State, input: &Input) -> (DMatrix<f64>, DMatrix<f64>) {
    let eps = JACOBIAN_STEP;
    let mut a = SMatrix::<f64, STATE_DIM, STATE_DIM>::zeros();
    for j in 0..STATE_DIM {
        let mut d = Tangent::zeros();
        d[j] = eps;
        let col = (local_rate(params, model, state, &d, input)
            - local_rate(params, model, state, &-d, input))
            / (2.0 * eps);
        a.set_column(j, &col);
    }
    let mut b = SMatrix::<f64, STATE_DIM, INPUT_DIM>::zeros();
    let zero = Tangent::zeros();
    let u0 = input.to_array();
    for j in 0..INPUT_DIM {
        let (mut up, mut um) = (u0, u0);
        up[j] += eps;
        um[j] -= eps;
        let col = (local_rate(params, model, state, &zero, &Input::from_array(&up))
            - local_rate(params, model, state, &zero, &Input::from_array(&um)))
            / (2.0 * eps);
        b.set_column(j, &col);
    }
    (
        DMatrix::from_column_slice(STATE_DIM, STATE_DIM, a.as_slice()),
        DMatrix::from_column_slice(STATE_DIM, INPUT_DIM, b.as_slice()),
    )
}

/// The eigenvalues Proposition 2 predicts for the leg's tilt at an equilibrium with
/// leg length `rho_e`: `λ² = ∓ m g ρ_e / J_L,ii(ρ_e)` for i = 1, 2 (eqs. 22, 23):
/// a real pair `±√(m g ρ_e / J_L,ii)` at the inverted one, imaginary at the hanging one.
/// Returns `m g ρ_e / J_L,ii` for i = 1, 2 (the leg inertia must be diagonal).
///
/// # Example
/// ```
/// let p = rmp_core::Params::default();
/// let [r1, r2] = rmp_core::analysis::proposition2_rates(&p, 0.35);
/// // The inverted RMP diverges at √r ≈ 3.4 s⁻¹ about e1, 3.47 s⁻¹ about e2.
/// assert!((r1.sqrt() - 3.3979).abs() < 1e-4 && (r2.sqrt() - 3.4716).abs() < 1e-4);
/// ```
pub fn proposition2_rates(params: &Params, rho_e: f64) -> [f64; 2] {
    let j = params.j_l(rho_e);
    let mgr = params.total_mass() * params.g * rho_e;
    [mgr / j[(0, 0)], mgr / j[(1, 1)]]
}
