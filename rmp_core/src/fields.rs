//! The configuration spec as data: every field of [`crate::Params`], [`crate::Gains`],
//! [`crate::Targets`] and [`crate::env::EnvConfig`] with its name, kind, unit, bound and
//! doc, as [`crate::State::FIELDS`] declares the state.
//!
//! Each struct is declared once, by `config_struct!` (a crate-private macro): its fields, their doc comments,
//! defaults, units and bounds in one place. The macro writes the struct (with its serde
//! derives), its `Default`, its table `FIELDS` and `check_bounds`, which checks every
//! field against its [`Bound`] and names the first offender by its path
//! (`action.tau_l[0]`). A struct's `validate()` runs `check_bounds` and then the rules
//! that relate several fields (`rho_min < rho_max`), which stay code. The bindings expose
//! the tables (`EnvConfig.fields()`), and the docs page, the Python keyword types and the
//! bound tests are generated from them: a new field is one entry here and its use.
//!
//! Why a table of our own and not `schemars` + `garde`: the structs hold nalgebra types
//! (which implement neither crate's traits, so every matrix and vector field would need
//! an adapter), the bounds are the crate's own constants ([`crate::bounds`]) and error
//! type ([`crate::RmpError`], whose messages the bindings and tests read), and the table
//! is forty lines of types. A JSON Schema is one function of the table away if a user
//! ever needs one.
//!
//! # Example
//! ```
//! use rmp_core::env::EnvConfig;
//! use rmp_core::fields::{Bound, Kind};
//! let dt = EnvConfig::FIELDS.iter().find(|f| f.name == "dt").unwrap();
//! assert_eq!(dt.unit, "s");
//! assert!(matches!(dt.bound, Bound::Range { min, max } if min == 1e-6 && max == 1.0));
//! let start = EnvConfig::FIELDS.iter().find(|f| f.name == "start").unwrap();
//! assert!(matches!(start.kind, Kind::Section { fields, .. } if fields.iter().any(|f| f.name == "max_tilt_deg")));
//! ```

use crate::error::{self, Result};
use nalgebra::{Matrix3, Vector3};

/// One field of a configuration struct.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldSpec {
    /// Its name, as serde (and Python) spell it.
    pub name: &'static str,
    /// What values it holds.
    pub kind: Kind,
    /// Its SI unit (`"m/s"`, `"N·m"`; `""`: dimensionless, or not a number).
    pub unit: &'static str,
    /// The range its values must lie in.
    pub bound: Bound,
    /// A rule that relates it to other fields, checked by the struct's own code
    /// (`"more than rho_min"`; `""`: none), for the docs.
    pub rule: &'static str,
    /// Its doc comment, one line per source line.
    pub doc: &'static str,
}

/// The kind of values a field holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// An `f64`.
    Float,
    /// A `u32` count.
    Count,
    /// A `bool`.
    Flag,
    /// `n` floats (`[f64; 2]`, `Vector3<f64>`).
    Vector(usize),
    /// A 3×3 matrix, as three rows.
    Matrix,
    /// One name of a unit enum.
    Choice(&'static [ChoiceSpec]),
    /// A nested struct, with its own fields.
    Section {
        /// Its fields.
        fields: &'static [FieldSpec],
        /// The struct's doc comment.
        doc: &'static str,
    },
}

/// One variant of a unit enum, as a configuration names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChoiceSpec {
    /// Its serde name (`"two_dof_ankle"`).
    pub name: &'static str,
    /// Its doc comment.
    pub doc: &'static str,
}

/// The values a field may take. Every number must be finite unless a bound says
/// otherwise; a vector's bound holds for each component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// Any value of the kind (a flag, a choice, a section, whose fields have their own).
    Any,
    /// Finite.
    Finite,
    /// In `[min, max]` (`max` may be `f64::INFINITY`: only at least `min`).
    Range {
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// In `(0, max]`.
    Positive {
        /// Upper bound.
        max: f64,
    },
    /// A count in `[min, max]`.
    Count {
        /// Least count.
        min: u32,
        /// Most count.
        max: u32,
    },
    /// Symmetric positive definite, each entry at most
    /// [`crate::bounds::MAX_MATRIX_ENTRY`] in magnitude.
    Spd,
    /// [`Bound::Spd`], or exactly zero.
    SpdOrZero,
    /// A rotation matrix (to [`crate::math::ROTATION_TOL`]).
    Rotation,
}

