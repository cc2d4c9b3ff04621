//! `RMPBalance-v0`: the balance task as a batched environment.
//!
//! * [`spec`]: the configuration (one serde struct for every front end);
//! * [`observation`]: the observation vector and its bounds;
//! * [`action`]: the action box, the physical inputs, and Theorem 1 as an expert;
//! * [`start`]: start states, domain randomisation and pushes;
//! * [`reward`](mod@reward): reward, success and termination;
//! * [`output`]: what a reset or step reports for one env (its info keys declared once);
//! * [`episode`]: one env's slot and episode logic (reset, begin and finish a step);
//! * [`kernel`]: the machine code of a batch step (scalar, SIMD lanes, AVX2 lanes);
//! * [`batch`]: `N` envs reset and stepped together;
//! * [`columns`]: their outputs as one array per quantity.
//!
//! The modules import downwards only: `output` ← `episode` ← `kernel` ← `batch`, and
//! `output` ← `columns` ← `batch`.

pub mod action;
pub mod batch;
pub mod columns;
pub mod episode;
pub mod kernel;
pub mod observation;
pub mod output;
pub mod reward;
pub mod spec;
pub mod start;

pub use action::{
    action_to_input, action_to_input_within, applied_action, applied_action_within, episode_limits,
    expert_actions, input_to_action, input_to_action_within,
};
pub use batch::{BatchEnv, SEGMENT_WORK};
pub use columns::{Column, FinalColumns, InfoColumns, OutputColumns};
pub use episode::AutoresetMode;
pub use kernel::Kernel;
pub use observation::{ACT_DIM, OBS_DIM, decode, encode, observation_bounds};
pub use output::{EnvOutput, INFO_KEYS, StepInfo};
pub use reward::{RewardTerms, Termination, action_rate_cost, is_success, reward, reward_terms, termination};
pub use spec::{
    ActionLimits, DomainRandomization, EnvConfig, Pushes, ResidualExpert, RewardWeights, StartDistribution,
    SuccessCriteria, TiltSampling,
};
