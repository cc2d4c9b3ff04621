//! # rmp_core
//!
//! The Reaction Mass Pendulum (Sanyal & Goswami) as a simulation library:
//!
//! * [`model`]: parameters, state and the equations of motion of Proposition 1
//!   (eqs. 1–12) with its variants, and the energy;
//! * [`integrator`]: a rotation-preserving fourth-order Runge–Kutta–Munthe-Kaas step,
//!   and classical RK4 for comparison;
//! * [`control`]: Theorem 1's law (eqs. 28–30) and its Morse–Lyapunov function;
//! * [`analysis`]: equilibria and linearisation (Proposition 2);
//! * [`scenario`]: the simulation of Section 5;
//! * [`env`](mod@env): a batched reinforcement-learning environment, `RMPBalance-v0`;
//! * [`mpc`]: sampling model-predictive control (MPPI) on the env's nominal model;
//! * [`bounds`]: the upper bound of every size and count a caller can ask for;
//! * [`names`]: the string names of the enums (serde's, one mechanism for all).
//! * [`fields`]: the configuration spec as data (each field's unit, bound and doc).
//!
//! Frames: `Ω_L` is in the leg frame {L}; `Ω_PL`, `Ω_P`, `s` are in the PMA frame {P};
//! gravity points along `+e3` of the inertial frame {I}.

pub mod analysis;
pub mod bounds;
pub mod control;
pub mod env;
pub mod error;
pub mod fields;
pub mod integrator;
pub mod lanes;
pub mod math;
pub mod model;
pub mod mpc;
pub mod names;
mod pool;
pub mod scenario;
mod serde_repr;

pub use control::{Gains, Phi, Targets, lyapunov, lyapunov_rate, theorem1};
pub use error::{Result, RmpError};
pub use integrator::Integrator;
pub use model::{Derivative, Input, Model, Params, State, derivative, energy, power};
