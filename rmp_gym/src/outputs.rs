//! A batch's outputs as the columns that Python receives: gathered from the core's
//! per-env records in one pass (with the GIL released), then handed to numpy without a
//! further copy (`from_vec` / `into_pyarray` adopt the buffers).

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rmp_core::env::{EnvOutput, OBS_DIM, StepInfo};

/// The columns of `info` (Gymnasium's vector-env convention: one array per key).
pub struct InfoColumns {
    tilt_deg: Vec<f64>,
    lyapunov: Vec<f64>,
    energy: Vec<f64>,
    is_success: Vec<bool>,
    reason: Vec<u8>,
}

impl InfoColumns {
    fn with_capacity(n: usize) -> Self {
        Self {
            tilt_deg: Vec::with_capacity(n),
            lyapunov: Vec::with_capacity(n),
            energy: Vec::with_capacity(n),
            is_success: Vec::with_capacity(n),
            reason: Vec::with_capacity(n),
        }
    }

    #[inline]
    fn push(&mut self, info: &StepInfo) {
        self.tilt_deg.push(info.tilt_deg);
        self.lyapunov.push(info.lyapunov);
        self.energy.push(info.energy);
        self.is_success.push(info.is_success);
        self.reason.push(info.reason as u8);
    }

    /// The info dict.
    pub fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("tilt_deg", PyArray1::from_vec(py, self.tilt_deg))?;
        d.set_item("lyapunov", PyArray1::from_vec(py, self.lyapunov))?;
        d.set_item("energy", PyArray1::from_vec(py, self.energy))?;
        d.set_item("is_success", PyArray1::from_vec(py, self.is_success))?;
        d.set_item("reason", PyArray1::from_vec(py, self.reason))?;
        Ok(d)
    }
}

/// The final observation and info of envs that ended and were reset at this step
/// (`AutoresetMode::SameStep`).
pub struct FinalColumns {
    has_final: Vec<bool>,
    obs: Vec<f32>,
    info: InfoColumns,
}

/// `(obs, reward, terminated, truncated, info)` of a step, or `(obs, info)` of a reset.
pub struct Columns {
    n: usize,
    obs: Vec<f32>,
    reward: Vec<f32>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    info: InfoColumns,
    finals: Option<FinalColumns>,
}

fn obs_array(py: Python<'_>, n: usize, obs: Vec<f32>) -> Bound<'_, PyArray2<f32>> {
    Array2::from_shape_vec((n, OBS_DIM), obs).expect("N × OBS_DIM values").into_pyarray(py)
}

impl Columns {
    /// Gather `outs` in one pass; `finals`: also the final observations and infos.
    pub fn gather(outs: &[EnvOutput], finals: bool) -> Self {
        let n = outs.len();
        let mut c = Self {
            n,
            obs: Vec::with_capacity(n * OBS_DIM),
            reward: Vec::with_capacity(n),
            terminated: Vec::with_capacity(n),
            truncated: Vec::with_capacity(n),
            info: InfoColumns::with_capacity(n),
            finals: finals.then(|| FinalColumns {
                has_final: Vec::with_capacity(n),
                obs: Vec::with_capacity(n * OBS_DIM),
                info: InfoColumns::with_capacity(n),
            }),
        };
        for o in outs {
            c.obs.extend_from_slice(&o.obs);
            c.reward.push(o.reward);
            c.terminated.push(o.terminated);
            c.truncated.push(o.truncated);
            c.info.push(&o.info);
            if let Some(f) = &mut c.finals {
                f.has_final.push(o.has_final);
                f.obs.extend_from_slice(&o.final_obs);
                f.info.push(&o.final_info);
            }
        }
        c
    }

    /// The info dict, with `has_final`, `final_obs` and `final_info` when gathered.
    fn info_dict(
        py: Python<'_>,
        n: usize,
        info: InfoColumns,
        finals: Option<FinalColumns>,
    ) -> PyResult<Bound<'_, PyDict>> {
        let d = info.into_dict(py)?;
        if let Some(f) = finals {
            d.set_item("has_final", PyArray1::from_vec(py, f.has_final))?;
            d.set_item("final_obs", obs_array(py, n, f.obs))?;
            d.set_item("final_info", f.info.into_dict(py)?)?;
        }
        Ok(d)
    }

    /// `(obs, info)`.
    pub fn into_reset(self, py: Python<'_>) -> PyResult<ResetResult<'_>> {
        let info = Self::info_dict(py, self.n, self.info, self.finals)?;
        Ok((obs_array(py, self.n, self.obs), info))
    }

    /// `(obs, reward, terminated, truncated, info)`.
    pub fn into_step(self, py: Python<'_>) -> PyResult<StepResult<'_>> {
        let info = Self::info_dict(py, self.n, self.info, self.finals)?;
        Ok((
            obs_array(py, self.n, self.obs),
            PyArray1::from_vec(py, self.reward),
            PyArray1::from_vec(py, self.terminated),
            PyArray1::from_vec(py, self.truncated),
            info,
        ))
    }
}

/// What `reset` returns.
pub type ResetResult<'py> = (Bound<'py, PyArray2<f32>>, Bound<'py, PyDict>);

/// What `step` returns.
pub type StepResult<'py> = (
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<f32>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyDict>,
);
