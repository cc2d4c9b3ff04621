//! The task `RMPBalance-v0`, declared apart from its reset/step logic (in the manner
//! of envpool's specs): every default, limit and weight lives in [`EnvConfig`].

use crate::bounds;
use crate::control::{Gains, Targets};
use crate::error::{self, Result, RmpError};
use crate::integrator::Integrator;
use crate::model::{Model, Params};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Bound on `|ρ̇|` (m/s): beyond it the episode ends (`velocity_limit`); the
/// observation's bound too.
pub const RHO_DOT_LIMIT: f64 = 5.0;
/// Bound on each component of `Ω_L` and `Ω_PL` (rad/s): beyond it the episode ends.
pub const OMEGA_LIMIT: f64 = 50.0;
/// Bound on each `|ṡ_i|` (m/s): beyond it the episode ends.
pub const S_DOT_LIMIT: f64 = 5.0;

/// Actuator limits that map the action box `[-1, 1]^7` to physical inputs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActionLimits {
    /// Leg-force range `[f_min, f_max]` (N); `a0 ∈ [-1, 1]` maps affinely onto it, so
    /// `a0 = 0` is its midpoint (≈ `m g`, gravity support, by default).
    pub f_l: [f64; 2],
    /// Largest ankle torque per axis (N·m): `τ_L,i = a_i τ_max,i`.
    pub tau_l: Vector3<f64>,
    /// Largest proof-mass force per axis (N): `u_s,i = a_i u_max,i`.
    pub u_s: Vector3<f64>,
}

impl Default for ActionLimits {
    /// `f_L ∈ [0, 55] N` (midpoint 27.5 N ≈ m g = 27.49 N), `|τ_L,i| ≤ 15 N·m`,
    /// `|u_s,i| ≤ 2 N`: Theorem 1 with the paper's gains never saturated on 1000 seeded
    /// default starts (`examples/expert_rollout`; docs/tasks.md, "RMPBalance-v0").
    fn default() -> Self {
        Self { f_l: [0.0, 55.0], tau_l: Vector3::repeat(15.0), u_s: Vector3::repeat(2.0) }
    }
}

/// How the start tilt `Φ ∈ [0, max_tilt_deg]` is drawn (about a uniformly random
/// horizontal axis, either way).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TiltSampling {
    /// `Φ` uniform in `[0, max_tilt_deg]` (the default: every tilt equally often).
    #[default]
    Angle,
    /// The leg axis uniform over its attitudes on the spherical cap `Φ ≤ max_tilt_deg`
    /// (`cos Φ` uniform in `[cos max_tilt_deg, 1]`): with 180°, the whole sphere.
    Sphere,
}

/// How episodes start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StartDistribution {
    /// Largest tilt from upright (degrees), about a uniformly random horizontal axis
    /// (the paper starts at 48.6°); at most 89 while `terminate_on_fall` holds (a start
    /// at 90° or more has already fallen), up to 180 (hanging) otherwise.
    pub max_tilt_deg: f64,
    /// How the tilt is drawn in `[0, max_tilt_deg]`.
    pub tilt_sampling: TiltSampling,
    /// Uniformly random heading (rotation about gravity) of the leg; ignored by the
    /// two-DOF ankle, whose mount fixes the heading.
    pub random_heading: bool,
    /// Uniformly random PMA attitude `R_PL` (else the identity).
    pub random_pma_attitude: bool,
    /// `ρ − ρ_e` is uniform in `±rho_spread` (m).
    pub rho_spread: f64,
    /// Each `s_i − s_e,i` is uniform in `±s_spread` (m).
    pub s_spread: f64,
    /// `ρ̇` is uniform in `±rho_dot_max` (m/s), at most `RHO_DOT_LIMIT` (5 m/s).
    pub rho_dot_max: f64,
    /// Each component of `Ω_L` is uniform in `±omega_l_max` (rad/s), at most
    /// `OMEGA_LIMIT` (50 rad/s).
    pub omega_l_max: f64,
    /// Each component of `Ω_PL` is uniform in `±omega_pl_max` (rad/s), at most
    /// `OMEGA_LIMIT` (50 rad/s).
    pub omega_pl_max: f64,
    /// Each `ṡ_i` is uniform in `±s_dot_max` (m/s), at most `S_DOT_LIMIT` (5 m/s).
    pub s_dot_max: f64,
}

impl Default for StartDistribution {
    fn default() -> Self {
        Self {
            max_tilt_deg: 50.0,
            tilt_sampling: TiltSampling::Angle,
            random_heading: true,
            random_pma_attitude: true,
            rho_spread: 0.05,
            s_spread: 0.02,
            rho_dot_max: 0.05,
            omega_l_max: 0.1,
            omega_pl_max: 0.2,
            s_dot_max: 0.01,
        }
    }
}

