//! `BatchEnv`: the core's batched environment, arrays in and fresh arrays out.

use crate::config::{self, PyEnvConfig, PyParams};
use crate::convert;
use crate::errors::{guard, invalid};
use crate::outputs::{ResetResult, StepResult, reset_result, step_result};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use rmp_core::env::{ACT_DIM, AutoresetMode, BatchEnv, Kernel, OutputColumns, Termination};

/// `index` as the index of one of `n` envs (`ValueError` naming `field` otherwise).
fn check_index(field: &str, index: usize, n: usize) -> PyResult<usize> {
    if index >= n {
        return Err(invalid(field, format!("{index} is outside [0, {}]", n.saturating_sub(1))));
    }
    Ok(index)
}

fn parse_mode(mode: &str) -> PyResult<AutoresetMode> {
    guard(|| rmp_core::names::from_name("autoreset_mode", mode))
}

/// `N` RMPs reset and stepped together (see `rmp_core::env::BatchEnv`).
#[pyclass(name = "BatchEnv", module = "rmp_gym._rmp_gym")]
pub struct PyBatchEnv {
    inner: BatchEnv,
}

#[pymethods]
impl PyBatchEnv {
    /// Create `num_envs` envs from a configuration (an `EnvConfig` or a dict; `None`:
    /// the default task); env `i` is seeded with `seed + i` and reset.
    #[new]
    #[pyo3(signature = (config=None, num_envs=1, seed=0, autoreset_mode="next_step", threads=1))]
    fn new(
        config: Option<&Bound<'_, PyAny>>,
        num_envs: usize,
        seed: u64,
        autoreset_mode: &str,
        threads: usize,
    ) -> PyResult<Self> {
        let mode = parse_mode(autoreset_mode)?;
        let config = config::arg::<PyEnvConfig>(config)?;
        let inner = guard(|| BatchEnv::new(config, num_envs, seed, mode, threads))?;
        Ok(Self { inner })
    }

    /// Number of envs.
    #[getter]
    fn num_envs(&self) -> usize {
        self.inner.num_envs()
    }

    /// The validated configuration.
    #[getter]
    fn config(&self) -> PyEnvConfig {
        PyEnvConfig { inner: *self.inner.config() }
    }

    /// Replace the configuration (an `EnvConfig` or a dict, validated first: an error
    /// changes nothing); running episodes continue under it, so callers reset next.
    fn set_config(&mut self, config: &Bound<'_, PyAny>) -> PyResult<()> {
        let config = config::arg::<PyEnvConfig>(Some(config))?;
        guard(|| self.inner.set_config(config))
    }

    /// Worker threads a step may use.
    #[getter]
    fn threads(&self) -> usize {
        self.inner.threads()
    }

    #[setter]
    fn set_threads(&mut self, threads: usize) -> PyResult<()> {
        guard(|| self.inner.set_threads(threads))
    }

    /// The kernel that integrates a step: `"scalar"`, `"lanes"` or `"lanes_avx2"`
    /// (results do not depend on it; the default is the fastest this CPU runs).
    #[getter]
    fn kernel(&self) -> String {
        self.inner.kernel().name()
    }

    #[setter]
    fn set_kernel(&mut self, kernel: &str) -> PyResult<()> {
        let k = guard(|| Kernel::from_name(kernel))?;
        guard(|| self.inner.set_kernel(k))
    }

    /// The kernels this CPU runs, from the slowest.
    #[staticmethod]
    fn supported_kernels() -> Vec<String> {
        Kernel::supported().map(Kernel::name).collect()
    }

