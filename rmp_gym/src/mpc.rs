//! `Mppi`: the core's MPPI planners (`rmp_core::mpc`), observations in and actions out.

use crate::config::{self, PyEnvConfig, typed_to_dict};
use crate::convert;
use crate::errors::{guard, invalid, signal_check};
use crate::gate::Gate;
use crate::pyserde;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use rmp_core::env::{ACT_DIM, Kernel, OBS_DIM};
use rmp_core::mpc::{Feedback, Mppi, MppiSettings, TANGENT_DIM, TerminalCost};

/// MPPI planners for `N` envs of one task (see `rmp_core::mpc`). Calls from several
/// Python threads wait for each other, as the env's do ([`Gate`]).
#[pyclass(name = "Mppi", module = "rmp_gym._rmp_gym", frozen)]
pub struct PyMppi {
    gate: Gate,
    inner: std::sync::Mutex<Mppi>,
}

impl PyMppi {
    fn with<T>(&self, py: Python<'_>, f: impl FnOnce(&mut Mppi) -> PyResult<T>) -> PyResult<T> {
        let _entered = self.gate.enter(py)?;
        let mut m = self.inner.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        f(&mut m)
    }
}

#[pymethods]
impl PyMppi {
    /// Planners for `num_envs` envs of the task `config` (an `EnvConfig` or a dict;
    /// `None`: the default task), env `i` seeded with `seed + i`; `settings`: a dict of
    /// `MppiSettings` fields (missing ones: the defaults); `terminal`: the `20 × 20`
    /// matrix of a quadratic cost-to-go, or `None`; `feedback`: `(G, b)`, the `7 × 20` gain
    /// and the 7 offsets of an affine law in action units that the sequences are added
    /// to, or `None`.
    #[new]
    #[pyo3(signature = (config=None, settings=None, num_envs=1, seed=0, threads=1, terminal=None, feedback=None))]
    #[allow(clippy::too_many_arguments)] // Python keywords
    fn new(
        config: Option<&Bound<'_, PyAny>>,
        settings: Option<&Bound<'_, PyAny>>,
        num_envs: usize,
        seed: u64,
        threads: usize,
        terminal: Option<PyReadonlyArray2<'_, f64>>,
        feedback: Option<(PyReadonlyArray2<'_, f64>, PyReadonlyArray1<'_, f64>)>,
    ) -> PyResult<Self> {
        let config = config::arg::<PyEnvConfig>(config)?;
        let settings: MppiSettings = match settings {
            Some(s) if !s.is_none() => pyserde::from_py("settings", s, typed_to_dict)?,
            _ => MppiSettings::default(),
        };
        let terminal = match terminal {
            Some(m) => {
                if m.shape() != [TANGENT_DIM, TANGENT_DIM] {
                    return Err(invalid(
                        "terminal",
                        format!("expected shape ({TANGENT_DIM}, {TANGENT_DIM}), got {:?}", m.shape()),
                    ));
                }
                Some(guard(|| TerminalCost::new(&convert::rows2(&m)))?)
            }
            None => None,
        };
        let feedback = match feedback {
            Some((g, b)) => {
                if g.shape() != [ACT_DIM, TANGENT_DIM] || b.len() != ACT_DIM {
                    return Err(invalid(
                        "feedback",
                        format!(
                            "expected a ({ACT_DIM}, {TANGENT_DIM}) gain and {ACT_DIM} offsets, got {:?} and {}",
                            g.shape(),
                            b.len()
                        ),
                    ));
                }
                let bias: [f64; ACT_DIM] = std::array::from_fn(|j| b.as_array()[j]);
                Some(guard(|| Feedback::new(&convert::rows2(&g), &bias))?)
            }
            None => None,
        };
        let mut inner = guard(|| Mppi::new(config, settings, num_envs, seed, threads))?;
        inner.set_terminal(terminal);
        inner.set_feedback(feedback);
        Ok(Self { gate: Gate::default(), inner: std::sync::Mutex::new(inner) })
    }

    /// Number of envs planned for.
    #[getter]
    fn num_envs(&self, py: Python<'_>) -> PyResult<usize> {
        self.with(py, |m| Ok(m.num_envs()))
    }

    /// Worker threads that share one env's samples, or the envs.
    #[getter]
    fn threads(&self, py: Python<'_>) -> PyResult<usize> {
        self.with(py, |m| Ok(m.threads()))
    }

    /// The settings, as a dict.
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = self.with(py, |m| Ok(*m.settings()))?;
        pyserde::to_py(py, &s)
    }

    /// The kernel of the rollouts.
    #[getter]
    fn kernel(&self, py: Python<'_>) -> PyResult<String> {
        self.with(py, |m| Ok(m.kernel().name()))
    }

    #[setter]
    fn set_kernel(&self, py: Python<'_>, name: &str) -> PyResult<()> {
        let kernel = guard(|| Kernel::from_name(name))?;
        self.with(py, |m| guard(|| m.set_kernel(kernel)))
    }

    /// The mean sequence of env `index` (`H × 7` float32).
    fn mean<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let (h, v) = self.with(py, |m| {
            if index >= m.num_envs() {
                return Err(invalid("index", format!("{index} is outside [0, {}]", m.num_envs() - 1)));
            }
            let mean = m.mean(index);
            Ok((mean.len(), mean.iter().flatten().copied().collect::<Vec<f32>>()))
        })?;
        Ok(Array2::from_shape_vec((h, ACT_DIM), v).expect("shape").into_pyarray(py))
    }

    /// Begin new episodes where `mask` holds (all if `None`): zero mean sequences, no
    /// previous action; `seeds` (one `int` or `None` per env) reseeds generators.
    #[pyo3(signature = (seeds=None, mask=None))]
    fn reset(
        &self,
        py: Python<'_>,
        seeds: Option<Vec<Option<u64>>>,
        mask: Option<PyReadonlyArray1<'_, bool>>,
    ) -> PyResult<()> {
        let mask: Option<Vec<bool>> = mask.map(|m| m.as_array().to_vec());
        self.with(py, |m| guard(|| m.reset(seeds.as_deref(), mask.as_deref())))
    }

    /// One control step: the actions (`N × 7` float32) planned from observations
    /// (`N × 32` float32, finite), with the GIL released; Ctrl-C stops it, leaving the
    /// planners as they were.
    fn plan<'py>(
        &self,
        py: Python<'py>,
        obs: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let shape = obs.shape();
        let o = convert::rows2(&obs);
        let n = self.with(py, |m| {
            if shape != [m.num_envs(), OBS_DIM] {
                return Err(invalid(
                    "obs",
                    format!("expected shape ({}, {OBS_DIM}), got {shape:?}", m.num_envs()),
                ));
            }
            Ok(m.num_envs())
        })?;
        let mut out = vec![0f32; n * ACT_DIM];
        self.with(py, |m| {
            let mut raised = None;
            let planned =
                py.detach(|| guard(|| m.plan_observations(&o, &mut out, &mut signal_check(&mut raised))));
            match (planned, raised) {
                (_, Some(e)) => Err(e),
                (r, None) => r,
            }
        })?;
        Ok(Array2::from_shape_vec((n, ACT_DIM), out).expect("shape").into_pyarray(py))
    }
}
