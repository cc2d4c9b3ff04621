//! Equations of motion: Proposition 1 (eqs. 1–12) and its two variants, the fixed
//! proof masses of Corollary 1 (eqs. 24–27) and the two-DOF (Cardan) ankle of the
//! Remark after Proposition 1.

use crate::fields::config_enum;
use crate::lanes::Real;
use crate::model::{Inertial, Input, InputOf, Params, State, StateOf};
use nalgebra::{Matrix3, Vector3};

config_enum! {
    /// Which mechanism the equations describe.
    pub enum Model {
        /// Proposition 1: spherical ankle, 10 DOF, 7 inputs.
        Full => "full",
        /// Corollary 1 (eqs. 24–27): `s` is held constant (`ṡ = 0`), 7 DOF; `u_s` is ignored.
        FixedMasses => "fixed_masses",
        /// The Remark after Proposition 1: a universal (Cardan) ankle,
        /// `R_L = exp(α e1^×) exp(β e2^×)`, so `Ω_L = β̇ e2 + α̇ (cos β e1 + sin β e3)`.
        ///
        /// The Remark also says that "the third component of `Ω_L` is zero", which
        /// contradicts its own formula (`Ω_L3 = α̇ sin β`); the formula is followed here.
        /// The motion is confined by a constraint torque `λ n(β)` along
        /// `n = (−sin β, 0, cos β)`, the direction normal to the allowed rates: it does no
        /// work on allowed motions. Only the components of `τ_L` along
        /// `c(β) = (cos β, 0, sin β)` and `e2` are commanded; the `n` component of a
        /// commanded torque is discarded. 8 DOF.
        TwoDofAnkle => "two_dof_ankle",
    }
    default Full
}

/// Time derivative of a [`State`], split as the integrators need it.
pub type Derivative = DerivativeOf<f64>;

/// [`Derivative`] over any scalar (see [`StateOf`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DerivativeOf<T: Real> {
    /// `ρ̇`.
    pub rho_dot: T,
    /// `ρ̈` (eq. 9).
    pub rho_ddot: T,
    /// The body rate that moves `R_L`: `Ṙ_L = R_L Ω_L^×` (eq. 1).
    pub omega_l: Vector3<T>,
    /// `Ω̇_L` (eq. 10).
    pub omega_l_dot: Vector3<T>,
    /// The body rate that moves `R_PL`: `Ṙ_PL = R_PL Ω_PL^×` (eq. 2).
    pub omega_pl: Vector3<T>,
    /// `Ω̇_PL`, from eq. (11) by differentiating eq. (4) (NOTES.md, erratum 3).
    pub omega_pl_dot: Vector3<T>,
    /// `ṡ`.
    pub s_dot: Vector3<T>,
    /// `s̈` (eq. 12, an acceleration equation: NOTES.md, erratum 1).
    pub s_ddot: Vector3<T>,
    /// Constraint torque of the two-DOF ankle, in {L} (zero for the other models).
    pub constraint_torque: Vector3<T>,
}

/// Solve `m x = b` for a symmetric positive-definite 3×3 `m` by its adjugate.
#[inline(always)]
pub(crate) fn solve_spd3<T: Real>(m: &Matrix3<T>, b: &Vector3<T>) -> Vector3<T> {
    let (a, bb, c) = (m[(0, 0)], m[(0, 1)], m[(0, 2)]);
    let (d, e, f) = (m[(1, 1)], m[(1, 2)], m[(2, 2)]);
    let c00 = d * f - e * e;
    let c01 = c * e - bb * f;
    let c02 = bb * e - c * d;
    let c11 = a * f - c * c;
    let c12 = bb * c - a * e;
    let c22 = a * d - bb * bb;
    let inv_det = T::one() / (a * c00 + bb * c01 + c * c02);
    Vector3::new(
        (c00 * b.x + c01 * b.y + c02 * b.z) * inv_det,
        (c01 * b.x + c11 * b.y + c12 * b.z) * inv_det,
        (c02 * b.x + c12 * b.y + c22 * b.z) * inv_det,
    )
}