/// Per-episode randomisation of the physical parameters (the expert keeps nominal ones).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DomainRandomization {
    /// `m_L` and `m_p` are each scaled by `1 + U(−mass_frac, mass_frac)`.
    pub mass_frac: f64,
    /// `J_L0` and `J_P0` are each scaled by `1 + U(−inertia_frac, inertia_frac)`.
    pub inertia_frac: f64,
    /// The actuator limits of an episode are scaled by `1 − U(0, actuator_frac)`
    /// (dimensionless): every `τ_max,i`, `u_max,i` and the half-range of `f_L` about its
    /// midpoint; at most 0.9, limits down to a tenth. At 0.5, limits down to half, the
    /// benchmark's saturation condition lies at the edge of the distribution; a larger
    /// fraction puts it inside, so that a policy meets it in training often and not only
    /// as its worst case. The action box stays `[-1, 1]^7`: an action means less force
    /// in a weaker episode.
    pub actuator_frac: f64,
    /// The observation noise of an episode is [`EnvConfig::obs_noise_std`] scaled by
    /// `1 − U(0, noise_frac)` (dimensionless, at most 1): at 1, every σ from 0 to
    /// `obs_noise_std`, so that a policy trained with noise also meets clean sensors (the
    /// benchmark's nominal condition) and not only noisy ones.
    pub noise_frac: f64,
}

/// Random pushes: horizontal impulses applied at the CoM.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Pushes {
    /// Probability of a push at each control step.
    pub probability: f64,
    /// Impulse magnitude range `[min, max]` (N·s), uniform; direction uniform horizontal.
    pub impulse: [f64; 2],
}

/// Weights of the reward terms (docs/tasks.md, "RMPBalance-v0"); they must sum to at most 1 so that
/// the reward lies in `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RewardWeights {
    /// Weight of the tilt term `min(1, Φ / tilt_scale_deg)`.
    pub tilt: f64,
    /// Weight of the leg-length term `min(1, ((ρ − ρ_e) / rho_scale)²)`.
    pub rho: f64,
    /// Weight of the proof-mass term `min(1, ‖s − s_e‖² / s_scale²)`.
    pub s: f64,
    /// Weight of the motion term `min(1, (ρ̇/0.5)² + ‖Ω_L‖² + (‖Ω_PL‖/2)² + ‖ṡ/0.5‖²)`.
    pub velocity: f64,
    /// Weight of the effort term `‖a‖² / 7` (clipped action).
    pub effort: f64,
    /// Weight of the action-rate term `min(1, ‖a_k − a_{k−1}‖² / 7)` (clipped applied
    /// actions of consecutive steps; none at an episode's first step): 0 by default, a
    /// cost of chatter when set.
    pub action_rate: f64,
    /// Weight of the success term: a cost of 1 at every step whose state fails the
    /// episode's success test ([`SuccessCriteria`]: tilt, `‖Ω_L‖` and `|ρ − ρ_e|`), 0 inside
    /// it. 0 by default; when set, the reward pays for what the benchmark counts, at every
    /// step rather than at the last one only.
    pub success: f64,
    /// Scale of the leg-length error (m).
    pub rho_scale: f64,
    /// Scale of the proof-mass error (m).
    pub s_scale: f64,
    /// Tilt at which the tilt term reaches its full cost (degrees): 90, the fall, by
    /// default; 180 makes the cost fall all the way from hanging to upright; a degree or
    /// less spends the whole weight on the last degree (the success test's tolerance is
    /// 2°).
    pub tilt_scale_deg: f64,
}

impl Default for RewardWeights {
    fn default() -> Self {
        Self {
            tilt: 0.5,
            rho: 0.1,
            s: 0.1,
            velocity: 0.15,
            effort: 0.15,
            action_rate: 0.0,
            success: 0.0,
            rho_scale: 0.05,
            s_scale: 0.03,
            tilt_scale_deg: 90.0,
        }
    }
}

/// What counts as a balanced end of episode (`info["is_success"]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SuccessCriteria {
    /// Tilt at most this (degrees).
    pub tilt_deg: f64,
    /// `‖Ω_L‖` at most this (rad/s).
    pub omega_l: f64,
    /// `|ρ − ρ_e|` at most this (m).
    pub rho_error: f64,
}

impl Default for SuccessCriteria {
    fn default() -> Self {
        Self { tilt_deg: 2.0, omega_l: 0.1, rho_error: 0.02 }
    }
}

