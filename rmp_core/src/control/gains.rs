//! Gains and targets of Theorem 1, with the paper's Section 5 values as defaults.

use crate::bounds;
use crate::error::{self, Result, RmpError};
use crate::fields::{Bound, config_enum, config_struct};
use crate::math::ROTATION_TOL;
use crate::model::State;
use nalgebra::{Matrix3, Vector3};

config_enum! {
    /// The function `Φ` of Theorem 1, applied to `x = trace(A − A Q_L) ≥ 0`.
    ///
    /// The theorem asks `Φ(0) = 0`, `Φ′ > 0`, and `Φ′ ≤ α` of class K; these cannot all
    /// hold at 0 (NOTES.md, erratum 13). [`Phi::Linear`] keeps `Φ′ > 0` and converges
    /// exponentially; [`Phi::Quadratic`] meets the class-K bound but converges slowly.
    pub enum Phi {
        /// `Φ(x) = x`, `Φ′(x) = 1` (the default, NOTES.md, erratum 6).
        Linear => "linear",
        /// `Φ(x) = x²/2`, `Φ′(x) = x`.
        Quadratic => "quadratic",
    }
    default Linear
}

impl Phi {
    /// `Φ(x)`.
    ///
    /// # Example
    /// ```
    /// use rmp_core::Phi;
    /// assert_eq!(Phi::Linear.value(0.5), 0.5);
    /// assert_eq!(Phi::Quadratic.value(0.5), 0.125);
    /// assert_eq!(Phi::Quadratic.value(0.0), 0.0); // Φ(0) = 0 for both
    /// ```
    #[inline]
    pub fn value(self, x: f64) -> f64 {
        match self {
            Phi::Linear => x,
            Phi::Quadratic => 0.5 * x * x,
        }
    }

    /// `Φ′(x)`.
    ///
    /// # Example
    /// ```
    /// use rmp_core::Phi;
    /// assert_eq!(Phi::Linear.derivative(0.0), 1.0); // Φ′ > 0 at the target
    /// assert_eq!(Phi::Quadratic.derivative(0.0), 0.0); // but not for x²/2 (erratum 13)
    /// ```
    #[inline]
    pub fn derivative(self, x: f64) -> f64 {
        match self {
            Phi::Linear => 1.0,
            Phi::Quadratic => x,
        }
    }
}

config_struct! {
    /// Gains of the control laws (28)–(30). The defaults are Section 5's: `k = 0.91`,
    /// `γ = 1.4`, `L_Ω = 0.98 diag(2, 3, 4)`, `A = diag(1.2, 1.5, 1.8)`, the printed `P`,
    /// `G = 0.42 I`, `Φ(x) = x`.
    pub struct Gains {
        /// Leg-length stiffness `k` (N/m), eq. (28).
        pub k: f64 = 0.91 => ("N/m", Bound::positive(bounds::MAX_GAIN)),
        /// Leg-length damping `γ` (N·s/m), eq. (28).
        pub gamma: f64 = 1.4 => ("N·s/m", Bound::positive(bounds::MAX_GAIN)),
        /// Leg angular damping `L_Ω` (N·m·s/rad), symmetric positive definite, eq. (30).
        #[serde(with = "crate::serde_repr::mat")]
        pub l_omega: Matrix3<f64> = Matrix3::from_diagonal(&Vector3::new(2.0, 3.0, 4.0)) * 0.98
            => ("N·m·s/rad", Bound::Spd),
        /// Diagonal of `A = diag(a1, a2, a3)`, `a3 > a2 > a1 > 0` (N·m), eq. (30).
        pub a: Vector3<f64> = Vector3::new(1.2, 1.5, 1.8)
            => ("N·m", Bound::positive(bounds::MAX_GAIN), "a3 > a2 > a1"),
        /// Proof-mass stiffness `P` (N/m), symmetric positive definite, eq. (29).
        #[serde(with = "crate::serde_repr::mat")]
        pub p: Matrix3<f64> = Matrix3::new(1.1, -0.2, 0.1, -0.2, 1.2, 0.3, 0.1, 0.3, 1.3)
            => ("N/m", Bound::Spd),
        /// Proof-mass damping `G` (N·s/m), symmetric positive definite, eq. (29).
        #[serde(with = "crate::serde_repr::mat")]
        pub g: Matrix3<f64> = Matrix3::identity() * 0.42 => ("N·s/m", Bound::Spd),
        /// The choice of `Φ`.
        pub phi: Phi = Phi::Linear => ("", Bound::Any),
    }
}

impl Gains {
    /// Check the hypotheses of Theorem 1 on the gains.
    ///
    /// # Example
    /// ```
    /// let mut g = rmp_core::Gains::default();
    /// assert!(g.validate().is_ok());
    /// g.a = nalgebra::Vector3::new(1.5, 1.2, 1.8); // a2 < a1
    /// assert!(g.validate().unwrap_err().to_string().contains("gains.a"));
    /// ```
    pub fn validate(&self) -> Result<()> {
        self.check_bounds("gains")?;
        self.check_rules()
    }

