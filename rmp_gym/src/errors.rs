//! The one place where core errors and panics become Python exceptions: every
//! [`RmpError`] is a `ValueError` whose message starts with the field it names, and a
//! panic (a bug) is caught and raised as `RuntimeError` instead of crossing into Python.

use pyo3::PyErr;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use rmp_core::RmpError;

/// Convert a core error into a Python `ValueError`.
pub fn to_py(e: RmpError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Run `f`, turning a core error into `ValueError` and a panic into `RuntimeError`.
pub fn guard<T>(f: impl FnOnce() -> Result<T, RmpError>) -> Result<T, PyErr> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r.map_err(to_py),
        Err(p) => {
            let msg = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(PyRuntimeError::new_err(format!("internal error in rmp_core (please report): {msg}")))
        }
    }
}

/// A `ValueError` for a field, from the bindings' own checks.
pub fn invalid(field: &str, why: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{field}: {why}"))
}