/// The residual-expert option: the agent's action is added to Theorem 1's before the sum
/// is clipped to the box, `a = clip(a_T1(o) + scale · a_agent, −1, 1)`.
///
/// `a_T1(o)` is the action of Theorem 1 ([`crate::env::expert_actions`]) on the
/// observation `o` the agent acted on (noise and all, as the benchmark's expert acts),
/// with the nominal [`EnvConfig::params`] and [`EnvConfig::gains`], mapped into the box as
/// the expert policy applies it. A zero action is then exactly the expert policy; the
/// reward's effort term and the benchmark see the applied (summed, clipped) action.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ResidualExpert {
    /// Add Theorem 1's action to the agent's (off by default).
    pub enabled: bool,
    /// Factor of the agent's action (dimensionless), at most 2: enough to reach any action
    /// of the box from any action of the expert.
    pub scale: f64,
}

impl Default for ResidualExpert {
    fn default() -> Self {
        Self { enabled: false, scale: 1.0 }
    }
}

/// The complete configuration of `RMPBalance-v0`: the one source of truth that the CLI,
/// Gymnasium, SB3 and the benchmark all build.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvConfig {
    /// Mechanism variant.
    pub model: Model,
    /// Nominal physical parameters.
    pub params: Params,
    /// The upright target set `S_L`.
    pub targets: Targets,
    /// Integration scheme.
    pub integrator: Integrator,
    /// Control period (s): 0.02, i.e. 50 Hz; at least [`bounds::MIN_DT`], at most
    /// [`bounds::MAX_DT`]. An episode lasts `max_episode_steps · dt` seconds: a new `dt`
    /// alone changes its duration (the Python envs warn), so give `max_episode_steps` with it.
    pub dt: f64,
    /// Integrator steps per control step: 2, a physics step of 0.01 s; at most
    /// [`bounds::MAX_SUBSTEPS`].
    pub substeps: u32,
    /// Episode length in control steps before truncation: 1000, which is 20 s at the
    /// default `dt`: the duration is `max_episode_steps · dt` seconds.
    pub max_episode_steps: u32,
    /// End the episode when the leg falls (tilt ≥ 90°, `info["reason"] == "fell"`): the
    /// CoM reaches the ground plane. Without it the RMP is the paper's 3D multibody
    /// pendulum, with no ground plane, free to hang (`RMPSwingUp-v0`).
    pub terminate_on_fall: bool,
    /// Actuator limits.
    pub action: ActionLimits,
    /// Start distribution.
    pub start: StartDistribution,
    /// Domain randomisation.
    pub randomization: DomainRandomization,
    /// Random pushes.
    pub pushes: Pushes,
    /// Standard deviation of Gaussian noise added to each observation component.
    pub obs_noise_std: f64,
    /// Reward weights.
    pub reward: RewardWeights,
    /// Success criteria.
    pub success: SuccessCriteria,
    /// Theorem 1 gains: those of the Lyapunov value reported in `info`, of the
    /// default expert and of the residual expert.
    pub gains: Gains,
    /// The residual-expert option (off by default).
    pub residual: ResidualExpert,
}

impl Default for EnvConfig {
    fn default() -> Self {
        Self {
            model: Model::Full,
            params: Params::default(),
            targets: Targets::default(),
            integrator: Integrator::Rkmk4,
            dt: 0.02,
            substeps: 2,
            max_episode_steps: 1000,
            terminate_on_fall: true,
            action: ActionLimits::default(),
            start: StartDistribution::default(),
            randomization: DomainRandomization::default(),
            pushes: Pushes::default(),
            obs_noise_std: 0.0,
            reward: RewardWeights::default(),
            success: SuccessCriteria::default(),
            gains: Gains::default(),
            residual: ResidualExpert::default(),
        }
    }
}

