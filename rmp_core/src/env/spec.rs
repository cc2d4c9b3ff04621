//! The task `RMPBalance-v0`, declared apart from its reset/step logic (in the manner
//! of envpool's specs): every default, limit and weight lives in [`EnvConfig`].

use crate::bounds;
use crate::control::{Gains, Targets};
use crate::error::{Result, RmpError};
use crate::fields::{Bound, config_enum, config_struct};
use crate::integrator::Integrator;
use crate::model::{Model, Params};
use nalgebra::Vector3;

/// Bound on `|ρ̇|` (m/s): beyond it the episode ends (`velocity_limit`); the
/// observation's bound too.
pub const RHO_DOT_LIMIT: f64 = 5.0;
/// Bound on each component of `Ω_L` and `Ω_PL` (rad/s): beyond it the episode ends.
pub const OMEGA_LIMIT: f64 = 50.0;
/// Bound on each `|ṡ_i|` (m/s): beyond it the episode ends.
pub const S_DOT_LIMIT: f64 = 5.0;

config_struct! {
    /// Actuator limits that map the action box `[-1, 1]^7` to physical inputs.
    ///
    /// The defaults, `f_L ∈ [0, 55] N` (midpoint 27.5 N ≈ m g = 27.49 N), `|τ_L,i| ≤ 15 N·m`
    /// and `|u_s,i| ≤ 2 N`: Theorem 1 with the paper's gains never saturated on 1000 seeded
    /// default starts (`examples/expert_rollout`; docs/tasks.md, "RMPBalance-v0").
    pub struct ActionLimits {
        /// Leg-force range `[f_min, f_max]` (N), `f_min < f_max`; `a0 ∈ [-1, 1]` maps
        /// affinely onto it, so `a0 = 0` is its midpoint (≈ `m g`, gravity support, by
        /// default).
        pub f_l: [f64; 2] = [0.0, 55.0]
            => ("N", Bound::range(-bounds::MAX_INPUT, bounds::MAX_INPUT), "f_min < f_max"),
        /// Largest ankle torque per axis (N·m): `τ_L,i = a_i τ_max,i`.
        pub tau_l: Vector3<f64> = Vector3::repeat(15.0) => ("N·m", Bound::positive(bounds::MAX_INPUT)),
        /// Largest proof-mass force per axis (N): `u_s,i = a_i u_max,i`.
        pub u_s: Vector3<f64> = Vector3::repeat(2.0) => ("N", Bound::positive(bounds::MAX_INPUT)),
    }
}

config_enum! {
    /// How the start tilt `Φ ∈ [0, max_tilt_deg]` is drawn (about a uniformly random
    /// horizontal axis, either way).
    pub enum TiltSampling {
        /// `Φ` uniform in `[0, max_tilt_deg]` (the default: every tilt equally often).
        Angle => "angle",
        /// The leg axis uniform over its attitudes on the spherical cap `Φ ≤ max_tilt_deg`
        /// (`cos Φ` uniform in `[cos max_tilt_deg, 1]`): with 180°, the whole sphere.
        Sphere => "sphere",
    }
    default Angle
}

