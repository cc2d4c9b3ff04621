//! Fixed-step integrators on `TC = ([0, r] × SO(3) × SO(3) × S) × ℝ¹⁰`.
//!
//! * [`Integrator::Rkmk4`]: the fourth-order Runge–Kutta–Munthe-Kaas method. Each
//!   rotation is advanced as `R ← R exp(Θ^×)`, with `Θ` built in the Lie algebra
//!   from stage rates corrected by [`crate::math::dexp_inv`]; the Euclidean part takes the classical
//!   RK4 weights. Rotations stay on SO(3) to round-off with no re-orthonormalisation.
//! * [`Integrator::Rk4`]: classical RK4 on the nine entries of each rotation matrix,
//!   the non-geometric comparison: its rotations drift off SO(3) at `O(h⁴)` per unit time.

use crate::fields::config_enum;
use crate::lanes::Real;
use crate::math::{dexp_inv_of, hat, so3_exp_of};
use crate::model::{
    Derivative, DerivativeOf, Inertial, Input, InputOf, Model, Params, STATE_LEN, State, StateOf, derivative,
    derivative_of,
};
use nalgebra::{SVector, Vector3};

config_enum! {
    /// Which integration scheme advances the state.
    pub enum Integrator {
        /// Runge–Kutta–Munthe-Kaas, order 4, rotation-preserving.
        Rkmk4 => "rkmk4",
        /// Classical Runge–Kutta, order 4, on the matrix entries (not rotation-preserving).
        Rk4 => "rk4",
    }
    default Rkmk4
}

/// Dimension of the local coordinates ([`Tangent`]).
pub const TANGENT_DIM: usize = 20;

/// A tangent increment in local coordinates: `(δρ, δρ̇, Θ_L, δΩ_L, Θ_PL, δΩ_PL, δs, δṡ)`,
/// the chart `x0 ⊕ δ` (rotations `R = R0 exp(Θ^×)`) in which RKMK4 integrates.
pub type Tangent<T = f64> = SVector<T, TANGENT_DIM>;

#[inline(always)]
fn v3<T: Real>(t: &Tangent<T>, i: usize) -> Vector3<T> {
    Vector3::new(t[i], t[i + 1], t[i + 2])
}

#[inline(always)]
fn put3<T: Real>(t: &mut Tangent<T>, i: usize, v: &Vector3<T>) {
    t[i] = v.x;
    t[i + 1] = v.y;
    t[i + 2] = v.z;
}

/// The Lie-algebra rate of a stage: rotation rates corrected by `dexp⁻¹` at the
/// stage's offset `Θ` (zero for the first stage).
#[inline(always)]
pub(crate) fn stage_rate<T: Real>(d: &DerivativeOf<T>, offset: &Tangent<T>, first: bool) -> Tangent<T> {
    let mut k = Tangent::zeros();
    k[0] = d.rho_dot;
    k[1] = d.rho_ddot;
    let (th_l, th_pl) = if first {
        (d.omega_l, d.omega_pl)
    } else {
        (dexp_inv_of(&v3(offset, 2), &d.omega_l), dexp_inv_of(&v3(offset, 8), &d.omega_pl))
    };
    put3(&mut k, 2, &th_l);
    put3(&mut k, 5, &d.omega_l_dot);
    put3(&mut k, 8, &th_pl);
    put3(&mut k, 11, &d.omega_pl_dot);
    put3(&mut k, 14, &d.s_dot);
    put3(&mut k, 17, &d.s_ddot);
    k
}

/// `y ⊕ Θ`: rotations by the exponential, everything else by addition.
#[inline(always)]
pub(crate) fn retract<T: Real>(y: &StateOf<T>, t: &Tangent<T>) -> StateOf<T> {
    let mut out = *y;
    retract_into(y, t, &mut out);
    out
}

/// [`retract`] into `out`.
#[inline(always)]
pub(crate) fn retract_into<T: Real>(y: &StateOf<T>, t: &Tangent<T>, out: &mut StateOf<T>) {
    out.rho = y.rho + t[0];
    out.rho_dot = y.rho_dot + t[1];
    out.r_l = y.r_l * so3_exp_of(&v3(t, 2));
    out.omega_l = y.omega_l + v3(t, 5);
    out.r_pl = y.r_pl * so3_exp_of(&v3(t, 8));
    out.omega_pl = y.omega_pl + v3(t, 11);
    out.s = y.s + v3(t, 14);
    out.s_dot = y.s_dot + v3(t, 17);
}

/// `x0 ⊕ δ`: the state at local coordinates `delta` around `x0` (rotations by the
/// exponential map, everything else by addition).
///
/// # Example
/// ```
/// use rmp_core::integrator::{Tangent, local_state};
/// let x = rmp_core::scenario::paper_initial_state();
/// assert_eq!(local_state(&x, &Tangent::zeros()), x);
/// ```
#[inline]
pub fn local_state(x0: &State, delta: &Tangent) -> State {
    retract(x0, delta)
}

