//! The model for control research: wrappers of `rmp_core` functions on flat arrays
//! (state: 32 × f64, input: `[f_L, τ_L1..3, u_s1..3]`), each taking one state `(32,)` or
//! a batch `(N, 32)` ([`crate::rows`]).

use crate::config::{self, PyEnvConfig, PyGains, PyParams, PyTargets};
use crate::convert::{self, STATE_LEN, state_to_vec, vec_to_state};
use crate::errors::{guard, invalid, signal_check};
use crate::rows;
use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArrayDyn,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rmp_core::env::{ACT_DIM, OBS_DIM, expert_actions as core_expert, observation_bounds as core_bounds};
use rmp_core::scenario::{ScenarioConfig, run_closed_loop_interruptible};
use rmp_core::{State, analysis, derivative as core_derivative};

/// Two 1-D arrays.
type Arrays1<'py, T> = (Bound<'py, PyArray1<T>>, Bound<'py, PyArray1<T>>);

fn state_arg(state: &PyReadonlyArray1<'_, f64>) -> PyResult<State> {
    vec_to_state(&convert::values1(state))
}

fn checked_state_for(
    state: &PyReadonlyArray1<'_, f64>,
    params: &rmp_core::Params,
    model: rmp_core::Model,
) -> PyResult<State> {
    let x = state_arg(state)?;
    guard(|| x.validate_for(model, params))?;
    Ok(x)
}

/// One row's check: its structure, the limits of `params` and the joints of `model`
/// (`Model::Full`: the limits alone).
fn checked(x: &State, params: &rmp_core::Params, model: rmp_core::Model) -> PyResult<()> {
    guard(|| x.validate_for(model, params))
}

/// A scalar result, finite or a `ValueError` naming the state it came from.
fn finite(what: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid("state", format!("its {what} is {v} (its rates are too large for a finite value)")))
    }
}

/// Targets (typed or a dict) checked against the limits of `p`.
fn targets_for(targets: Option<&Bound<'_, PyAny>>, p: &rmp_core::Params) -> PyResult<rmp_core::Targets> {
    let t = config::arg::<PyTargets>(targets)?;
    guard(|| t.validate(p))?;
    Ok(t)
}

fn arr<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// Validate a state against the limits of `params` and the joints of `model`
/// (what an env's `reset(options={"state": ...})` checks).
#[pyfunction]
#[pyo3(signature = (state, params=None, model=None))]
pub fn validate_state(
    state: PyReadonlyArray1<'_, f64>,
    params: Option<&Bound<'_, PyAny>>,
    model: Option<&str>,
) -> PyResult<()> {
    let p = config::arg::<PyParams>(params)?;
    let m = guard(|| convert::model(model))?;
    checked_state_for(&state, &p, m).map(|_| ())
}

/// Lower and upper bounds of the observation box of a configuration.
#[pyfunction]
#[pyo3(signature = (config=None))]
pub fn observation_bounds<'py>(
    py: Python<'py>,
    config: Option<&Bound<'_, PyAny>>,
) -> PyResult<Arrays1<'py, f32>> {
    let c = config::arg::<PyEnvConfig>(config)?;
    let (lo, hi) = core_bounds(&c);
    Ok((PyArray1::from_slice(py, &lo), PyArray1::from_slice(py, &hi)))
}

/// The paper's initial state (Section 5), flat.
#[pyfunction]
pub fn paper_initial_state<'py>(py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
    arr(py, &state_to_vec(&rmp_core::scenario::paper_initial_state()))
}

/// The state derivative (eqs. 1–12): `(ẋ, constraint_torque)` with `ẋ` in the flat
/// layout (`Ṙ = R Ω^×` for the rotations); `(N, 32)` and `(N, 3)` for a batch.
#[pyfunction]
#[pyo3(signature = (state, input, params=None, model=None))]
pub fn derivative<'py>(
    py: Python<'py>,
    state: PyReadonlyArrayDyn<'py, f64>,
    input: PyReadonlyArrayDyn<'py, f64>,
    params: Option<&Bound<'_, PyAny>>,
    model: Option<&str>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let p = config::arg::<PyParams>(params)?;
    let m = guard(|| convert::model(model))?;
    let xs = rows::states(&state)?;
    let us = rows::inputs(&input, &xs)?;
    let k = STATE_LEN + 3;
    let out = xs.map(py, k, |i, x| {
        checked(x, &p, m)?;
        let u = us.get(i)?;
        let d = guard(|| Ok(core_derivative(&p, m, x, &u)))?;
        let dot = State {
            rho: d.rho_dot,
            rho_dot: d.rho_ddot,
            r_l: x.r_l * rmp_core::math::hat(&d.omega_l),
            omega_l: d.omega_l_dot,
            r_pl: x.r_pl * rmp_core::math::hat(&d.omega_pl),
            omega_pl: d.omega_pl_dot,
            s: d.s_dot,
            s_dot: d.s_ddot,
        };
        let mut row = state_to_vec(&dot).to_vec();
        row.extend_from_slice(d.constraint_torque.as_slice());
        Ok(row)
    })?;
    Ok((xs.answer(py, &out, k, 0..STATE_LEN, &[STATE_LEN])?, xs.answer(py, &out, k, STATE_LEN..k, &[3])?))
}

