//! The one error type of the crate. Every variant names the offending field, so
//! that the bindings can raise a `ValueError` that says what to fix.

use thiserror::Error;

/// Why a parameter set, gain set, configuration, state or input was rejected.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RmpError {
    /// A scalar that must be strictly positive (a mass, a gain, a limit) is not.
    #[error("{field} must be positive and finite, got {value}")]
    NotPositive {
        /// Field name, as in the serde struct (`params.m_l`, `gains.k`, ...).
        field: String,
        /// The rejected value.
        value: f64,
    },
    /// A matrix that must be symmetric positive definite is not.
    #[error("{field} must be symmetric positive definite ({why})")]
    NotPositiveDefinite {
        /// Field name.
        field: String,
        /// What failed: asymmetry, a non-positive eigenvalue, a non-finite entry.
        why: String,
    },
    /// A matrix that must be a rotation is not.
    #[error("{field} is not a rotation matrix: ‖RᵀR − I‖ = {orthogonality_error:.3e}, det = {det:.6}")]
    NotRotation {
        /// Field name.
        field: String,
        /// `‖RᵀR − I‖_F`.
        orthogonality_error: f64,
        /// `det R`.
        det: f64,
    },
    /// A value lies outside its allowed range.
    #[error("{field} = {value} is outside [{min}, {max}]")]
    OutOfRange {
        /// Field name.
        field: String,
        /// The rejected value.
        value: f64,
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// A value is NaN or infinite.
    #[error("{field} contains a non-finite value")]
    NonFinite {
        /// Field name.
        field: String,
    },
    /// Anything else that is wrong with a field (ordering of gains, shapes, ...).
    #[error("{field}: {why}")]
    Invalid {
        /// Field name.
        field: String,
        /// Explanation.
        why: String,
    },
    /// A long call was stopped by its caller (the bindings: Ctrl-C, `KeyboardInterrupt`).
    #[error("interrupted")]
    Interrupted,
    /// Memory for a buffer could not be allocated (the bindings raise `MemoryError`).
    #[error("{field}: cannot allocate {bytes} bytes")]
    OutOfMemory {
        /// The size or count that asked for the memory (`num_envs`, `duration`, ...).
        field: String,
        /// The bytes asked for.
        bytes: usize,
    },
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, RmpError>;

pub(crate) fn positive(field: &str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(RmpError::NotPositive { field: field.into(), value })
    }
}

pub(crate) fn finite(field: &str, values: impl IntoIterator<Item = f64>) -> Result<()> {
    if values.into_iter().all(f64::is_finite) {
        Ok(())
    } else {
        Err(RmpError::NonFinite { field: field.into() })
    }
}

/// Parse JSON into `T`, an error naming the field that failed: `root.path` (`path` alone
/// for an empty `root`), e.g. `params.j_l0[1]` or `start.max_tilt_deg`, with serde's
/// reason and without its position in the text.
///
/// # Example
/// ```
/// let e = rmp_core::error::from_json::<rmp_core::env::EnvConfig>("", r#"{"start": {"max_tilt_deg": "9"}}"#);
/// assert!(e.unwrap_err().to_string().starts_with("start.max_tilt_deg: invalid type: string"));
/// ```
pub fn from_json<T: serde::de::DeserializeOwned>(root: &str, json: &str) -> Result<T> {
    let named = |path: String, e: &dyn std::fmt::Display| {
        let field = match (root.is_empty(), path.as_str()) {
            (true, "" | ".") => "config".to_string(),
            (false, "" | ".") => root.to_string(),
            (true, p) => p.to_string(),
            (false, p) => format!("{root}.{p}"),
        };
        let why = e.to_string();
        let why = why.split(" at line ").next().unwrap_or(&why).to_string();
        RmpError::Invalid { field, why }
    };
    let mut de = serde_json::Deserializer::from_str(json);
    let value =
        serde_path_to_error::deserialize(&mut de).map_err(|e| named(e.path().to_string(), e.inner()))?;
    de.end().map_err(|e| named(String::new(), &e))?;
    Ok(value)
}

/// A count that must lie in `[min, max]` (an env count, a thread count, substeps).
pub(crate) fn count_in(field: &str, value: u64, min: u64, max: u64) -> Result<()> {
    if (min..=max).contains(&value) {
        Ok(())
    } else {
        Err(RmpError::Invalid { field: field.into(), why: format!("{value} is outside [{min}, {max}]") })
    }
}

/// A vector of `n` default values, allocated fallibly: an [`RmpError::OutOfMemory`]
/// naming `field` instead of an abort when the memory is not there.
pub fn try_vec<T: Clone>(field: &str, n: usize, value: T) -> Result<Vec<T>> {
    let mut v = Vec::new();
    try_reserve(field, &mut v, n)?;
    v.resize(n, value);
    Ok(v)
}

/// Reserve room for `n` more elements of `v`, or an [`RmpError::OutOfMemory`] naming `field`.
pub fn try_reserve<T>(field: &str, v: &mut Vec<T>, n: usize) -> Result<()> {
    v.try_reserve_exact(n).map_err(|_| RmpError::OutOfMemory {
        field: field.into(),
        bytes: n.saturating_mul(std::mem::size_of::<T>()),
    })
}

pub(crate) fn in_range(field: &str, value: f64, min: f64, max: f64) -> Result<()> {
    if value.is_finite() && value >= min && value <= max {
        Ok(())
    } else {
        Err(RmpError::OutOfRange { field: field.into(), value, min, max })
    }
}

/// Symmetric (each `|m_ij − m_ji|` at most 1e-12 of the largest entry) with all
/// eigenvalues strictly positive, every entry at most
/// [`MAX_MATRIX_ENTRY`](crate::bounds::MAX_MATRIX_ENTRY) in magnitude. The test runs on `m` divided by its largest entry, so
/// that no norm or eigenvalue computation overflows, whatever the entries' size.
pub(crate) fn spd(field: &str, m: &nalgebra::Matrix3<f64>) -> Result<()> {
    finite(field, m.iter().copied())?;
    let scale = m.amax();
    if scale == 0.0 {
        return Err(RmpError::NotPositiveDefinite { field: field.into(), why: "zero matrix".into() });
    }
    if scale > crate::bounds::MAX_MATRIX_ENTRY {
        return Err(RmpError::OutOfRange {
            field: field.into(),
            value: scale,
            min: -crate::bounds::MAX_MATRIX_ENTRY,
            max: crate::bounds::MAX_MATRIX_ENTRY,
        });
    }
    let m = m / scale; // entries in [-1, 1]; exact for a power-of-two scale, else to round-off
    if (0..3).any(|i| (0..i).any(|j| (m[(i, j)] - m[(j, i)]).abs() > 1e-12)) {
        return Err(RmpError::NotPositiveDefinite { field: field.into(), why: "not symmetric".into() });
    }
    let min_eig = m.symmetric_eigenvalues().min();
    if min_eig > 0.0 {
        Ok(())
    } else {
        Err(RmpError::NotPositiveDefinite {
            field: field.into(),
            why: format!("smallest eigenvalue {min_eig:.3e}"),
        })
    }
}

pub(crate) fn rotation(field: &str, r: &nalgebra::Matrix3<f64>, tol: f64) -> Result<()> {
    finite(field, r.iter().copied())?;
    if crate::math::is_rotation(r, tol) {
        Ok(())
    } else {
        Err(RmpError::NotRotation {
            field: field.into(),
            orthogonality_error: crate::math::orthogonality_error(r),
            det: r.determinant(),
        })
    }
}
