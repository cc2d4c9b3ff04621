//! The typed configuration objects `Params`, `Gains`, `Targets` and `EnvConfig`:
//! `#[pyclass]` wrappers of the core's serde structs, validated once, when built.
//!
//! Keywords and dicts are read straight into the serde struct ([`crate::pyserde`]): no
//! JSON in between, so a float crosses exactly and NaN reaches the core's `validate()`,
//! which names its field; a wrong type is named by its field path too
//! (`action.tau_l: invalid type: ...`). A field added to a core struct needs nothing
//! here. Every binding that takes a configuration takes either the typed object
//! (used as it is) or a dict (read and validated once per call, [`arg`]).

use crate::errors::guard;
use crate::pyserde::{describe, from_py, mapping_items, to_py};
use pyo3::exceptions::{PyAttributeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple, PyType};
use rmp_core::env::EnvConfig;
use rmp_core::fields::{Bound as FieldBound, FieldSpec, Kind};
use rmp_core::{Gains, Params, RmpError, Targets};
use serde::Serialize;
use serde::de::DeserializeOwned;

/// A core struct that a typed object wraps.
pub trait Section: Serialize + DeserializeOwned + Default + Clone + PartialEq {
    /// The field path of the whole value in messages (`params`, ...; `""`: the fields of
    /// a configuration are named alone, `dt`, `action.tau_l`).
    const ROOT: &'static str;
    /// Only plain fields (no nested sections): merging into the defaults is then what
    /// serde's `#[serde(default)]` does, and a dict is read directly.
    const FLAT: bool;
    /// The core's spec of its fields ([`rmp_core::fields`]).
    const FIELDS: &'static [FieldSpec];
    /// The core's validation.
    fn check(&self) -> Result<(), RmpError>;
    /// A field that reads as a typed object rather than plain values (`EnvConfig.params`).
    fn typed_field<'py>(&self, _py: Python<'py>, _name: &str) -> Option<PyResult<Bound<'py, PyAny>>> {
        None
    }
}

impl Section for Params {
    const FIELDS: &'static [FieldSpec] = Params::FIELDS;
    const ROOT: &'static str = "params";
    const FLAT: bool = true;
    fn check(&self) -> Result<(), RmpError> {
        self.validate()
    }
}

impl Section for Gains {
    const FIELDS: &'static [FieldSpec] = Gains::FIELDS;
    const ROOT: &'static str = "gains";
    const FLAT: bool = true;
    fn check(&self) -> Result<(), RmpError> {
        self.validate()
    }
}

impl Section for Targets {
    const FIELDS: &'static [FieldSpec] = Targets::FIELDS;
    const ROOT: &'static str = "targets";
    const FLAT: bool = true;
    /// Alone: the limits of `ρ_e` and `s_e` are the parameters', checked where the
    /// targets meet them (a physics call, an `EnvConfig`).
    fn check(&self) -> Result<(), RmpError> {
        self.validate_alone()
    }
}

impl Section for EnvConfig {
    const FIELDS: &'static [FieldSpec] = EnvConfig::FIELDS;
    const ROOT: &'static str = "";
    const FLAT: bool = false;
    fn check(&self) -> Result<(), RmpError> {
        self.validate()
    }
    fn typed_field<'py>(&self, py: Python<'py>, name: &str) -> Option<PyResult<Bound<'py, PyAny>>> {
        match name {
            "params" => Some(Bound::new(py, PyParams { inner: self.params }).map(Bound::into_any)),
            "gains" => Some(Bound::new(py, PyGains { inner: self.gains }).map(Bound::into_any)),
            "targets" => Some(Bound::new(py, PyTargets { inner: self.targets }).map(Bound::into_any)),
            _ => None,
        }
    }
}

fn shown(root: &str) -> &str {
    if root.is_empty() { "config" } else { root }
}

