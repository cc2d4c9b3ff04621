//! Physical parameters of the RMP (Section 3.2.2) with the paper's Section 5 values
//! (a NAO-like robot) as defaults.

use crate::bounds;
use crate::error::{Result, RmpError};
use crate::fields::{Bound, config_struct};
use crate::lanes::Real;
use nalgebra::{Matrix3, Vector3};

config_struct! {
    /// Mass and inertia properties, the hip damping and the mechanical limits.
    ///
    /// Units are SI: kg, kg·m², N·m·s/rad, m/s², m. The defaults are the paper's Section 5
    /// values, `D = 0.03 I`, `g = 9.81`, and limits that contain the paper's trajectory
    /// with margin.
    pub struct Params {
        /// Leg mass `m_L` (kg).
        pub m_l: f64 = 0.882 => ("kg", Bound::positive(bounds::MAX_MASS)),
        /// Leg inertia `J_L0` about the CoM, in {L} (kg·m²), symmetric positive definite.
        #[serde(with = "crate::serde_repr::mat")]
        pub j_l0: Matrix3<f64> = Matrix3::from_diagonal(&Vector3::new(0.98, 0.91, 0.63)) * 0.5
            => ("kg·m²", Bound::Spd),
        /// Mass `m_p` of **each** of the six proof masses (kg); `m = 6 m_p + m_L`.
        pub m_p: f64 = 0.32 => ("kg", Bound::positive(bounds::MAX_MASS)),
        /// Inertia `J_P0` of the PMA frame without its proof masses, in {P} (kg·m²),
        /// symmetric positive definite.
        #[serde(with = "crate::serde_repr::mat")]
        pub j_p0: Matrix3<f64> = Matrix3::new(
            0.2126, 0.0004, -0.0002, //
            0.0004, 0.2042, 0.0010, //
            -0.0002, 0.0010, 0.2246,
        ) => ("kg·m²", Bound::Spd),
        /// Hip damping `D` (τ_D = −D Ω_PL), in {P} (N·m·s/rad). May be zero (no damping)
        /// but must then be exactly zero; otherwise symmetric positive definite.
        #[serde(with = "crate::serde_repr::mat")]
        pub d: Matrix3<f64> = Matrix3::identity() * 0.03 => ("N·m·s/rad", Bound::SpdOrZero),
        /// Gravitational acceleration `g` (m/s²); gravity points along `+e3`.
        pub g: f64 = 9.81 => ("m/s²", Bound::positive(bounds::MAX_G)),
        /// Shortest leg length `ρ` the telescopic leg reaches (m).
        pub rho_min: f64 = 0.15 => ("m", Bound::positive(bounds::MAX_LENGTH)),
        /// Longest leg length (m), more than `rho_min`.
        pub rho_max: f64 = 0.65 => ("m", Bound::range(0.0, bounds::MAX_LENGTH), "more than rho_min"),
        /// Smallest proof-mass position `s_i` on its track (m).
        pub s_min: f64 = 0.0 => ("m", Bound::range(-bounds::MAX_LENGTH, bounds::MAX_LENGTH)),
        /// Largest proof-mass position `s_i` on its track (m), more than `s_min`.
        pub s_max: f64 = 0.15
            => ("m", Bound::range(-bounds::MAX_LENGTH, bounds::MAX_LENGTH), "more than s_min"),
    }
}

impl Params {
    /// Total mass `m = 6 m_p + m_L` (Section 3.2.2).
    ///
    /// # Example
    /// ```
    /// let p = rmp_core::Params::default();
    /// assert!((p.total_mass() - 2.802).abs() < 1e-12);
    /// ```
    #[inline]
    pub fn total_mass(&self) -> f64 {
        self.inertial().total_mass()
    }

    /// Leg inertia about the ankle, `J_L(ρ) = J_L0 − m ρ² (e3^×)²` (eq. 8), that is
    /// `J_L0 + m ρ² diag(1, 1, 0)`.
    ///
    /// # Example
    /// ```
    /// let p = rmp_core::Params::default();
    /// let j = p.j_l(0.35);
    /// assert!((j[(0, 0)] - (0.49 + 2.802 * 0.35 * 0.35)).abs() < 1e-12);
    /// assert_eq!(j[(2, 2)], p.j_l0[(2, 2)]); // no change about the leg axis
    /// ```
    #[inline]
    pub fn j_l(&self, rho: f64) -> Matrix3<f64> {
        self.inertial().j_l(rho)
    }

