//! A batch's outputs handed to Python: the core's columns ([`OutputColumns`], written by
//! the threads that stepped the envs) become numpy arrays without a further copy
//! (`from_vec` / `into_pyarray` adopt the buffers).

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rmp_core::env::{Column, FinalColumns, InfoColumns, OBS_DIM, OutputColumns, RewardTerms};

/// What `reset` returns: `(obs, info)`.
pub type ResetResult<'py> = (Bound<'py, PyArray2<f32>>, Bound<'py, PyDict>);

/// What `step` returns: `(obs, reward, terminated, truncated, info)`.
pub type StepResult<'py> = (
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<f32>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyDict>,
);

fn obs_array(py: Python<'_>, obs: Vec<f32>) -> Bound<'_, PyArray2<f32>> {
    let n = obs.len() / OBS_DIM;
    Array2::from_shape_vec((n, OBS_DIM), obs).expect("N × OBS_DIM values").into_pyarray(py)
}

/// The info dict (Gymnasium's vector-env convention: one array per key), keys in the
/// order of `INFO_KEYS`, then `reward_terms`.
fn info_dict(py: Python<'_>, info: InfoColumns) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let (columns, reward_terms) = info.into_columns();
    for (key, column) in columns {
        match column {
            Column::F64(v) => d.set_item(key, PyArray1::from_vec(py, v))?,
            Column::Bool(v) => d.set_item(key, PyArray1::from_vec(py, v))?,
            Column::U8(v) => d.set_item(key, PyArray1::from_vec(py, v))?,
        }
    }
    let terms = PyDict::new(py);
    for (name, column) in RewardTerms::NAMES.into_iter().zip(reward_terms) {
        terms.set_item(name, PyArray1::from_vec(py, column))?;
    }
    d.set_item("reward_terms", terms)?;
    Ok(d)
}

/// The info dict, with `has_final`, `final_obs` and `final_info` when present.
fn full_info(py: Python<'_>, info: InfoColumns, finals: Option<FinalColumns>) -> PyResult<Bound<'_, PyDict>> {
    let d = info_dict(py, info)?;
    if let Some(f) = finals {
        d.set_item("has_final", PyArray1::from_vec(py, f.has_final))?;
        d.set_item("final_obs", obs_array(py, f.obs))?;
        d.set_item("final_info", info_dict(py, f.info)?)?;
    }
    Ok(d)
}

/// `(obs, info)` of a reset.
pub fn reset_result(py: Python<'_>, c: OutputColumns) -> PyResult<ResetResult<'_>> {
    let info = full_info(py, c.info, c.finals)?;
    Ok((obs_array(py, c.obs), info))
}

/// `(obs, reward, terminated, truncated, info)` of a step.
pub fn step_result(py: Python<'_>, c: OutputColumns) -> PyResult<StepResult<'_>> {
    let info = full_info(py, c.info, c.finals)?;
    Ok((
        obs_array(py, c.obs),
        PyArray1::from_vec(py, c.reward),
        PyArray1::from_vec(py, c.terminated),
        PyArray1::from_vec(py, c.truncated),
        info,
    ))
}