impl Bound {
    /// `[min, max]`.
    pub const fn range(min: f64, max: f64) -> Self {
        Self::Range { min, max }
    }
    /// `[0, ∞)`.
    pub const NON_NEGATIVE: Self = Self::Range { min: 0.0, max: f64::INFINITY };
    /// `(0, max]`.
    pub const fn positive(max: f64) -> Self {
        Self::Positive { max }
    }
    /// `(0, ∞)`.
    pub const POSITIVE: Self = Self::Positive { max: f64::INFINITY };
}

/// A type a configuration field may have: its [`Kind`] and its check against a [`Bound`].
pub trait Field {
    /// The kind of its values.
    const KIND: Kind;
    /// `Ok` if `self` lies within `bound`, else an error naming `path`.
    fn check(&self, path: &str, bound: &Bound) -> Result<()>;
}

fn scalar(path: &str, v: f64, bound: &Bound) -> Result<()> {
    match *bound {
        Bound::Any => Ok(()),
        Bound::Finite => error::finite(path, [v]),
        Bound::Range { min, max } => error::in_range(path, v, min, max),
        Bound::Positive { max } => {
            error::positive(path, v)?;
            error::in_range(path, v, 0.0, max)
        }
        _ => Err(unfit(path, bound)),
    }
}

fn unfit(path: &str, bound: &Bound) -> crate::RmpError {
    crate::RmpError::Invalid {
        field: path.into(),
        why: format!("the spec's bound {bound:?} does not fit its kind"),
    }
}

fn components(path: &str, v: &[f64], bound: &Bound) -> Result<()> {
    match bound {
        Bound::Finite => error::finite(path, v.iter().copied()),
        _ => v.iter().enumerate().try_for_each(|(i, &x)| scalar(&format!("{path}[{i}]"), x, bound)),
    }
}

impl Field for f64 {
    const KIND: Kind = Kind::Float;
    fn check(&self, path: &str, bound: &Bound) -> Result<()> {
        scalar(path, *self, bound)
    }
}

impl Field for u32 {
    const KIND: Kind = Kind::Count;
    fn check(&self, path: &str, bound: &Bound) -> Result<()> {
        match *bound {
            Bound::Any => Ok(()),
            Bound::Count { min, max } => error::count_in(path, (*self).into(), min.into(), max.into()),
            _ => Err(unfit(path, bound)),
        }
    }
}

impl Field for bool {
    const KIND: Kind = Kind::Flag;
    fn check(&self, path: &str, bound: &Bound) -> Result<()> {
        match bound {
            Bound::Any => Ok(()),
            _ => Err(unfit(path, bound)),
        }
    }
}

impl Field for [f64; 2] {
    const KIND: Kind = Kind::Vector(2);
    fn check(&self, path: &str, bound: &Bound) -> Result<()> {
        components(path, self, bound)
    }
}

impl Field for Vector3<f64> {
    const KIND: Kind = Kind::Vector(3);
    fn check(&self, path: &str, bound: &Bound) -> Result<()> {
        components(path, self.as_slice(), bound)
    }
}

impl Field for Matrix3<f64> {
    const KIND: Kind = Kind::Matrix;
    fn check(&self, path: &str, bound: &Bound) -> Result<()> {
        match bound {
            Bound::Any => Ok(()),
            Bound::Finite => error::finite(path, self.iter().copied()),
            Bound::Spd => error::spd(path, self),
            Bound::SpdOrZero if *self == Matrix3::zeros() => Ok(()),
            Bound::SpdOrZero => error::spd(path, self),
            Bound::Rotation => error::rotation(path, self, crate::math::ROTATION_TOL),
            _ => Err(unfit(path, bound)),
        }
    }
}

