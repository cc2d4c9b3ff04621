//! Conversions between core types and flat arrays, and of the names of models and
//! integrators.
//!
//! A state crosses as 32 float64 values: `ρ, ρ̇, R_L (9, row-major), Ω_L (3),
//! R_PL (9, row-major), Ω_PL (3), s (3), ṡ (3)`. Parameters, gains, targets and
//! configurations cross as typed objects or dicts (`crate::config`).

use crate::errors::invalid;
use nalgebra::{Matrix3, Vector3};
use numpy::{Element, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::PyResult;
use rmp_core::{Integrator, Model, RmpError, State};
use serde::de::DeserializeOwned;

/// Length of the flat state vector.
pub const STATE_LEN: usize = 32;

/// Flatten a state.
pub fn state_to_vec(x: &State) -> [f64; STATE_LEN] {
    let mut v = [0.0; STATE_LEN];
    v[0] = x.rho;
    v[1] = x.rho_dot;
    for i in 0..3 {
        for j in 0..3 {
            v[2 + 3 * i + j] = x.r_l[(i, j)];
            v[14 + 3 * i + j] = x.r_pl[(i, j)];
        }
        v[11 + i] = x.omega_l[i];
        v[23 + i] = x.omega_pl[i];
        v[26 + i] = x.s[i];
        v[29 + i] = x.s_dot[i];
    }
    v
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
    if v.len() != STATE_LEN {
        return Err(invalid("state", format!("expected {STATE_LEN} values, got {}", v.len())));
    }
    let v3 = |i: usize| Vector3::new(v[i], v[i + 1], v[i + 2]);
    Ok(State {
        rho: v[0],
        rho_dot: v[1],
        r_l: Matrix3::from_fn(|i, j| v[2 + 3 * i + j]),
        omega_l: v3(11),
        r_pl: Matrix3::from_fn(|i, j| v[14 + 3 * i + j]),
        omega_pl: v3(23),
        s: v3(26),
        s_dot: v3(29),
    })
}

fn parse<T: DeserializeOwned>(field: &str, json: &str) -> Result<T, RmpError> {
    rmp_core::error::from_json(field, json)
}

/// Parse a model name.
pub fn model(name: Option<&str>) -> Result<Model, RmpError> {
    name.map(|n| parse("model", &format!("\"{n}\""))).transpose().map(Option::unwrap_or_default)
}

/// Parse an integrator name.
pub fn integrator(name: Option<&str>) -> Result<Integrator, RmpError> {
    name.map(|n| parse("integrator", &format!("\"{n}\""))).transpose().map(Option::unwrap_or_default)
}
