//! The reward, the success test and the reasons an episode ends.

use crate::env::observation::rates_within_limits;
use crate::env::spec::EnvConfig;
use crate::model::{Model, Params, State};
use serde::{Deserialize, Serialize};

/// Why an episode terminated (`info["reason"]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[repr(u8)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// Still running (or truncated by the time limit).
    #[default]
    None = 0,
    /// The leg fell: tilt ≥ 90°, the CoM reached the ground plane (only with
    /// [`EnvConfig::terminate_on_fall`]).
    Fell = 1,
    /// `ρ` left `[ρ_min, ρ_max]`.
    LegLimit = 2,
    /// A proof mass left `[s_min, s_max]`.
    MassLimit = 3,
    /// A rate left the observation bounds.
    VelocityLimit = 4,
    /// The state became NaN or infinite; the env keeps the last finite state, the one
    /// at the start of the step (after its push, if that was finite).
    NonFinite = 5,
}

impl Termination {
    /// The names of the reasons, indexed by their code.
    pub const NAMES: [&'static str; 6] =
        ["", "fell", "leg_limit", "mass_limit", "velocity_limit", "non_finite"];

    /// The reason's name, as reported in `info["reason"]`.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

impl From<Termination> for u8 {
    /// The reason's code (its column in [`crate::env::InfoColumns`]).
    fn from(t: Termination) -> u8 {
        t as u8
    }
}

/// Check the state against the episode-ending conditions of `config`, in order of
/// precedence (the limits are the nominal `config.params`').
#[inline]
pub fn termination(config: &EnvConfig, x: &State) -> Termination {
    if !x.is_finite() { Termination::NonFinite } else { limit_reason(config, x) }
}

/// [`termination`] for a state known to be finite.
#[inline]
pub(crate) fn limit_reason(config: &EnvConfig, x: &State) -> Termination {
    let params: &Params = &config.params;
    if config.terminate_on_fall && x.r_l[(2, 2)] >= 0.0 {
        // −e3ᵀ Γ_L ≤ 0 ⇔ tilt ≥ 90°
        Termination::Fell
    } else if x.rho < params.rho_min || x.rho > params.rho_max {
        Termination::LegLimit
    } else if (0..3).any(|i| x.s[i] < params.s_min || x.s[i] > params.s_max) {
        Termination::MassLimit
    } else if !rates_within_limits(x) {
        Termination::VelocityLimit
    } else {
        Termination::None
    }
}

/// The reward `r = 1 − Σ_k w_k c_k ∈ [0, 1]` with costs `c_k ∈ [0, 1]`:
///
/// * tilt `c = min(1, Φ / tilt_scale_deg)` (90° by default: the fall),
/// * leg length `c = min(1, ((ρ − ρ_e)/rho_scale)²)`,
/// * proof masses `c = min(1, ‖s − s_e‖² / s_scale²)`,
/// * motion `c = min(1, (ρ̇/0.5)² + ‖Ω_L‖² + ‖Ω_PL/2‖² + ‖ṡ/0.5‖²)`,
/// * success `c = 0` where the state passes the success test ([`is_success`]), 1 elsewhere,
/// * effort `c = ‖a‖²/7` for the clipped action `a ∈ [-1, 1]^7`; with
///   [`Model::FixedMasses`] the proof-mass components `a_4..a_6` (which move nothing)
///   cost nothing, so `c = (a_0² + … + a_3²)/7`, what the same leg and ankle actions
///   cost in the full model.
///
/// Heading does not enter: `Φ` depends on `Γ_L` alone. It is
/// [`RewardTerms::total`] of [`reward_terms`], bit for bit.
#[inline]
pub fn reward(config: &EnvConfig, x: &State, action: &[f32; 7]) -> f64 {
    reward_at(config, x, x.tilt(), action)
}

/// [`reward`] with the tilt (radians) already computed.
#[inline]
pub(crate) fn reward_at(config: &EnvConfig, x: &State, tilt: f64, action: &[f32; 7]) -> f64 {
    reward_terms_at(config, x, tilt, action).total()
}

/// The reward's terms (`info["reward_terms"]`): the constant `alive = 1` and, for each
/// weight of [`crate::env::RewardWeights`], its contribution `−w_k c_k ≤ 0`, so that the
/// reward is their sum, `r = alive + tilt + rho + s + velocity + effort + action_rate + success`, as Gymnasium's
/// MuJoCo envs report `reward_survive`, `reward_ctrl`, ... A step that reports no reward
/// (a reset, a non-finite step) has all terms zero ([`RewardTerms::ZERO`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RewardTerms {
    /// The constant 1 that the costs are taken from.
    pub alive: f64,
    /// `−w_tilt c_tilt`.
    pub tilt: f64,
    /// `−w_rho c_rho` (leg length).
    pub rho: f64,
    /// `−w_s c_s` (proof masses).
    pub s: f64,
    /// `−w_velocity c_motion`.
    pub velocity: f64,
    /// `−w_effort c_effort`.
    pub effort: f64,
    /// `−w_action_rate c_rate` ([`action_rate_cost`] of this step's and the previous
    /// step's actions; zero on an episode's first step, and in [`reward_terms`], which
    /// has no memory of the previous action).
    #[serde(default)]
    pub action_rate: f64,
    /// `−w_success c_success`: `−w_success` at a step whose state fails the success test,
    /// 0 at one that passes it.
    #[serde(default)]
    pub success: f64,
}

impl RewardTerms {
    /// Number of terms.
    pub const COUNT: usize = 8;
    /// The terms' names, in the order of [`RewardTerms::values`].
    pub const NAMES: [&'static str; Self::COUNT] =
        ["alive", "tilt", "rho", "s", "velocity", "effort", "action_rate", "success"];
    /// All terms zero: no reward.
    pub const ZERO: Self = Self {
        alive: 0.0,
        tilt: 0.0,
        rho: 0.0,
        s: 0.0,
        velocity: 0.0,
        effort: 0.0,
        action_rate: 0.0,
        success: 0.0,
    };

    /// The terms in the order of [`RewardTerms::NAMES`].
    #[inline]
    pub fn values(&self) -> [f64; Self::COUNT] {
        [self.alive, self.tilt, self.rho, self.s, self.velocity, self.effort, self.action_rate, self.success]
    }

    /// The reward: the terms summed from the left, in the order of
    /// [`RewardTerms::NAMES`] (`a − b` and `a + (−b)` round alike, so this is
    /// `1 − w_tilt c_tilt − …` bit for bit, and Python's `sum(terms.values())` too).
    #[inline]
    pub fn total(&self) -> f64 {
        self.values().iter().fold(0.0, |acc, v| acc + v)
    }
}

/// The terms of [`reward`].
///
/// # Example
/// ```
/// use rmp_core::env::{EnvConfig, reward, reward_terms};
/// let (config, x) = (EnvConfig::default(), rmp_core::scenario::paper_initial_state());
/// let a = [0.5, 0.1, -0.2, 0.0, 0.3, 0.0, -1.0];
/// let t = reward_terms(&config, &x, &a);
/// assert_eq!(t.total(), reward(&config, &x, &a));
/// assert!(t.tilt < 0.0 && t.alive == 1.0);
/// ```
#[inline]
pub fn reward_terms(config: &EnvConfig, x: &State, action: &[f32; 7]) -> RewardTerms {
    reward_terms_at(config, x, x.tilt(), action)
}

/// [`reward_terms`] with the tilt (radians) already computed.
#[inline]
pub(crate) fn reward_terms_at(config: &EnvConfig, x: &State, tilt: f64, action: &[f32; 7]) -> RewardTerms {
    let w = &config.reward;
    let t = &config.targets;
    let balanced = w.success == 0.0 || success_at(config, x, tilt);
    let tilt = (tilt / w.tilt_scale_deg.to_radians()).min(1.0);
    let dr = (x.rho - t.rho_e) / w.rho_scale;
    let ds = (x.s - t.s_e).norm_squared() / (w.s_scale * w.s_scale);
    let motion = (x.rho_dot / 0.5).powi(2)
        + x.omega_l.norm_squared()
        + 0.25 * x.omega_pl.norm_squared()
        + 4.0 * x.s_dot.norm_squared();
    let effort =
        action[..effort_components(config.model)].iter().map(|a| (*a as f64) * (*a as f64)).sum::<f64>()
            / 7.0;
    RewardTerms {
        alive: 1.0,
        tilt: -(w.tilt * tilt),
        rho: -(w.rho * (dr * dr).min(1.0)),
        s: -(w.s * ds.min(1.0)),
        velocity: -(w.velocity * motion.min(1.0)),
        effort: -(w.effort * effort.min(1.0)),
        action_rate: 0.0,
        // No test at all where the term is off (the default): the step costs what it did.
        success: if balanced { 0.0 } else { -w.success },
    }
}

/// The action-rate cost `min(1, ‖a − a_prev‖² / 7)` of two consecutive clipped actions
/// (weighted by [`crate::env::RewardWeights::action_rate`]; the batch subtracts it from
/// [`reward`], which has no memory of the previous action).
#[inline]
pub fn action_rate_cost(prev: &[f32; 7], action: &[f32; 7]) -> f64 {
    let d2: f64 = prev.iter().zip(action).map(|(p, a)| (f64::from(*a) - f64::from(*p)).powi(2)).sum();
    (d2 / 7.0).min(1.0)
}

/// The action components the effort term charges: all seven, or the leg force and
/// ankle torque alone when the proof masses are fixed (their forces do nothing).
#[inline]
pub fn effort_components(model: Model) -> usize {
    match model {
        Model::FixedMasses => 4,
        Model::Full | Model::TwoDofAnkle => 7,
    }
}

/// Balanced: upright within `success.tilt_deg`, `‖Ω_L‖ ≤ success.omega_l`, and
/// `|ρ − ρ_e| ≤ success.rho_error`.
#[inline]
pub fn is_success(config: &EnvConfig, x: &State) -> bool {
    success_at(config, x, x.tilt())
}

/// [`is_success`] with the tilt (radians) already computed.
#[inline]
pub(crate) fn success_at(config: &EnvConfig, x: &State, tilt: f64) -> bool {
    let s = &config.success;
    tilt.to_degrees() <= s.tilt_deg
        && x.omega_l.norm() <= s.omega_l
        && (x.rho - config.targets.rho_e).abs() <= s.rho_error
}