config_struct! {
    /// How episodes start.
    pub struct StartDistribution {
        /// Largest tilt from upright (degrees), about a uniformly random horizontal axis
        /// (the paper starts at 48.6°); at most 89 while `terminate_on_fall` holds (a start
        /// at 90° or more has already fallen), up to 180 (hanging) otherwise.
        pub max_tilt_deg: f64 = 50.0
            => ("deg", Bound::range(0.0, 180.0), "at most 89 while terminate_on_fall holds"),
        /// How the tilt is drawn in `[0, max_tilt_deg]`.
        pub tilt_sampling: TiltSampling = TiltSampling::Angle => ("", Bound::Any),
        /// Uniformly random heading (rotation about gravity) of the leg; ignored by the
        /// two-DOF ankle, whose mount fixes the heading.
        pub random_heading: bool = true => ("", Bound::Any),
        /// Uniformly random PMA attitude `R_PL` (else the identity).
        pub random_pma_attitude: bool = true => ("", Bound::Any),
        /// `ρ − ρ_e` is uniform in `±rho_spread` (m); `ρ_e ± rho_spread` must lie within
        /// `[rho_min, rho_max]`.
        pub rho_spread: f64 = 0.05
            => ("m", Bound::NON_NEGATIVE, "rho_e ± rho_spread within [rho_min, rho_max]"),
        /// Each `s_i − s_e,i` is uniform in `±s_spread` (m); `s_e ± s_spread` must lie
        /// within `[s_min, s_max]`.
        pub s_spread: f64 = 0.02 => ("m", Bound::NON_NEGATIVE, "s_e ± s_spread within [s_min, s_max]"),
        /// `ρ̇` is uniform in `±rho_dot_max` (m/s), at most `RHO_DOT_LIMIT` (5 m/s): a
        /// faster start would end the episode at its first step (`velocity_limit`).
        pub rho_dot_max: f64 = 0.05 => ("m/s", Bound::range(0.0, RHO_DOT_LIMIT)),
        /// Each component of `Ω_L` is uniform in `±omega_l_max` (rad/s), at most
        /// `OMEGA_LIMIT` (50 rad/s).
        pub omega_l_max: f64 = 0.1 => ("rad/s", Bound::range(0.0, OMEGA_LIMIT)),
        /// Each component of `Ω_PL` is uniform in `±omega_pl_max` (rad/s), at most
        /// `OMEGA_LIMIT` (50 rad/s).
        pub omega_pl_max: f64 = 0.2 => ("rad/s", Bound::range(0.0, OMEGA_LIMIT)),
        /// Each `ṡ_i` is uniform in `±s_dot_max` (m/s), at most `S_DOT_LIMIT` (5 m/s).
        pub s_dot_max: f64 = 0.01 => ("m/s", Bound::range(0.0, S_DOT_LIMIT)),
    }
}

config_struct! {
    /// Per-episode randomisation of the physical parameters (the expert keeps nominal ones).
    pub struct DomainRandomization {
        /// `m_L` and `m_p` are each scaled by `1 + U(−mass_frac, mass_frac)`.
        pub mass_frac: f64 = 0.0 => ("", Bound::range(0.0, 0.9)),
        /// `J_L0` and `J_P0` are each scaled by `1 + U(−inertia_frac, inertia_frac)`.
        pub inertia_frac: f64 = 0.0 => ("", Bound::range(0.0, 0.9)),
        /// The actuator limits of an episode are scaled by `1 − U(0, actuator_frac)`
        /// (dimensionless): every `τ_max,i`, `u_max,i` and the half-range of `f_L` about its
        /// midpoint; at most 0.9, limits down to a tenth. At 0.5, limits down to half, the
        /// benchmark's saturation condition lies at the edge of the distribution; a larger
        /// fraction puts it inside, so that a policy meets it in training often and not only
        /// as its worst case. The action box stays `[-1, 1]^7`: an action means less force
        /// in a weaker episode.
        pub actuator_frac: f64 = 0.0 => ("", Bound::range(0.0, 0.9)),
        /// The observation noise of an episode is [`EnvConfig::obs_noise_std`] scaled by
        /// `1 − U(0, noise_frac)` (dimensionless, at most 1): at 1, every σ from 0 to
        /// `obs_noise_std`, so that a policy trained with noise also meets clean sensors (the
        /// benchmark's nominal condition) and not only noisy ones.
        pub noise_frac: f64 = 0.0 => ("", Bound::range(0.0, 1.0)),
    }
}

config_struct! {
    /// Random pushes: horizontal impulses applied at the CoM.
    pub struct Pushes {
        /// Probability of a push at each control step.
        pub probability: f64 = 0.0 => ("", Bound::range(0.0, 1.0)),
        /// Impulse magnitude range `[min, max]` (N·s), `min ≤ max`, uniform; direction
        /// uniform horizontal.
        pub impulse: [f64; 2] = [0.0, 0.0] => ("N·s", Bound::NON_NEGATIVE, "min ≤ max"),
    }
}

