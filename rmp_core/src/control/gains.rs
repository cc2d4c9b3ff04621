//! Gains and targets of Theorem 1, with the paper's Section 5 values as defaults.

use crate::bounds;
use crate::error::{self, Result, RmpError};
use crate::math::ROTATION_TOL;
use crate::model::State;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// The function `Φ` of Theorem 1, applied to `x = trace(A − A Q_L) ≥ 0`.
///
/// The theorem asks `Φ(0) = 0`, `Φ′ > 0`, and `Φ′ ≤ α` of class K; these cannot all
/// hold at 0 (NOTES.md, erratum 13). [`Phi::Linear`] keeps `Φ′ > 0` and converges
/// exponentially; [`Phi::Quadratic`] meets the class-K bound but converges slowly.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phi {
    /// `Φ(x) = x`, `Φ′(x) = 1` (the default, NOTES.md, erratum 6).
    #[default]
    Linear,
    /// `Φ(x) = x²/2`, `Φ′(x) = x`.
    Quadratic,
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

/// Gains of the control laws (28)–(30).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Gains {
    /// Leg-length stiffness `k` (N/m), eq. (28).
    pub k: f64,
    /// Leg-length damping `γ` (N·s/m), eq. (28).
    pub gamma: f64,
    /// Leg angular damping `L_Ω` (N·m·s/rad), symmetric positive definite, eq. (30).
    #[serde(with = "crate::serde_repr::mat")]
    pub l_omega: Matrix3<f64>,
    /// Diagonal of `A = diag(a1, a2, a3)`, `a3 > a2 > a1 > 0` (N·m), eq. (30).
    pub a: Vector3<f64>,
    /// Proof-mass stiffness `P` (N/m), symmetric positive definite, eq. (29).
    #[serde(with = "crate::serde_repr::mat")]
    pub p: Matrix3<f64>,
    /// Proof-mass damping `G` (N·s/m), symmetric positive definite, eq. (29).
    #[serde(with = "crate::serde_repr::mat")]
    pub g: Matrix3<f64>,
    /// The choice of `Φ`.
    pub phi: Phi,
}

impl Default for Gains {
    /// Section 5: `k = 0.91`, `γ = 1.4`, `L_Ω = 0.98 diag(2, 3, 4)`,
    /// `A = diag(1.2, 1.5, 1.8)`, the printed `P`, `G = 0.42 I`, `Φ(x) = x`.
    fn default() -> Self {
        Self {
            k: 0.91,
            gamma: 1.4,
            l_omega: Matrix3::from_diagonal(&Vector3::new(2.0, 3.0, 4.0)) * 0.98,
            a: Vector3::new(1.2, 1.5, 1.8),
            p: Matrix3::new(1.1, -0.2, 0.1, -0.2, 1.2, 0.3, 0.1, 0.3, 1.3),
            g: Matrix3::identity() * 0.42,
            phi: Phi::Linear,
        }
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
        error::positive("gains.k", self.k)?;
        error::in_range("gains.k", self.k, 0.0, bounds::MAX_GAIN)?;
        error::positive("gains.gamma", self.gamma)?;
        error::in_range("gains.gamma", self.gamma, 0.0, bounds::MAX_GAIN)?;
        error::spd("gains.l_omega", &self.l_omega)?;
        error::spd("gains.p", &self.p)?;
        error::spd("gains.g", &self.g)?;
        error::finite("gains.a", self.a.iter().copied())?;
        if !(self.a.z > self.a.y && self.a.y > self.a.x && self.a.x > 0.0) {
            return Err(RmpError::Invalid {
                field: "gains.a".into(),
                why: format!("need a3 > a2 > a1 > 0, got {:?}", self.a.as_slice()),
            });
        }
        if self.a.z > bounds::MAX_GAIN {
            return Err(RmpError::Invalid {
                field: "gains.a".into(),
                why: format!("a3 must be at most MAX_GAIN = {:e}", bounds::MAX_GAIN),
            });
        }
        Ok(())
    }
}

/// The set `S_L` of eq. (31) that Theorem 1 stabilises: `ρ = ρ_e`, `s = s_e`, `R_L = E2`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Targets {
    /// Desired leg length `ρ_e` (m).
    pub rho_e: f64,
    /// Desired proof-mass positions `s_e` (m).
    pub s_e: Vector3<f64>,
    /// Desired leg attitude `E2`, an upright rotation (`E2ᵀ e3 = −e3`).
    #[serde(with = "crate::serde_repr::mat")]
    pub e2: Matrix3<f64>,
}

impl Default for Targets {
    /// Section 5: `ρ_e = 0.35`, `s_e = (0.0735, 0.0525, 0.0588)`, `E2 = diag(−1, 1, −1)`.
    fn default() -> Self {
        Self {
            rho_e: 0.35,
            s_e: Vector3::new(0.0735, 0.0525, 0.0588),
            e2: Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, -1.0)),
        }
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
        error::in_range("targets.rho_e", self.rho_e, params.rho_min, params.rho_max)?;
        for i in 0..3 {
            error::in_range(&format!("targets.s_e[{i}]"), self.s_e[i], params.s_min, params.s_max)?;
        }
        error::rotation("targets.e2", &self.e2, ROTATION_TOL)?;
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
        error::finite("targets.rho_e", [self.rho_e])?;
        error::finite("targets.s_e", self.s_e.iter().copied())?;
        // `validate` against limits that every finite value meets: its `E2` checks.
        let unlimited = crate::Params {
            rho_min: f64::MIN,
            rho_max: f64::MAX,
            s_min: f64::MIN,
            s_max: f64::MAX,
            ..Default::default()
        };
        self.validate(&unlimited)
    }
}
