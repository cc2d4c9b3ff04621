//! Serde straight over Python objects, without JSON in between: [`PyDe`] reads a
//! `dict` (and lists, floats, ints, strings, bools, numpy arrays and scalars) as serde
//! input, and [`PySer`] writes any `Serialize` value as plain Python objects (dicts in
//! field order, lists, floats, ints, strings).
//!
//! The module knows no type of this crate: a caller whose own Python objects should read as
//! mappings (the typed configs) passes an [`AsDict`] hook that turns them into dicts.
//!
//! The core's serde structs stay the one source of truth: a field added to one of them
//! is read and written here with no change. Floats cross as they are, so NaN and
//! infinities reach the core's `validate()`, which names the field that holds them.

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyMapping, PyString, PyTuple};
use serde::de::{self, DeserializeOwned, DeserializeSeed, IntoDeserializer, MapAccess, SeqAccess, Visitor};
use serde::ser::{self, Impossible, Serialize};
use std::fmt;

/// Why a Python value could not be read (or written): serde's message, and whether
/// it is a `TypeError` (a section that is not a dict) rather than a `ValueError`.
#[derive(Debug)]
pub struct SerdeError {
    msg: String,
    type_error: bool,
}

impl SerdeError {
    fn type_error(msg: String) -> Self {
        Self { msg, type_error: true }
    }
}

impl fmt::Display for SerdeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.msg)
    }
}

impl std::error::Error for SerdeError {}

impl de::Error for SerdeError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        Self { msg: msg.to_string(), type_error: false }
    }
}

impl ser::Error for SerdeError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        Self { msg: msg.to_string(), type_error: false }
    }
}

impl From<PyErr> for SerdeError {
    fn from(e: PyErr) -> Self {
        Python::attach(|py| de::Error::custom(e.value(py).to_string()))
    }
}

/// `"float 0.5"`, `"str 'x'"`: how a message shows a Python value (its repr cut short).
pub fn describe(o: &Bound<'_, PyAny>) -> String {
    let name = o.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "object".into());
    let repr = o.repr().map(|r| r.to_string()).unwrap_or_default();
    let repr: String =
        if repr.chars().count() > 60 { repr.chars().take(57).chain("...".chars()).collect() } else { repr };
    format!("{name} {repr}")
}

/// The dict of one of the caller's own objects (a typed config), or `None` for any other
/// value: how [`PyDe`] reads objects that are no `dict` or `Mapping` as mappings.
pub type AsDict = for<'py> fn(&Bound<'py, PyAny>) -> PyResult<Option<Bound<'py, PyDict>>>;

/// Read `obj` as a `T` (objects that `typed` turns into dicts read as mappings); an error names the path of the field that failed, under `root`
/// (`params.j_l0[1]: invalid type: string "x", expected f64`; the path alone for an
/// empty `root`, `config` for the whole value).
pub fn from_py<T: DeserializeOwned>(root: &str, obj: &Bound<'_, PyAny>, typed: AsDict) -> PyResult<T> {
    serde_path_to_error::deserialize(PyDe { obj, typed }).map_err(|e| {
        // (serde_path_to_error writes `?` for a key it could not read)
        let full = e.path().to_string();
        let path = full.trim_end_matches('?').trim_end_matches('.');
        let field = match (root.is_empty(), path) {
            (true, "" | ".") => "config".to_string(),
            (false, "" | ".") => root.to_string(),
            (true, p) => p.to_string(),
            (false, p) => format!("{root}.{p}"),
        };
        let inner = e.into_inner();
        let msg = format!("{field}: {}", inner.msg);
        if inner.type_error { PyTypeError::new_err(msg) } else { PyValueError::new_err(msg) }
    })
}

/// `value` as plain Python objects (structs as dicts in field order).
pub fn to_py<'py, T: Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    value.serialize(PySer(py)).map_err(|e| PyValueError::new_err(e.msg))
}

/// The `(key, value)` pairs of a mapping.
pub type PyItems<'py> = Vec<(Bound<'py, PyAny>, Bound<'py, PyAny>)>;

