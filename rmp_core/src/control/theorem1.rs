//! Theorem 1: the control laws (28)–(30), the Morse–Lyapunov function
//! `V = V_L + V_P` (eqs. 32, 34) and its rate along the closed loop (eq. 39).

use crate::control::{Gains, Targets};
use crate::model::{Input, Params, State};
use nalgebra::Vector3;

/// `x = trace(A − A Q_L)` with `Q_L = E2ᵀ R_L`: zero exactly at `R_L = E2`.
#[inline]
fn attitude_error(gains: &Gains, targets: &Targets, state: &State) -> (f64, Vector3<f64>) {
    let q = targets.e2.tr_mul(&state.r_l);
    let a = gains.a;
    let x = a.x * (1.0 - q[(0, 0)]) + a.y * (1.0 - q[(1, 1)]) + a.z * (1.0 - q[(2, 2)]);
    // S(Q_L) = Σ a_i (Q_Lᵀ e_i) × e_i, with Q_Lᵀ e_i the i-th row of Q_L.
    let mut s = Vector3::zeros();
    for i in 0..3 {
        let row = Vector3::new(q[(i, 0)], q[(i, 1)], q[(i, 2)]);
        s += row.cross(&Vector3::ith(i, 1.0)) * a[i];
    }
    (x, s)
}

/// The control inputs of Theorem 1 at `state`:
///
/// * `f_L = −m g e3ᵀ Γ_L − k (ρ − ρ_e) − γ ρ̇` (eq. 28),
/// * `u_s = −P (s − s_e) − G ṡ` (eq. 29),
/// * `τ_L = m g ρ Γ_L × e3 − L_Ω Ω_L − Φ′(trace(A − A Q_L)) S(Q_L)` (eq. 30).
///
/// # Example
/// ```
/// use rmp_core::{theorem1, Gains, Params, Targets, State};
/// use nalgebra::{Matrix3, Vector3};
/// let (p, g, t) = (Params::default(), Gains::default(), Targets::default());
/// // On S_L the law only holds the leg up: f_L = m g, τ_L = 0, u_s = 0.
/// let x = State::at_rest(t.rho_e, t.e2, Matrix3::identity(), t.s_e);
/// let u = theorem1(&p, &g, &t, &x);
/// assert!((u.f_l - p.total_mass() * p.g).abs() < 1e-12);
/// assert!(u.tau_l.norm() < 1e-12 && u.u_s.norm() < 1e-15);
/// ```
#[inline]
pub fn theorem1(params: &Params, gains: &Gains, targets: &Targets, state: &State) -> Input {
    let m = params.total_mass();
    let gamma = state.gamma_l();
    let f_l = -m * params.g * gamma.z - gains.k * (state.rho - targets.rho_e) - gains.gamma * state.rho_dot;
    let u_s = -(gains.p * (state.s - targets.s_e)) - gains.g * state.s_dot;
    let (x, s_q) = attitude_error(gains, targets, state);
    // Γ_L × e3 = (Γ2, −Γ1, 0)
    let tau_l = Vector3::new(gamma.y, -gamma.x, 0.0) * (m * params.g * state.rho)
        - gains.l_omega * state.omega_l
        - s_q * gains.phi.derivative(x);
    Input { f_l, tau_l, u_s }
}

/// The leg part `V_L = ½ m ρ̇² + ½ Ω_Lᵀ J_L(ρ) Ω_L + ½ k (ρ − ρ_e)² + Φ(trace(A − A Q_L))` (eq. 32).
///
/// # Example
/// ```
/// use rmp_core::{control::lyapunov_leg, Gains, Params, State, Targets};
/// let (p, g, t) = (Params::default(), Gains::default(), Targets::default());
/// // Upright but 0.1 m too long: only the leg-length spring term, ½ k (ρ − ρ_e)².
/// let x = State::at_rest(t.rho_e + 0.1, t.e2, nalgebra::Matrix3::identity(), t.s_e);
/// assert!((lyapunov_leg(&p, &g, &t, &x) - 0.5 * g.k * 0.01).abs() < 1e-15);
/// ```
pub fn lyapunov_leg(params: &Params, gains: &Gains, targets: &Targets, state: &State) -> f64 {
    let (x, _) = attitude_error(gains, targets, state);
    let dr = state.rho - targets.rho_e;
    0.5 * params.total_mass() * state.rho_dot * state.rho_dot
        + 0.5 * state.omega_l.dot(&(params.j_l(state.rho) * state.omega_l))
        + 0.5 * gains.k * dr * dr
        + gains.phi.value(x)
}

