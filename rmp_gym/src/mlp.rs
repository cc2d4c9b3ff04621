//! `MlpActor`: a learned policy's actor evaluated by `rmp_core::control::mlp` (f64, one
//! fixed order: the same actions on every run, whatever the batch and the threads).

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use rmp_core::control::mlp::{Activation, Dense, Mlp};

use crate::convert;
use crate::errors::{guard, invalid};

/// A chain of dense layers `(weight, bias, activation)`, then `tanh` if `squash`.
#[pyclass(name = "MlpActor", module = "rmp_gym._rmp_gym", frozen)]
pub struct MlpActor {
    mlp: Mlp,
}

#[pymethods]
impl MlpActor {
    /// `layers`: `(weight (units × inputs) float64, bias (units,) float64, activation)`
    /// tuples in order, the activation a torch module name or `None`.
    #[new]
    #[pyo3(signature = (layers, squash=false))]
    fn new(
        layers: Vec<(PyReadonlyArray2<'_, f64>, PyReadonlyArray1<'_, f64>, Option<String>)>,
        squash: bool,
    ) -> PyResult<Self> {
        let mut dense = Vec::with_capacity(layers.len());
        for (i, (w, b, act)) in layers.iter().enumerate() {
            let field = |f: &str| format!("layers[{i}].{f}");
            let [units, inputs] = [w.shape()[0], w.shape()[1]];
            if b.len() != units {
                return Err(invalid(&field("bias"), format!("{} entries for {units} units", b.len())));
            }
            let activation =
                Activation::from_name(act.as_deref()).map_err(|e| invalid(&field("activation"), e))?;
            let bias = b.as_array().iter().copied().collect();
            let layer = Dense::new(convert::rows2(w), bias, inputs, activation)
                .map_err(|e| invalid(&field("weight"), e))?;
            dense.push(layer);
        }
        Ok(Self { mlp: guard(|| Mlp::new(dense, squash))? })
    }

    /// Number of inputs (the observation's length).
    #[getter]
    fn inputs(&self) -> usize {
        self.mlp.inputs()
    }

    /// Number of outputs (the action's length).
    #[getter]
    fn outputs(&self) -> usize {
        self.mlp.outputs()
    }

    /// Actions (`N × outputs` float32, clipped to `[-1, 1]`) for observations
    /// (`N × inputs` float32, finite).
    fn actions<'py>(
        &self,
        py: Python<'py>,
        obs: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let (n, ni, no) = (obs.shape()[0], self.mlp.inputs(), self.mlp.outputs());
        if obs.shape()[1] != ni {
            return Err(invalid("obs", format!("expected shape (N, {ni}), got {:?}", obs.shape())));
        }
        let o = convert::rows2(&obs);
        if let Some(k) = o.iter().position(|v| !v.is_finite()) {
            return Err(invalid("obs", format!("non-finite value at row {}, component {}", k / ni, k % ni)));
        }
        let mut out = vec![0f32; n * no];
        py.detach(|| {
            guard(|| {
                self.mlp.actions(&o, &mut out);
                Ok(())
            })
        })?;
        Ok(Array2::from_shape_vec((n, no), out).expect("shape").into_pyarray(py))
    }
}
