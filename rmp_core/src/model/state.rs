//! The RMP state `(ρ, ρ̇, R_L, Ω_L, R_PL, Ω_PL, s, ṡ)` on `TC` (Section 3.2.1), and
//! the inputs `(f_L, τ_L, u_s)` of Proposition 1.

use crate::error::{self, Result};
use crate::lanes::Real;
use crate::math::{self, ROTATION_TOL};
use crate::model::Params;
use nalgebra::{Matrix3, Scalar, Vector3};
use num_traits::Zero;
use serde::{Deserialize, Serialize};

/// A point of the state space: 10 degrees of freedom and their rates (256 bytes).
pub type State = StateOf<f64>;

/// [`State`] over any scalar: `T = f64` is one env (the [`State`] everything uses),
/// `T = Lanes<L>` is `L` envs stepped together by the batch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(bound(serialize = "T: Scalar + Serialize", deserialize = "T: Scalar + Deserialize<'de>"))]
pub struct StateOf<T: Scalar> {
    /// Leg length `ρ` (m).
    pub rho: T,
    /// Leg extension rate `ρ̇` (m/s).
    pub rho_dot: T,
    /// Leg attitude `R_L`: {L} → {I}.
    #[serde(with = "crate::serde_repr::mat")]
    pub r_l: Matrix3<T>,
    /// Leg angular velocity `Ω_L`, in {L} (rad/s).
    pub omega_l: Vector3<T>,
    /// PMA attitude relative to the leg `R_PL`: {P} → {L}.
    #[serde(with = "crate::serde_repr::mat")]
    pub r_pl: Matrix3<T>,
    /// PMA angular velocity relative to the leg `Ω_PL`, in {P} (rad/s).
    pub omega_pl: Vector3<T>,
    /// Proof-mass positions `s`, in {P} (m).
    pub s: Vector3<T>,
    /// Proof-mass velocities `ṡ` (m/s).
    pub s_dot: Vector3<T>,
}

/// How a field of the state is stored: a scalar, a vector of ℝ³, or a rotation of SO(3)
/// (which the integrator moves by the exponential map, not by addition).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldKind {
    /// One value.
    Scalar,
    /// Three values.
    Vector,
    /// A 3×3 rotation matrix: nine values, row by row in the flat layout.
    Rotation,
}

impl FieldKind {
    /// Number of values in the flat layout.
    pub const fn size(self) -> usize {
        match self {
            FieldKind::Scalar => 1,
            FieldKind::Vector => 3,
            FieldKind::Rotation => 9,
        }
    }

    /// The shape of the field's values (numpy's: `()`, `(3,)`, `(3, 3)`).
    pub const fn shape(self) -> &'static [usize] {
        match self {
            FieldKind::Scalar => &[],
            FieldKind::Vector => &[3],
            FieldKind::Rotation => &[3, 3],
        }
    }

    /// Where the `k`-th value of the field as nalgebra stores it (a matrix column by
    /// column) goes in the flat layout (a matrix row by row).
    #[inline(always)]
    const fn flat_index(self, k: usize) -> usize {
        match self {
            FieldKind::Rotation => k % 3 * 3 + k / 3,
            FieldKind::Scalar | FieldKind::Vector => k,
        }
    }
}

/// Length of the flat layout of a state ([`StateOf::LEN`]).
pub const STATE_LEN: usize = 32;

/// One field of the canonical flat layout of a state ([`StateOf::FIELDS`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Field {
    /// The field's name, as in [`StateOf`] and its serde form.
    pub name: &'static str,
    /// What it holds.
    pub kind: FieldKind,
    /// Index of its first value in the flat layout.
    pub offset: usize,
}

impl Field {
    /// The indices of its values in the flat layout.
    pub const fn range(&self) -> std::ops::Range<usize> {
        self.offset..self.offset + self.kind.size()
    }
}