/// Advance each state by `substeps` integrator steps of `dt / substeps` under its held
/// input.
#[pyfunction]
#[pyo3(signature = (state, input, dt, params=None, model=None, integrator=None, substeps=1))]
#[allow(clippy::too_many_arguments)]
pub fn step<'py>(
    py: Python<'py>,
    state: PyReadonlyArrayDyn<'py, f64>,
    input: PyReadonlyArrayDyn<'py, f64>,
    dt: f64,
    params: Option<&Bound<'_, PyAny>>,
    model: Option<&str>,
    integrator: Option<&str>,
    substeps: u32,
) -> PyResult<Bound<'py, PyAny>> {
    let (lo, hi) = (rmp_core::bounds::MIN_DT, rmp_core::bounds::MAX_DT);
    if !(dt.is_finite() && dt > 0.0) {
        return Err(invalid("dt", format!("must be positive and finite, got {dt}")));
    }
    if !(lo..=hi).contains(&dt) {
        return Err(invalid("dt", format!("{dt} is outside [{lo:e}, {hi}] (s), the env's control periods")));
    }
    if !(1..=rmp_core::bounds::MAX_SUBSTEPS).contains(&substeps) {
        return Err(invalid(
            "substeps",
            format!("{substeps} is outside [1, {}]", rmp_core::bounds::MAX_SUBSTEPS),
        ));
    }
    let p = config::arg::<PyParams>(params)?;
    let m = guard(|| convert::model(model))?;
    let integ = guard(|| convert::integrator(integrator))?;
    let xs = rows::states(&state)?;
    let us = rows::inputs(&input, &xs)?;
    let h = dt / substeps as f64;
    let out = xs.map(py, STATE_LEN, |i, x0| {
        checked(x0, &p, m)?;
        let u = us.get(i)?;
        let mut x = *x0;
        py.detach(|| {
            guard(|| {
                for k in 0..substeps {
                    x = integ.step(&p, m, &x, k as f64 * h, h, &mut |_, _| u);
                }
                Ok(())
            })
        })?;
        // The result is finite, with rotations that are rotations, or an error: a step
        // that overflows is refused, not returned. (It may leave the model's limits:
        // integrating past them is what a reference integration does; the envs end the
        // episode there.)
        if let Err(e) = x.validate_structure() {
            return Err(invalid(
                "result",
                format!("the state after the step is not finite ({e}); take a smaller dt or input"),
            ));
        }
        Ok(state_to_vec(&x).to_vec())
    })?;
    xs.answer(py, &out, STATE_LEN, 0..STATE_LEN, &[STATE_LEN])
}

/// Each state put back onto the model's joints (`Model::project`: the two-DOF ankle's
/// Cardan family and allowed rates; the other models' states are returned unchanged),
/// as the envs do after every control step.
#[pyfunction]
#[pyo3(signature = (state, params=None, model=None))]
pub fn project_onto_joint<'py>(
    py: Python<'py>,
    state: PyReadonlyArrayDyn<'py, f64>,
    params: Option<&Bound<'_, PyAny>>,
    model: Option<&str>,
) -> PyResult<Bound<'py, PyAny>> {
    let p = config::arg::<PyParams>(params)?;
    let m = guard(|| convert::model(model))?;
    let xs = rows::states(&state)?;
    let out = xs.map(py, STATE_LEN, |_, x0| {
        if !x0.is_finite() {
            return Err(invalid("state", "contains a non-finite value"));
        }
        let mut x = *x0;
        m.project(&p, &mut x);
        Ok(state_to_vec(&x).to_vec())
    })?;
    xs.answer(py, &out, STATE_LEN, 0..STATE_LEN, &[STATE_LEN])
}