    /// The rules that relate several fields (the bounds of each are in [`Self::FIELDS`]).
    pub(crate) fn check_rules(&self) -> Result<()> {
        if !(self.a.z > self.a.y && self.a.y > self.a.x) {
            return Err(RmpError::Invalid {
                field: "gains.a".into(),
                why: format!("need a3 > a2 > a1 > 0, got {:?}", self.a.as_slice()),
            });
        }
        Ok(())
    }
}

config_struct! {
    /// The set `S_L` of eq. (31) that Theorem 1 stabilises: `ρ = ρ_e`, `s = s_e`, `R_L = E2`.
    /// The defaults are Section 5's: `ρ_e = 0.35`, `s_e = (0.0735, 0.0525, 0.0588)`,
    /// `E2 = diag(−1, 1, −1)`.
    pub struct Targets {
        /// Desired leg length `ρ_e` (m), within `[rho_min, rho_max]`.
        pub rho_e: f64 = 0.35 => ("m", Bound::Finite, "in [params.rho_min, params.rho_max]"),
        /// Desired proof-mass positions `s_e` (m), each within `[s_min, s_max]`.
        pub s_e: Vector3<f64> = Vector3::new(0.0735, 0.0525, 0.0588)
            => ("m", Bound::Finite, "each in [params.s_min, params.s_max]"),
        /// Desired leg attitude `E2`, an upright rotation (`E2ᵀ e3 = −e3`).
        #[serde(with = "crate::serde_repr::mat")]
        pub e2: Matrix3<f64> = Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, -1.0))
            => ("", Bound::Rotation, "upright: E2 e3 = −e3"),
    }
}

impl Targets {
    /// The upright equilibrium these targets define: at rest with `ρ = ρ_e`, `R_L = E2`,
    /// `R_PL = I` and `s = s_e` (held by `f_L = m g`).
    ///
    /// # Example
    /// ```
    /// use rmp_core::analysis::{Equilibrium, classify_equilibrium};
    /// let x = rmp_core::Targets::default().equilibrium();
    /// assert_eq!(classify_equilibrium(&x, 1e-12), Equilibrium::Inverted);
    /// ```
    pub fn equilibrium(&self) -> State {
        State::at_rest(self.rho_e, self.e2, Matrix3::identity(), self.s_e)
    }

    /// Check the targets against the limits of `params`; `E2` must be an upright rotation.
    ///
    /// # Example
    /// ```
    /// let (p, mut t) = (rmp_core::Params::default(), rmp_core::Targets::default());
    /// assert!(t.validate(&p).is_ok());
    /// t.e2 = nalgebra::Matrix3::identity(); // hanging, not upright
    /// assert!(t.validate(&p).unwrap_err().to_string().contains("targets.e2"));
    /// ```
    pub fn validate(&self, params: &crate::Params) -> Result<()> {
        self.check_bounds("targets")?;
        self.check_limits(params)
    }

    /// The rules past [`Self::FIELDS`]' bounds: `ρ_e` and `s_e` within the limits of
    /// `params`, `E2` upright.
    pub(crate) fn check_limits(&self, params: &crate::Params) -> Result<()> {
        error::in_range("targets.rho_e", self.rho_e, params.rho_min, params.rho_max)?;
        for i in 0..3 {
            error::in_range(&format!("targets.s_e[{i}]"), self.s_e[i], params.s_min, params.s_max)?;
        }
        self.check_upright()
    }

    fn check_upright(&self) -> Result<()> {
        if (self.e2[(2, 2)] + 1.0).abs() > ROTATION_TOL {
            return Err(RmpError::Invalid {
                field: "targets.e2".into(),
                why: "must be upright: its leg axis E2 e3 must be −e3".into(),
            });
        }
        Ok(())
    }

    /// The checks that need no parameters: `ρ_e` and `s_e` finite, `E2` an upright
    /// rotation. [`Targets::validate`] adds the limits of the parameters; targets held
    /// apart from their parameters (the bindings' `Targets`) are checked with this, and
    /// against the parameters where they meet them.
    ///
    /// # Example
    /// ```
    /// let mut t = rmp_core::Targets::default();
    /// t.rho_e = 10.0; // beyond the paper's leg, but no parameters to say so here
    /// assert!(t.validate_alone().is_ok());
    /// assert!(t.validate(&rmp_core::Params::default()).is_err());
    /// t.s_e.x = f64::NAN;
    /// assert!(t.validate_alone().unwrap_err().to_string().contains("targets.s_e"));
    /// ```
    pub fn validate_alone(&self) -> Result<()> {
        self.check_bounds("targets")?;
        self.check_upright()
    }
}