impl EnvConfig {
    /// The names of the presets [`EnvConfig::preset`] knows: one per registered task.
    pub const PRESETS: [&'static str; 2] = ["balance", "swing_up"];

    /// A named task: `"balance"` ([`EnvConfig::default`], `RMPBalance-v0`) or
    /// `"swing_up"` ([`EnvConfig::swing_up`], `RMPSwingUp-v0`).
    ///
    /// # Example
    /// ```
    /// use rmp_core::env::EnvConfig;
    /// assert_eq!(EnvConfig::preset("balance").unwrap(), EnvConfig::default());
    /// assert!(EnvConfig::preset("cartwheel").unwrap_err().to_string().contains("preset"));
    /// ```
    pub fn preset(name: &str) -> Result<Self> {
        match name {
            "balance" => Ok(Self::default()),
            "swing_up" => Ok(Self::swing_up()),
            _ => Err(RmpError::Invalid {
                field: "preset".into(),
                why: format!("{name:?} is not one of {:?}", Self::PRESETS),
            }),
        }
    }

    /// `RMPSwingUp-v0`, the almost-global task: the default task (`RMPBalance-v0`) with
    /// these changes, each chosen by measurement (docs/tasks.md, "RMPSwingUp-v0";
    /// `python -m training.swingup`):
    ///
    /// * no ground plane, so no fall (`terminate_on_fall = false`): the paper's 3D
    ///   multibody pendulum, free to hang; the limits on `ρ`, `s` and the rates stay;
    /// * the leg axis uniform over the whole sphere, hanging included
    ///   (`max_tilt_deg = 180`, [`TiltSampling::Sphere`]); the other start draws as the
    ///   default's;
    /// * a leg force that can pull as well as push, `f_L ∈ [−55, 55] N` (`a0 = 0` is
    ///   0 N): hanging, Theorem 1's eq. (28) commands `f_L ≈ −m g` (tension);
    /// * a stiffer, critically damped leg-length loop, `k = 400 N/m`, `γ = 67 N·s/m`
    ///   (the paper's 0.91 N/m lets the swing's centrifugal load stretch the leg past
    ///   `ρ_max`). Since `V` never increases along the unsaturated closed loop (39),
    ///   `½ k (ρ − ρ_e)² ≤ V(0)`: with the largest start value `V(0) < 7.2` (hanging,
    ///   `Φ ≤ 2 (a2 + a3) = 6.6`) this keeps `|ρ − ρ_e| < 0.19 m`, inside the leg's
    ///   limits `[0.15, 0.65]` around `ρ_e = 0.35`;
    /// * 40 s episodes (2000 steps), for the slow escapes from near the closed loop's
    ///   saddles: from rest 10⁻⁶ ° off a hanging one, balanced within 31.6 s;
    /// * a tilt cost that keeps falling all the way from hanging (`tilt_scale_deg = 180`).
    ///
    /// # Example
    /// ```
    /// use rmp_core::env::{EnvConfig, TiltSampling};
    /// let c = EnvConfig::swing_up();
    /// assert!(c.validate().is_ok());
    /// assert!(!c.terminate_on_fall && c.start.max_tilt_deg == 180.0);
    /// assert_eq!(c.start.tilt_sampling, TiltSampling::Sphere);
    /// assert_eq!(c.success, EnvConfig::default().success); // the same success test
    /// ```
    pub fn swing_up() -> Self {
        let d = Self::default();
        Self {
            terminate_on_fall: false,
            max_episode_steps: 2000,
            start: StartDistribution { max_tilt_deg: 180.0, tilt_sampling: TiltSampling::Sphere, ..d.start },
            action: ActionLimits { f_l: [-55.0, 55.0], ..d.action },
            gains: Gains { k: 400.0, gamma: 67.0, ..d.gains },
            reward: RewardWeights { tilt_scale_deg: 180.0, ..d.reward },
            ..d
        }
    }
}

fn nonneg(field: &str, v: f64) -> Result<()> {
    error::in_range(field, v, 0.0, f64::MAX)
}

impl EnvConfig {
    /// The integrator step `h = dt / substeps`.
    #[inline]
    pub fn h(&self) -> f64 {
        self.dt / self.substeps as f64
    }