/// The PMA part `V_P = ½ Ω_Pᵀ J_P(s) Ω_P + m_p ṡᵀ ṡ + ½ zᵀ P z`, `z = s − s_e` (eq. 34).
///
/// # Example
/// ```
/// use rmp_core::{control::lyapunov_pma, Gains, Params, State, Targets};
/// let (p, g, t) = (Params::default(), Gains::default(), Targets::default());
/// let mut x = State::at_rest(t.rho_e, t.e2, nalgebra::Matrix3::identity(), t.s_e);
/// x.s_dot.x = 1.0; // m_p ṡᵀṡ
/// assert!((lyapunov_pma(&p, &g, &t, &x) - p.m_p).abs() < 1e-15);
/// ```
pub fn lyapunov_pma(params: &Params, gains: &Gains, targets: &Targets, state: &State) -> f64 {
    let omega_p = state.omega_p();
    let z = state.s - targets.s_e;
    0.5 * omega_p.dot(&(params.j_p(&state.s) * omega_p))
        + params.m_p * state.s_dot.norm_squared()
        + 0.5 * z.dot(&(gains.p * z))
}

/// The Morse–Lyapunov function `V = V_L + V_P` of Theorem 1.
///
/// # Example
/// ```
/// use rmp_core::{lyapunov, Gains, Params, Targets, State};
/// let (p, g, t) = (Params::default(), Gains::default(), Targets::default());
/// let on_target = State::at_rest(t.rho_e, t.e2, nalgebra::Matrix3::identity(), t.s_e);
/// assert!(lyapunov(&p, &g, &t, &on_target).abs() < 1e-15);
/// assert!(lyapunov(&p, &g, &t, &rmp_core::scenario::paper_initial_state()) > 0.0);
/// ```
pub fn lyapunov(params: &Params, gains: &Gains, targets: &Targets, state: &State) -> f64 {
    crate::model::kinetic_energy(params, state) + lyapunov_shaping(gains, targets, state)
}

/// The part of `V` beyond the kinetic energy: the kinetic terms of `V_L` (32) and `V_P`
/// (34) add up to exactly `T` of the Lagrangian (8), so
/// `V = T + ½ k (ρ − ρ_e)² + Φ(trace(A − A Q_L)) + ½ zᵀ P z`.
///
/// # Example
/// ```
/// use rmp_core::control::{lyapunov_leg, lyapunov_pma, lyapunov_shaping};
/// use rmp_core::{Gains, Params, Targets, model::kinetic_energy};
/// let (p, g, t) = (Params::default(), Gains::default(), Targets::default());
/// let mut x = rmp_core::scenario::paper_initial_state();
/// x.omega_l.x = 0.3;
/// x.s_dot.y = 0.1;
/// let v = lyapunov_leg(&p, &g, &t, &x) + lyapunov_pma(&p, &g, &t, &x);
/// assert!((v - kinetic_energy(&p, &x) - lyapunov_shaping(&g, &t, &x)).abs() < 1e-14);
/// ```
#[inline]
pub fn lyapunov_shaping(gains: &Gains, targets: &Targets, state: &State) -> f64 {
    let (x, _) = attitude_error(gains, targets, state);
    let dr = state.rho - targets.rho_e;
    let z = state.s - targets.s_e;
    0.5 * gains.k * dr * dr + gains.phi.value(x) + 0.5 * z.dot(&(gains.p * z))
}

/// The rate of `V` along the closed loop that eq. (39) predicts:
/// `V̇ = −(γ ρ̇² + Ω_Lᵀ L_Ω Ω_L + Ω_PLᵀ D Ω_PL + ṡᵀ G ṡ) ≤ 0`.
///
/// # Example
/// ```
/// use rmp_core::{lyapunov_rate, Gains, Params};
/// let (p, g) = (Params::default(), Gains::default());
/// let mut x = rmp_core::scenario::paper_initial_state();
/// assert_eq!(lyapunov_rate(&p, &g, &x), 0.0); // at rest
/// x.rho_dot = 1.0;
/// assert_eq!(lyapunov_rate(&p, &g, &x), -g.gamma);
/// ```
pub fn lyapunov_rate(params: &Params, gains: &Gains, state: &State) -> f64 {
    -(gains.gamma * state.rho_dot * state.rho_dot
        + state.omega_l.dot(&(gains.l_omega * state.omega_l))
        + state.omega_pl.dot(&(params.d * state.omega_pl))
        + state.s_dot.dot(&(gains.g * state.s_dot)))
}