config_struct! {
    /// Weights of the reward terms (docs/tasks.md, "RMPBalance-v0"); they must sum to at
    /// most 1 so that the reward lies in `[0, 1]`.
    pub struct RewardWeights {
        /// Weight of the tilt term `min(1, Φ / tilt_scale_deg)`.
        pub tilt: f64 = 0.5 => ("", Bound::NON_NEGATIVE, "the seven weights sum to at most 1"),
        /// Weight of the leg-length term `min(1, ((ρ − ρ_e) / rho_scale)²)`.
        pub rho: f64 = 0.1 => ("", Bound::NON_NEGATIVE, "the seven weights sum to at most 1"),
        /// Weight of the proof-mass term `min(1, ‖s − s_e‖² / s_scale²)`.
        pub s: f64 = 0.1 => ("", Bound::NON_NEGATIVE, "the seven weights sum to at most 1"),
        /// Weight of the motion term `min(1, (ρ̇/0.5)² + ‖Ω_L‖² + (‖Ω_PL‖/2)² + ‖ṡ/0.5‖²)`.
        pub velocity: f64 = 0.15 => ("", Bound::NON_NEGATIVE, "the seven weights sum to at most 1"),
        /// Weight of the effort term `‖a‖² / 7` (clipped action).
        pub effort: f64 = 0.15 => ("", Bound::NON_NEGATIVE, "the seven weights sum to at most 1"),
        /// Weight of the action-rate term `min(1, ‖a_k − a_{k−1}‖² / 7)` (clipped applied
        /// actions of consecutive steps; none at an episode's first step): 0 by default, a
        /// cost of chatter when set.
        pub action_rate: f64 = 0.0 => ("", Bound::NON_NEGATIVE, "the seven weights sum to at most 1"),
        /// Weight of the success term: a cost of 1 at every step whose state fails the
        /// episode's success test ([`EnvConfig::success`]: tilt, `‖Ω_L‖` and `|ρ − ρ_e|`), 0 inside
        /// it. 0 by default; when set, the reward pays for what the benchmark counts, at every
        /// step rather than at the last one only.
        pub success: f64 = 0.0 => ("", Bound::NON_NEGATIVE, "the seven weights sum to at most 1"),
        /// Scale of the leg-length error (m).
        pub rho_scale: f64 = 0.05 => ("m", Bound::POSITIVE),
        /// Scale of the proof-mass error (m).
        pub s_scale: f64 = 0.03 => ("m", Bound::POSITIVE),
        /// Tilt at which the tilt term reaches its full cost (degrees): 90, the fall, by
        /// default; 180 makes the cost fall all the way from hanging to upright; a degree or
        /// less spends the whole weight on the last degree (the success test's tolerance is
        /// 2°).
        pub tilt_scale_deg: f64 = 90.0 => ("deg", Bound::range(0.1, 180.0)),
    }
}

config_struct! {
    /// What counts as a balanced end of episode (`info["is_success"]`).
    pub struct SuccessCriteria {
        /// Tilt at most this (degrees).
        pub tilt_deg: f64 = 2.0 => ("deg", Bound::POSITIVE),
        /// `‖Ω_L‖` at most this (rad/s).
        pub omega_l: f64 = 0.1 => ("rad/s", Bound::POSITIVE),
        /// `|ρ − ρ_e|` at most this (m).
        pub rho_error: f64 = 0.02 => ("m", Bound::POSITIVE),
    }
}

config_struct! {
    /// The residual-expert option: the agent's action is added to Theorem 1's before the sum
    /// is clipped to the box, `a = clip(a_T1(o) + scale · a_agent, −1, 1)`.
    ///
    /// `a_T1(o)` is the action of Theorem 1 ([`crate::env::expert_actions`]) on the
    /// observation `o` the agent acted on (noise and all, as the benchmark's expert acts),
    /// with the nominal [`EnvConfig::params`] and [`EnvConfig::gains`], mapped into the box as
    /// the expert policy applies it. A zero action is then exactly the expert policy; the
    /// reward's effort term and the benchmark see the applied (summed, clipped) action.
    pub struct ResidualExpert {
        /// Add Theorem 1's action to the agent's (off by default).
        pub enabled: bool = false => ("", Bound::Any),
        /// Factor of the agent's action (dimensionless), at most 2: enough to reach any action
        /// of the box from any action of the expert.
        pub scale: f64 = 1.0 => ("", Bound::range(0.0, 2.0)),
    }
}

