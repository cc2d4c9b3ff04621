//! The records a batch writes for each env at each reset and step: [`EnvOutput`] and its
//! [`StepInfo`], whose keys are declared once, in [`info_keys!`](crate::env::output),
//! for the records, the columns ([`crate::env::columns`]) and the front ends alike.

use crate::env::observation::OBS_DIM;
use crate::env::reward::{RewardTerms, Termination};
use serde::{Deserialize, Serialize};

/// The info keys of a step, declared once (as EnvPool's `StateSpec` declares a state):
/// each key's doc, name, type in a [`StepInfo`] and type in its column (and numpy
/// array), with its serde attribute if any. `info_keys!(m)` calls the macro `m` with the
/// list: [`StepInfo`], [`INFO_KEYS`], [`crate::env::InfoColumns`] and its writers are
/// generated from it, and the bindings and Python read [`INFO_KEYS`]. A new key is one
/// entry here (and the code that computes it). `reward_terms` ([`RewardTerms`]), a
/// record of named terms, follows the keys in every form.
macro_rules! info_keys {
    ($m:ident) => {
        $m! {
            /// Tilt from upright (degrees).
            tilt_deg: f64 => f64, serde(with = "crate::serde_repr::float");
            /// Theorem 1's `V = V_L + V_P` with the configured gains.
            lyapunov: f64 => f64, serde(with = "crate::serde_repr::float");
            /// Total energy `E = T + V_grav` (J).
            energy: f64 => f64, serde(with = "crate::serde_repr::float");
            /// Balanced within the success criteria.
            is_success: bool => bool;
            /// Why the episode terminated, if it did (in a column: the
            /// [`Termination`](crate::env::Termination) code).
            reason: Termination => u8;
        }
    };
}
pub(crate) use info_keys;

macro_rules! step_info {
    ($( $(#[doc = $doc:literal])* $key:ident : $ty:ty => $col:ty $(, serde($($serde:tt)*))? ; )*) => {
        /// What `info` reports about one env at one instant: the keys of [`INFO_KEYS`],
        /// then the reward's terms.
        /// The energies of a finite but enormous state (after an absurd push) can be `inf`;
        /// snapshots carry them exactly.
        #[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
        pub struct StepInfo {
            $(
                $(#[doc = $doc])*
                $(#[serde($($serde)*)])?
                pub $key: $ty,
            )*
            /// The terms of the step's reward, which sum to it (all zero after a reset).
            #[serde(default)]
            pub reward_terms: RewardTerms,
        }

        /// The names of the info keys, in order (Python's `INFO_KEYS`); `reward_terms`
        /// follows them, a dict of [`RewardTerms::NAMES`].
        pub const INFO_KEYS: [&str; [$(stringify!($key)),*].len()] = [$(stringify!($key)),*];
    };
}
info_keys!(step_info);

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
