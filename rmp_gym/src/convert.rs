//! Conversions between core types and flat arrays, and of the names of models and
//! integrators.
//!
//! A state crosses as its 32 float64 values in the core's layout (`State::FIELDS`:
//! `ρ, ρ̇, R_L (9, row-major), Ω_L (3), R_PL (9, row-major), Ω_PL (3), s (3), ṡ (3)`),
//! which Python reads by name through `STATE_SLICES`. Parameters, gains, targets and
//! configurations cross as typed objects or dicts (`crate::config`).

use crate::errors::invalid;
use numpy::{Element, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::PyResult;
use rmp_core::names::from_name;
use rmp_core::{Integrator, Model, RmpError, State};

/// Length of the flat state vector.
pub const STATE_LEN: usize = State::LEN;

/// Flatten a state (the core's layout, [`State::to_array`]).
pub fn state_to_vec(x: &State) -> [f64; STATE_LEN] {
    x.to_array()
}

/// The values of a 1-D array in index order, whatever its strides (a copy, taken while
/// the GIL is held).
pub fn values1<T: Element + Copy>(a: &PyReadonlyArray1<'_, T>) -> Vec<T> {
    match a.as_slice() {
        Ok(s) => s.to_vec(),
        Err(_) => a.as_array().iter().copied().collect(),
    }
}

/// The rows of a 2-D array, row after row (C order), whatever its memory layout: a
/// Fortran-ordered or strided array is read by index, never in memory order. A copy,
/// taken while the GIL is held, so that no other thread can change it afterwards.
pub fn rows2<T: Element + Copy>(a: &PyReadonlyArray2<'_, T>) -> Vec<T> {
    match a.as_slice() {
        Ok(s) if a.is_c_contiguous() => s.to_vec(),
        _ => a.as_array().iter().copied().collect(),
    }
}

/// Unflatten a state (not validated).
pub fn vec_to_state(v: &[f64]) -> PyResult<State> {
    let a: &[f64; STATE_LEN] = v
        .try_into()
        .map_err(|_| invalid("state", format!("expected {STATE_LEN} values, got {}", v.len())))?;
    Ok(State::from_array(a))
}

/// Parse a model name (`rmp_core::names`: serde's names).
pub fn model(name: Option<&str>) -> Result<Model, RmpError> {
    name.map(|n| from_name("model", n)).transpose().map(Option::unwrap_or_default)
}

/// Parse an integrator name.
pub fn integrator(name: Option<&str>) -> Result<Integrator, RmpError> {
    name.map(|n| from_name("integrator", n)).transpose().map(Option::unwrap_or_default)
}