    /// Reset the envs selected by `mask` (all when `None`), reseeding env `i` with
    /// `seeds[i]` where given. Returns `(obs, info)` for all envs.
    #[pyo3(signature = (seeds=None, mask=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Option<Vec<Option<u64>>>,
        mask: Option<PyReadonlyArray1<'py, bool>>,
    ) -> PyResult<ResetResult<'py>> {
        let mask_vec: Option<Vec<bool>> = mask.map(|m| m.as_array().to_vec());
        guard(|| self.inner.reset(seeds.as_deref(), mask_vec.as_deref()))?;
        reset_result(py, guard(|| OutputColumns::gather(self.inner.outputs(), false))?)
    }

    /// Start env `index` from the flat 32-value state (validated).
    fn reset_to_state<'py>(
        &mut self,
        py: Python<'py>,
        index: usize,
        state: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<ResetResult<'py>> {
        let x = convert::vec_to_state(&convert::values1(&state))?;
        guard(|| self.inner.reset_to_state(index, &x))?;
        reset_result(py, guard(|| OutputColumns::gather(self.inner.outputs(), false))?)
    }

    /// Start env `indices[k]` from row `k` of `states` (`len(indices) × 32`), in that
    /// order, as that many `reset_to_state` calls would, but gathering the outputs once
    /// (O(N) where the calls are O(N²)). Every index and row is checked before any env
    /// changes. Returns `(obs, info)` for all envs.
    fn reset_to_states<'py>(
        &mut self,
        py: Python<'py>,
        indices: Vec<usize>,
        states: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<ResetResult<'py>> {
        let shape = states.shape();
        if shape != [indices.len(), convert::STATE_LEN] {
            return Err(invalid(
                "states",
                format!("expected shape ({}, {}), got {shape:?}", indices.len(), convert::STATE_LEN),
            ));
        }
        let n = self.inner.num_envs();
        let rows = convert::rows2(&states);
        let config = self.inner.config();
        let mut starts = Vec::with_capacity(indices.len());
        for (k, (&i, row)) in indices.iter().zip(rows.chunks_exact(convert::STATE_LEN)).enumerate() {
            check_index(&format!("indices[{k}]"), i, n)?;
            let x = convert::vec_to_state(row)?;
            if let Err(e) = x.validate_for(config.model, &config.params) {
                return Err(invalid(&format!("states[{k}]"), e));
            }
            starts.push((i, x));
        }
        for (i, x) in &starts {
            guard(|| self.inner.reset_to_state(*i, x))?;
        }
        reset_result(py, guard(|| OutputColumns::gather(self.inner.outputs(), false))?)
    }

    /// Step every env with its row of `actions` (`N × 7` float32). Returns
    /// `(obs, reward, terminated, truncated, info)`; in same-step mode `info` also
    /// holds `has_final`, `final_obs` and `final_info` (a dict of the same arrays).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<StepResult<'py>> {
        let shape = actions.shape();
        if shape != [self.inner.num_envs(), ACT_DIM] {
            return Err(invalid(
                "actions",
                format!("expected shape ({}, {ACT_DIM}), got {shape:?}", self.inner.num_envs()),
            ));
        }
        // Our own copy, in C order whatever the layout (a Fortran-ordered array is not
        // read in memory order), taken while the GIL is held: once it is released another
        // thread may write into the caller's array, and what the core checked must be
        // what it steps.
        let a = convert::rows2(&actions);
        let inner = &mut self.inner;
        let same_step = inner.autoreset() == AutoresetMode::SameStep;
        // Step, and write the columns, with the GIL released.
        let columns = py.detach(|| guard(|| inner.step_columns(&a, same_step)))?;
        step_result(py, columns)
    }

    /// The current states, `N × 32` float64 (see `physics` for the layout).
    fn states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.inner.num_envs();
        let mut v = Vec::new();
        guard(|| rmp_core::error::try_reserve("num_envs", &mut v, n * convert::STATE_LEN))?;
        for i in 0..n {
            v.extend_from_slice(&convert::state_to_vec(self.inner.state(i)));
        }
        Ok(Array2::from_shape_vec((n, convert::STATE_LEN), v).expect("shape matches").into_pyarray(py))
    }

    /// The current state of env `index`, 32 float64 values: row `index` of `states()`,
    /// without copying the other envs' states.
    fn state<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let i = check_index("index", index, self.inner.num_envs())?;
        Ok(PyArray1::from_slice(py, &convert::state_to_vec(self.inner.state(i))))
    }

    /// Control steps taken in each env's current episode.
    fn episode_steps<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        PyArray1::from_vec(py, (0..self.inner.num_envs()).map(|i| self.inner.episode_steps(i)).collect())
    }

    /// The physical parameters of env `index`'s current episode.
    fn episode_params(&self, index: usize) -> PyResult<PyParams> {
        let i = check_index("index", index, self.inner.num_envs())?;
        Ok(PyParams { inner: self.inner.episode_params(i) })
    }

    /// The whole batch (configuration, states, generators, counters) as JSON (what
    /// pickling an env keeps).
    fn snapshot(&self) -> String {
        self.inner.snapshot()
    }

    /// Rebuild a batch from `snapshot()`.
    #[staticmethod]
    fn from_snapshot(json: &str) -> PyResult<Self> {
        Ok(Self { inner: guard(|| BatchEnv::from_snapshot(json))? })
    }

    /// Names of the termination reasons, indexed by the codes in `info["reason"]`.
    #[staticmethod]
    fn reason_names() -> Vec<&'static str> {
        Termination::NAMES.to_vec()
    }
}
