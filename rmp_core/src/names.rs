//! The names of the enums that Python, the configurations and the benchmarks spell as
//! strings ([`crate::Model`], [`crate::Integrator`], [`crate::env::AutoresetMode`],
//! [`crate::env::Kernel`], [`crate::env::TiltSampling`], [`crate::analysis::Equilibrium`]):
//! one mechanism, serde's. Each enum declares its names once, by
//! `#[serde(rename_all = "snake_case")]`; a configuration's JSON, a snapshot, and a
//! name passed alone ([`from_name`], [`name_of`]) all read them there.

use crate::error::{Result, RmpError};
use serde::Serialize;
use serde::de::{DeserializeOwned, value::StrDeserializer};

/// The variant of `T` called `name` (its serde name), or an error naming `field` that
/// lists the names serde knows.
///
/// # Example
/// ```
/// use rmp_core::{Model, names::from_name};
/// assert_eq!(from_name::<Model>("model", "two_dof_ankle").unwrap(), Model::TwoDofAnkle);
/// let e = from_name::<Model>("model", "rigid").unwrap_err().to_string();
/// assert!(e.starts_with("model: unknown variant `rigid`, expected one of `full`"));
/// ```
pub fn from_name<T: DeserializeOwned>(field: &str, name: &str) -> Result<T> {
    T::deserialize(StrDeserializer::<serde::de::value::Error>::new(name))
        .map_err(|e| RmpError::Invalid { field: field.into(), why: e.to_string() })
}

/// The serde name of a unit variant.
///
/// # Example
/// ```
/// use rmp_core::{env::Kernel, names::{from_name, name_of}};
/// assert_eq!(name_of(Kernel::LanesAvx2), "lanes_avx2");
/// assert_eq!(from_name::<Kernel>("kernel", &name_of(Kernel::Lanes)).unwrap(), Kernel::Lanes);
/// ```
///
/// # Panics
/// If `value` does not serialise to a string (not a unit variant).
pub fn name_of<T: Serialize>(value: T) -> String {
    match serde_json::to_value(value) {
        Ok(serde_json::Value::String(s)) => s,
        other => panic!("not a unit variant: {other:?}"),
    }
}