/// The Cardan angle `β` of a leg attitude `R_L = exp(α e1^×) exp(β e2^×)`:
/// the first row of such an `R_L` is `(cos β, 0, sin β)`.
///
/// # Example
/// ```
/// use rmp_core::model::{cardan_attitude, cardan_beta};
/// assert!((cardan_beta(&cardan_attitude(0.5, -0.4)) + 0.4).abs() < 1e-15);
/// assert_eq!(cardan_beta(&nalgebra::Matrix3::identity()), 0.0); // hanging
/// ```
#[inline]
pub fn cardan_beta(r_l: &Matrix3<f64>) -> f64 {
    r_l[(0, 2)].atan2(r_l[(0, 0)])
}

/// The Cardan angles `(α, β)` of a leg attitude in the two-DOF ankle's family,
/// in `(−π, π]`; the inverse of [`cardan_attitude`] for `|β| < π/2`.
///
/// # Example
/// ```
/// use rmp_core::model::{cardan_angles, cardan_attitude};
/// let (alpha, beta) = cardan_angles(&cardan_attitude(2.4, 0.3));
/// assert!((alpha - 2.4).abs() < 1e-14 && (beta - 0.3).abs() < 1e-14);
/// ```
pub fn cardan_angles(r_l: &Matrix3<f64>) -> (f64, f64) {
    (r_l[(2, 1)].atan2(r_l[(1, 1)]), cardan_beta(r_l))
}

/// The rate change `ΔΩ_L` that removes the two-DOF ankle's forbidden component from
/// `Ω_L + d_omega`: the impulse along `n(β)` that keeps `nᵀ Ω_L = 0` and is smallest in
/// the leg's kinetic-energy metric `J_L(ρ)` (Gauss's principle for an impulse), added to
/// `d_omega`. With `d_omega = 0` it projects `Ω_L` itself onto the allowed rates.
pub(crate) fn cardan_rate_correction(params: &Params, x: &State, d_omega: &Vector3<f64>) -> Vector3<f64> {
    let beta = cardan_beta(&x.r_l);
    let n = Vector3::new(-beta.sin(), 0.0, beta.cos());
    let y = solve_spd3(&params.j_l(x.rho), &n);
    d_omega - y * (n.dot(&(x.omega_l + d_omega)) / n.dot(&y))
}

/// Put a two-DOF-ankle state back onto its joint. The equations hold the joint at the
/// acceleration level only, so over a long run `R_L` drifts off the Cardan family
/// (`(R_L)₁₂ ≠ 0`) and `Ω_L` off the allowed rates (`nᵀ Ω_L ≠ 0`) by round-off that
/// accumulates (6.5e-6 after 3000 s with pushes). This sets `R_L` to the attitude of its
/// own Cardan angles (exact for members of the family, since `cardan_angles` reads
/// entries that determine `α` and `β` for every `R_L` of it) and removes `nᵀ Ω_L` by the
/// impulse along `n(β)` that is smallest in the leg's kinetic energy (the constraint
/// impulse of a push, [`crate::env::start::apply_push`]), which leaves the PMA's inertial rate `Ω_P`
/// unchanged (`ΔΩ_PL = −R_PLᵀ ΔΩ_L`, as for a push: the hip transmits no torque).
///
/// # Example
/// ```
/// use rmp_core::{Model, Params, model::{cardan_attitude, project_onto_cardan}};
/// let p = Params::default();
/// let mut x = rmp_core::scenario::paper_initial_state();
/// x.r_l = cardan_attitude(3.0, 0.2);
/// x.r_l[(0, 1)] += 1e-5; // drifted off the family
/// x.omega_l = nalgebra::Vector3::new(0.1, 0.2, 0.3); // not an allowed rate
/// assert!(x.validate_for(Model::TwoDofAnkle, &p).is_err());
/// project_onto_cardan(&p, &mut x);
/// assert!(x.validate_for(Model::TwoDofAnkle, &p).is_ok());
/// ```
pub fn project_onto_cardan(params: &Params, x: &mut State) {
    let (alpha, beta) = cardan_angles(&x.r_l);
    x.r_l = cardan_attitude(alpha, beta);
    let d_omega = cardan_rate_correction(params, x, &Vector3::zeros());
    x.omega_l += d_omega;
    x.omega_pl -= x.r_pl.tr_mul(&d_omega);
}