config_struct! {
    /// The complete configuration of `RMPBalance-v0`: the one source of truth that the CLI,
    /// Gymnasium, SB3 and the benchmark all build.
    pub struct EnvConfig {
        /// Mechanism variant.
        pub model: Model = Model::Full => ("", Bound::Any),
        /// Nominal physical parameters.
        pub params: Params = Params::default() => ("", Bound::Any),
        /// The upright target set `S_L`; `ρ_e` within `[rho_min, rho_max]` and each `s_e,i`
        /// within `[s_min, s_max]` of `params`.
        pub targets: Targets = Targets::default() => ("", Bound::Any),
        /// Integration scheme.
        pub integrator: Integrator = Integrator::Rkmk4 => ("", Bound::Any),
        /// Control period (s). An episode lasts `max_episode_steps · dt` seconds: a new
        /// `dt` alone changes its duration (the Python envs warn), so give
        /// `max_episode_steps` with it.
        pub dt: f64 = 0.02 => ("s", Bound::range(bounds::MIN_DT, bounds::MAX_DT)),
        /// Integrator steps per control step (a physics step of `dt / substeps`).
        pub substeps: u32 = 2 => ("", Bound::Count { min: 1, max: bounds::MAX_SUBSTEPS }),
        /// Episode length in control steps before truncation: the duration is
        /// `max_episode_steps · dt` seconds.
        pub max_episode_steps: u32 = 1000 => ("", Bound::Count { min: 1, max: u32::MAX }),
        /// End the episode when the leg falls (tilt ≥ 90°, `info["reason"] == "fell"`): the
        /// CoM reaches the ground plane. Without it the RMP is the paper's 3D multibody
        /// pendulum, with no ground plane, free to hang (`RMPSwingUp-v0`).
        pub terminate_on_fall: bool = true => ("", Bound::Any),
        /// Actuator limits.
        pub action: ActionLimits = ActionLimits::default() => ("", Bound::Any),
        /// Start distribution.
        pub start: StartDistribution = StartDistribution::default() => ("", Bound::Any),
        /// Domain randomisation.
        pub randomization: DomainRandomization = DomainRandomization::default() => ("", Bound::Any),
        /// Random pushes.
        pub pushes: Pushes = Pushes::default() => ("", Bound::Any),
        /// Standard deviation of Gaussian noise added to each observation component.
        pub obs_noise_std: f64 = 0.0 => ("", Bound::NON_NEGATIVE),
        /// Reward weights.
        pub reward: RewardWeights = RewardWeights::default() => ("", Bound::Any),
        /// Success criteria.
        pub success: SuccessCriteria = SuccessCriteria::default() => ("", Bound::Any),
        /// Theorem 1 gains: those of the Lyapunov value reported in `info`, of the
        /// default expert and of the residual expert.
        pub gains: Gains = Gains::default() => ("", Bound::Any),
        /// The residual-expert option (off by default).
        pub residual: ResidualExpert = ResidualExpert::default() => ("", Bound::Any),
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
        self.check_bounds("")?;
        self.params.check_rules()?;
        self.targets.check_limits(&self.params)?;
        self.gains.check_rules()?;
        self.check_rules()
    }

    /// The rules that relate several fields (the bounds of each are in [`Self::FIELDS`]).
    fn check_rules(&self) -> Result<()> {
        let [f0, f1] = self.action.f_l;
        if f1 <= f0 {
            return Err(RmpError::Invalid { field: "action.f_l".into(), why: "need f_min < f_max".into() });
        }
        let st = &self.start;
        if self.terminate_on_fall && st.max_tilt_deg > 89.0 {
            return Err(RmpError::Invalid {
                field: "start.max_tilt_deg".into(),
                why: "at most 89 while terminate_on_fall holds (a start at 90° or more has fallen)".into(),
            });
        }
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
        let [i0, i1] = self.pushes.impulse;
        if i1 < i0 {
            return Err(RmpError::Invalid {
                field: "pushes.impulse".into(),
                why: "need 0 ≤ min ≤ max".into(),
            });
        }
        let r = &self.reward;
        if r.tilt + r.rho + r.s + r.velocity + r.effort + r.action_rate + r.success > 1.0 + 1e-12 {
            return Err(RmpError::Invalid {
                field: "reward".into(),
                why: "weights must sum to at most 1 (reward in [0, 1])".into(),
            });
        }
        Ok(())
    }
}
