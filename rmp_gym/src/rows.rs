//! One state or a batch, the same entry: every physics function takes a state `(32,)` or
//! states `(N, 32)` (and an input `(7,)`, held for every state, or `(N, 7)`), checks each
//! row as it would check one state (a batch's error names the row, `state[i]: ...`), and
//! answers with its per-state shape, or `(N, ...)` for a batch.

use crate::convert::STATE_LEN;
use crate::errors::invalid;
use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{IntoPyArray, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyFloat;
use rmp_core::{Input, State};

/// Rows between two looks for Ctrl-C in a long batch.
const SIGNAL_EVERY: usize = 1024;

/// The values of an array in C order (a copy, whatever its memory layout, taken while
/// the GIL is held).
fn c_order(a: &PyReadonlyArrayDyn<'_, f64>) -> Vec<f64> {
    match a.as_slice() {
        Ok(s) if a.is_c_contiguous() => s.to_vec(),
        _ => a.as_array().iter().copied().collect(),
    }
}

/// The states of a call: one, or a batch of `n`.
pub struct States {
    values: Vec<f64>,
    /// How many states.
    pub n: usize,
    /// Whether they came as `(N, 32)` (the answer is then batched too).
    pub batched: bool,
}

/// Read `(32,)` or `(N, 32)` float64 states (a copy, in C order, whatever the layout).
pub fn states(a: &PyReadonlyArrayDyn<'_, f64>) -> PyResult<States> {
    let (n, batched) = match *a.shape() {
        [STATE_LEN] => (1, false),
        [n, STATE_LEN] => (n, true),
        ref s => return Err(invalid("state", format!("expected shape (32,) or (N, 32), got {s:?}"))),
    };
    if n > rmp_core::bounds::MAX_ENVS {
        return Err(invalid("state", format!("{n} states exceed {}", rmp_core::bounds::MAX_ENVS)));
    }
    let values = c_order(a);
    Ok(States { values, n, batched })
}

impl States {
    /// State `i` (unflattened, not validated).
    pub fn get(&self, i: usize) -> State {
        let row: &[f64; STATE_LEN] = self.values[i * STATE_LEN..][..STATE_LEN].try_into().expect("a row");
        State::from_array(row)
    }

    /// `f(i, state_i)` for every state, its `k` values each after the other; a batch's
    /// error names the row (`state[i]: ...`, the same exception type).
    pub fn map(
        &self,
        py: Python<'_>,
        k: usize,
        mut f: impl FnMut(usize, &State) -> PyResult<Vec<f64>>,
    ) -> PyResult<Vec<f64>> {
        let mut out = Vec::new();
        crate::errors::guard(|| rmp_core::error::try_reserve("state", &mut out, self.n.saturating_mul(k)))?;
        for i in 0..self.n {
            if i > 0 && i % SIGNAL_EVERY == 0 {
                py.check_signals()?;
            }
            let row = f(i, &self.get(i)).map_err(|e| self.name_row(py, i, e))?;
            debug_assert_eq!(row.len(), k);
            out.extend_from_slice(&row);
        }
        Ok(out)
    }

    /// An error of row `i`, named by its row in a batch (a single state's as it is).
    pub fn name_row(&self, py: Python<'_>, i: usize, e: PyErr) -> PyErr {
        if !self.batched {
            return e;
        }
        let kind = e.get_type(py);
        let message = format!("state[{i}]: {}", e.value(py));
        PyErr::from_type(kind, message)
    }

    /// Columns `cols` of `values` (`k` per state) as an array of the per-state `shape`,
    /// `(N, *shape)` for a batch; a single state's scalar as a Python float.
    pub fn answer<'py>(
        &self,
        py: Python<'py>,
        values: &[f64],
        k: usize,
        cols: std::ops::Range<usize>,
        shape: &[usize],
    ) -> PyResult<Bound<'py, PyAny>> {
        let picked: Vec<f64> = if cols == (0..k) {
            values.to_vec()
        } else {
            values.chunks_exact(k).flat_map(|r| &r[cols.clone()]).copied().collect()
        };
        if !self.batched && shape.is_empty() {
            return Ok(PyFloat::new(py, picked[0]).into_any());
        }
        let dims: Vec<usize> = if self.batched {
            std::iter::once(self.n).chain(shape.iter().copied()).collect()
        } else {
            shape.to_vec()
        };
        let array = ArrayD::from_shape_vec(IxDyn(&dims), picked).expect("the values fill the shape");
        Ok(array.into_pyarray(py).into_any())
    }
}

/// The inputs of a call: `(7,)` held for every state, or `(N, 7)`, one per state.
pub struct Inputs {
    values: Vec<f64>,
    per_state: bool,
}

/// Read the inputs of `states` (shape checked against them; values checked per row).
pub fn inputs(a: &PyReadonlyArrayDyn<'_, f64>, states: &States) -> PyResult<Inputs> {
    let per_state = match *a.shape() {
        [7] => false,
        [n, 7] if states.batched && n == states.n => true,
        ref s => {
            let want = if states.batched { format!("(7,) or ({}, 7)", states.n) } else { "(7,)".into() };
            return Err(invalid("input", format!("expected shape {want}, got {s:?}")));
        }
    };
    let values = c_order(a);
    Ok(Inputs { values, per_state })
}

impl Inputs {
    /// The input of state `i`, checked: finite, each within `MAX_INPUT`.
    pub fn get(&self, i: usize) -> PyResult<Input> {
        let at = if self.per_state { i * 7 } else { 0 };
        let a: [f64; 7] = self.values[at..at + 7].try_into().expect("7 values");
        if a.iter().any(|v| !v.is_finite()) {
            return Err(invalid("input", "contains a non-finite value"));
        }
        let max = rmp_core::bounds::MAX_INPUT;
        if let Some(j) = a.iter().position(|v| v.abs() > max) {
            return Err(invalid(&format!("input[{j}]"), format!("{} is outside [-{max:e}, {max:e}]", a[j])));
        }
        Ok(Input::from_array(&a))
    }
}