    /// Check every field; the error names the first offending one.
    ///
    /// # Example
    /// ```
    /// let mut c = rmp_core::env::EnvConfig::default();
    /// assert!(c.validate().is_ok());
    /// c.dt = 0.0;
    /// assert!(c.validate().unwrap_err().to_string().contains("dt"));
    /// ```
    pub fn validate(&self) -> Result<()> {
        self.params.validate()?;
        self.targets.validate(&self.params)?;
        error::positive("dt", self.dt)?;
        error::in_range("dt", self.dt, bounds::MIN_DT, bounds::MAX_DT)?;
        error::count_in("substeps", self.substeps.into(), 1, bounds::MAX_SUBSTEPS.into())?;
        if self.max_episode_steps == 0 {
            return Err(RmpError::Invalid {
                field: "max_episode_steps".into(),
                why: "must be at least 1".into(),
            });
        }
        let [f0, f1] = self.action.f_l;
        error::finite("action.f_l", [f0, f1])?;
        for (k, f) in [f0, f1].into_iter().enumerate() {
            error::in_range(&format!("action.f_l[{k}]"), f, -bounds::MAX_INPUT, bounds::MAX_INPUT)?;
        }
        if f1 <= f0 {
            return Err(RmpError::Invalid { field: "action.f_l".into(), why: "need f_min < f_max".into() });
        }
        for i in 0..3 {
            error::positive(&format!("action.tau_l[{i}]"), self.action.tau_l[i])?;
            error::positive(&format!("action.u_s[{i}]"), self.action.u_s[i])?;
            error::in_range(&format!("action.tau_l[{i}]"), self.action.tau_l[i], 0.0, bounds::MAX_INPUT)?;
            error::in_range(&format!("action.u_s[{i}]"), self.action.u_s[i], 0.0, bounds::MAX_INPUT)?;
        }
        let st = &self.start;
        error::in_range("start.max_tilt_deg", st.max_tilt_deg, 0.0, 180.0)?;
        if self.terminate_on_fall && st.max_tilt_deg > 89.0 {
            return Err(RmpError::Invalid {
                field: "start.max_tilt_deg".into(),
                why: "at most 89 while terminate_on_fall holds (a start at 90° or more has fallen)".into(),
            });
        }
        nonneg("start.rho_spread", st.rho_spread)?;
        nonneg("start.s_spread", st.s_spread)?;
        // A start rate past the observation bound would end the episode at its first
        // step (`velocity_limit`), so the bound of each rate is its observation bound.
        error::in_range("start.rho_dot_max", st.rho_dot_max, 0.0, RHO_DOT_LIMIT)?;
        error::in_range("start.omega_l_max", st.omega_l_max, 0.0, OMEGA_LIMIT)?;
        error::in_range("start.omega_pl_max", st.omega_pl_max, 0.0, OMEGA_LIMIT)?;
        error::in_range("start.s_dot_max", st.s_dot_max, 0.0, S_DOT_LIMIT)?;
        let p = &self.params;
        let t = &self.targets;
        if t.rho_e - st.rho_spread < p.rho_min || t.rho_e + st.rho_spread > p.rho_max {
            return Err(RmpError::Invalid {
                field: "start.rho_spread".into(),
                why: "rho_e ± rho_spread must lie within [rho_min, rho_max]".into(),
            });
        }
        if (0..3).any(|i| t.s_e[i] - st.s_spread < p.s_min || t.s_e[i] + st.s_spread > p.s_max) {
            return Err(RmpError::Invalid {
                field: "start.s_spread".into(),
                why: "s_e ± s_spread must lie within [s_min, s_max]".into(),
            });
        }
        error::in_range("randomization.mass_frac", self.randomization.mass_frac, 0.0, 0.9)?;
        error::in_range("randomization.inertia_frac", self.randomization.inertia_frac, 0.0, 0.9)?;
        error::in_range("randomization.actuator_frac", self.randomization.actuator_frac, 0.0, 0.9)?;
        error::in_range("randomization.noise_frac", self.randomization.noise_frac, 0.0, 1.0)?;
        error::in_range("pushes.probability", self.pushes.probability, 0.0, 1.0)?;
        let [i0, i1] = self.pushes.impulse;
        nonneg("pushes.impulse", i0)?;
        if !(i1.is_finite() && i1 >= i0) {
            return Err(RmpError::Invalid {
                field: "pushes.impulse".into(),
                why: "need 0 ≤ min ≤ max".into(),
            });
        }
        nonneg("obs_noise_std", self.obs_noise_std)?;
        let r = &self.reward;
        for (f, v) in [
            ("reward.tilt", r.tilt),
            ("reward.rho", r.rho),
            ("reward.s", r.s),
            ("reward.velocity", r.velocity),
            ("reward.effort", r.effort),
            ("reward.action_rate", r.action_rate),
            ("reward.success", r.success),
        ] {
            nonneg(f, v)?;
        }
        if r.tilt + r.rho + r.s + r.velocity + r.effort + r.action_rate + r.success > 1.0 + 1e-12 {
            return Err(RmpError::Invalid {
                field: "reward".into(),
                why: "weights must sum to at most 1 (reward in [0, 1])".into(),
            });
        }
        error::positive("reward.rho_scale", r.rho_scale)?;
        error::positive("reward.s_scale", r.s_scale)?;
        error::in_range("reward.tilt_scale_deg", r.tilt_scale_deg, 0.1, 180.0)?;
        error::positive("success.tilt_deg", self.success.tilt_deg)?;
        error::positive("success.omega_l", self.success.omega_l)?;
        error::positive("success.rho_error", self.success.rho_error)?;
        error::in_range("residual.scale", self.residual.scale, 0.0, 2.0)?;
        self.gains.validate()
    }
}