/// The fields with their offsets, each following the previous one.
const fn layout<const N: usize>(spec: [(&'static str, FieldKind); N]) -> [Field; N] {
    let mut out = [Field { name: "", kind: FieldKind::Scalar, offset: 0 }; N];
    let (mut i, mut offset) = (0, 0);
    while i < N {
        out[i] = Field { name: spec[i].0, kind: spec[i].1, offset };
        offset += spec[i].1.size();
        i += 1;
    }
    out
}

/// Run `$body` once for each of the 8 fields, with the constant `$k` its index: each
/// field's loop then has a constant length and unrolls (a loop over the array of
/// [`StateOf::fields`] does not, and the batch's hot path walks states).
macro_rules! each_field {
    ($k:ident => $body:expr) => {{
        {
            const $k: usize = 0;
            $body;
        }
        {
            const $k: usize = 1;
            $body;
        }
        {
            const $k: usize = 2;
            $body;
        }
        {
            const $k: usize = 3;
            $body;
        }
        {
            const $k: usize = 4;
            $body;
        }
        {
            const $k: usize = 5;
            $body;
        }
        {
            const $k: usize = 6;
            $body;
        }
        {
            const $k: usize = 7;
            $body;
        }
    }};
}

// each_field! walks as many fields as FIELDS lists.
const _: () = assert!(StateOf::<f64>::FIELDS.len() == 8);

/// The canonical layout of a state, the one definition that every flat form of it
/// follows (the bindings' arrays, Python's `STATE_SLICES`, the observation):
/// `ρ, ρ̇, R_L (row-major), Ω_L, R_PL (row-major), Ω_PL, s, ṡ`, 32 values.
///
/// [`StateOf::fields`], [`StateOf::fields_mut`] and [`StateOf::splat`] list the fields
/// in this order (a unit test holds them and serde's names to this table); every other
/// walk over a state ([`StateOf::to_array`], [`StateOf::from_array`], [`StateOf::map`],
/// [`StateOf::zip_apply`], [`StateOf::all`]) goes through them.
impl<T: Scalar> StateOf<T> {
    /// The fields in order, with their offsets in the flat layout.
    pub const FIELDS: [Field; 8] = layout([
        ("rho", FieldKind::Scalar),
        ("rho_dot", FieldKind::Scalar),
        ("r_l", FieldKind::Rotation),
        ("omega_l", FieldKind::Vector),
        ("r_pl", FieldKind::Rotation),
        ("omega_pl", FieldKind::Vector),
        ("s", FieldKind::Vector),
        ("s_dot", FieldKind::Vector),
    ]);

    /// Length of the flat layout ([`STATE_LEN`]).
    pub const LEN: usize = STATE_LEN;

    /// Every component equal to `v` (no physical state: a buffer to write into).
    #[inline(always)]
    pub fn splat(v: T) -> Self {
        let m = Matrix3::from_element(v.clone());
        let w = Vector3::from_element(v.clone());
        Self {
            rho: v.clone(),
            rho_dot: v,
            r_l: m.clone(),
            omega_l: w.clone(),
            r_pl: m,
            omega_pl: w.clone(),
            s: w.clone(),
            s_dot: w,
        }
    }

    /// The fields' values in the order of [`StateOf::FIELDS`], each as nalgebra stores
    /// it (a matrix column by column).
    #[inline(always)]
    pub fn fields(&self) -> [&[T]; 8] {
        [
            std::slice::from_ref(&self.rho),
            std::slice::from_ref(&self.rho_dot),
            self.r_l.as_slice(),
            self.omega_l.as_slice(),
            self.r_pl.as_slice(),
            self.omega_pl.as_slice(),
            self.s.as_slice(),
            self.s_dot.as_slice(),
        ]
    }

    /// [`StateOf::fields`], mutably.
    #[inline(always)]
    pub fn fields_mut(&mut self) -> [&mut [T]; 8] {
        [
            std::slice::from_mut(&mut self.rho),
            std::slice::from_mut(&mut self.rho_dot),
            self.r_l.as_mut_slice(),
            self.omega_l.as_mut_slice(),
            self.r_pl.as_mut_slice(),
            self.omega_pl.as_mut_slice(),
            self.s.as_mut_slice(),
            self.s_dot.as_mut_slice(),
        ]
    }

    /// Whether `f` holds for every component.
    #[inline(always)]
    pub fn all(&self, mut f: impl FnMut(&T) -> bool) -> bool {
        let v = self.fields();
        let mut ok = true;
        each_field!(K => ok = ok && v[K].iter().all(&mut f));
        ok
    }

    /// Call `f` on each component of `self` with the same component of `other`, in place.
    ///
    /// # Example
    /// ```
    /// let x = rmp_core::scenario::paper_initial_state();
    /// let mut y = rmp_core::State::splat(0.0);
    /// y.zip_apply(&x, |a, b| *a = 2.0 * b);
    /// assert_eq!(y.r_l, 2.0 * x.r_l);
    /// ```
    #[inline(always)]
    pub fn zip_apply<U: Scalar>(&mut self, other: &StateOf<U>, mut f: impl FnMut(&mut T, &U)) {
        let (a, b) = (self.fields_mut(), other.fields());
        each_field!(K => {
            for (a, b) in a[K].iter_mut().zip(b[K]) {
                f(a, b);
            }
        });
    }

    /// The state with `f` applied to every component.
    #[inline(always)]
    pub fn map<U: Scalar + Zero>(&self, mut f: impl FnMut(&T) -> U) -> StateOf<U> {
        let mut out = StateOf::splat(U::zero());
        out.zip_apply(self, |a, b| *a = f(b));
        out
    }

    /// The flat layout of [`StateOf::FIELDS`].
    ///
    /// # Example
    /// ```
    /// use rmp_core::State;
    /// let x = rmp_core::scenario::paper_initial_state();
    /// let a = x.to_array();
    /// let r_l = State::FIELDS[2];
    /// assert_eq!((r_l.name, a[r_l.offset + 1]), ("r_l", x.r_l[(0, 1)])); // row-major
    /// assert_eq!(State::from_array(&a), x);
    /// ```
    #[inline(always)]
    pub fn to_array(&self) -> [T; STATE_LEN]
    where
        T: Copy + Zero,
    {
        let mut a = [T::zero(); STATE_LEN];
        let v = self.fields();
        each_field!(K => {
            let f = Self::FIELDS[K];
            for (k, x) in v[K].iter().enumerate() {
                a[f.offset + f.kind.flat_index(k)] = *x;
            }
        });
        a
    }

    /// Inverse of [`StateOf::to_array`].
    #[inline(always)]
    pub fn from_array(a: &[T; STATE_LEN]) -> Self
    where
        T: Copy + Zero,
    {
        let mut x = Self::splat(T::zero());
        let v = x.fields_mut();
        each_field!(K => {
            let f = Self::FIELDS[K];
            for (k, x) in v[K].iter_mut().enumerate() {
                *x = a[f.offset + f.kind.flat_index(k)];
            }
        });
        x
    }
}

impl State {
    /// A state at rest with the given configuration.
    ///
    /// # Example
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// let x = rmp_core::State::at_rest(0.35, Matrix3::identity(), Matrix3::identity(), Vector3::zeros());
    /// assert!(x.rho_dot == 0.0 && x.omega_l == Vector3::zeros() && x.s_dot == Vector3::zeros());
    /// ```
    pub fn at_rest(rho: f64, r_l: Matrix3<f64>, r_pl: Matrix3<f64>, s: Vector3<f64>) -> Self {
        Self {
            rho,
            rho_dot: 0.0,
            r_l,
            omega_l: Vector3::zeros(),
            r_pl,
            omega_pl: Vector3::zeros(),
            s,
            s_dot: Vector3::zeros(),
        }
    }

    /// Reduced attitude `Γ_L = R_Lᵀ e3`: gravity seen in {L} (Section 3.2.2).
    /// Upright is `Γ_L = −e3`, hanging `Γ_L = +e3`.
    ///
    /// # Example
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// let upright = Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, -1.0));
    /// let x = rmp_core::State::at_rest(0.35, upright, Matrix3::identity(), Vector3::zeros());
    /// assert_eq!(x.gamma_l(), -Vector3::z());
    /// ```
    #[inline]
    pub fn gamma_l(&self) -> Vector3<f64> {
        // third row of R_L
        Vector3::new(self.r_l[(2, 0)], self.r_l[(2, 1)], self.r_l[(2, 2)])
    }

    /// PMA inertial angular velocity `Ω_P = Ω_PL + R_PLᵀ Ω_L`, in {P} (eq. 4).
    ///
    /// # Example
    /// ```
    /// use nalgebra::Vector3;
    /// let mut x = rmp_core::scenario::paper_initial_state();
    /// x.omega_l = Vector3::new(0.3, -0.2, 0.1);
    /// x.omega_pl = -x.r_pl.transpose() * x.omega_l; // the PMA held still in {I}
    /// assert!(x.omega_p().norm() < 1e-16);
    /// ```
    #[inline]
    pub fn omega_p(&self) -> Vector3<f64> {
        self.omega_pl + self.r_pl.tr_mul(&self.omega_l)
    }

    /// Tilt of the leg from upright, `Φ = arccos(−e3ᵀ Γ_L)` (Fig. 6), in radians,
    /// evaluated as `atan2(‖Γ_L × e3‖, −e3ᵀ Γ_L)`, which keeps full precision near 0.
    /// (`‖Γ_L × e3‖ = √(Γ1² + Γ2²)` needs no `hypot`: `|Γ_L| = 1`, so nothing overflows,
    /// and only a tilt below about 1e-154 rad loses precision to subnormal squares.)
    ///
    /// # Example
    /// ```
    /// let s = rmp_core::scenario::paper_initial_state();
    /// assert!((s.tilt().to_degrees() - 48.6).abs() < 0.05);
    /// ```
    #[inline]
    pub fn tilt(&self) -> f64 {
        tilt_of(self)
    }

    /// Whether every component is finite.
    ///
    /// # Example
    /// ```
    /// let mut x = rmp_core::scenario::paper_initial_state();
    /// assert!(x.is_finite());
    /// x.s_dot.y = f64::NAN;
    /// assert!(!x.is_finite());
    /// ```
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.all(|x| x.is_finite())
    }

    /// Whether every component is finite and both rotations are rotations (to
    /// [`ROTATION_TOL`]): a state the equations can start from, limits aside. The error
    /// names the first field that fails.
    ///
    /// # Example
    /// ```
    /// let mut x = rmp_core::scenario::paper_initial_state();
    /// x.rho = 10.0; // far past the limits, but a state
    /// assert!(x.validate_structure().is_ok());
    /// x.omega_pl.z = f64::INFINITY;
    /// assert!(x.validate_structure().unwrap_err().to_string().contains("state.omega_pl"));
    /// ```
    pub fn validate_structure(&self) -> Result<()> {
        for (f, values) in Self::FIELDS.iter().zip(self.fields()) {
            let field = format!("state.{}", f.name);
            match f.kind {
                FieldKind::Rotation => {
                    error::rotation(&field, &Matrix3::from_column_slice(values), ROTATION_TOL)?
                }
                FieldKind::Scalar | FieldKind::Vector => error::finite(&field, values.iter().copied())?,
            }
        }
        Ok(())
    }

    /// Check a user-supplied state: finite, rotations orthogonal with determinant 1
    /// to [`ROTATION_TOL`], `ρ` and `s` within the limits of `params`.
    ///
    /// # Example
    /// ```
    /// let p = rmp_core::Params::default();
    /// let mut s = rmp_core::scenario::paper_initial_state();
    /// assert!(s.validate(&p).is_ok());
    /// s.r_l *= 1.01;
    /// assert!(s.validate(&p).unwrap_err().to_string().contains("state.r_l"));
    /// ```
    pub fn validate(&self, params: &Params) -> Result<()> {
        error::in_range("state.rho", self.rho, params.rho_min, params.rho_max)?;
        error::finite("state.rho_dot", [self.rho_dot])?;
        error::rotation("state.r_l", &self.r_l, ROTATION_TOL)?;
        error::finite("state.omega_l", self.omega_l.iter().copied())?;
        error::rotation("state.r_pl", &self.r_pl, ROTATION_TOL)?;
        error::finite("state.omega_pl", self.omega_pl.iter().copied())?;
        for i in 0..3 {
            error::in_range(&format!("state.s[{i}]"), self.s[i], params.s_min, params.s_max)?;
        }
        error::finite("state.s_dot", self.s_dot.iter().copied())?;
        Ok(())
    }

    /// [`State::validate`], plus what the model's joints impose: `ṡ = 0` for the fixed
    /// proof masses; for the two-DOF ankle, `R_L` in the Cardan family
    /// `exp(α e1^×) exp(β e2^×)` (its (0, 1) entry is zero) and `Ω_L` among the allowed
    /// rates (`nᵀ Ω_L = 0`, `n = (−sin β, 0, cos β)`), each to [`ROTATION_TOL`].
    ///
    /// # Example
    /// ```
    /// use rmp_core::{Model, Params, model::cardan_attitude};
    /// let p = Params::default();
    /// let mut x = rmp_core::scenario::paper_initial_state();
    /// assert!(x.validate_for(Model::TwoDofAnkle, &p).unwrap_err().to_string().contains("state.r_l"));
    /// x.r_l = cardan_attitude(0.2, 3.0);
    /// assert!(x.validate_for(Model::TwoDofAnkle, &p).is_ok());
    /// ```
    pub fn validate_for(&self, model: crate::model::Model, params: &Params) -> Result<()> {
        use crate::error::RmpError;
        use crate::model::Model;
        self.validate(params)?;
        match model {
            Model::Full => Ok(()),
            Model::FixedMasses if self.s_dot != Vector3::zeros() => Err(RmpError::Invalid {
                field: "state.s_dot".into(),
                why: "must be zero for the fixed_masses model".into(),
            }),
            Model::FixedMasses => Ok(()),
            Model::TwoDofAnkle => {
                if self.r_l[(0, 1)].abs() > ROTATION_TOL {
                    return Err(RmpError::Invalid {
                        field: "state.r_l".into(),
                        why: "not of the two-DOF ankle's form exp(α e1^×) exp(β e2^×)".into(),
                    });
                }
                let beta = crate::model::cardan_beta(&self.r_l);
                let n = Vector3::new(-beta.sin(), 0.0, beta.cos());
                if n.dot(&self.omega_l).abs() > ROTATION_TOL * (1.0 + self.omega_l.norm()) {
                    return Err(RmpError::Invalid {
                        field: "state.omega_l".into(),
                        why: "has a component the two-DOF ankle forbids (nᵀ Ω_L ≠ 0)".into(),
                    });
                }
                Ok(())
            }
        }
    }

    /// The state seen from an inertial frame rotated by `q` about `e3` (heading
    /// change): only `R_L` changes, to `q R_L`.
    ///
    /// # Example
    /// ```
    /// let x = rmp_core::scenario::paper_initial_state();
    /// let y = x.rotated_about_gravity(1.0);
    /// assert_eq!(y.gamma_l(), x.gamma_l()); // gravity seen from the leg is unchanged
    /// assert!((y.tilt() - x.tilt()).abs() < 1e-15 && y.r_l != x.r_l);
    /// ```
    pub fn rotated_about_gravity(&self, angle: f64) -> Self {
        let q = math::axis_angle(&Vector3::z(), angle);
        Self { r_l: q * self.r_l, ..*self }
    }
}

/// The inputs of Proposition 1.
pub type Input = InputOf<f64>;

/// [`Input`] over any scalar (see [`StateOf`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct InputOf<T: Scalar> {
    /// Leg force `f_L` along the leg (N).
    pub f_l: T,
    /// Ankle torque `τ_L`, in {L} (N·m).
    pub tau_l: Vector3<T>,
    /// Proof-mass forces `u_s`, in {P} (N).
    pub u_s: Vector3<T>,
}

