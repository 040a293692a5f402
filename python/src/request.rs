//! Keyword arguments into the library's typed requests ([`octcd::request`]): the Python layer
//! passes a dict of plain values (numbers, strings, lists, dicts; `None` for "not given"),
//! turned into a JSON-like tree by serde ([`pythonize::depythonize`]) and into the request by
//! [`octcd::request::from_value`], which refuses an unknown key and names the parameter a bad
//! value belongs to. The request's `validate()` then holds every rule, so that a bad argument
//! is refused where the object is built, in the keyword's words.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyList, PyTuple};
use serde::Serialize;
use serde::de::DeserializeOwned;

use octcd::error::Error;
use octcd::param::Param;

use crate::errors::{py_err, readable};

/// The request of type `T` that `kwargs` give, keys whose value is `None` left at their
/// defaults; not yet validated.
pub fn request<T: DeserializeOwned + Serialize + Default>(
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<T> {
    let mut map = serde_json::Map::new();
    if let Some(kwargs) = kwargs {
        for (key, value) in kwargs.iter() {
            if value.is_none() {
                continue;
            }
            let key: String = key.extract()?;
            // JSON-like trees hold no NaN or infinity (serde_json makes them null, which would
            // leave the parameter at its default): a non-finite number is refused here.
            if let Some(x) = non_finite(&value) {
                let message = format!("{x} is not a finite number");
                return Err(py_err(match Param::from_key(&key) {
                    Some(param) => Error::input(param, message),
                    None => Error::usage(format_args!("{key}: {message}")),
                }));
            }
            let value: serde_json::Value = pythonize::depythonize(&value).map_err(|e| {
                let kind = value.get_type().name().map(|n| n.to_string()).unwrap_or_default();
                let message = format!("a {kind} is not a value of a parameter ({e})");
                py_err(match Param::from_key(&key) {
                    Some(param) => Error::input(param, message),
                    None => Error::usage(format_args!("{key}: {message}")),
                })
            })?;
            map.insert(key, value);
        }
    }
    octcd::request::from_value(serde_json::Value::Object(map)).map_err(py_err)
}

/// The first number of `value` (a number, or the lists, tuples and dicts it holds) that is
/// not finite.
fn non_finite(value: &Bound<'_, PyAny>) -> Option<f64> {
    if let Ok(x) = value.cast::<PyFloat>() {
        let x = x.value();
        return (!x.is_finite()).then_some(x);
    }
    if let Ok(list) = value.cast::<PyList>() {
        return list.iter().find_map(|v| non_finite(&v));
    }
    if let Ok(tuple) = value.cast::<PyTuple>() {
        return tuple.iter().find_map(|v| non_finite(&v));
    }
    if let Ok(dict) = value.cast::<PyDict>() {
        return dict.values().iter().find_map(|v| non_finite(&v));
    }
    None
}

/// `scenario`, if any, opened and read from: a missing one raises `FileNotFoundError` before
/// the work starts.
pub fn scenario_readable(scenario: &Option<std::path::PathBuf>) -> PyResult<()> {
    scenario.as_deref().map_or(Ok(()), readable)
}