/// `prefix.name`, or `name` alone for an empty prefix.
pub fn join(prefix: &str, name: &str) -> String {
    if prefix.is_empty() { name.to_string() } else { format!("{prefix}.{name}") }
}

/// Declare a configuration struct and its spec at once. Each field reads
///
/// ```text
/// /// Its doc comment.
/// pub name: Type = default => ("unit", bound),
/// pub other: Type = default => ("unit", bound, "a rule across fields, for the docs"),
/// ```
///
/// optionally with `#[serde(...)]` after its docs. The struct derives `Debug`, `Clone`,
/// `Copy`, `PartialEq`, serde's traits with `deny_unknown_fields` and `default`, and gets
/// `Default` (the declared defaults), `FIELDS` ([`FieldSpec`]s in declaration order),
/// `check_bounds(prefix)` and an impl of [`Field`] as a [`Kind::Section`].
macro_rules! config_struct {
    (
        $(#[doc = $sdoc:literal])*
        pub struct $name:ident {
            $(
                $(#[doc = $doc:literal])*
                $(#[serde($($serde:tt)*)])?
                pub $field:ident : $ty:ty = $default:expr => ($unit:literal, $bound:expr $(, $rule:literal)?)
            ),* $(,)?
        }
    ) => {
        $(#[doc = $sdoc])*
        #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct $name {
            $(
                $(#[doc = $doc])*
                $(#[serde($($serde)*)])?
                pub $field: $ty,
            )*
        }

        impl Default for $name {
            fn default() -> Self {
                Self { $($field: $default),* }
            }
        }

        impl $name {
            /// The spec of every field, in declaration order ([`crate::fields`]).
            pub const FIELDS: &'static [$crate::fields::FieldSpec] = &[$(
                $crate::fields::FieldSpec {
                    name: stringify!($field),
                    kind: <$ty as $crate::fields::Field>::KIND,
                    unit: $unit,
                    bound: $bound,
                    rule: concat!($($rule)?),
                    doc: concat!($($doc, "\n"),*),
                }
            ),*];

            /// Check every field (nested sections' too) against its bound in
            /// [`Self::FIELDS`]; the error names the first offender by its path under
            /// `prefix`.
            pub fn check_bounds(&self, prefix: &str) -> $crate::error::Result<()> {
                let mut specs = Self::FIELDS.iter();
                $(
                    let spec = specs.next().expect("one spec per field");
                    $crate::fields::Field::check(
                        &self.$field,
                        &$crate::fields::join(prefix, stringify!($field)),
                        &spec.bound,
                    )?;
                )*
                Ok(())
            }
        }

        impl $crate::fields::Field for $name {
            const KIND: $crate::fields::Kind =
                $crate::fields::Kind::Section { fields: Self::FIELDS, doc: concat!($($sdoc, "\n"),*) };
            fn check(&self, path: &str, _bound: &$crate::fields::Bound) -> $crate::error::Result<()> {
                self.check_bounds(path)
            }
        }
    };
}
pub(crate) use config_struct;

/// Declare a unit enum that a configuration names by string, and its choices at once:
///
/// ```text
/// /// Its doc comment.
/// pub enum Name {
///     /// A variant's doc.
///     Variant => "serde_name",
/// }
/// default Variant
/// ```
///
/// It derives `Debug`, `Clone`, `Copy`, `PartialEq`, `Eq`, serde's traits (each variant
/// renamed to its name), `Default` (the variant after `default`), `CHOICES`
/// ([`ChoiceSpec`]s) and an impl of [`Field`] as a [`Kind::Choice`].
macro_rules! config_enum {
    (
        $(#[doc = $edoc:literal])*
        pub enum $name:ident {
            $(
                $(#[doc = $doc:literal])*
                $variant:ident => $serde:literal
            ),* $(,)?
        }
        default $default:ident
    ) => {
        $(#[doc = $edoc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
        pub enum $name {
            $(
                $(#[doc = $doc])*
                #[serde(rename = $serde)]
                $variant,
            )*
        }

        impl Default for $name {
            fn default() -> Self {
                Self::$default
            }
        }

        impl $name {
            /// Every variant with its name, in declaration order ([`crate::fields`]).
            pub const CHOICES: &'static [$crate::fields::ChoiceSpec] = &[$(
                $crate::fields::ChoiceSpec { name: $serde, doc: concat!($($doc, "\n"),*) }
            ),*];
        }

        impl $crate::fields::Field for $name {
            const KIND: $crate::fields::Kind = $crate::fields::Kind::Choice(Self::CHOICES);
            fn check(&self, _path: &str, _bound: &$crate::fields::Bound) -> $crate::error::Result<()> {
                Ok(())
            }
        }
    };
}
pub(crate) use config_enum;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::EnvConfig;
    use crate::names::{from_name, name_of};
    use crate::{Gains, Integrator, Model, Params, Phi, Targets, env::TiltSampling};

    /// The leaf paths of a serialised value: `a.b` for nested maps, a vector or matrix one leaf.
    fn leaves(prefix: &str, v: &serde_json::Value, out: &mut Vec<String>) {
        match v {
            serde_json::Value::Object(m) => m.iter().for_each(|(k, v)| leaves(&join(prefix, k), v, out)),
            _ => out.push(prefix.to_string()),
        }
    }

    fn spec_leaves(prefix: &str, fields: &[FieldSpec], out: &mut Vec<String>) {
        for f in fields {
            match f.kind {
                Kind::Section { fields: sub, .. } => spec_leaves(&join(prefix, f.name), sub, out),
                _ => out.push(join(prefix, f.name)),
            }
        }
    }

    #[test]
    fn the_tables_list_exactly_the_serialised_fields() {
        fn same<T: serde::Serialize + Default>(fields: &[FieldSpec]) {
            let mut serde_side = Vec::new();
            leaves("", &serde_json::to_value(T::default()).unwrap(), &mut serde_side);
            let mut table = Vec::new();
            spec_leaves("", fields, &mut table);
            serde_side.sort();
            table.sort();
            assert_eq!(serde_side, table);
        }
        same::<EnvConfig>(EnvConfig::FIELDS);
        same::<Params>(Params::FIELDS);
        same::<Gains>(Gains::FIELDS);
        same::<Targets>(Targets::FIELDS);
    }

    #[test]
    fn every_choice_is_its_variants_serde_name() {
        fn round_trip<T: serde::Serialize + serde::de::DeserializeOwned + Copy>(choices: &[ChoiceSpec]) {
            for c in choices {
                let v: T = from_name("choice", c.name).unwrap();
                assert_eq!(name_of(v), c.name);
                assert!(!c.doc.trim().is_empty(), "{} has no doc", c.name);
            }
        }
        round_trip::<Model>(Model::CHOICES);
        round_trip::<Integrator>(Integrator::CHOICES);
        round_trip::<TiltSampling>(TiltSampling::CHOICES);
        round_trip::<Phi>(Phi::CHOICES);
    }

    #[test]
    fn every_field_has_a_doc_and_every_default_lies_within_its_bound() {
        fn walk(fields: &[FieldSpec]) {
            for f in fields {
                assert!(!f.doc.trim().is_empty(), "{} has no doc", f.name);
                if let Kind::Section { fields: sub, doc } = f.kind {
                    assert!(!doc.trim().is_empty(), "{} has no struct doc", f.name);
                    walk(sub);
                }
            }
        }
        walk(EnvConfig::FIELDS);
        EnvConfig::default().check_bounds("").unwrap();
        EnvConfig::swing_up().check_bounds("").unwrap();
    }

    #[test]
    fn a_value_past_a_bound_is_named_by_its_path() {
        let mut c = EnvConfig::default();
        c.action.tau_l.y = 1e10;
        let e = c.check_bounds("").unwrap_err().to_string();
        assert!(e.starts_with("action.tau_l[1] = 10000000000 is outside [0, 1000000000]"), "{e}");
        let p = Params { m_l: -1.0, ..Params::default() };
        assert!(p.check_bounds("params").unwrap_err().to_string().starts_with("params.m_l must be positive"));
    }
}