/// A scalar per state: `f` after the state's check against `p` (and `model`'s joints).
fn scalar<'py>(
    py: Python<'py>,
    xs: &rows::States,
    what: &str,
    p: &rmp_core::Params,
    m: rmp_core::Model,
    f: impl Fn(usize, &State) -> PyResult<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let out = xs.map(py, 1, |i, x| {
        checked(x, p, m)?;
        Ok(vec![finite(what, f(i, x)?)?])
    })?;
    xs.answer(py, &out, 1, 0..1, &[])
}

/// Total energy `E = T + V_grav`, per state.
#[pyfunction]
#[pyo3(signature = (state, params=None))]
pub fn energy<'py>(
    py: Python<'py>,
    state: PyReadonlyArrayDyn<'py, f64>,
    params: Option<&Bound<'_, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let p = config::arg::<PyParams>(params)?;
    scalar(py, &rows::states(&state)?, "energy", &p, rmp_core::Model::Full, |_, x| {
        Ok(rmp_core::energy(&p, x))
    })
}

/// The power balance's right side `f_L ρ̇ + τ_Lᵀ Ω_L + u_sᵀ ṡ − Ω_PLᵀ D Ω_PL`, per state.
#[pyfunction]
#[pyo3(signature = (state, input, params=None, model=None))]
pub fn power<'py>(
    py: Python<'py>,
    state: PyReadonlyArrayDyn<'py, f64>,
    input: PyReadonlyArrayDyn<'py, f64>,
    params: Option<&Bound<'_, PyAny>>,
    model: Option<&str>,
) -> PyResult<Bound<'py, PyAny>> {
    let p = config::arg::<PyParams>(params)?;
    let m = guard(|| convert::model(model))?;
    let xs = rows::states(&state)?;
    let us = rows::inputs(&input, &xs)?;
    scalar(py, &xs, "power", &p, m, |i, x| Ok(rmp_core::power(&p, m, x, &us.get(i)?)))
}

/// Theorem 1's `V = V_L + V_P` (eqs. 32, 34), per state.
#[pyfunction]
#[pyo3(signature = (state, params=None, gains=None, targets=None))]
pub fn lyapunov<'py>(
    py: Python<'py>,
    state: PyReadonlyArrayDyn<'py, f64>,
    params: Option<&Bound<'_, PyAny>>,
    gains: Option<&Bound<'_, PyAny>>,
    targets: Option<&Bound<'_, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let p = config::arg::<PyParams>(params)?;
    let g = config::arg::<PyGains>(gains)?;
    let t = targets_for(targets, &p)?;
    scalar(py, &rows::states(&state)?, "Lyapunov function", &p, rmp_core::Model::Full, |_, x| {
        Ok(rmp_core::lyapunov(&p, &g, &t, x))
    })
}

/// Eq. (39): the closed-loop rate of `V`, per state.
#[pyfunction]
#[pyo3(signature = (state, params=None, gains=None))]
pub fn lyapunov_rate<'py>(
    py: Python<'py>,
    state: PyReadonlyArrayDyn<'py, f64>,
    params: Option<&Bound<'_, PyAny>>,
    gains: Option<&Bound<'_, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let p = config::arg::<PyParams>(params)?;
    let g = config::arg::<PyGains>(gains)?;
    scalar(py, &rows::states(&state)?, "Lyapunov rate", &p, rmp_core::Model::Full, |_, x| {
        Ok(rmp_core::lyapunov_rate(&p, &g, x))
    })
}

/// Theorem 1's law (eqs. 28–30): `(f_L, τ_L, u_s)`; `(N,)`, `(N, 3)`, `(N, 3)` for a batch.
#[pyfunction]
#[pyo3(signature = (state, params=None, gains=None, targets=None))]
pub fn theorem1<'py>(
    py: Python<'py>,
    state: PyReadonlyArrayDyn<'py, f64>,
    params: Option<&Bound<'_, PyAny>>,
    gains: Option<&Bound<'_, PyAny>>,
    targets: Option<&Bound<'_, PyAny>>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let p = config::arg::<PyParams>(params)?;
    let g = config::arg::<PyGains>(gains)?;
    let t = targets_for(targets, &p)?;
    let xs = rows::states(&state)?;
    let out = xs.map(py, 7, |_, x| {
        checked(x, &p, rmp_core::Model::Full)?;
        Ok(rmp_core::theorem1(&p, &g, &t, x).to_array().to_vec())
    })?;
    Ok((
        xs.answer(py, &out, 7, 0..1, &[])?,
        xs.answer(py, &out, 7, 1..4, &[3])?,
        xs.answer(py, &out, 7, 4..7, &[3])?,
    ))
}