    /// PMA inertia `J_P(s) = J_P0 + K_P(s)`, `K_P = −2 m_p Σ s_i² (e_i^×)²
    /// = 2 m_p diag(s2² + s3², s1² + s3², s1² + s2²)` (eqs. 5, 8; NOTES.md, erratum 2).
    ///
    /// # Example
    /// ```
    /// use nalgebra::Vector3;
    /// let p = rmp_core::Params::default();
    /// let s = Vector3::new(0.1, 0.0, 0.0);
    /// let k = p.j_p(&s) - p.j_p0;
    /// assert!((k[(1, 1)] - 2.0 * 0.32 * 0.01).abs() < 1e-15 && k[(0, 0)] == 0.0);
    /// ```
    #[inline]
    pub fn j_p(&self, s: &Vector3<f64>) -> Matrix3<f64> {
        self.inertial().j_p(s)
    }

    /// The fields that the equations of motion read.
    #[inline]
    pub fn inertial(&self) -> Inertial<f64> {
        Inertial { m_l: self.m_l, j_l0: self.j_l0, m_p: self.m_p, j_p0: self.j_p0, d: self.d, g: self.g }
    }

    /// Check every field: positive masses and `g`, symmetric positive-definite
    /// inertias, a damping that is zero or symmetric positive definite, and ordered
    /// limits with `ρ_min > 0`; every magnitude within [`crate::bounds`].
    ///
    /// # Example
    /// ```
    /// let mut p = rmp_core::Params::default();
    /// assert!(p.validate().is_ok());
    /// p.m_p = -1.0;
    /// assert!(p.validate().unwrap_err().to_string().contains("m_p"));
    /// ```
    pub fn validate(&self) -> Result<()> {
        self.check_bounds("params")?;
        self.check_rules()
    }

    /// The rules that relate several fields (the bounds of each are in [`Self::FIELDS`]).
    pub(crate) fn check_rules(&self) -> Result<()> {
        if self.rho_max <= self.rho_min {
            return Err(RmpError::Invalid {
                field: "params.rho_max".into(),
                why: format!("must exceed rho_min = {}", self.rho_min),
            });
        }
        if self.s_max <= self.s_min {
            return Err(RmpError::Invalid {
                field: "params.s_max".into(),
                why: format!("must exceed s_min = {}", self.s_min),
            });
        }
        Ok(())
    }
}

/// The parameters that the equations of motion read (masses, inertias, damping, `g`;
/// not the limits), over any scalar: `T = f64` for one env, `T = Lanes<L>` for `L`
/// envs with their own (domain-randomised) parameters. See [`Params`] for the fields.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertial<T: Real> {
    /// `m_L`.
    pub m_l: T,
    /// `J_L0`.
    pub j_l0: Matrix3<T>,
    /// `m_p`.
    pub m_p: T,
    /// `J_P0`.
    pub j_p0: Matrix3<T>,
    /// `D`.
    pub d: Matrix3<T>,
    /// `g`.
    pub g: T,
}

impl<T: Real> Inertial<T> {
    /// Lane `i` of the result holds `params[i]` (`T::LANES` of them).
    #[inline]
    pub fn gather(params: &[Params]) -> Self {
        debug_assert_eq!(params.len(), T::LANES);
        #[inline(always)]
        fn lanes<T: Real>(params: &[Params], get: impl Fn(&Params) -> f64) -> T {
            let mut x = T::zero();
            for (i, p) in params.iter().enumerate() {
                x.set_lane(i, get(p));
            }
            x
        }
        Self {
            m_l: lanes(params, |p| p.m_l),
            j_l0: Matrix3::from_fn(|r, c| lanes(params, |p| p.j_l0[(r, c)])),
            m_p: lanes(params, |p| p.m_p),
            j_p0: Matrix3::from_fn(|r, c| lanes(params, |p| p.j_p0[(r, c)])),
            d: Matrix3::from_fn(|r, c| lanes(params, |p| p.d[(r, c)])),
            g: lanes(params, |p| p.g),
        }
    }

    /// Total mass `m = 6 m_p + m_L` (Section 3.2.2).
    #[inline(always)]
    pub fn total_mass(&self) -> T {
        T::splat(6.0) * self.m_p + self.m_l
    }

    /// `J_L(ρ) = J_L0 + m ρ² diag(1, 1, 0)` (eq. 8); see [`Params::j_l`].
    #[inline(always)]
    pub fn j_l(&self, rho: T) -> Matrix3<T> {
        let mr2 = self.total_mass() * rho * rho;
        let mut j = self.j_l0;
        j[(0, 0)] += mr2;
        j[(1, 1)] += mr2;
        j
    }

    /// `J_P(s) = J_P0 + 2 m_p diag(s2² + s3², s1² + s3², s1² + s2²)` (eqs. 5, 8);
    /// see [`Params::j_p`].
    #[inline(always)]
    pub fn j_p(&self, s: &Vector3<T>) -> Matrix3<T> {
        let q = s.component_mul(s) * (T::splat(2.0) * self.m_p);
        let mut j = self.j_p0;
        j[(0, 0)] += q.y + q.z;
        j[(1, 1)] += q.x + q.z;
        j[(2, 2)] += q.x + q.y;
        j
    }
}