/// The items of a mapping (a `dict`, any `collections.abc.Mapping`, or an object that
/// `typed` turns into a dict), or `None` for anything else.
pub fn mapping_items<'py>(o: &Bound<'py, PyAny>, typed: AsDict) -> PyResult<Option<PyItems<'py>>> {
    if let Ok(d) = o.cast::<PyDict>() {
        return Ok(Some(d.iter().collect()));
    }
    if let Some(d) = typed(o)? {
        return Ok(Some(d.iter().collect()));
    }
    if let Ok(m) = o.cast::<PyMapping>() {
        let items = m.items()?;
        let mut out = Vec::with_capacity(items.len());
        for pair in items.iter() {
            let pair = pair.cast_into::<PyTuple>()?;
            out.push((pair.get_item(0)?, pair.get_item(1)?));
        }
        return Ok(Some(out));
    }
    Ok(None)
}

/// A Python value as serde input.
pub struct PyDe<'a, 'py> {
    /// The value.
    pub obj: &'a Bound<'py, PyAny>,
    /// How the caller's own objects read as mappings.
    pub typed: AsDict,
}

impl<'de> de::Deserializer<'de> for PyDe<'_, '_> {
    type Error = SerdeError;

    fn deserialize_any<V: Visitor<'de>>(self, v: V) -> Result<V::Value, SerdeError> {
        let (o, typed) = (self.obj, self.typed);
        if o.is_none() {
            return v.visit_unit();
        }
        if let Ok(b) = o.cast::<PyBool>() {
            return v.visit_bool(b.is_true());
        }
        if let Ok(i) = o.cast::<PyInt>() {
            if let Ok(x) = i.extract::<i64>() {
                return v.visit_i64(x);
            }
            if let Ok(x) = i.extract::<u64>() {
                return v.visit_u64(x);
            }
            // Beyond 64 bits: as JSON would read it, a float (out of range for a count).
            return match i.extract::<f64>() {
                Ok(x) => v.visit_f64(x),
                Err(_) => Err(de::Error::custom(format!("integer {} is too large", describe(o)))),
            };
        }
        if let Ok(f) = o.cast::<PyFloat>() {
            return v.visit_f64(f.value());
        }
        if let Ok(s) = o.cast::<PyString>() {
            return v.visit_str(&s.to_cow()?);
        }
        if let Ok(l) = o.cast::<PyList>() {
            return v.visit_seq(Items::new(l.iter().collect(), typed));
        }
        if let Ok(t) = o.cast::<PyTuple>() {
            return v.visit_seq(Items::new(t.iter().collect(), typed));
        }
        if let Some(items) = mapping_items(o, typed)? {
            return v.visit_map(Pairs { items: items.into_iter(), value: None, typed });
        }
        // numpy arrays and scalars: as their Python values.
        if o.hasattr("tolist")? && o.get_type().module().is_ok_and(|m| m.to_string_lossy() == "numpy") {
            let plain = o.call_method0("tolist")?;
            if !plain.get_type().is(o.get_type()) {
                return PyDe { obj: &plain, typed }.deserialize_any(v);
            }
        }
        let what = describe(o);
        Err(de::Error::invalid_type(de::Unexpected::Other(&what), &v))
    }

    fn deserialize_option<V: Visitor<'de>>(self, v: V) -> Result<V::Value, SerdeError> {
        if self.obj.is_none() { v.visit_none() } else { v.visit_some(self) }
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        v: V,
    ) -> Result<V::Value, SerdeError> {
        v.visit_newtype_struct(self)
    }

    /// A struct (a section of a configuration) must be a mapping: a list is not read
    /// as its fields in order, as serde would.
    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        _: &'static [&'static str],
        v: V,
    ) -> Result<V::Value, SerdeError> {
        match mapping_items(self.obj, self.typed)? {
            Some(items) => v.visit_map(Pairs { items: items.into_iter(), value: None, typed: self.typed }),
            None => Err(SerdeError::type_error(format!("expected a dict, got {}", describe(self.obj)))),
        }
    }

    /// An enum of names (`model`, `integrator`, `gains.phi`, ...) is read from a string.
    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _: &'static str,
        variants: &'static [&'static str],
        v: V,
    ) -> Result<V::Value, SerdeError> {
        match self.obj.cast::<PyString>() {
            Ok(s) => v.visit_enum(s.to_cow()?.into_owned().into_deserializer()),
            Err(_) => {
                Err(de::Error::custom(format!("expected one of {variants:?}, got {}", describe(self.obj))))
            }
        }
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
        bytes byte_buf unit unit_struct seq tuple tuple_struct map identifier ignored_any
    }
}

struct Items<'py> {
    items: std::vec::IntoIter<Bound<'py, PyAny>>,
    len: usize,
    typed: AsDict,
}