/// The dynamics in the local coordinates around `x0`: `δ̇` at `x0 ⊕ δ` under `input`,
/// the rotation rates corrected by `dexp⁻¹` (what an RKMK4 stage integrates). The
/// linearisation of [`crate::analysis::jacobian`] differentiates it.
///
/// # Example
/// ```
/// use rmp_core::integrator::{Tangent, local_rate};
/// use rmp_core::{Input, Model, Params, Targets};
/// let (p, x) = (Params::default(), Targets::default().equilibrium());
/// let hold = Input { f_l: p.total_mass() * p.g, ..Input::ZERO };
/// assert!(local_rate(&p, Model::Full, &x, &Tangent::zeros(), &hold).norm() < 1e-12);
/// ```
#[inline]
pub fn local_rate(params: &Params, model: Model, x0: &State, delta: &Tangent, input: &Input) -> Tangent {
    let x = retract(x0, delta);
    stage_rate(&derivative(params, model, &x, input), delta, false)
}

/// One RKMK4 step of size `h` from time `t`; `input(t, x)` is evaluated at every stage.
///
/// # Example
/// ```
/// use rmp_core::integrator::rkmk4_step;
/// use rmp_core::{Input, Model, Params, State, Targets};
/// let (p, t) = (Params::default(), Targets::default());
/// // The upright equilibrium held by f_L = m g stays put.
/// let x = State::at_rest(t.rho_e, t.e2, nalgebra::Matrix3::identity(), t.s_e);
/// let hold = Input { f_l: p.total_mass() * p.g, ..Input::ZERO };
/// let y = rkmk4_step(&p, Model::Full, &x, 0.0, 1e-3, &mut |_, _| hold);
/// assert!((y.rho - x.rho).abs() < 1e-15 && (y.r_l - x.r_l).norm() < 1e-15);
/// ```
#[inline]
pub fn rkmk4_step<F>(params: &Params, model: Model, y: &State, t: f64, h: f64, input: &mut F) -> State
where
    F: FnMut(f64, &State) -> Input,
{
    rkmk4_step_of(&params.inertial(), model, y, t, h, input)
}

/// [`rkmk4_step`] over any scalar: `T = Lanes<L>` steps `L` envs at once, each lane
/// bit for bit as [`rkmk4_step`] would (see [`crate::lanes`]).
#[inline(always)]
pub fn rkmk4_step_of<T: Real, F>(
    params: &Inertial<T>,
    model: Model,
    y: &StateOf<T>,
    t: f64,
    h: f64,
    input: &mut F,
) -> StateOf<T>
where
    F: FnMut(f64, &StateOf<T>) -> InputOf<T>,
{
    let k = |x: f64| T::splat(x);
    // The stages write into these buffers in place: the lane states are a kilobyte each,
    // and moving them by value costs memcpy calls in the hot loop.
    let mut stage = *y;
    let k1 = stage_rate(&derivative_of(params, model, y, &input(t, y)), &Tangent::zeros(), true);
    let mut offset = k1 * k(0.5 * h);
    retract_into(y, &offset, &mut stage);
    let k2 = stage_rate(&derivative_of(params, model, &stage, &input(t + 0.5 * h, &stage)), &offset, false);
    offset = k2 * k(0.5 * h);
    retract_into(y, &offset, &mut stage);
    let mut k23 =
        stage_rate(&derivative_of(params, model, &stage, &input(t + 0.5 * h, &stage)), &offset, false);
    offset = k23 * k(h);
    retract_into(y, &offset, &mut stage);
    let k4 = stage_rate(&derivative_of(params, model, &stage, &input(t + h, &stage)), &offset, false);
    k23 += k2;
    offset = (k1 + k23 * k(2.0) + k4) * k(h / 6.0);
    retract_into(y, &offset, &mut stage);
    stage
}

/// The state as a flat vector ([`State::to_array`]: rotations by their nine entries).
type Flat = SVector<f64, STATE_LEN>;

fn flatten(x: &State) -> Flat {
    Flat::from(x.to_array())
}

fn unflatten(f: &Flat) -> State {
    State::from_array(&(*f).into())
}

/// The rate of the flat state: that of each entry, `Ṙ = R Ω^×` for a rotation.
fn flat_rate(x: &State, d: &Derivative) -> Flat {
    let rate = StateOf {
        rho: d.rho_dot,
        rho_dot: d.rho_ddot,
        r_l: x.r_l * hat(&d.omega_l),
        omega_l: d.omega_l_dot,
        r_pl: x.r_pl * hat(&d.omega_pl),
        omega_pl: d.omega_pl_dot,
        s: d.s_dot,
        s_dot: d.s_ddot,
    };
    flatten(&rate)
}

