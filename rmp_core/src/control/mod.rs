//! Control: Theorem 1's law and its Morse–Lyapunov function; a learned policy's actor.

mod gains;
pub mod mlp;
mod theorem1;

pub use gains::{Gains, Phi, Targets};
pub use theorem1::{lyapunov, lyapunov_leg, lyapunov_pma, lyapunov_rate, lyapunov_shaping, theorem1};