/// Merge `layer` (a mapping) into `base` key by key: a key whose value in `base` is a
/// dict (a section) takes a mapping, merged in turn; any other key is replaced. A layer
/// that is not a mapping is a `TypeError` naming `path`.
fn merge_into(base: &Bound<'_, PyDict>, layer: &Bound<'_, PyAny>, path: &str) -> PyResult<()> {
    let Some(items) = mapping_items(layer, typed_to_dict)? else {
        return Err(PyTypeError::new_err(format!(
            "{}: expected a dict, got {}",
            shown(path),
            describe(layer)
        )));
    };
    for (k, v) in items {
        match base.get_item(&k)? {
            Some(sub) if sub.is_instance_of::<PyDict>() => {
                let key = k.str()?;
                let sub_path = if path.is_empty() { key.to_string() } else { format!("{path}.{key}") };
                merge_into(sub.cast::<PyDict>()?, &v, &sub_path)?;
            }
            _ => base.set_item(k, v)?,
        }
    }
    Ok(())
}

/// `base` (the defaults when `None`) with `values` and then `changes` merged in, read
/// and validated: the one way every typed object is made.
pub fn build<T: Section>(
    py: Python<'_>,
    base: Option<&T>,
    values: Option<&Bound<'_, PyAny>>,
    changes: Option<&Bound<'_, PyDict>>,
) -> PyResult<T> {
    let values = values.filter(|v| !v.is_none());
    let changes = changes.filter(|c| !c.is_empty());
    let value: T = match (base, values, changes) {
        (None, None, None) => return Ok(T::default()),
        (Some(b), None, None) => return Ok(b.clone()),
        // Into the defaults, a flat dict is read as it is (missing fields: defaults).
        (None, Some(v), None) if T::FLAT && v.is_exact_instance_of::<PyDict>() => {
            from_py(T::ROOT, v, typed_to_dict)?
        }
        (None, None, Some(c)) if T::FLAT => from_py(T::ROOT, c.as_any(), typed_to_dict)?,
        _ => {
            let d = match (T::FLAT, base) {
                (true, None) => PyDict::new(py),
                (_, b) => to_py(py, b.unwrap_or(&T::default()))?.cast_into::<PyDict>()?,
            };
            if let Some(v) = values {
                merge_into(&d, v, T::ROOT)?;
            }
            if let Some(c) = changes {
                merge_into(&d, c.as_any(), T::ROOT)?;
            }
            from_py(T::ROOT, d.as_any(), typed_to_dict)?
        }
    };
    guard(|| value.check())?;
    Ok(value)
}

/// A typed configuration object of the bindings.
pub trait Typed: pyo3::PyClass + Sized {
    /// The core struct it wraps.
    type Inner: Section;
    /// The wrapped struct.
    fn inner(&self) -> &Self::Inner;
}

/// A binding's configuration argument: the typed object's struct as it is (validated
/// when it was made), a dict (or keywords' mapping) read and validated now, or the
/// defaults for `None`.
pub fn arg<C: Typed + Sync>(obj: Option<&Bound<'_, PyAny>>) -> PyResult<C::Inner>
where
    C::Inner: Clone,
{
    match obj {
        None => Ok(C::Inner::default()),
        Some(o) if o.is_none() => Ok(C::Inner::default()),
        Some(o) => match o.cast::<C>() {
            Ok(c) => Ok(c.borrow().inner().clone()),
            Err(_) => build::<C::Inner>(o.py(), None, Some(o), None),
        },
    }
}

/// The dict of a typed object, or `None` if `o` is not one.
pub fn typed_to_dict<'py>(o: &Bound<'py, PyAny>) -> PyResult<Option<Bound<'py, PyDict>>> {
    fn dict<'py, T: Serialize>(py: Python<'py>, v: &T) -> PyResult<Option<Bound<'py, PyDict>>> {
        Ok(Some(to_py(py, v)?.cast_into::<PyDict>()?))
    }
    let py = o.py();
    if let Ok(c) = o.cast::<PyParams>() {
        return dict(py, &c.get().inner);
    }
    if let Ok(c) = o.cast::<PyGains>() {
        return dict(py, &c.get().inner);
    }
    if let Ok(c) = o.cast::<PyTargets>() {
        return dict(py, &c.get().inner);
    }
    if let Ok(c) = o.cast::<PyEnvConfig>() {
        return dict(py, &c.get().inner);
    }
    Ok(None)
}

