//! The one place where core errors and panics become Python exceptions: an
//! [`RmpError`] is a `ValueError` whose message starts with the field it names (a
//! `MemoryError` for [`RmpError::OutOfMemory`], a `KeyboardInterrupt` for
//! [`RmpError::Interrupted`]), and a panic (a bug) is caught and raised as
//! `RuntimeError` instead of crossing into Python.

use pyo3::exceptions::{PyKeyboardInterrupt, PyMemoryError, PyRuntimeError, PyValueError};
use pyo3::{PyErr, Python};
use rmp_core::RmpError;

/// Convert a core error into a Python exception.
pub fn to_py(e: RmpError) -> PyErr {
    match e {
        RmpError::OutOfMemory { .. } => PyMemoryError::new_err(e.to_string()),
        RmpError::Interrupted => PyKeyboardInterrupt::new_err(()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// A `keep_going` callback for the core's interruptible loops, to call with the GIL
/// released: it takes the GIL for a moment and runs Python's signal handlers; a handler
/// that raised (Ctrl-C: `KeyboardInterrupt`) stops the loop, and its exception is kept
/// in `raised` for the caller to return.
pub fn signal_check(raised: &mut Option<PyErr>) -> impl FnMut() -> bool + '_ {
    move || match Python::attach(|py| py.check_signals()) {
        Ok(()) => true,
        Err(e) => {
            *raised = Some(e);
            false
        }
    }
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