/// One classical RK4 step on the flattened state (the non-geometric comparison).
///
/// # Example
/// ```
/// use rmp_core::integrator::{rk4_step, rkmk4_step};
/// use rmp_core::{Input, Model, Params, math::orthogonality_error};
/// let p = Params::default();
/// let mut x = rmp_core::scenario::paper_initial_state();
/// x.omega_pl = nalgebra::Vector3::new(3.0, -2.0, 1.0);
/// let mut zero = |_: f64, _: &rmp_core::State| Input::ZERO;
/// let a = rk4_step(&p, Model::Full, &x, 0.0, 0.1, &mut zero);
/// let b = rkmk4_step(&p, Model::Full, &x, 0.0, 0.1, &mut zero);
/// // Both are fourth order, but only RKMK4 stays on SO(3).
/// assert!(orthogonality_error(&a.r_pl) > 1e-6 && orthogonality_error(&b.r_pl) < 1e-14);
/// ```
pub fn rk4_step<F>(params: &Params, model: Model, y: &State, t: f64, h: f64, input: &mut F) -> State
where
    F: FnMut(f64, &State) -> Input,
{
    let mut rate = |tt: f64, f: &Flat| {
        let x = unflatten(f);
        flat_rate(&x, &derivative(params, model, &x, &input(tt, &x)))
    };
    let y0 = flatten(y);
    let k1 = rate(t, &y0);
    let k2 = rate(t + 0.5 * h, &(y0 + k1 * (0.5 * h)));
    let k3 = rate(t + 0.5 * h, &(y0 + k2 * (0.5 * h)));
    let k4 = rate(t + h, &(y0 + k3 * h));
    unflatten(&(y0 + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)))
}

impl Integrator {
    /// Whether the scheme is written over any [`Real`] scalar ([`rkmk4_step_of`]), so
    /// that the batch can step four envs at once in SIMD lanes; the classical RK4
    /// comparison is `f64` only.
    #[inline]
    pub fn is_generic(self) -> bool {
        self == Integrator::Rkmk4
    }

    /// Advance `y` from time `t` by one step `h`, evaluating `input(t, x)` at each stage
    /// (state feedback and time-varying open-loop inputs alike).
    ///
    /// # Example
    /// ```
    /// use rmp_core::{Integrator, Input, Model, Params, math::orthogonality_error};
    /// let p = Params::default();
    /// let mut x = rmp_core::scenario::paper_initial_state();
    /// for i in 0..1000 {
    ///     x = Integrator::Rkmk4.step(&p, Model::Full, &x, i as f64 * 1e-3, 1e-3, &mut |_, _| Input::ZERO);
    /// }
    /// assert!(orthogonality_error(&x.r_l) < 1e-13);
    /// ```
    #[inline]
    pub fn step<F>(self, params: &Params, model: Model, y: &State, t: f64, h: f64, input: &mut F) -> State
    where
        F: FnMut(f64, &State) -> Input,
    {
        match self {
            Integrator::Rkmk4 => rkmk4_step(params, model, y, t, h, input),
            Integrator::Rk4 => rk4_step(params, model, y, t, h, input),
        }
    }

    /// Integrate `n` steps of size `h` from `(t0, y)`, calling `observe(t, x)` after each.
    ///
    /// # Example
    /// ```
    /// use rmp_core::{theorem1, Gains, Integrator, Model, Params, Targets};
    /// let (p, g, t) = (Params::default(), Gains::default(), Targets::default());
    /// let x0 = rmp_core::scenario::paper_initial_state();
    /// let mut tilts = vec![];
    /// let mut law = |_: f64, x: &rmp_core::State| theorem1(&p, &g, &t, x);
    /// let observe = |_: f64, x: &rmp_core::State| tilts.push(x.tilt());
    /// let x = Integrator::Rkmk4.integrate(&p, Model::Full, &x0, 0.0, 1e-2, 500, &mut law, observe);
    /// assert_eq!(tilts.len(), 500);
    /// assert!(x.tilt() < 0.1 * x0.tilt()); // 5 s of Theorem 1 bring the leg up
    /// ```
    // The arguments are those of any ODE solver call: model, initial value, time grid, input, observer.
    #[allow(clippy::too_many_arguments)]
    pub fn integrate<F, O>(
        self,
        params: &Params,
        model: Model,
        y: &State,
        t0: f64,
        h: f64,
        n: usize,
        input: &mut F,
        mut observe: O,
    ) -> State
    where
        F: FnMut(f64, &State) -> Input,
        O: FnMut(f64, &State),
    {
        let mut x = *y;
        for i in 0..n {
            let t = t0 + i as f64 * h;
            x = self.step(params, model, &x, t, h, input);
            observe(t + h, &x);
        }
        x
    }
}