/// The entries of `d` that differ from `base`'s, nested sections compared key by key.
fn differences<'py>(
    d: &Bound<'py, PyDict>,
    base: &Bound<'py, PyDict>,
) -> PyResult<Vec<(String, Bound<'py, PyAny>)>> {
    let mut out = Vec::new();
    for (k, v) in d.iter() {
        let key = k.str()?.to_string();
        match base.get_item(&k)? {
            Some(b) if b.eq(&v)? => {}
            Some(b) if b.is_instance_of::<PyDict>() && v.is_instance_of::<PyDict>() => {
                let sub = PyDict::new(d.py());
                for (sk, sv) in differences(v.cast::<PyDict>()?, b.cast::<PyDict>()?)? {
                    sub.set_item(sk, sv)?;
                }
                out.push((key, sub.into_any()));
            }
            _ => out.push((key, v)),
        }
    }
    Ok(out)
}

/// `Name(field=value, ...)` with the fields that differ from the defaults: evaluated,
/// it builds an equal object.
fn repr<T: Section>(py: Python<'_>, name: &str, v: &T) -> PyResult<String> {
    let d = to_py(py, v)?.cast_into::<PyDict>()?;
    let base = to_py(py, &T::default())?.cast_into::<PyDict>()?;
    let parts: PyResult<Vec<String>> =
        differences(&d, &base)?.into_iter().map(|(k, v)| Ok(format!("{k}={}", v.repr()?))).collect();
    Ok(format!("{name}({})", parts?.join(", ")))
}

/// Field `name` of `v`: a plain Python value (a fresh copy), or a typed object.
fn field<'py, T: Section>(py: Python<'py>, cls: &str, v: &T, name: &str) -> PyResult<Bound<'py, PyAny>> {
    if let Some(typed) = v.typed_field(py, name) {
        return typed;
    }
    let d = to_py(py, v)?.cast_into::<PyDict>()?;
    d.get_item(name)?
        .ok_or_else(|| PyAttributeError::new_err(format!("'{cls}' object has no attribute '{name}'")))
}

/// `dir()`: the methods and the fields.
fn dir<'py, T: Section>(slf: &Bound<'py, PyAny>, v: &T) -> PyResult<Bound<'py, PyList>> {
    let py = slf.py();
    let names =
        py.import("builtins")?.getattr("object")?.getattr("__dir__")?.call1((slf,))?.cast_into::<PyList>()?;
    for (k, _) in to_py(py, v)?.cast_into::<PyDict>()?.iter() {
        names.append(k)?;
    }
    Ok(names)
}

/// A doc comment as prose: rustdoc's leading space of each line dropped.
fn doc_text(doc: &str) -> String {
    doc.lines().map(|l| l.strip_prefix(' ').unwrap_or(l)).collect::<Vec<_>>().join("\n").trim().to_string()
}

fn bound_dict<'py>(py: Python<'py>, bound: &FieldBound) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let kind = match *bound {
        FieldBound::Any => "any",
        FieldBound::Finite => "finite",
        FieldBound::Range { min, max } => {
            d.set_item("min", min)?;
            d.set_item("max", max)?;
            "range"
        }
        FieldBound::Positive { max } => {
            d.set_item("max", max)?;
            "positive"
        }
        FieldBound::Count { min, max } => {
            d.set_item("min", min)?;
            d.set_item("max", max)?;
            "count"
        }
        FieldBound::Spd => "spd",
        FieldBound::SpdOrZero => "spd_or_zero",
        FieldBound::Rotation => "rotation",
    };
    d.set_item("kind", kind)?;
    Ok(d)
}

