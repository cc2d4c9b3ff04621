//! The RMP model: parameters, state, equations of motion and energy.

mod centroidal;
mod dynamics;
mod energy;
mod params;
mod state;

pub use centroidal::{centroidal_inertia, com, proof_mass_positions};
pub(crate) use dynamics::cardan_rate_correction;
pub(crate) use dynamics::solve_spd3;
pub use dynamics::{
    Derivative, DerivativeOf, Model, cardan_angles, cardan_attitude, cardan_beta, derivative, derivative_of,
    project_onto_cardan,
};
pub use energy::{energy, kinetic_energy, kinetic_energy_of, potential_energy, potential_energy_of, power};
pub use params::{Inertial, Params};
pub use state::{Field, FieldKind, Input, InputOf, STATE_LEN, State, StateOf, tilt_of};
