//! How the extension runs the library's work: with the GIL released, panics caught, and, for
//! long work, on a thread of its own while the calling thread checks for signals, so that
//! Ctrl-C stops it ([`octcd::plan::interrupt`]) and raises `KeyboardInterrupt` (docs/python.md,
//! "Behaviour").

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use pyo3::prelude::*;

use octcd::error::Error;
use octcd::plan::interrupt;

use crate::errors::{internal, py_err};

/// How often a long call's waiting thread checks for signals: the work stops within this and
/// the work's own reading of its deadline (about 0.1 ms) of Ctrl-C.
const SIGNAL_CHECK: Duration = Duration::from_millis(20);

/// What a caught panic said.
fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic".into())
}

/// The outcome of work run under `catch_unwind`, as Python sees it.
fn outcome<T>(result: std::thread::Result<Result<T, Error>>) -> PyResult<T> {
    match result {
        Ok(Ok(value)) => Ok(value),
        Ok(Err(e)) => Err(py_err(e)),
        Err(panic) => Err(internal(panic_message(panic.as_ref()))),
    }
}

/// Runs short `work` on this thread with the GIL released.
pub fn quick<T: Send>(
    py: Python<'_>,
    work: impl FnOnce() -> Result<T, Error> + Send,
) -> PyResult<T> {
    outcome(py.detach(|| catch_unwind(AssertUnwindSafe(work))))
}

/// Runs long `work` with the GIL released on a thread of its own, while this thread checks for
/// signals every [`SIGNAL_CHECK`]: on Ctrl-C (or any signal whose handler raises) the work is
/// interrupted, and once it has stopped the handler's exception is raised.
pub fn run<T: Send>(py: Python<'_>, work: impl FnOnce() -> Result<T, Error> + Send) -> PyResult<T> {
    let (result, signal) = py.detach(|| {
        std::thread::scope(|scope| {
            let (sender, receiver) = mpsc::channel();
            scope.spawn(move || {
                let _ = sender.send(catch_unwind(AssertUnwindSafe(work)));
            });
            let mut signal = None;
            loop {
                match receiver.recv_timeout(SIGNAL_CHECK) {
                    Ok(result) => break (Some(result), signal),
                    Err(mpsc::RecvTimeoutError::Timeout) if signal.is_none() => {
                        if let Err(e) = Python::attach(|py| py.check_signals()) {
                            interrupt(true);
                            signal = Some(e);
                        }
                    }
                    Err(mpsc::RecvTimeoutError::Timeout) => {}
                    Err(mpsc::RecvTimeoutError::Disconnected) => break (None, signal),
                }
            }
        })
    });
    if let Some(e) = signal {
        interrupt(false);
        return Err(e);
    }
    match result {
        Some(result) => outcome(result),
        None => Err(internal("the worker left no result")),
    }
}

/// [`run`] if `long`, else [`quick`]: short work (a plan of a few milliseconds) costs no thread.
pub fn run_if<T: Send>(
    py: Python<'_>,
    long: bool,
    work: impl FnOnce() -> Result<T, Error> + Send,
) -> PyResult<T> {
    if long { run(py, work) } else { quick(py, work) }
}

/// `work`'s result and the seconds it took, the freeing of its temporaries included.
pub fn timed<T>(work: impl FnOnce() -> Result<T, Error>) -> Result<(T, f64), Error> {
    let started = Instant::now();
    let out = work()?;
    Ok((out, started.elapsed().as_secs_f64()))
}