/// One dict per field of `fields` and, after a section's own entry, per field of the
/// section (depth first): `path`, `kind`, `shape`, `unit`, `bound`, `rule`, `choices`,
/// `doc` and `default` (the value in `defaults`, a dict of plain values).
fn push_fields<'py>(
    out: &Bound<'py, PyList>,
    prefix: &str,
    fields: &[FieldSpec],
    defaults: &Bound<'py, PyDict>,
) -> PyResult<()> {
    let py = out.py();
    for f in fields {
        let path = rmp_core::fields::join(prefix, f.name);
        let default = defaults.get_item(f.name)?.ok_or_else(|| {
            pyo3::exceptions::PyRuntimeError::new_err(format!("{path}: no default (spec and struct differ)"))
        })?;
        let (kind, shape): (&str, Vec<usize>) = match f.kind {
            Kind::Float => ("float", vec![]),
            Kind::Count => ("int", vec![]),
            Kind::Flag => ("bool", vec![]),
            Kind::Vector(n) => ("vector", vec![n]),
            Kind::Matrix => ("matrix", vec![3, 3]),
            Kind::Choice(_) => ("choice", vec![]),
            Kind::Section { .. } => ("section", vec![]),
        };
        let d = PyDict::new(py);
        d.set_item("path", &path)?;
        d.set_item("kind", kind)?;
        d.set_item("shape", PyTuple::new(py, shape)?)?;
        d.set_item("unit", f.unit)?;
        d.set_item("bound", bound_dict(py, &f.bound)?)?;
        d.set_item("rule", f.rule)?;
        let choices = PyList::empty(py);
        if let Kind::Choice(cs) = f.kind {
            for c in cs {
                let cd = PyDict::new(py);
                cd.set_item("name", c.name)?;
                cd.set_item("doc", doc_text(c.doc))?;
                choices.append(cd)?;
            }
        }
        d.set_item("choices", choices)?;
        match f.kind {
            // A section's doc: the field's, then its struct's.
            Kind::Section { doc, .. } => {
                d.set_item("doc", format!("{}\n\n{}", doc_text(f.doc), doc_text(doc)))?
            }
            _ => d.set_item("doc", doc_text(f.doc))?,
        }
        let section =
            if let Kind::Section { .. } = f.kind { Some(default.cast::<PyDict>()?.clone()) } else { None };
        d.set_item("default", &default)?;
        out.append(d)?;
        if let (Kind::Section { fields: sub, .. }, Some(sd)) = (f.kind, section) {
            push_fields(out, &path, sub, &sd)?;
        }
    }
    Ok(())
}

/// The spec of every field of `T` (see [`push_fields`]), under `T`'s root path.
fn fields_of<'py, T: Section>(py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
    let out = PyList::empty(py);
    let defaults = to_py(py, &T::default())?.cast_into::<PyDict>()?;
    push_fields(&out, T::ROOT, T::FIELDS, &defaults)?;
    Ok(out)
}

