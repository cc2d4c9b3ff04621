//! What the RMP reproduces of a humanoid (Section 2): its centre of mass and its
//! centroidal composite rigid body (CCRB) inertia, the "locked" inertia about the CoM.
//!
//! # Where the masses are (Section 3.2)
//! The leg's centre of mass coincides with the PMA's, at the leg's tip `b = ρ R_L e3`
//! (the CoP at the origin of {I}, eq. 3): the leg's kinetic energy (6) is
//! `½ m_L |ḃ|² + ½ Ω_Lᵀ J_L0 Ω_L`, since `vᵀv = ρ̇² − ρ² Ω_Lᵀ (e3^×)² Ω_L = |ḃ|²`, so the
//! leg is a body of mass `m_L` and inertia `J_L0` (in {L}) about `b`. The PMA (5) is
//! the frame, of inertia `J_P0` about `b` in {P}, and the pairs of proof masses at
//! `b ± R_P s_i e_i` (`R_P = R_L R_PL`, eq. 4), whose centre of mass stays at `b`; about
//! `b` they add `K_P(s)`. Hence (König) the kinetic energy (8) is
//!
//! `T = ½ m |ḃ|² + ½ Ω_Lᵀ J_L0 Ω_L + ½ Ω_Pᵀ J_P(s) Ω_P + m_p ṡᵀ ṡ`,
//!
//! and with the joints locked (`Ω_PL = 0`, `ṡ = 0`, so `Ω_P = R_PLᵀ Ω_L` and the whole
//! RMP turns at `ω = R_L Ω_L` in {I}) the rotational part is `½ ωᵀ I_c ω` with
//!
//! `I_c = R_L J_L0 R_Lᵀ + R_P J_P(s) R_Pᵀ`.

use crate::model::{Params, State};
use nalgebra::{Matrix3, Vector3};

/// The RMP's centre of mass `b = ρ R_L e3` in {I}, relative to the CoP (the ankle,
/// the origin of {I}; eq. 3). `e3` points along gravity, so upright (`R_L e3 = −e3`)
/// puts the CoM at `−ρ e3`, a height `ρ` above the CoP.
///
/// # Example
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use rmp_core::{model::com, State};
/// let upright = Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, -1.0));
/// let x = State::at_rest(0.35, upright, Matrix3::identity(), Vector3::zeros());
/// assert_eq!(com(&x), Vector3::new(0.0, 0.0, -0.35));
/// ```
#[inline]
pub fn com(state: &State) -> Vector3<f64> {
    // R_L e3 is the third column of R_L.
    Vector3::new(state.r_l[(0, 2)], state.r_l[(1, 2)], state.r_l[(2, 2)]) * state.rho
}

/// The centroidal (CCRB, locked) inertia of the whole RMP about its centre of mass,
/// in {I}: `I_c = R_L J_L0 R_Lᵀ + R_P J_P(s) R_Pᵀ` with `R_P = R_L R_PL` (eq. 4) and
/// `J_P(s) = J_P0 + K_P(s)` (eqs. 5, 8; NOTES.md, erratum 2). The module docs derive
/// it from the Lagrangian (8). It depends on the configuration `(R_L, R_PL, s)` only,
/// not on `ρ` (the CoM is the reference point) nor on the rates.
///
/// # Example
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use rmp_core::{model::centroidal_inertia, Params, State};
/// let p = Params::default();
/// let s = Vector3::new(0.07, 0.05, 0.06);
/// let x = State::at_rest(0.35, rmp_core::math::axis_angle(&Vector3::x(), 0.3), Matrix3::identity(), s);
/// let i_c = centroidal_inertia(&p, &x);
/// // Rotations keep the trace: tr J_L0 + tr J_P0 + 4 m_p |s|² (each pair adds 2 m_p s_i²
/// // about the two axes normal to its track).
/// let tr = p.j_l0.trace() + p.j_p0.trace() + 4.0 * p.m_p * s.norm_squared();
/// assert!((i_c.trace() - tr).abs() < 1e-15);
/// assert!((i_c - i_c.transpose()).norm() < 1e-16);
/// ```
#[inline]
pub fn centroidal_inertia(params: &Params, state: &State) -> Matrix3<f64> {
    let r_p = state.r_l * state.r_pl;
    let leg = state.r_l * params.j_l0 * state.r_l.transpose();
    let pma = r_p * params.j_p(&state.s) * r_p.transpose();
    let i_c = leg + pma;
    // Symmetric by construction; make it so to the last bit.
    (i_c + i_c.transpose()) * 0.5
}

/// The six proof masses' positions `b ± R_P s_i e_i` in {I} (Section 3.2.1), `+`
/// then `−` for `i = 1, 2, 3`; for independent checks of [`com`] and
/// [`centroidal_inertia`].
///
/// # Example
/// ```
/// let x = rmp_core::scenario::paper_initial_state();
/// let r = rmp_core::model::proof_mass_positions(&x);
/// let mean = r.iter().sum::<nalgebra::Vector3<f64>>() / 6.0;
/// assert!((mean - rmp_core::model::com(&x)).norm() < 1e-15); // the pairs' CoM is b
/// ```
pub fn proof_mass_positions(state: &State) -> [Vector3<f64>; 6] {
    let b = com(state);
    let r_p: Matrix3<f64> = state.r_l * state.r_pl;
    std::array::from_fn(|k| {
        let (i, sign) = (k / 2, if k % 2 == 0 { 1.0 } else { -1.0 });
        b + r_p.column(i) * (sign * state.s[i])
    })
}
