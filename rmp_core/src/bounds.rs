//! Every size and count a caller can ask for, with its upper bound. A request past a
//! bound is an [`RmpError::Invalid`](crate::RmpError::Invalid) naming the field, never
//! an abort or a hang; memory within the bounds is still allocated fallibly
//! ([`RmpError::OutOfMemory`](crate::RmpError::OutOfMemory)).
//!
//! | bound | value | why |
//! |---|---|---|
//! | [`MAX_ENVS`] | 2²⁴ envs in one batch | ≈ 10 GB of state and outputs at 584 B an env |
//! | [`MAX_THREADS`] | 256 worker threads | an OS thread each; more than any CPU of today |
//! | [`MAX_SUBSTEPS`] | 10 000 integrator steps per control step or `physics.step` | a control step stays under about 10 ms per env |
//! | [`MAX_DT`] | 1 s control period | a balance loop runs at ≥ 1 Hz; past that RKMK4's error is no longer small |
//! | [`MIN_DT`] | 1 µs control period | no controller runs faster than 1 MHz; at it, even [`MAX_SUBSTEPS`] integrator steps of 10⁻¹⁰ s still advance an `f64` time of up to 4·10⁵ s, and `render_fps = 1/dt` is finite |
//! | [`MAX_STEPS_PER_CALL`] | 10⁹ integrator steps in one `closed_loop` | about 15 min on one core; Ctrl-C works throughout |
//! | [`MAX_RECORDS`] | 10⁷ recorded samples in one `closed_loop` | ≈ 3.4 GB of output arrays |
//! | [`MAX_HORIZON`] | 10⁴ control steps in an MPPI rollout | 200 s at the default `dt`, far past any balance horizon |
//! | [`MAX_SAMPLES`] | 2¹⁶ sampled sequences per MPPI control step | 256 times the engine's real-time stretch (1024) |
//! | [`MAX_PLAN_STEPS`] | 2²² rollout steps (samples × horizon) per env and MPPI control step | ≈ 117 MB of sampled actions; about 2 s of one core at 2 substeps; Ctrl-C works throughout |
//!
//! Physical magnitudes are bounded too, far beyond any robot, so that no product in
//! the equations of motion, the energy or Theorem 1's law can overflow at a state
//! within the limits (an unbounded mass of 3e307 kg made the energy `inf − inf = NaN`):
//!
//! | bound | value |
//! |---|---|
//! | [`MAX_MASS`] | 10⁶ kg (`m_L`, each `m_p`) |
//! | [`MAX_G`] | 10³ m/s² |
//! | [`MAX_LENGTH`] | 10³ m (`ρ_min`, `ρ_max`, `|s_min|`, `|s_max|`) |
//! | [`MAX_MATRIX_ENTRY`] | 10⁹ (each entry of an inertia, damping or gain matrix, SI units) |
//! | [`MAX_GAIN`] | 10⁹ (Theorem 1's `k`, `γ`, `a_i`) |
//! | [`MAX_INPUT`] | 10⁹ N or N·m (each actuator limit `action.*`, each input of `physics`) |

/// Most envs in one batch.
pub const MAX_ENVS: usize = 1 << 24;

/// Most worker threads of a batch step.
pub const MAX_THREADS: usize = 256;

/// Most integrator steps per control step (`EnvConfig::substeps`) or per `physics.step`.
pub const MAX_SUBSTEPS: u32 = 10_000;

/// Longest control period `EnvConfig::dt` (s).
pub const MAX_DT: f64 = 1.0;

/// Shortest control period `EnvConfig::dt` (s): a step must advance time (see the table).
pub const MIN_DT: f64 = 1e-6;

/// Most integrator steps in one closed-loop run (`duration / h`).
pub const MAX_STEPS_PER_CALL: f64 = 1e9;

/// Most recorded samples of one closed-loop run (`duration / record_every + 1`).
pub const MAX_RECORDS: f64 = 1e7;

/// Most control steps of an MPPI rollout ([`crate::mpc::MppiSettings::horizon`]).
pub const MAX_HORIZON: u32 = 10_000;

/// Most sampled sequences of an MPPI control step ([`crate::mpc::MppiSettings::samples`]).
pub const MAX_SAMPLES: u32 = 1 << 16;

/// Most rollout steps (samples × horizon) per env and MPPI control step.
pub const MAX_PLAN_STEPS: u64 = 1 << 22;

/// Largest mass (kg): `m_L` and each `m_p`.
pub const MAX_MASS: f64 = 1e6;

/// Largest gravitational acceleration (m/s²).
pub const MAX_G: f64 = 1e3;

/// Largest length (m): the leg's and the tracks' limits.
pub const MAX_LENGTH: f64 = 1e3;

/// Largest magnitude of an entry of an inertia, damping or gain matrix (SI units).
pub const MAX_MATRIX_ENTRY: f64 = 1e9;

/// Largest scalar gain of Theorem 1 (`k`, `γ`, `a_i`).
pub const MAX_GAIN: f64 = 1e9;

/// Largest magnitude of an input (N or N·m): each actuator limit of the env
/// (`action.f_l`, `action.tau_l`, `action.u_s`) and each input of the physics API.
pub const MAX_INPUT: f64 = 1e9;