macro_rules! typed_config {
    ($(#[$doc:meta])* $py:ident, $name:literal, $inner:ty { $($extra:tt)* }) => {
        $(#[$doc])*
        #[pyclass(name = $name, module = "rmp_gym._rmp_gym", frozen)]
        #[derive(Clone)]
        pub struct $py {
            /// The validated core struct.
            pub inner: $inner,
        }

        impl Typed for $py {
            type Inner = $inner;
            fn inner(&self) -> &$inner {
                &self.inner
            }
        }

        #[pymethods]
        impl $py {
            /// The defaults with `values` (a dict, or an object of this class) and then
            /// the keyword `changes` merged in, nested sections key by key; validated
            /// (`ValueError`/`TypeError` naming the field).
            #[new]
            #[pyo3(signature = (values=None, /, **changes))]
            fn new(
                py: Python<'_>,
                values: Option<&Bound<'_, PyAny>>,
                changes: Option<&Bound<'_, PyDict>>,
            ) -> PyResult<Self> {
                Ok(Self { inner: build::<$inner>(py, None, values, changes)? })
            }

            /// A new object: this one with `values` and the keyword `changes` merged in
            /// (nested sections key by key), validated; this one is unchanged.
            #[pyo3(signature = (values=None, /, **changes))]
            fn replace(
                &self,
                py: Python<'_>,
                values: Option<&Bound<'_, PyAny>>,
                changes: Option<&Bound<'_, PyDict>>,
            ) -> PyResult<Self> {
                Ok(Self { inner: build(py, Some(&self.inner), values, changes)? })
            }

            /// Every field as plain Python values (a fresh dict; matrices as lists of
            /// rows); `type(self)(d)` rebuilds an equal object.
            fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                Ok(to_py(py, &self.inner)?.cast_into::<PyDict>()?)
            }

            /// The spec of every field, in the core's order, a section's fields after
            /// it: a list of dicts with `path` (`"start.max_tilt_deg"`), `kind`
            /// (`"float"`, `"int"`, `"bool"`, `"vector"`, `"matrix"`, `"choice"`,
            /// `"section"`), `shape`, `unit`, `bound` (`{"kind": "range", "min": ...,
            /// "max": ...}`, ...), `rule` (one across fields, `""` for none), `choices`
            /// (`[{"name", "doc"}]`), `doc` and `default`.
            /// The docs, the keyword types and the bound tests are made from it.
            #[staticmethod]
            fn fields(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
                fields_of::<$inner>(py)
            }

            fn __eq__(&self, other: PyRef<'_, Self>) -> bool {
                self.inner == other.inner
            }

            fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
                repr(py, $name, &self.inner)
            }

            fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
                field(py, $name, &self.inner, name)
            }

            fn __setattr__(&self, name: &str, _value: &Bound<'_, PyAny>) -> PyResult<()> {
                Err(PyAttributeError::new_err(format!(
                    "{} is immutable: replace({name}=...) gives a changed copy", $name
                )))
            }

            fn __delattr__(&self, name: &str) -> PyResult<()> {
                Err(PyAttributeError::new_err(format!("{} is immutable: cannot delete {name}", $name)))
            }

            fn __dir__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyList>> {
                dir(slf.as_any(), &slf.get().inner)
            }

            fn __reduce__<'py>(
                slf: &Bound<'py, Self>,
            ) -> PyResult<(Bound<'py, PyType>, Bound<'py, PyTuple>)> {
                let d = to_py(slf.py(), &slf.get().inner)?;
                Ok((slf.get_type(), PyTuple::new(slf.py(), [d])?))
            }

            fn __copy__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
                slf
            }

            fn __deepcopy__<'py>(slf: PyRef<'py, Self>, _memo: &Bound<'py, PyAny>) -> PyRef<'py, Self> {
                slf
            }

            $($extra)*
        }
    };
}

typed_config!(
    /// Physical parameters (`rmp_core::Params`), validated.
    PyParams, "Params", Params {}
);

typed_config!(
    /// Theorem 1 gains (`rmp_core::Gains`), validated.
    PyGains, "Gains", Gains {}
);

typed_config!(
    /// Theorem 1 targets (`rmp_core::Targets`), validated alone (finite, `E2` an upright
    /// rotation); against the parameters' limits where they meet them.
    PyTargets, "Targets", Targets {
        /// Check against the limits of `params` (the paper's when `None`): `ValueError`
        /// naming the field.
        #[pyo3(signature = (params=None))]
        fn validate(&self, params: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
            let p = arg::<PyParams>(params)?;
            guard(|| self.inner.validate(&p))
        }
    }
);

typed_config!(
    /// An env configuration (`rmp_core::env::EnvConfig`), validated.
    PyEnvConfig, "EnvConfig", EnvConfig {
        /// A named task of the core (`"balance"`, `"swing_up"`) with `values` and the
        /// keyword `changes` merged in.
        #[staticmethod]
        #[pyo3(signature = (name, values=None, /, **changes))]
        fn preset(
            py: Python<'_>,
            name: &Bound<'_, PyAny>,
            values: Option<&Bound<'_, PyAny>>,
            changes: Option<&Bound<'_, PyDict>>,
        ) -> PyResult<Self> {
            let Ok(name) = name.cast::<PyString>() else {
                return Err(PyTypeError::new_err(format!("preset: expected a str, got {}", describe(name))));
            };
            let name = name.to_cow()?.into_owned();
            let base = guard(|| EnvConfig::preset(&name))?;
            Ok(Self { inner: build(py, Some(&base), values, changes)? })
        }
    }
);