/// `R_L` of a state is a rotation (a reflection or a zero matrix has no tilt).
fn rotation_r_l(x: &State) -> PyResult<()> {
    if !rmp_core::math::is_rotation(&x.r_l, rmp_core::math::ROTATION_TOL) {
        return Err(invalid("state.r_l", "not a rotation (orthogonal, determinant 1)"));
    }
    Ok(())
}

/// Tilt from upright (degrees), per state; `R_L` must be a rotation.
#[pyfunction]
pub fn tilt_deg<'py>(py: Python<'py>, state: PyReadonlyArrayDyn<'py, f64>) -> PyResult<Bound<'py, PyAny>> {
    let xs = rows::states(&state)?;
    let out = xs.map(py, 1, |_, x| {
        rotation_r_l(x)?;
        Ok(vec![x.tilt().to_degrees()])
    })?;
    xs.answer(py, &out, 1, 0..1, &[])
}

/// The linearisation `(A, B)` at `(state, input)` in local coordinates (20 × 20, 20 × 7);
/// `(N, 20, 20)` and `(N, 20, 7)` for a batch.
#[pyfunction]
#[pyo3(signature = (state, input, params=None, model=None))]
pub fn jacobian<'py>(
    py: Python<'py>,
    state: PyReadonlyArrayDyn<'py, f64>,
    input: PyReadonlyArrayDyn<'py, f64>,
    params: Option<&Bound<'_, PyAny>>,
    model: Option<&str>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let p = config::arg::<PyParams>(params)?;
    let m = guard(|| convert::model(model))?;
    let xs = rows::states(&state)?;
    let us = rows::inputs(&input, &xs)?;
    const D: usize = rmp_core::integrator::TANGENT_DIM;
    let k = D * D + D * 7;
    let out = xs.map(py, k, |i, x| {
        checked(x, &p, m)?;
        let (a, b) = analysis::jacobian(&p, m, x, &us.get(i)?);
        let mut row = Vec::with_capacity(k);
        row.extend((0..D).flat_map(|r| (0..D).map(move |c| (r, c))).map(|(r, c)| a[(r, c)]));
        row.extend((0..D).flat_map(|r| (0..7).map(move |c| (r, c))).map(|(r, c)| b[(r, c)]));
        Ok(row)
    })?;
    Ok((xs.answer(py, &out, k, 0..D * D, &[D, D])?, xs.answer(py, &out, k, D * D..k, &[D, 7])?))
}

/// Theorem 1's closed loop from `state` (default: the paper's), recorded every
/// `record_every` seconds: a dict of `t`, `states` (T × 32), `inputs` (T × 7),
/// `lyapunov`, `energy`.
#[pyfunction]
#[pyo3(signature = (state=None, params=None, gains=None, targets=None, duration=120.0, h=1e-3, record_every=0.01, model=None, integrator=None))]
#[allow(clippy::too_many_arguments)]
pub fn closed_loop<'py>(
    py: Python<'py>,
    state: Option<PyReadonlyArray1<'py, f64>>,
    params: Option<&Bound<'_, PyAny>>,
    gains: Option<&Bound<'_, PyAny>>,
    targets: Option<&Bound<'_, PyAny>>,
    duration: f64,
    h: f64,
    record_every: f64,
    model: Option<&str>,
    integrator: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = config::arg::<PyParams>(params)?;
    let g = config::arg::<PyGains>(gains)?;
    let t = targets_for(targets, &p)?;
    let m = guard(|| convert::model(model))?;
    let x0 = match state {
        Some(s) => checked_state_for(&s, &p, m)?,
        None => rmp_core::scenario::paper_initial_state(),
    };
    let cfg = ScenarioConfig {
        duration,
        h,
        record_every,
        model: m,
        integrator: guard(|| convert::integrator(integrator))?,
    };
    guard(|| cfg.validate())?;
    // Without the GIL, looking for Ctrl-C every `STEPS_PER_CHECK` steps.
    let mut raised = None;
    let tr = py.detach(|| {
        guard(|| run_closed_loop_interruptible(&p, &g, &t, &x0, &cfg, &mut signal_check(&mut raised)))
    });
    let tr = match (tr, raised) {
        (_, Some(e)) => return Err(e),
        (r, None) => r?,
    };
    let n = tr.len();
    // Each output column allocated fallibly: a MemoryError, not an abort.
    let column = |width: usize, f: &dyn Fn(&rmp_core::scenario::Sample, &mut Vec<f64>)| {
        let mut v = Vec::new();
        guard(|| rmp_core::error::try_reserve("duration", &mut v, n * width))?;
        for r in &tr {
            f(r, &mut v);
        }
        Ok::<_, PyErr>(v)
    };
    let d = PyDict::new(py);
    d.set_item("t", PyArray1::from_vec(py, column(1, &|r, v| v.push(r.t))?))?;
    let states = column(STATE_LEN, &|r, v| v.extend(state_to_vec(&r.state)))?;
    d.set_item("states", Array2::from_shape_vec((n, STATE_LEN), states).expect("shape").into_pyarray(py))?;
    let inputs = column(7, &|r, v| v.extend(r.input.to_array()))?;
    d.set_item("inputs", Array2::from_shape_vec((n, 7), inputs).expect("shape").into_pyarray(py))?;
    d.set_item("lyapunov", PyArray1::from_vec(py, column(1, &|r, v| v.push(r.lyapunov))?))?;
    d.set_item("energy", PyArray1::from_vec(py, column(1, &|r, v| v.push(r.energy))?))?;
    Ok(d)
}