impl<'py> Items<'py> {
    fn new(items: Vec<Bound<'py, PyAny>>, typed: AsDict) -> Self {
        Self { len: items.len(), items: items.into_iter(), typed }
    }
}

impl<'de> SeqAccess<'de> for Items<'_> {
    type Error = SerdeError;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, SerdeError> {
        self.items.next().map(|o| seed.deserialize(PyDe { obj: &o, typed: self.typed })).transpose()
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.len)
    }
}

struct Pairs<'py> {
    items: <PyItems<'py> as IntoIterator>::IntoIter,
    value: Option<Bound<'py, PyAny>>,
    typed: AsDict,
}

impl<'de> MapAccess<'de> for Pairs<'_> {
    type Error = SerdeError;

    fn next_key_seed<K: DeserializeSeed<'de>>(&mut self, seed: K) -> Result<Option<K::Value>, SerdeError> {
        let Some((k, v)) = self.items.next() else { return Ok(None) };
        if !k.is_instance_of::<PyString>() {
            // (serde would take an int key as a field's index)
            return Err(SerdeError::type_error(format!("keys must be strings, got {}", describe(&k))));
        }
        self.value = Some(v);
        seed.deserialize(PyDe { obj: &k, typed: self.typed }).map(Some)
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, SerdeError> {
        let v = self.value.take().expect("a value follows its key");
        seed.deserialize(PyDe { obj: &v, typed: self.typed })
    }
}

/// Serde output as Python objects.
pub struct PySer<'py>(pub Python<'py>);

/// A sequence being written (a list).
pub struct SeqSer<'py> {
    py: Python<'py>,
    items: Vec<Bound<'py, PyAny>>,
}

/// A struct or map being written (a dict).
pub struct MapSer<'py> {
    dict: Bound<'py, PyDict>,
    key: Option<Bound<'py, PyAny>>,
}

impl<'py> ser::Serializer for PySer<'py> {
    type Ok = Bound<'py, PyAny>;
    type Error = SerdeError;
    type SerializeSeq = SeqSer<'py>;
    type SerializeTuple = SeqSer<'py>;
    type SerializeTupleStruct = SeqSer<'py>;
    type SerializeTupleVariant = Impossible<Self::Ok, SerdeError>;
    type SerializeMap = MapSer<'py>;
    type SerializeStruct = MapSer<'py>;
    type SerializeStructVariant = Impossible<Self::Ok, SerdeError>;

    fn serialize_bool(self, v: bool) -> Result<Self::Ok, SerdeError> {
        Ok(PyBool::new(self.0, v).to_owned().into_any())
    }
    fn serialize_i8(self, v: i8) -> Result<Self::Ok, SerdeError> {
        self.serialize_i64(v.into())
    }
    fn serialize_i16(self, v: i16) -> Result<Self::Ok, SerdeError> {
        self.serialize_i64(v.into())
    }
    fn serialize_i32(self, v: i32) -> Result<Self::Ok, SerdeError> {
        self.serialize_i64(v.into())
    }
    fn serialize_i64(self, v: i64) -> Result<Self::Ok, SerdeError> {
        Ok(PyInt::new(self.0, v).into_any())
    }
    fn serialize_u8(self, v: u8) -> Result<Self::Ok, SerdeError> {
        self.serialize_u64(v.into())
    }
    fn serialize_u16(self, v: u16) -> Result<Self::Ok, SerdeError> {
        self.serialize_u64(v.into())
    }
    fn serialize_u32(self, v: u32) -> Result<Self::Ok, SerdeError> {
        self.serialize_u64(v.into())
    }
    fn serialize_u64(self, v: u64) -> Result<Self::Ok, SerdeError> {
        Ok(PyInt::new(self.0, v).into_any())
    }
    fn serialize_f32(self, v: f32) -> Result<Self::Ok, SerdeError> {
        self.serialize_f64(v.into())
    }
    fn serialize_f64(self, v: f64) -> Result<Self::Ok, SerdeError> {
        Ok(PyFloat::new(self.0, v).into_any())
    }
    fn serialize_char(self, v: char) -> Result<Self::Ok, SerdeError> {
        self.serialize_str(v.encode_utf8(&mut [0; 4]))
    }
    fn serialize_str(self, v: &str) -> Result<Self::Ok, SerdeError> {
        Ok(PyString::new(self.0, v).into_any())
    }
    fn serialize_bytes(self, v: &[u8]) -> Result<Self::Ok, SerdeError> {
        Ok(pyo3::types::PyBytes::new(self.0, v).into_any())
    }
    fn serialize_none(self) -> Result<Self::Ok, SerdeError> {
        self.serialize_unit()
    }
    fn serialize_some<T: ?Sized + Serialize>(self, v: &T) -> Result<Self::Ok, SerdeError> {
        v.serialize(self)
    }
    fn serialize_unit(self) -> Result<Self::Ok, SerdeError> {
        Ok(self.0.None().into_bound(self.0))
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<Self::Ok, SerdeError> {
        self.serialize_unit()
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
    ) -> Result<Self::Ok, SerdeError> {
        self.serialize_str(variant)
    }
    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<Self::Ok, SerdeError> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        v: &T,
    ) -> Result<Self::Ok, SerdeError> {
        let d = PyDict::new(self.0);
        d.set_item(variant, v.serialize(PySer(self.0))?)?;
        Ok(d.into_any())
    }
    fn serialize_seq(self, len: Option<usize>) -> Result<SeqSer<'py>, SerdeError> {
        Ok(SeqSer { py: self.0, items: Vec::with_capacity(len.unwrap_or(0)) })
    }
    fn serialize_tuple(self, len: usize) -> Result<SeqSer<'py>, SerdeError> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_struct(self, _: &'static str, len: usize) -> Result<SeqSer<'py>, SerdeError> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_variant(
        self,
        name: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, SerdeError> {
        Err(ser::Error::custom(format!("{name}: tuple variants are not written")))
    }
    fn serialize_map(self, _: Option<usize>) -> Result<MapSer<'py>, SerdeError> {
        Ok(MapSer { dict: PyDict::new(self.0), key: None })
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<MapSer<'py>, SerdeError> {
        self.serialize_map(None)
    }
    fn serialize_struct_variant(
        self,
        name: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, SerdeError> {
        Err(ser::Error::custom(format!("{name}: struct variants are not written")))
    }
}

