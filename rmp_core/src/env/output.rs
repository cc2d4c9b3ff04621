//! The records a batch writes for each env at each reset and step: [`EnvOutput`] and its
//! [`StepInfo`].

use crate::env::observation::OBS_DIM;
use crate::env::reward::{RewardTerms, Termination};
use serde::{Deserialize, Serialize};

/// What `info` reports about one env at one instant. The energies of a finite but
/// enormous state (after an absurd push) can be `inf`; snapshots carry them exactly.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StepInfo {
    /// Tilt from upright (degrees).
    #[serde(with = "crate::serde_float")]
    pub tilt_deg: f64,
    /// Theorem 1's `V = V_L + V_P` with the configured gains.
    #[serde(with = "crate::serde_float")]
    pub lyapunov: f64,
    /// Total energy `E = T + V_grav` (J).
    #[serde(with = "crate::serde_float")]
    pub energy: f64,
    /// Balanced within the success criteria.
    pub is_success: bool,
    /// Why the episode terminated, if it did.
    pub reason: Termination,
    /// The terms of the step's reward, which sum to it (all zero after a reset).
    #[serde(default)]
    pub reward_terms: RewardTerms,
}

/// The outputs of one env for the last reset or step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EnvOutput {
    /// Observation (after any same-step reset: the new episode's first).
    pub obs: [f32; OBS_DIM],
    /// Reward of the step.
    pub reward: f32,
    /// The episode terminated at this step.
    pub terminated: bool,
    /// The episode hit the time limit at this step.
    pub truncated: bool,
    /// Info about `obs`.
    pub info: StepInfo,
    /// [`crate::env::AutoresetMode::SameStep`]: the env ended and was reset at this step.
    pub has_final: bool,
    /// The last observation of the ended episode (valid when `has_final`).
    pub final_obs: [f32; OBS_DIM],
    /// Info about `final_obs` (valid when `has_final`).
    pub final_info: StepInfo,
}

impl Default for EnvOutput {
    fn default() -> Self {
        Self {
            obs: [0.0; OBS_DIM],
            reward: 0.0,
            terminated: false,
            truncated: false,
            info: StepInfo::default(),
            has_final: false,
            final_obs: [0.0; OBS_DIM],
            final_info: StepInfo::default(),
        }
    }
}