impl Input {
    /// No input at all.
    pub const ZERO: Self =
        Self { f_l: 0.0, tau_l: Vector3::new(0.0, 0.0, 0.0), u_s: Vector3::new(0.0, 0.0, 0.0) };

    /// The seven inputs as `[f_L, τ_L1..3, u_s1..3]`.
    ///
    /// # Example
    /// ```
    /// use rmp_core::Input;
    /// let a = [27.5, 0.1, -0.2, 0.3, 0.01, 0.02, 0.03];
    /// let u = Input::from_array(&a);
    /// assert_eq!(u.tau_l.y, -0.2);
    /// assert_eq!(u.to_array(), a);
    /// ```
    pub fn to_array(&self) -> [f64; 7] {
        [self.f_l, self.tau_l.x, self.tau_l.y, self.tau_l.z, self.u_s.x, self.u_s.y, self.u_s.z]
    }

    /// Inverse of [`Input::to_array`].
    pub fn from_array(a: &[f64; 7]) -> Self {
        Self { f_l: a[0], tau_l: Vector3::new(a[1], a[2], a[3]), u_s: Vector3::new(a[4], a[5], a[6]) }
    }
}

/// [`State::tilt`] over any scalar: the square root is IEEE-exact in every lane and
/// `atan2` goes lane by lane through the same libm call.
#[inline(always)]
pub fn tilt_of<T: Real>(state: &StateOf<T>) -> T {
    let (x, y, z) = (state.r_l[(2, 0)], state.r_l[(2, 1)], state.r_l[(2, 2)]); // Γ_L
    (x * x + y * y).map(f64::sqrt).zip_map(-z, f64::atan2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hand-written lists of fields ([`StateOf::fields`], [`StateOf::fields_mut`],
    /// [`StateOf::splat`], serde's names) agree with [`StateOf::FIELDS`].
    #[test]
    fn the_field_lists_follow_the_layout() {
        let mut x = crate::scenario::paper_initial_state();
        let json: serde_json::Value = serde_json::to_value(x).unwrap();
        assert_eq!(json.as_object().unwrap().len(), State::FIELDS.len());
        let text = serde_json::to_string(&x).unwrap();
        let at: Vec<usize> =
            State::FIELDS.iter().map(|f| text.find(&format!("\"{}\":", f.name)).expect(f.name)).collect();
        assert!(at.windows(2).all(|w| w[0] < w[1]), "serde's field order is the layout's: {text}");
        let lens: Vec<usize> = x.fields().iter().map(|v| v.len()).collect();
        assert_eq!(lens, State::FIELDS.iter().map(|f| f.kind.size()).collect::<Vec<_>>());
        let last = State::FIELDS[7];
        assert_eq!(last.range().end, State::LEN);
        // Each field's slice is that field: write a marker through fields_mut, read it by name.
        for (k, v) in x.fields_mut().into_iter().enumerate() {
            v[0] = 100.0 + k as f64;
        }
        let json = serde_json::to_value(x).unwrap();
        for (k, f) in State::FIELDS.iter().enumerate() {
            let v = &json[f.name];
            let first = match f.kind {
                FieldKind::Scalar => v.as_f64(),
                FieldKind::Vector => v[0].as_f64(),
                FieldKind::Rotation => v[0][0].as_f64(),
            };
            assert_eq!(first, Some(100.0 + k as f64), "{}", f.name);
        }
        let s = StateOf::splat(3.0);
        assert!(s.all(|v| *v == 3.0) && s.to_array() == [3.0; State::LEN]);
    }

    /// The flat layout is row-major for rotations and round-trips.
    #[test]
    fn the_flat_layout_is_the_documented_one() {
        let mut x = crate::scenario::paper_initial_state();
        x.omega_l = Vector3::new(1.0, 2.0, 3.0);
        x.s_dot = Vector3::new(-1.0, -2.0, -3.0);
        let a = x.to_array();
        assert_eq!(a[0], x.rho);
        assert_eq!(a[1], x.rho_dot);
        for i in 0..3 {
            for j in 0..3 {
                assert_eq!(a[2 + 3 * i + j], x.r_l[(i, j)]);
                assert_eq!(a[14 + 3 * i + j], x.r_pl[(i, j)]);
            }
            assert_eq!(a[11 + i], x.omega_l[i]);
            assert_eq!(a[23 + i], x.omega_pl[i]);
            assert_eq!(a[26 + i], x.s[i]);
            assert_eq!(a[29 + i], x.s_dot[i]);
        }
        assert_eq!(State::from_array(&a), x);
        assert_eq!(x.map(|v| 2.0 * v).to_array(), a.map(|v| 2.0 * v));
    }
}
