//! Total energy and the power that the inputs and the hip damper deliver: the
//! identity `dE/dt = f_L ρ̇ + τ_Lᵀ Ω_L + u_sᵀ ṡ − Ω_PLᵀ D Ω_PL` (NOTES.md) is the
//! strongest single check of the equations of motion.

use crate::lanes::Real;
use crate::model::{Inertial, Input, Model, Params, State, StateOf};

/// Kinetic energy `T` of the Lagrangian (8):
/// `½ m ρ̇² + ½ Ω_Lᵀ J_L(ρ) Ω_L + ½ Ω_Pᵀ J_P(s) Ω_P + m_p ṡᵀ ṡ`.
///
/// # Example
/// ```
/// use rmp_core::{model::kinetic_energy, Params};
/// let p = Params::default();
/// let mut x = rmp_core::scenario::paper_initial_state();
/// assert_eq!(kinetic_energy(&p, &x), 0.0); // at rest
/// x.rho_dot = 2.0; // ½ m ρ̇²
/// assert!((kinetic_energy(&p, &x) - 2.0 * p.total_mass()).abs() < 1e-12);
/// ```
pub fn kinetic_energy(params: &Params, state: &State) -> f64 {
    kinetic_energy_of(&params.inertial(), state)
}

/// [`kinetic_energy`] over any scalar (the batch evaluates it for four envs at once).
#[inline(always)]
pub fn kinetic_energy_of<T: Real>(params: &Inertial<T>, state: &StateOf<T>) -> T {
    let half = T::splat(0.5);
    let omega_p = state.omega_pl + state.r_pl.tr_mul(&state.omega_l); // eq. (4)
    half * params.total_mass() * state.rho_dot * state.rho_dot
        + half * state.omega_l.dot(&(params.j_l(state.rho) * state.omega_l))
        + half * omega_p.dot(&(params.j_p(&state.s) * omega_p))
        + params.m_p * state.s_dot.dot(&state.s_dot)
}

/// Gravitational potential energy `V = −m g ρ e3ᵀ Γ_L` (eq. 7), zero at the ankle height.
///
/// # Example
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use rmp_core::{model::potential_energy, Params, State};
/// let p = Params::default();
/// let hanging = State::at_rest(0.35, Matrix3::identity(), Matrix3::identity(), Vector3::zeros());
/// // The hanging leg's mass is 0.35 m below the ankle.
/// assert!((potential_energy(&p, &hanging) + p.total_mass() * p.g * 0.35).abs() < 1e-12);
/// ```
pub fn potential_energy(params: &Params, state: &State) -> f64 {
    potential_energy_of(&params.inertial(), state)
}

/// [`potential_energy`] over any scalar.
#[inline(always)]
pub fn potential_energy_of<T: Real>(params: &Inertial<T>, state: &StateOf<T>) -> T {
    // e3ᵀ Γ_L = (R_L)₃₃
    -(params.total_mass() * params.g * state.rho * state.r_l[(2, 2)])
}

/// Total mechanical energy `E = T + V`.
///
/// # Example
/// ```
/// let p = rmp_core::Params::default();
/// let x = rmp_core::scenario::paper_initial_state();
/// // At rest, E is the potential: m g ρ cos Φ above the ankle.
/// let e = rmp_core::energy(&p, &x);
/// assert!((e - p.total_mass() * p.g * x.rho * x.tilt().cos()).abs() < 1e-12);
/// ```
pub fn energy(params: &Params, state: &State) -> f64 {
    kinetic_energy(params, state) + potential_energy(params, state)
}

/// The rate `dE/dt` that the identity predicts: power of the inputs minus the hip
/// dissipation, `f_L ρ̇ + τ_Lᵀ Ω_L + u_sᵀ ṡ − Ω_PLᵀ D Ω_PL`. For the fixed masses
/// `ṡ = 0`; for the two-DOF ankle the constraint torque does no work, and only the
/// commanded part of `τ_L` counts (its `n` component meets `nᵀ Ω_L = 0`).
///
/// # Example
/// ```
/// use nalgebra::Vector3;
/// use rmp_core::{power, Input, Model, Params};
/// let p = Params::default();
/// let mut x = rmp_core::scenario::paper_initial_state();
/// x.rho_dot = 0.1;
/// x.omega_pl = Vector3::new(1.0, 0.0, 0.0);
/// let u = Input { f_l: 10.0, ..Input::ZERO };
/// // f_L ρ̇ = 1 W in, Ω_PLᵀ D Ω_PL = 0.03 W dissipated in the hip.
/// assert!((power(&p, Model::Full, &x, &u) - 0.97).abs() < 1e-12);
/// ```
pub fn power(params: &Params, model: Model, state: &State, input: &Input) -> f64 {
    let s_power = match model {
        Model::FixedMasses => 0.0,
        _ => input.u_s.dot(&state.s_dot),
    };
    input.f_l * state.rho_dot + input.tau_l.dot(&state.omega_l) + s_power
        - state.omega_pl.dot(&(params.d * state.omega_pl))
}
