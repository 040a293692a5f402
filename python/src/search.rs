//! The commands around the inner loop: `optimize`, `certify`, `sensitivity`, the exact polish
//! and `mass`, each from its typed request made of the keywords, run by the same
//! `octcd::commands::*::run` as the binary on a field held in memory, its report returned as
//! Python objects (dicts, lists, numbers: [`pythonize`]) that `octcd._search` makes into
//! typed results.

use std::time::Instant;

use nalgebra::DVector;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::Serialize;
use serde::de::DeserializeOwned;

use octcd::codesign::{ExactObjective, ExactPoint, methods};
use octcd::commands;
use octcd::error::Error;
use octcd::model::Design;
use octcd::plan::Deadline;
use octcd::progress::{Progress, Reporter};
use octcd::request::{
    CertifyRequest, MassRequest, ModelRequest, OptimizeRequest, SensitivityRequest,
};
use octcd::session::Session;

use crate::errors::{internal, py_err};
use crate::field::Field;
use crate::request::scenario_readable;
use crate::work::{quick, run};

/// `value` as Python objects.
fn python<'py, T: Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, value).map_err(internal)
}

/// A request's parts a command needs before its work: its rules and its model.
trait Command: DeserializeOwned + Serialize + Default + Sync {
    /// The request's `validate`.
    fn check(&self) -> Result<(), Error>;
    /// The scenario and its overrides.
    fn model(&self) -> &ModelRequest;
}

macro_rules! commands {
    ($($request:ty),*) => {$(
        impl Command for $request {
            fn check(&self) -> Result<(), Error> {
                self.validate()
            }

            fn model(&self) -> &ModelRequest {
                &self.model
            }
        }
    )*};
}

commands!(OptimizeRequest, CertifyRequest, SensitivityRequest);

/// The command `work` on `field` with the request of `kwargs`, checked first, run on a session
/// (`progress`: the command line's progress lines on stderr): its report as Python objects.
fn command<'py, R: Command, Report: Serialize + Send>(
    py: Python<'py>,
    field: &Field,
    kwargs: Option<&Bound<'py, PyDict>>,
    progress: bool,
    work: impl FnOnce(&Session, &R, &mut (dyn FnMut(Progress<'_>) + Send)) -> Result<Report, Error>
    + Send,
) -> PyResult<Bound<'py, PyAny>> {
    let request: R = crate::request::request(kwargs)?;
    request.check().map_err(py_err)?;
    scenario_readable(&request.model().scenario)?;
    let mut reporter = Reporter::new(!progress);
    let report = run(py, || {
        let session = Session::open_with(request.model(), field.loader())?;
        work(&session, &request, &mut |p| reporter.report(p))
    })?;
    python(py, &report)
}

/// `octcd optimize` with the parameters `request` on `field` (`progress`: the command line's
/// progress lines on stderr): its report.
#[pyfunction]
#[pyo3(signature = (field, request=None, progress=false))]
pub fn optimize<'py>(
    py: Python<'py>,
    field: &Field,
    request: Option<&Bound<'py, PyDict>>,
    progress: bool,
) -> PyResult<Bound<'py, PyAny>> {
    command(py, field, request, progress, commands::optimize::run)
}

/// `octcd certify` with the parameters `request` on `field`: its report.
#[pyfunction]
#[pyo3(signature = (field, request=None, progress=false))]
pub fn certify<'py>(
    py: Python<'py>,
    field: &Field,
    request: Option<&Bound<'py, PyDict>>,
    progress: bool,
) -> PyResult<Bound<'py, PyAny>> {
    command(py, field, request, progress, commands::certify::run)
}

/// `octcd sensitivity` with the parameters `request` on `field`: its report.
#[pyfunction]
#[pyo3(signature = (field, request=None))]
pub fn sensitivity<'py>(
    py: Python<'py>,
    field: &Field,
    request: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    command(py, field, request, false, |session, request: &SensitivityRequest, _| {
        commands::sensitivity::run(session, request)
    })
}

/// What [`polish`] reached.
#[derive(Serialize)]
struct Polished {
    /// The design reached, evaluated exactly.
    best: ExactPoint,
    /// The design it started from.
    start: Design,
    /// Exact evaluations it made.
    inner_evaluations: usize,
    /// Seconds it took.
    wall_s: f64,
}

/// The exact polish (a short Nelder-Mead on P/m_t by the exact planner, docs/model.md §8) from
/// the design of the `optimize` parameters `request`, over their `vars` in their box.
#[pyfunction]
#[pyo3(signature = (field, request=None))]
pub fn polish<'py>(
    py: Python<'py>,
    field: &Field,
    request: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let request: OptimizeRequest = crate::request::request(request)?;
    request.validate().map_err(py_err)?;
    scenario_readable(&request.model.scenario)?;
    let polished = run(py, || {
        let session = Session::open_with(&request.model, field.loader())?;
        let planner = session.exact_planner()?;
        let space = session.search_space(&request.search.vars)?;
        let objective = ExactObjective::new(&session.grid, session.constants(), &space, planner)
            .with_deadline(Deadline::INTERRUPTIBLE);
        let started = Instant::now();
        let start = DVector::from_vec(space.coords(&session.design()));
        let clock = (&objective.counter, started, objective.deadline);
        let (best, _) = methods::polish(&objective, clock, &start, &request.search.settings())
            .map_err(|e| match objective.deadline.passed() {
                true => Error::Interrupted(format!("polish: {e}")),
                false => Error::Failed(format!("polish: {e}")),
            })?;
        let best = objective.point(&space.design(best.as_slice()))?;
        Ok(Polished {
            best,
            start: session.design(),
            inner_evaluations: objective.counter.get(),
            wall_s: started.elapsed().as_secs_f64(),
        })
    })?;
    python(py, &polished)
}

/// `octcd mass` with the parameters `request` (`design`, `scenario`): (the design, its masses
/// in kg).
#[pyfunction]
#[pyo3(signature = (request=None))]
pub fn mass<'py>(
    py: Python<'py>,
    request: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let request: MassRequest = crate::request::request(request)?;
    scenario_readable(&request.scenario)?;
    let out = quick(py, || commands::mass::run(&request))?;
    python(py, &out)
}

/// The keys of the request of `command` (`plan`, `optimize`, ...): what its Python function
/// may be given, for the tests that hold the keywords to the requests.
#[pyfunction]
pub fn request_keys(command: &str) -> PyResult<Vec<String>> {
    use octcd::request::*;
    Ok(match command {
        "plan" => keys::<PlanRequest>(),
        "optimize" => keys::<OptimizeRequest>(),
        "certify" => keys::<CertifyRequest>(),
        "sensitivity" => keys::<SensitivityRequest>(),
        "sweep" => keys::<SweepRequest>(),
        "currents" => keys::<CurrentsRequest>(),
        "mass" => keys::<MassRequest>(),
        other => {
            return Err(py_err(Error::usage(format_args!("`{other}` has no request here"))));
        }
    })
}