/// The physical inputs `[f_L, τ_L, u_s]` (`N × 7` float64) that actions (`N × 7`
/// float32, clipped to the box) command under a configuration's actuator limits.
#[pyfunction]
#[pyo3(signature = (actions, config=None))]
pub fn actions_to_inputs<'py>(
    py: Python<'py>,
    actions: PyReadonlyArray2<'py, f32>,
    config: Option<&Bound<'_, PyAny>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let c = config::arg::<PyEnvConfig>(config)?;
    let shape = actions.shape();
    if shape.len() != 2 || shape[1] != ACT_DIM {
        return Err(invalid("actions", format!("expected shape (N, {ACT_DIM}), got {shape:?}")));
    }
    let a = convert::rows2(&actions);
    if let Some(k) = a.iter().position(|v| !v.is_finite()) {
        return Err(invalid(
            "actions",
            format!("non-finite value at row {}, component {}", k / ACT_DIM, k % ACT_DIM),
        ));
    }
    let mut out = Vec::with_capacity(a.len());
    for row in a.chunks_exact(ACT_DIM) {
        let mut r: [f32; ACT_DIM] = row.try_into().expect("chunk of ACT_DIM");
        out.extend(rmp_core::env::action_to_input(&c, &mut r).to_array());
    }
    Ok(Array2::from_shape_vec((shape[0], ACT_DIM), out).expect("shape").into_pyarray(py))
}

/// Theorem 1 as a batch expert with its configuration and gains validated
/// once (see `rmp_gym.experts.Theorem1Policy`).
#[pyclass(name = "Theorem1Expert", module = "rmp_gym._rmp_gym", frozen)]
pub struct Theorem1Expert {
    config: rmp_core::env::EnvConfig,
    gains: rmp_core::Gains,
}

#[pymethods]
impl Theorem1Expert {
    /// The configuration and gains, typed or dicts, validated once (`None`: the default
    /// task; the configuration's gains).
    #[new]
    #[pyo3(signature = (config=None, gains=None))]
    fn new(config: Option<&Bound<'_, PyAny>>, gains: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let config = config::arg::<PyEnvConfig>(config)?;
        let gains = match gains {
            Some(g) if !g.is_none() => config::arg::<PyGains>(Some(g))?,
            _ => config.gains,
        };
        Ok(Self { config, gains })
    }

    /// Actions (`N × 7` float32) for observations (`N × 32` float32).
    fn actions<'py>(
        &self,
        py: Python<'py>,
        obs: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let shape = obs.shape();
        if shape.len() != 2 || shape[1] != OBS_DIM {
            return Err(invalid("obs", format!("expected shape (N, {OBS_DIM}), got {shape:?}")));
        }
        let o = convert::rows2(&obs);
        if let Some(k) = o.iter().position(|v| !v.is_finite()) {
            return Err(invalid(
                "obs",
                format!("non-finite value at row {}, component {}", k / OBS_DIM, k % OBS_DIM),
            ));
        }
        let mut out = vec![0f32; shape[0] * ACT_DIM];
        py.detach(|| {
            guard(|| {
                core_expert(&self.config, &self.gains, &o, &mut out);
                Ok(())
            })
        })?;
        Ok(Array2::from_shape_vec((shape[0], ACT_DIM), out).expect("shape").into_pyarray(py))
    }
}

