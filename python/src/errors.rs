//! The library's errors as the exceptions of `octcd.errors` (docs/python.md, "Errors"): each
//! variant of [`Error`] raises its class, the message in Python's words
//! ([`Error::render`] with [`Surface::Python`]: `max_gap`, never `--max-gap`), a bad
//! parameter's keyword as `.param` and Clarabel's status as `.status`. A file the system
//! cannot open raises the `OSError` subclass of its errno (`FileNotFoundError`, ...).

use std::path::Path;

use pyo3::exceptions::{
    PyFileNotFoundError, PyIsADirectoryError, PyKeyboardInterrupt, PyOSError, PyPermissionError,
    PyRuntimeError,
};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyType;

use octcd::error::Error;
use octcd::param::Surface;

/// The classes of `octcd.errors`, imported on the first error.
struct Classes {
    input: Py<PyType>,
    data: Py<PyType>,
    limit: Py<PyType>,
    solver: Py<PyType>,
    computation: Py<PyType>,
    no_net_power: Py<PyType>,
}

static CLASSES: PyOnceLock<Classes> = PyOnceLock::new();

fn classes(py: Python<'_>) -> PyResult<&Classes> {
    CLASSES.get_or_try_init(py, || {
        let module = py.import("octcd.errors")?;
        let class = |name: &str| -> PyResult<Py<PyType>> {
            Ok(module.getattr(name)?.cast_into::<PyType>()?.unbind())
        };
        Ok(Classes {
            input: class("InputError")?,
            data: class("DataError")?,
            limit: class("LimitError")?,
            solver: class("SolverError")?,
            computation: class("ComputationError")?,
            no_net_power: class("NoNetPowerError")?,
        })
    })
}

/// An instance of `class` with the message `message` and the attributes `attrs`.
fn raise(
    py: Python<'_>,
    class: &Py<PyType>,
    message: String,
    attrs: &[(&str, Option<String>)],
) -> PyErr {
    let made = class.bind(py).call1((message,)).and_then(|e| {
        for (name, value) in attrs {
            e.setattr(*name, value.clone())?;
        }
        Ok(e)
    });
    match made {
        Ok(e) => PyErr::from_value(e),
        Err(e) => e,
    }
}

/// `e` as the exception docs/python.md documents for it.
pub fn py_err(e: Error) -> PyErr {
    Python::attach(|py| {
        let message = e.render(Surface::Python);
        let classes = match classes(py) {
            Ok(c) => c,
            Err(import) => return import,
        };
        match &e {
            Error::Input(input) => {
                let param = input.param.map(|p| p.key().to_string());
                raise(py, &classes.input, message, &[("param", param)])
            }
            Error::Data(_) => raise(py, &classes.data, message, &[]),
            Error::Io { source, .. } => os_error(source.kind(), message),
            Error::Limit(_) => raise(py, &classes.limit, message, &[]),
            Error::Interrupted(_) => PyKeyboardInterrupt::new_err(message),
            Error::Solver { status, .. } => {
                let status = Some(format!("{status:?}"));
                raise(py, &classes.solver, message, &[("status", status)])
            }
            Error::Failed(_) => raise(py, &classes.computation, message, &[]),
            Error::NoNetPower(_) => raise(py, &classes.no_net_power, message, &[]),
        }
    })
}

/// The `OSError` subclass of an I/O error of kind `kind`.
fn os_error(kind: std::io::ErrorKind, message: String) -> PyErr {
    match kind {
        std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
        std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(message),
        std::io::ErrorKind::IsADirectory => PyIsADirectoryError::new_err(message),
        _ => PyOSError::new_err(message),
    }
}

/// A failure of the extension itself (a caught panic, a result it could not build).
pub fn internal(what: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(format!("octcd: internal error (please report it): {what}"))
}

/// The file at `path` opened and its first byte read, or the `OSError` (its subclass by the
/// system's error) naming it: a missing scenario or data file is Python's `FileNotFoundError`,
/// where the command line calls both bad input.
pub fn readable(path: &Path) -> PyResult<()> {
    use std::io::Read;
    let probe = std::fs::File::open(path).and_then(|mut f| f.read(&mut [0u8; 1]));
    let Err(e) = probe else { return Ok(()) };
    let message = octcd::input::clean_message(&format!(
        "{}: cannot read the file: {e}",
        octcd::input::path(&path.display().to_string())
    ));
    Err(os_error(e.kind(), message))
}