impl Model {
    /// Put a state back onto this model's joints after an integration step: the two-DOF
    /// ankle's [`project_onto_cardan`]; nothing for the other models, whose joints the
    /// integrator keeps exactly (SO(3) by RKMK4, `ṡ = 0` by construction). The envs do
    /// this after every control step.
    pub fn project(self, params: &Params, x: &mut State) {
        if self == Model::TwoDofAnkle {
            project_onto_cardan(params, x);
        }
    }
}

/// The leg attitude `exp(α e1^×) exp(β e2^×)` of the two-DOF ankle. Its members
/// are exactly the rotations with `(R_L)₁₂ = 0`.
///
/// # Example
/// ```
/// use rmp_core::model::cardan_attitude;
/// use rmp_core::math::{orthogonality_error, ROTATION_TOL, is_rotation};
/// let r = cardan_attitude(0.5, -0.4);
/// assert!(is_rotation(&r, ROTATION_TOL) && r[(0, 1)] == 0.0);
/// // α = π tilts the hanging leg (Γ_L = e3) to upright (Γ_L = −e3).
/// let up = cardan_attitude(std::f64::consts::PI, 0.0);
/// assert!((up[(2, 2)] + 1.0).abs() < 1e-15);
/// ```
pub fn cardan_attitude(alpha: f64, beta: f64) -> Matrix3<f64> {
    crate::math::axis_angle(&Vector3::x(), alpha) * crate::math::axis_angle(&Vector3::y(), beta)
}

/// The state derivative for inputs `input` held at `state` (Proposition 1 with the
/// errata of NOTES.md; Corollary 1 and the two-DOF ankle by `model`).
///
/// # Example
/// ```
/// use rmp_core::{derivative, Input, Model, Params, State};
/// use nalgebra::{Matrix3, Vector3};
/// // Upright at rest with f_L = m g: an equilibrium of E2 (eq. 21).
/// let p = Params::default();
/// let upright = Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, -1.0));
/// let x = State::at_rest(0.35, upright, Matrix3::identity(), Vector3::new(0.07, 0.05, 0.06));
/// let u = Input { f_l: p.total_mass() * p.g, ..Input::ZERO };
/// let dx = derivative(&p, Model::Full, &x, &u);
/// assert!(dx.rho_ddot.abs() < 1e-12 && dx.omega_l_dot.norm() < 1e-12);
/// ```
#[inline]
pub fn derivative(params: &Params, model: Model, state: &State, input: &Input) -> Derivative {
    derivative_of(&params.inertial(), model, state, input)
}

