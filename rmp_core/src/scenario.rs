//! The simulation of Section 5: the paper's initial state, gains and 120 s closed loop.

use crate::bounds;
use crate::control::{Gains, Targets, lyapunov, theorem1};
use crate::error::{self, Result, RmpError};
use crate::integrator::Integrator;
use crate::math::{axis_angle, project_to_so3};
use crate::model::{Input, Model, Params, State, energy};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// `R_L(0)` as printed (four decimals; not exactly a rotation).
pub const R_L0_PRINTED: [[f64; 3]; 3] =
    [[-0.4767, -0.8325, -0.2823], [-0.4966, 0.5201, -0.6949], [0.7253, -0.1911, -0.6613]];

/// The initial state of Section 5: `ρ(0) = 0.41`, `R_L(0)` projected onto SO(3)
/// (NOTES.md, erratum 4), `R_PL(0)` the rotation of π/8 about `(1, −1, 1)/√3`,
/// `s(0) = 1.47 (0.035, 0.025, 0.028)`, all velocities zero (erratum 5).
///
/// # Example
/// ```
/// use rmp_core::math::orthogonality_error;
/// let x = rmp_core::scenario::paper_initial_state();
/// assert!(orthogonality_error(&x.r_l) < 1e-14); // projected onto SO(3)
/// assert!((x.tilt().to_degrees() - 48.6).abs() < 0.05);
/// assert!(x.validate(&rmp_core::Params::default()).is_ok());
/// ```
pub fn paper_initial_state() -> State {
    let r_l = project_to_so3(&Matrix3::from_fn(|i, j| R_L0_PRINTED[i][j]));
    let r_pl = axis_angle(&Vector3::new(1.0, -1.0, 1.0), std::f64::consts::FRAC_PI_8);
    State::at_rest(0.41, r_l, r_pl, Vector3::new(0.035, 0.025, 0.028) * 1.47)
}

/// One recorded instant of a closed-loop run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// The state.
    pub state: State,
    /// The Theorem 1 input at this state.
    pub input: Input,
    /// `V = V_L + V_P`.
    pub lyapunov: f64,
    /// `E = T + V_grav`.
    pub energy: f64,
}

/// How to run the paper's scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScenarioConfig {
    /// Simulated time (s): 120 (NOTES.md, erratum 7).
    pub duration: f64,
    /// Integrator step (s).
    pub h: f64,
    /// Recording interval (s): 0.01, i.e. 100 Hz; a multiple of `h`.
    pub record_every: f64,
    /// Integration scheme.
    pub integrator: Integrator,
    /// Mechanism variant.
    pub model: Model,
}

impl Default for ScenarioConfig {
    fn default() -> Self {
        Self {
            duration: 120.0,
            h: 1e-3,
            record_every: 0.01,
            integrator: Integrator::Rkmk4,
            model: Model::Full,
        }
    }
}

impl ScenarioConfig {
    /// Check the run: `duration`, `h` and `record_every` positive and finite,
    /// `record_every ≥ h`, at most [`bounds::MAX_STEPS_PER_CALL`] integrator steps and
    /// [`bounds::MAX_RECORDS`] samples.
    ///
    /// # Example
    /// ```
    /// use rmp_core::scenario::ScenarioConfig;
    /// assert!(ScenarioConfig::default().validate().is_ok());
    /// let forever = ScenarioConfig { duration: 1e300, ..Default::default() };
    /// assert!(forever.validate().unwrap_err().to_string().contains("duration"));
    /// ```
    pub fn validate(&self) -> Result<()> {
        error::positive("duration", self.duration)?;
        error::positive("h", self.h)?;
        error::positive("record_every", self.record_every)?;
        if self.record_every < self.h {
            return Err(RmpError::Invalid { field: "record_every".into(), why: "must be at least h".into() });
        }
        let steps = self.duration / self.h;
        if steps > bounds::MAX_STEPS_PER_CALL {
            return Err(RmpError::Invalid {
                field: "duration".into(),
                why: format!(
                    "duration / h = {steps:.3e} integrator steps exceeds {:.0e}",
                    bounds::MAX_STEPS_PER_CALL
                ),
            });
        }
        let records = self.duration / self.record_every;
        if records > bounds::MAX_RECORDS {
            return Err(RmpError::Invalid {
                field: "record_every".into(),
                why: format!(
                    "duration / record_every = {records:.3e} samples exceeds {:.0e}",
                    bounds::MAX_RECORDS
                ),
            });
        }
        Ok(())
    }
}

