//! `CurrentField.from_xarray` without a file (docs/python.md, "Current fields"): the variables
//! of an xarray object, encoded as on disk by `octcd/_xarray.py`, are a
//! [`Source`] that octcd's NetCDF reader reads as it reads a file, by the same rules and bit
//! for bit alike.
//!
//! The Python side hands over every variable's description (name, dimensions, on-disk type,
//! attributes) and the global attributes; the reader picks the velocity, its layout and the
//! site from them and the coordinate axes, then asks for one hyperslab of each variable it
//! needs through the source's `read(name, selection)`, which indexes the (lazy) variable before
//! it encodes and computes it. The GIL is held throughout: every read is a call into Python.

use std::cell::RefCell;

use numpy::PyReadonlyArray1;
use pyo3::exceptions::{PyKeyboardInterrupt, PyMemoryError, PyOSError, PySystemExit};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use octcd::currents::RawRecord;
use octcd::currents::netcdf::{
    AttrValue, Attribute, Dimension, Select, Source, StoredType, Variable,
};
use octcd::error::Error;

use crate::errors::py_err;
use crate::field::Field;

/// An attribute as `_xarray.py` describes it: name, kind (`text`, `f32`, `num`, `other`), text,
/// numbers.
type HostAttribute = (String, String, String, Vec<f64>);

/// A variable as `_xarray.py` describes it: name, dimensions, on-disk type, attributes.
type HostVariable = (String, Vec<(String, u64)>, String, Vec<HostAttribute>);

/// The variables a Python object hands over, and the first exception it raised while read.
struct Host<'py> {
    source: Bound<'py, PyAny>,
    variables: Vec<Variable>,
    globals: Vec<Attribute>,
    /// Whether the object came from HDF5 that declares no dimensions.
    undeclared_dimensions: bool,
    /// Raised again once the read has stopped: as it is when it is an interrupt or a failure of
    /// the machine (`KeyboardInterrupt` during a dask compute, `MemoryError`, `OSError`), else as
    /// the cause of the reader's error, which names the variable.
    raised: RefCell<Option<PyErr>>,
}

impl Host<'_> {
    /// The message of `e`, kept to be raised again.
    fn failed(&self, e: PyErr) -> String {
        let message = octcd::input::echo(&octcd::input::clean_message(&e.to_string()));
        self.raised.borrow_mut().get_or_insert(e);
        message
    }
}

/// An attribute as the reader reads it.
fn attribute((name, kind, text, numbers): HostAttribute) -> Attribute {
    let value = match kind.as_str() {
        "text" => AttrValue::Text(text),
        "f32" => AttrValue::Floats(numbers.iter().map(|&x| x as f32).collect()),
        "num" => AttrValue::Numbers(numbers),
        _ => AttrValue::Other,
    };
    Attribute { name, value }
}

/// A variable as the reader reads it.
fn variable((name, dimensions, stored, attributes): HostVariable) -> Variable {
    let stored = match stored.as_str() {
        "i1" => StoredType::Byte,
        "u1" => StoredType::UByte,
        "i2" => StoredType::Short,
        "u2" => StoredType::UShort,
        "i4" => StoredType::Int,
        "u4" => StoredType::UInt,
        "i8" => StoredType::Int64,
        "u8" => StoredType::UInt64,
        "f4" => StoredType::Float,
        "f8" => StoredType::Double,
        "str" => StoredType::String,
        _ => StoredType::Other,
    };
    Variable {
        name,
        dimensions: dimensions.into_iter().map(|(name, size)| Dimension { name, size }).collect(),
        stored,
        attributes: attributes.into_iter().map(attribute).collect(),
    }
}

impl Source for Host<'_> {
    fn format(&self) -> String {
        "xarray Dataset".into()
    }

    fn variables(&self) -> Result<&[Variable], String> {
        Ok(&self.variables)
    }

    fn global_attributes(&self) -> &[Attribute] {
        &self.globals
    }

    fn undeclared_dimensions(&self) -> bool {
        self.undeclared_dimensions
    }

    fn read_raw(&self, var: &Variable, selection: &[Select]) -> Result<Vec<f64>, String> {
        let py = self.source.py();
        let read = || -> PyResult<Vec<f64>> {
            let mut items = Vec::with_capacity(selection.len());
            for s in selection {
                items.push(match s {
                    Select::Index(i) => i.into_pyobject(py)?.into_any(),
                    Select::Range(r) => (r.start, r.end).into_pyobject(py)?.into_any(),
                });
            }
            let values = self.source.call_method1("read", (&var.name, PyTuple::new(py, items)?))?;
            let values: PyReadonlyArray1<'_, f64> = values.extract()?;
            Ok(values.as_array().iter().copied().collect())
        };
        read().map_err(|e| self.failed(e))
    }

    fn read_strings(&self, var: &Variable) -> Result<Vec<String>, String> {
        let strings = self.source.call_method1("strings", (&var.name,));
        strings.and_then(|s| s.extract()).map_err(|e| self.failed(e))
    }
}

/// The record of the xarray object behind `source` (`_xarray._Source`), named `name`, read
/// with the reading keywords `read` (`site`, `qc`, `step_minutes`, `max_gap`: a
/// `ReadRequest`'s fields).
#[pyfunction]
pub(crate) fn field_from_xarray(
    py: Python<'_>,
    name: String,
    source: Bound<'_, PyAny>,
    read: Option<&Bound<'_, PyDict>>,
) -> PyResult<Field> {
    let request = Field::reading(read)?;
    let variables: Vec<HostVariable> = source.getattr("variables")?.extract()?;
    let globals: Vec<HostAttribute> = source.getattr("attributes")?.extract()?;
    let host = Host {
        variables: variables.into_iter().map(variable).collect(),
        globals: globals.into_iter().map(attribute).collect(),
        undeclared_dimensions: source.getattr("undeclared_dimensions")?.extract()?,
        source,
        raised: RefCell::new(None),
    };
    let name = octcd::input::escape(&name);
    match RawRecord::from_source(&name, &host, &request.read.options()) {
        Ok(raw) => Ok(Field::new(raw, request.read.resample())),
        Err(e) => {
            let error = py_err(Error::from(e));
            match host.raised.into_inner() {
                Some(raised) if passes_through(py, &raised) => Err(raised),
                Some(raised) => {
                    error.set_cause(py, Some(raised));
                    Err(error)
                }
                None => Err(error),
            }
        }
    }
}

/// Whether an exception the host raised is raised as it is: an interrupt, or a failure of the
/// machine or of a file, not of the data.
fn passes_through(py: Python<'_>, e: &PyErr) -> bool {
    e.is_instance_of::<PyKeyboardInterrupt>(py)
        || e.is_instance_of::<PySystemExit>(py)
        || e.is_instance_of::<PyMemoryError>(py)
        || e.is_instance_of::<PyOSError>(py)
}