impl<'py> SeqSer<'py> {
    fn push<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), SerdeError> {
        self.items.push(v.serialize(PySer(self.py))?);
        Ok(())
    }
    fn list(self) -> Result<Bound<'py, PyAny>, SerdeError> {
        Ok(PyList::new(self.py, self.items)?.into_any())
    }
}

impl<'py> ser::SerializeSeq for SeqSer<'py> {
    type Ok = Bound<'py, PyAny>;
    type Error = SerdeError;
    fn serialize_element<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), SerdeError> {
        self.push(v)
    }
    fn end(self) -> Result<Self::Ok, SerdeError> {
        self.list()
    }
}

impl<'py> ser::SerializeTuple for SeqSer<'py> {
    type Ok = Bound<'py, PyAny>;
    type Error = SerdeError;
    fn serialize_element<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), SerdeError> {
        self.push(v)
    }
    fn end(self) -> Result<Self::Ok, SerdeError> {
        self.list()
    }
}

impl<'py> ser::SerializeTupleStruct for SeqSer<'py> {
    type Ok = Bound<'py, PyAny>;
    type Error = SerdeError;
    fn serialize_field<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), SerdeError> {
        self.push(v)
    }
    fn end(self) -> Result<Self::Ok, SerdeError> {
        self.list()
    }
}

impl<'py> ser::SerializeMap for MapSer<'py> {
    type Ok = Bound<'py, PyAny>;
    type Error = SerdeError;
    fn serialize_key<T: ?Sized + Serialize>(&mut self, k: &T) -> Result<(), SerdeError> {
        self.key = Some(k.serialize(PySer(self.dict.py()))?);
        Ok(())
    }
    fn serialize_value<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), SerdeError> {
        let k = self.key.take().expect("a key comes first");
        self.dict.set_item(k, v.serialize(PySer(self.dict.py()))?)?;
        Ok(())
    }
    fn end(self) -> Result<Self::Ok, SerdeError> {
        Ok(self.dict.into_any())
    }
}

impl<'py> ser::SerializeStruct for MapSer<'py> {
    type Ok = Bound<'py, PyAny>;
    type Error = SerdeError;
    fn serialize_field<T: ?Sized + Serialize>(
        &mut self,
        name: &'static str,
        v: &T,
    ) -> Result<(), SerdeError> {
        self.dict.set_item(name, v.serialize(PySer(self.dict.py()))?)?;
        Ok(())
    }
    fn end(self) -> Result<Self::Ok, SerdeError> {
        Ok(self.dict.into_any())
    }
}