/// [`derivative`] over any scalar: `T = Lanes<L>` evaluates `L` envs at once, each lane
/// bit for bit as [`derivative`] would (see [`crate::lanes`]).
#[inline(always)]
pub fn derivative_of<T: Real>(
    params: &Inertial<T>,
    model: Model,
    state: &StateOf<T>,
    input: &InputOf<T>,
) -> DerivativeOf<T> {
    let k = |x: f64| T::splat(x);
    let zero = T::zero();
    let m = params.total_mass();
    let (rho, rho_dot) = (state.rho, state.rho_dot);
    let w = state.omega_l;
    // Γ_L = R_Lᵀ e3, the third row of R_L.
    let gamma = Vector3::new(state.r_l[(2, 0)], state.r_l[(2, 1)], state.r_l[(2, 2)]);
    let s_dot = match model {
        Model::FixedMasses => Vector3::zeros(),
        _ => state.s_dot,
    };

    // Eq. (9): m ρ̈ = −m ρ Ω_Lᵀ (e3^×)² Ω_L + m g e3ᵀ Γ_L + f_L, with (e3^×)² = −diag(1, 1, 0).
    let rho_ddot = rho * (w.x * w.x + w.y * w.y) + params.g * gamma.z + input.f_l / m;

    // Hip damping τ_D = −D Ω_PL, in {P}; the leg feels −R_PL τ_D (Proposition 1).
    let tau_d = -(params.d * state.omega_pl);

    // Eq. (10): J_L Ω̇_L = J_L Ω_L × Ω_L + 2 m ρ ρ̇ (e3^×)² Ω_L + m g ρ e3 × Γ_L − R_PL τ_D + τ_L.
    let j_l = params.j_l(rho);
    let two_m_rho_rhodot = k(2.0) * m * rho * rho_dot;
    let mgr = m * params.g * rho;
    let leg_rhs_no_tau = (j_l * w).cross(&w) - Vector3::new(w.x, w.y, zero) * two_m_rho_rhodot
        + Vector3::new(-gamma.y, gamma.x, zero) * mgr
        - state.r_pl * tau_d;

    let (omega_l_dot, constraint_torque) = match model {
        Model::TwoDofAnkle => {
            // β as in cardan_beta, lane by lane.
            let beta = state.r_l[(0, 2)].zip_map(state.r_l[(0, 0)], f64::atan2);
            let (sb, cb) = (beta.map(f64::sin), beta.map(f64::cos));
            let c = Vector3::new(cb, zero, sb);
            let n = Vector3::new(-sb, zero, cb);
            let tau_cmd = c * input.tau_l.dot(&c) + Vector3::new(zero, input.tau_l.y, zero);
            let free = solve_spd3(&j_l, &(leg_rhs_no_tau + tau_cmd));
            let y = solve_spd3(&j_l, &n);
            // Keep d/dt (nᵀ Ω_L) = 0: nᵀ Ω̇_L = −Ω_Lᵀ ṅ = β̇ (cᵀ Ω_L) = β̇ α̇.
            let (alpha_dot, beta_dot) = (w.dot(&c), w.y);
            let lambda = (alpha_dot * beta_dot - n.dot(&free)) / n.dot(&y);
            (free + y * lambda, n * lambda)
        }
        _ => (solve_spd3(&j_l, &(leg_rhs_no_tau + input.tau_l)), Vector3::zeros()),
    };

    // Eq. (11): J_P Ω̇_P = J_P Ω_P × Ω_P − N(s, ṡ) Ω_P + τ_D,
    // N = 4 m_p diag(s2ṡ2 + s3ṡ3, s1ṡ1 + s3ṡ3, s1ṡ1 + s2ṡ2) (NOTES.md, erratum 2).
    let s = state.s;
    let r_pl_t_w = state.r_pl.tr_mul(&w);
    let omega_p = state.omega_pl + r_pl_t_w;
    let j_p = params.j_p(&s);
    let ss = s.component_mul(&s_dot) * (k(4.0) * params.m_p);
    let n_omega_p =
        Vector3::new((ss.y + ss.z) * omega_p.x, (ss.x + ss.z) * omega_p.y, (ss.x + ss.y) * omega_p.z);
    let omega_p_dot = solve_spd3(&j_p, &((j_p * omega_p).cross(&omega_p) - n_omega_p + tau_d));

    // Differentiate eq. (4): Ω̇_PL = Ω̇_P − R_PLᵀ Ω̇_L + Ω_PL × (R_PLᵀ Ω_L) (NOTES.md, erratum 3).
    let omega_pl_dot = omega_p_dot - state.r_pl.tr_mul(&omega_l_dot) + state.omega_pl.cross(&r_pl_t_w);

    // Eq. (12), an acceleration equation: 2 m_p s̈ = L(s, Ω_P) + u_s,
    // L = 2 m_p (s1 (Ω2² + Ω3²), s2 (Ω3² + Ω1²), s3 (Ω1² + Ω2²)).
    let s_ddot = match model {
        Model::FixedMasses => Vector3::zeros(),
        _ => {
            let o2 = omega_p.component_mul(&omega_p);
            Vector3::new(s.x * (o2.y + o2.z), s.y * (o2.z + o2.x), s.z * (o2.x + o2.y))
                + input.u_s / (k(2.0) * params.m_p)
        }
    };

    DerivativeOf {
        rho_dot,
        rho_ddot,
        omega_l: w,
        omega_l_dot,
        omega_pl: state.omega_pl,
        omega_pl_dot,
        s_dot,
        s_ddot,
        constraint_torque,
    }
}
