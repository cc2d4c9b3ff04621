//! Python bindings of `rmp_core` (module `rmp_gym._rmp_gym`): arrays in, arrays out,
//! configurations as typed objects (`config`) read straight from Python (`pyserde`),
//! errors mapped in one place (`errors`). No physics lives here.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

mod config;
mod convert;
mod env;
mod errors;
mod gate;
mod mlp;
mod mpc;
mod outputs;
mod physics;
mod pyserde;
mod rows;

/// The core's state layout by field name: `{"rho": slice(0, 1), "r_l": slice(2, 11), ...}`
/// (the order of `State::FIELDS`).
fn state_slices(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let slice = py.import("builtins")?.getattr("slice")?; // slice(start, stop), step None
    for f in rmp_core::State::FIELDS {
        let r = f.range();
        d.set_item(f.name, slice.call1((r.start, r.end))?)?;
    }
    Ok(d)
}

/// The shape of each field's values: `{"rho": (), "r_l": (3, 3), "omega_l": (3,), ...}`.
fn state_shapes(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for f in rmp_core::State::FIELDS {
        d.set_item(f.name, PyTuple::new(py, f.kind.shape())?)?;
    }
    Ok(d)
}

/// The compiled core of `rmp_gym`.
#[pymodule]
fn _rmp_gym(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Load numpy's C API now, fallibly: loaded lazily, by the first array a call returns,
    // a KeyboardInterrupt pending at that moment would make the load fail inside
    // rust-numpy, which panics ("Failed to access NumPy array API capsule").
    m.py().import("numpy")?;
    let _ = numpy::PyArray1::<f64>::zeros(m.py(), 0, false);
    m.add_class::<config::PyParams>()?;
    m.add_class::<config::PyGains>()?;
    m.add_class::<config::PyTargets>()?;
    m.add_class::<config::PyEnvConfig>()?;
    m.add_class::<env::PyBatchEnv>()?;
    m.add_class::<physics::Theorem1Expert>()?;
    m.add_class::<mlp::MlpActor>()?;
    m.add_class::<mpc::PyMppi>()?;
    m.add("OBS_DIM", rmp_core::env::OBS_DIM)?;
    m.add("ACT_DIM", rmp_core::env::ACT_DIM)?;
    m.add("STATE_LEN", convert::STATE_LEN)?;
    m.add("STATE_SLICES", state_slices(m.py())?)?;
    m.add("STATE_SHAPES", state_shapes(m.py())?)?;
    m.add("INFO_KEYS", PyTuple::new(m.py(), rmp_core::env::INFO_KEYS)?)?;
    m.add("MAX_ENVS", rmp_core::bounds::MAX_ENVS)?;
    m.add("MAX_THREADS", rmp_core::bounds::MAX_THREADS)?;
    m.add("MAX_SUBSTEPS", rmp_core::bounds::MAX_SUBSTEPS)?;
    m.add("SEGMENT_WORK", rmp_core::env::SEGMENT_WORK)?;
    m.add("MAX_HORIZON", rmp_core::bounds::MAX_HORIZON)?;
    m.add("MAX_SAMPLES", rmp_core::bounds::MAX_SAMPLES)?;
    m.add("MAX_PLAN_STEPS", rmp_core::bounds::MAX_PLAN_STEPS)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(physics::validate_state, m)?)?;
    m.add_function(wrap_pyfunction!(physics::observation_bounds, m)?)?;
    m.add_function(wrap_pyfunction!(physics::paper_initial_state, m)?)?;
    m.add_function(wrap_pyfunction!(physics::derivative, m)?)?;
    m.add_function(wrap_pyfunction!(physics::step, m)?)?;
    m.add_function(wrap_pyfunction!(physics::project_onto_joint, m)?)?;
    m.add_function(wrap_pyfunction!(physics::energy, m)?)?;
    m.add_function(wrap_pyfunction!(physics::power, m)?)?;
    m.add_function(wrap_pyfunction!(physics::lyapunov, m)?)?;
    m.add_function(wrap_pyfunction!(physics::lyapunov_rate, m)?)?;
    m.add_function(wrap_pyfunction!(physics::theorem1, m)?)?;
    m.add_function(wrap_pyfunction!(physics::tilt_deg, m)?)?;
    m.add_function(wrap_pyfunction!(physics::jacobian, m)?)?;
    m.add_function(wrap_pyfunction!(physics::closed_loop, m)?)?;
    m.add_function(wrap_pyfunction!(physics::actions_to_inputs, m)?)?;
    m.add_function(wrap_pyfunction!(physics::com, m)?)?;
    m.add_function(wrap_pyfunction!(physics::centroidal_inertia, m)?)?;
    m.add_function(wrap_pyfunction!(physics::classify_equilibrium, m)?)?;
    m.add_function(wrap_pyfunction!(physics::equilibrium_names, m)?)?;
    m.add_function(wrap_pyfunction!(physics::proposition2_rates, m)?)?;
    Ok(())
}
