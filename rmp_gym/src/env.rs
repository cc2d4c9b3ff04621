//! `BatchEnv`: the core's batched environment, arrays in and fresh arrays out.

use crate::config::{self, PyEnvConfig, PyParams};
use crate::convert;
use crate::errors::{guard, invalid, signal_check};
use crate::gate::Gate;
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
///
/// Calls from several Python threads are serialised: a call made while another thread
/// steps (with the GIL released) waits for it, without the GIL. In a child of `fork`
/// taken while a thread of the parent was inside a call, the env is incomplete, and
/// every call raises a `RuntimeError` that says so (see [`Gate`]).
#[pyclass(name = "BatchEnv", module = "rmp_gym._rmp_gym", frozen)]
pub struct PyBatchEnv {
    gate: Gate,
    inner: std::sync::Mutex<BatchEnv>,
}

impl PyBatchEnv {
    fn wrap(inner: BatchEnv) -> Self {
        Self { gate: Gate::default(), inner: std::sync::Mutex::new(inner) }
    }

    /// Run `f` on the batch, once no other thread is inside a call (see [`Gate`]).
    fn with<T>(&self, py: Python<'_>, f: impl FnOnce(&mut BatchEnv) -> PyResult<T>) -> PyResult<T> {
        let _entered = self.gate.enter(py)?;
        // Never contended: the gate admits one caller. A panic is caught by `guard`
        // before it could poison the mutex, but a poisoned one would still hold a whole
        // batch (every core call changes it all or nothing).
        let mut env = self.inner.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        f(&mut env)
    }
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
        Ok(Self::wrap(inner))
    }

    /// Number of envs.
    #[getter]
    fn num_envs(&self, py: Python<'_>) -> PyResult<usize> {
        self.with(py, |e| Ok(e.num_envs()))
    }

    /// The validated configuration.
    #[getter]
    fn config(&self, py: Python<'_>) -> PyResult<PyEnvConfig> {
        self.with(py, |e| Ok(PyEnvConfig { inner: *e.config() }))
    }

    /// Replace the configuration (an `EnvConfig` or a dict, validated first: an error
    /// changes nothing); running episodes continue under it, so callers reset next.
    fn set_config(&self, py: Python<'_>, config: &Bound<'_, PyAny>) -> PyResult<()> {
        let config = config::arg::<PyEnvConfig>(Some(config))?;
        self.with(py, |e| guard(|| e.set_config(config)))
    }

    /// Worker threads a step may use.
    #[getter]
    fn threads(&self, py: Python<'_>) -> PyResult<usize> {
        self.with(py, |e| Ok(e.threads()))
    }

    #[setter]
    fn set_threads(&self, py: Python<'_>, threads: usize) -> PyResult<()> {
        self.with(py, |e| guard(|| e.set_threads(threads)))
    }

    /// The kernel that integrates a step: `"scalar"`, `"lanes"` or `"lanes_avx2"`
    /// (results do not depend on it; the default is the fastest this CPU runs).
    #[getter]
    fn kernel(&self, py: Python<'_>) -> PyResult<String> {
        self.with(py, |e| Ok(e.kernel().name()))
    }

    #[setter]
    fn set_kernel(&self, py: Python<'_>, kernel: &str) -> PyResult<()> {
        let k = guard(|| Kernel::from_name(kernel))?;
        self.with(py, |e| guard(|| e.set_kernel(k)))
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
        &self,
        py: Python<'py>,
        seeds: Option<Vec<Option<u64>>>,
        mask: Option<PyReadonlyArray1<'py, bool>>,
    ) -> PyResult<ResetResult<'py>> {
        let mask_vec: Option<Vec<bool>> = mask.map(|m| m.as_array().to_vec());
        let columns = self.with(py, |e| {
            guard(|| e.reset(seeds.as_deref(), mask_vec.as_deref()))?;
            guard(|| OutputColumns::gather(e.outputs(), false))
        })?;
        reset_result(py, columns)
    }

    /// Start env `index` from the flat 32-value state (validated).
    fn reset_to_state<'py>(
        &self,
        py: Python<'py>,
        index: usize,
        state: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<ResetResult<'py>> {
        let x = convert::vec_to_state(&convert::values1(&state))?;
        let columns = self.with(py, |e| {
            guard(|| e.reset_to_state(index, &x))?;
            guard(|| OutputColumns::gather(e.outputs(), false))
        })?;
        reset_result(py, columns)
    }

    /// Start env `indices[k]` from row `k` of `states` (`len(indices) × 32`), in that
    /// order, as that many `reset_to_state` calls would, but gathering the outputs once
    /// (O(N) where the calls are O(N²)). Every index and row is checked before any env
    /// changes. Returns `(obs, info)` for all envs.
    fn reset_to_states<'py>(
        &self,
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
        let rows = convert::rows2(&states);
        let columns = self.with(py, |e| {
            let n = e.num_envs();
            let config = e.config();
            let mut starts = Vec::with_capacity(indices.len());
            for (k, (&i, row)) in indices.iter().zip(rows.chunks_exact(convert::STATE_LEN)).enumerate() {
                check_index(&format!("indices[{k}]"), i, n)?;
                let x = convert::vec_to_state(row)?;
                if let Err(err) = x.validate_for(config.model, &config.params) {
                    return Err(invalid(&format!("states[{k}]"), err));
                }
                starts.push((i, x));
            }
            for (i, x) in &starts {
                guard(|| e.reset_to_state(*i, x))?;
            }
            guard(|| OutputColumns::gather(e.outputs(), false))
        })?;
        reset_result(py, columns)
    }

    /// Step every env with its row of `actions` (`N × 7` float32). Returns
    /// `(obs, reward, terminated, truncated, info)`; in same-step mode `info` also
    /// holds `has_final`, `final_obs` and `final_info` (a dict of the same arrays).
    /// Ctrl-C during a long step (more than `SEGMENT_WORK` integrator steps per worker
    /// thread) raises `KeyboardInterrupt` within one segment and leaves every env as it
    /// was before the step.
    fn step<'py>(&self, py: Python<'py>, actions: PyReadonlyArray2<'py, f32>) -> PyResult<StepResult<'py>> {
        // Our own copy, in C order whatever the layout (a Fortran-ordered array is not
        // read in memory order), taken while the GIL is held: once it is released another
        // thread may write into the caller's array, and what the core checked must be
        // what it steps.
        let shape = actions.shape().to_vec();
        let a = convert::rows2(&actions);
        let columns = self.with(py, |inner| {
            if shape != [inner.num_envs(), ACT_DIM] {
                return Err(invalid(
                    "actions",
                    format!("expected shape ({}, {ACT_DIM}), got {shape:?}", inner.num_envs()),
                ));
            }
            let same_step = inner.autoreset() == AutoresetMode::SameStep;
            // Step, and write the columns, with the GIL released; a long step looks for
            // Ctrl-C between its segments and, interrupted, leaves the batch as it was.
            let mut raised = None;
            let stepped = py.detach(|| {
                guard(|| inner.step_columns_interruptible(&a, same_step, &mut signal_check(&mut raised)))
            });
            match (stepped, raised) {
                (_, Some(e)) => Err(e),
                (r, None) => r,
            }
        })?;
        step_result(py, columns)
    }

    /// The current states, `N × 32` float64 (see `physics` for the layout).
    fn states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (n, v) = self.with(py, |e| {
            let n = e.num_envs();
            let mut v = Vec::new();
            guard(|| rmp_core::error::try_reserve("num_envs", &mut v, n * convert::STATE_LEN))?;
            for i in 0..n {
                v.extend_from_slice(&convert::state_to_vec(e.state(i)));
            }
            Ok((n, v))
        })?;
        Ok(Array2::from_shape_vec((n, convert::STATE_LEN), v).expect("shape matches").into_pyarray(py))
    }

    /// The current state of env `index`, 32 float64 values: row `index` of `states()`,
    /// without copying the other envs' states.
    fn state<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let v = self.with(py, |e| {
            let i = check_index("index", index, e.num_envs())?;
            Ok(convert::state_to_vec(e.state(i)))
        })?;
        Ok(PyArray1::from_slice(py, &v))
    }

    /// Control steps taken in each env's current episode.
    fn episode_steps<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<u64>>> {
        let v = self.with(py, |e| Ok((0..e.num_envs()).map(|i| e.episode_steps(i)).collect()))?;
        Ok(PyArray1::from_vec(py, v))
    }

    /// The physical parameters of env `index`'s current episode.
    fn episode_params(&self, py: Python<'_>, index: usize) -> PyResult<PyParams> {
        self.with(py, |e| {
            let i = check_index("index", index, e.num_envs())?;
            Ok(PyParams { inner: e.episode_params(i) })
        })
    }

    /// The whole batch (configuration, states, generators, counters) as JSON (what
    /// pickling an env keeps).
    fn snapshot(&self, py: Python<'_>) -> PyResult<String> {
        self.with(py, |e| Ok(e.snapshot()))
    }

    /// Rebuild a batch from `snapshot()`.
    #[staticmethod]
    fn from_snapshot(json: &str) -> PyResult<Self> {
        Ok(Self::wrap(guard(|| BatchEnv::from_snapshot(json))?))
    }

    /// Names of the termination reasons, indexed by the codes in `info["reason"]`.
    #[staticmethod]
    fn reason_names() -> Vec<&'static str> {
        Termination::NAMES.to_vec()
    }
}