/// Run Theorem 1's closed loop (28)–(30) from `x0` and record it, starting with `t = 0`.
/// Panics if `cfg` is invalid ([`ScenarioConfig::validate`]); see
/// [`run_closed_loop_interruptible`] for a run that can fail and be stopped.
///
/// # Example
/// ```
/// use rmp_core::scenario::{run_closed_loop, paper_initial_state, ScenarioConfig};
/// let cfg = ScenarioConfig { duration: 1.0, ..Default::default() };
/// let tr = run_closed_loop(&Default::default(), &Default::default(), &Default::default(), &paper_initial_state(), &cfg);
/// assert_eq!(tr.len(), 101);
/// assert!(tr[100].lyapunov < tr[0].lyapunov);
/// ```
pub fn run_closed_loop(
    params: &Params,
    gains: &Gains,
    targets: &Targets,
    x0: &State,
    cfg: &ScenarioConfig,
) -> Vec<Sample> {
    run_closed_loop_interruptible(params, gains, targets, x0, cfg, &mut || true).expect("a valid scenario")
}

/// Integrator steps between two calls of the `keep_going` callback of
/// [`run_closed_loop_interruptible`] (about 10 ms).
pub const STEPS_PER_CHECK: usize = 10_000;

/// [`run_closed_loop`] for callers that need a bounded, stoppable run: `cfg` is checked
/// first, the recording is allocated fallibly ([`RmpError::OutOfMemory`]), and
/// `keep_going` is called every [`STEPS_PER_CHECK`] integrator steps; when it returns
/// `false` the run stops with [`RmpError::Interrupted`] (the bindings check for Ctrl-C there).
pub fn run_closed_loop_interruptible(
    params: &Params,
    gains: &Gains,
    targets: &Targets,
    x0: &State,
    cfg: &ScenarioConfig,
    keep_going: &mut dyn FnMut() -> bool,
) -> Result<Vec<Sample>> {
    cfg.validate()?;
    let per_record = (cfg.record_every / cfg.h).round().max(1.0) as usize;
    let n_records = (cfg.duration / cfg.record_every).round() as usize;
    let law = |x: &State| theorem1(params, gains, targets, x);
    let sample = |t: f64, x: &State| Sample {
        t,
        state: *x,
        input: law(x),
        lyapunov: lyapunov(params, gains, targets, x),
        energy: energy(params, x),
    };
    let mut out = Vec::new();
    error::try_reserve("duration", &mut out, n_records + 1)?;
    let mut x = *x0;
    out.push(sample(0.0, &x));
    let mut feedback = |_: f64, x: &State| law(x);
    let mut since_check = 0;
    for r in 0..n_records {
        for k in 0..per_record {
            let t = (r * per_record + k) as f64 * cfg.h;
            x = cfg.integrator.step(params, cfg.model, &x, t, cfg.h, &mut feedback);
            since_check += 1;
            if since_check == STEPS_PER_CHECK {
                since_check = 0;
                if !keep_going() {
                    return Err(RmpError::Interrupted);
                }
            }
        }
        out.push(sample(((r + 1) * per_record) as f64 * cfg.h, &x));
    }
    Ok(out)
}

/// The paper's Section 5 run: default parameters, gains and targets, from
/// [`paper_initial_state`], for 120 s at `h = 1 ms`, recorded at 100 Hz.
///
/// # Example
/// ```no_run
/// // 120 000 steps: about 0.1 s in a release build.
/// let run = rmp_core::scenario::paper_scenario();
/// assert_eq!(run.len(), 12_001);
/// assert!(run[12_000].state.tilt().to_degrees() < 1e-6); // on S_L
/// ```
pub fn paper_scenario() -> Vec<Sample> {
    run_closed_loop(
        &Params::default(),
        &Gains::default(),
        &Targets::default(),
        &paper_initial_state(),
        &ScenarioConfig::default(),
    )
}