/// The RMP's centre of mass `b = ρ R_L e3` in {I}, relative to the CoP (eq. 3), per state.
#[pyfunction]
#[pyo3(signature = (state, params=None))]
pub fn com<'py>(
    py: Python<'py>,
    state: PyReadonlyArrayDyn<'py, f64>,
    params: Option<&Bound<'_, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let p = config::arg::<PyParams>(params)?;
    let xs = rows::states(&state)?;
    let out = xs.map(py, 3, |_, x| {
        checked(x, &p, rmp_core::Model::Full)?;
        Ok(rmp_core::model::com(x).as_slice().to_vec())
    })?;
    xs.answer(py, &out, 3, 0..3, &[3])
}

/// The whole RMP's centroidal (CCRB) inertia about its CoM in {I}, 3 × 3 per state:
/// `R_L J_L0 R_Lᵀ + R_P J_P(s) R_Pᵀ`.
#[pyfunction]
#[pyo3(signature = (state, params=None))]
pub fn centroidal_inertia<'py>(
    py: Python<'py>,
    state: PyReadonlyArrayDyn<'py, f64>,
    params: Option<&Bound<'_, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let p = config::arg::<PyParams>(params)?;
    let xs = rows::states(&state)?;
    let out = xs.map(py, 9, |_, x| {
        checked(x, &p, rmp_core::Model::Full)?;
        let i_c = rmp_core::model::centroidal_inertia(&p, x);
        Ok((0..3).flat_map(|r| (0..3).map(move |c| (r, c))).map(|(r, c)| i_c[(r, c)]).collect())
    })?;
    xs.answer(py, &out, 9, 0..9, &[3, 3])
}

/// Which equilibrium manifold each state is on (eqs. 20, 21): its index in
/// [`EQUILIBRIA`] (`equilibrium_names()`) as a float, or `(N,)` float64 for a batch.
#[pyfunction]
#[pyo3(signature = (state, tol=1e-9))]
pub fn classify_equilibrium<'py>(
    py: Python<'py>,
    state: PyReadonlyArrayDyn<'py, f64>,
    tol: f64,
) -> PyResult<Bound<'py, PyAny>> {
    if !(tol.is_finite() && tol >= 0.0) {
        return Err(invalid("tol", format!("must be finite and ≥ 0, got {tol}")));
    }
    let xs = rows::states(&state)?;
    let out = xs.map(py, 1, |_, x| {
        rotation_r_l(x)?;
        let e = analysis::classify_equilibrium(x, tol);
        Ok(vec![EQUILIBRIA.iter().position(|(_, v)| *v == e).expect("listed") as f64])
    })?;
    xs.answer(py, &out, 1, 0..1, &[])
}

/// The equilibrium classes of [`analysis::classify_equilibrium`], by name.
pub const EQUILIBRIA: [(&str, analysis::Equilibrium); 3] = [
    ("hanging", analysis::Equilibrium::Hanging),
    ("inverted", analysis::Equilibrium::Inverted),
    ("not_equilibrium", analysis::Equilibrium::NotEquilibrium),
];

/// The names of the equilibrium classes, indexed by the codes of `classify_equilibrium`.
#[pyfunction]
pub fn equilibrium_names() -> Vec<&'static str> {
    EQUILIBRIA.iter().map(|(n, _)| *n).collect()
}

/// Proposition 2's `m g ρ_e / J_L,ii(ρ_e)`, i = 1, 2 (eqs. 22, 23).
#[pyfunction]
#[pyo3(signature = (rho_e, params=None))]
pub fn proposition2_rates(rho_e: f64, params: Option<&Bound<'_, PyAny>>) -> PyResult<(f64, f64)> {
    let p = config::arg::<PyParams>(params)?;
    if !(rho_e.is_finite() && rho_e > 0.0) {
        return Err(invalid("rho_e", format!("must be finite and > 0, got {rho_e}")));
    }
    let [a, b] = analysis::proposition2_rates(&p, rho_e);
    Ok((a, b))
}
