//! `octcd._octcd`, the Python package's extension module (docs/python.md).
//!
//! Every function takes the command line's own flags, parsed by the same clap definitions
//! ([`octcd::cli`]), and runs the same function of [`octcd::commands`] on a current field held
//! in memory ([`Field`]): the defaults, the validation and the error messages are the command
//! line's, and no rule is written twice. The Python layer (`octcd/__init__.py`) turns keyword
//! arguments into those flags and the results into dataclasses and numpy arrays.
//!
//! Errors: bad input raises `ValueError` with the one line the command line prints after
//! `octcd: `, a file that cannot be read `OSError`, a computation that stopped without an
//! answer `RuntimeError`; a panic is caught and raised as `RuntimeError`. Long calls run with
//! the GIL released on a thread of their own while the calling thread checks for signals
//! ([`run`]): Ctrl-C stops the work ([`octcd::plan::interrupt`]) and raises
//! `KeyboardInterrupt`.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use std::sync::{Mutex, mpsc};
use std::time::{Duration, Instant};

use clap::{CommandFactory, FromArgMatches};
use nalgebra::DVector;
use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use octcd::cells::Cells;
use octcd::cli::{Cli, Command};
use octcd::codesign::ExactObjective;
use octcd::codesign::methods;
use octcd::commands::{self, Inputs, Setup};
use octcd::currents::profiles::{Band, Clock, Profiles, Resample};
use octcd::currents::{CurrentsError, Loaded, Provenance, RawRecord};
use octcd::error::Error;
use octcd::model::{DESIGN_DIM, DesignVar};
use octcd::plan::{Deadline, interrupt};
use octcd::soft::SoftDp;
use octcd::sweep::{SiteRecord, SiteStatus};

/// How often a long call's waiting thread checks for signals (Ctrl-C).
const SIGNAL_CHECK: Duration = Duration::from_millis(50);

/// Plans of more transitions than this (about 20 ms) run on their own thread, so that Ctrl-C
/// can stop them; shorter ones run on the calling thread, which costs nothing extra.
const INLINE_TRANSITIONS: u64 = 20_000_000;

/// An octcd error as the exception docs/python.md documents.
fn py_err(e: Error) -> PyErr {
    let line = e.one_line();
    match e {
        Error::Input(_) => PyValueError::new_err(line),
        Error::Io { .. } => PyOSError::new_err(line),
        Error::Failed(_) => PyRuntimeError::new_err(line),
    }
}

/// The file at `path` opened and its first byte read, or the `OSError` (its subclass by the
/// system's error: `FileNotFoundError`, `PermissionError`, `IsADirectoryError`) naming it.
fn readable(path: &std::path::Path) -> PyResult<()> {
    use pyo3::exceptions::{PyIsADirectoryError, PyPermissionError};
    use std::io::Read;
    let probe = std::fs::File::open(path).and_then(|mut f| f.read(&mut [0u8; 1]));
    let Err(e) = probe else { return Ok(()) };
    let message = octcd::input::clean_message(&format!(
        "{}: cannot read the file: {e}",
        octcd::input::path(&path.display().to_string())
    ));
    Err(match e.kind() {
        std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
        std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(message),
        std::io::ErrorKind::IsADirectory => PyIsADirectoryError::new_err(message),
        _ => PyOSError::new_err(message),
    })
}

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
        Err(panic) => Err(PyRuntimeError::new_err(format!(
            "octcd: internal error (please report it): {}",
            panic_message(panic.as_ref())
        ))),
    }
}

/// Runs short `work` on this thread with the GIL released.
fn quick<T: Send>(py: Python<'_>, work: impl FnOnce() -> Result<T, Error> + Send) -> PyResult<T> {
    outcome(py.detach(|| catch_unwind(AssertUnwindSafe(work))))
}

/// Runs long `work` with the GIL released on a thread of its own, while this thread checks for
/// signals every [`SIGNAL_CHECK`]: on Ctrl-C (or any signal whose handler raises) the work is
/// interrupted, and once it has stopped the handler's exception is raised.
fn run<T: Send>(py: Python<'_>, work: impl FnOnce() -> Result<T, Error> + Send) -> PyResult<T> {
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
        None => Err(PyRuntimeError::new_err("octcd: internal error: the worker left no result")),
    }
}

/// The command line's definition, built on the first call.
static COMMAND: Mutex<Option<clap::Command>> = Mutex::new(None);

/// Parses `argv` (the flags after `octcd`) as the command line does, refusing what the
/// command would ignore.
fn parse(argv: Vec<String>) -> PyResult<Command> {
    let usage = |e| PyValueError::new_err(octcd::cli::usage_line(e));
    let argv = std::iter::once("octcd".to_string()).chain(argv);
    // The command's definition is built once: building it took 250 µs, more than the DP of a
    // 720 × 17 plan.
    let matches = {
        let mut command = COMMAND.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        command.get_or_insert_with(Cli::command).try_get_matches_from_mut(argv)
    }
    .map_err(usage)?;
    let cli = Cli::from_arg_matches(&matches).map_err(usage)?;
    cli.refuse_ignored(&matches).map_err(py_err)?;
    Ok(cli.command)
}

/// The flags `argv` of the command `$name` parsed, or a `ValueError` naming what came instead.
macro_rules! parsed {
    ($name:literal, $argv:expr, $variant:ident) => {
        match parse(std::iter::once($name.to_string()).chain($argv).collect())? {
            Command::$variant(args) => args,
            _ => {
                return Err(PyValueError::new_err(concat!(
                    "expected the flags of octcd ",
                    stringify!($variant)
                )));
            }
        }
    };
}

/// A record of current profiles, as read (a file, bytes of NetCDF, numpy arrays), and the
/// planning step to put it on; each call resamples it with the band of its scenario, as the
/// command line reads a file, and keeps the last result.
#[pyclass(frozen, module = "octcd._octcd")]
struct Field {
    raw: RawRecord,
    /// `--step-minutes` and `--max-gap` (the band is the call's).
    resample: Resample,
    /// The last resampling and what it asked for.
    last: Mutex<Option<(Resample, Loaded)>>,
}

impl Field {
    fn new(raw: RawRecord, resample: Resample) -> Field {
        Field { raw, resample: Resample { band: None, ..resample }, last: Mutex::new(None) }
    }

    /// The record on the planning step with `band` required.
    fn loaded(&self, band: Option<Band>) -> Result<Loaded, CurrentsError> {
        let how = Resample { band, ..self.resample };
        let mut last = self.last.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        if let Some((asked, loaded)) = last.as_ref()
            && *asked == how
        {
            return Ok(loaded.clone());
        }
        let loaded = self.raw.regularize(&how)?;
        *last = Some((how, loaded.clone()));
        Ok(loaded)
    }

    /// The inputs of a command run with `setup` on this record.
    fn inputs(&self, setup: &Setup) -> Result<Inputs, Error> {
        setup.load_with(|band| Ok((self.loaded(Some(band))?, self.raw.name.clone())))
    }

    /// The reading flags `argv` give to `octcd currents`, which must name no data.
    fn reading(argv: Vec<String>) -> PyResult<Setup> {
        Ok(parsed!("currents", argv, Currents).setup())
    }
}

#[pymethods]
impl Field {
    /// A record from arrays: hours (since 1970 when `utc`), depths in m positive down, and
    /// speeds in m/s of shape (times, depths), NaN where missing; `argv` holds
    /// `--step-minutes` and `--max-gap`.
    #[staticmethod]
    fn from_arrays(
        py: Python<'_>,
        name: String,
        times_h: PyReadonlyArray1<'_, f64>,
        utc: bool,
        depths_m: PyReadonlyArray1<'_, f64>,
        speed_m_s: PyReadonlyArray2<'_, f64>,
        argv: Vec<String>,
    ) -> PyResult<Field> {
        let setup = Field::reading(argv)?;
        if setup.read.site.is_some() || setup.read.qc.is_some() || setup.read.columns.is_some() {
            return Err(PyValueError::new_err(
                "--site, --qc and --columns apply to files only, not to arrays",
            ));
        }
        let (steps, bins) = (times_h.len(), depths_m.len());
        let shape = speed_m_s.shape();
        if shape != [steps, bins] {
            return Err(PyValueError::new_err(format!(
                "{name}: speeds of shape ({}, {}) for {steps} times and {bins} depths: they \
                 must be (times, depths)",
                shape[0], shape[1]
            )));
        }
        // Row-major arrays are read in place; others (Fortran order, strided views) element by
        // element, in their logical order.
        let vector = |a: &PyReadonlyArray1<'_, f64>| match a.as_slice() {
            Ok(s) => s.to_vec(),
            Err(_) => a.as_array().iter().copied().collect(),
        };
        let speeds = match (speed_m_s.is_c_contiguous(), speed_m_s.as_slice()) {
            (true, Ok(s)) => s.to_vec(),
            _ => speed_m_s.as_array().iter().copied().collect(),
        };
        let (times, depths) = (vector(&times_h), vector(&depths_m));
        let clock = if utc { Clock::Utc } else { Clock::Hours };
        let profiles = py.detach(|| Profiles::new(clock, times, depths, speeds)).map_err(|e| {
            PyValueError::new_err(octcd::input::clean_message(&format!("{name}: {e}")))
        })?;
        let provenance = Provenance { format: "numpy arrays".into(), ..Provenance::default() };
        let name = octcd::input::escape(&name);
        Ok(Field::new(RawRecord { name, profiles, provenance }, setup.read.resample))
    }

    /// Reads a file as `octcd currents --currents PATH` with the reading flags `argv`.
    #[staticmethod]
    fn read(py: Python<'_>, path: PathBuf, argv: Vec<String>) -> PyResult<Field> {
        let mut setup = Field::reading(argv)?;
        readable(&path)?;
        setup.currents = Some(path);
        let raw = quick(py, || setup.read_raw())?;
        Ok(Field::new(raw, setup.read.resample))
    }

    /// The embedded 30 days of synthetic Florida Current, as the command line reads it without
    /// `--currents`.
    #[staticmethod]
    fn default(py: Python<'_>) -> PyResult<Field> {
        let setup = Setup::default();
        let raw = quick(py, || setup.read_raw())?;
        Ok(Field::new(raw, setup.read.resample))
    }

    /// Reads a NetCDF file held in memory (xarray's `to_netcdf()`) named `name`, with the
    /// reading flags `argv` (`--site`, `--qc`, `--step-minutes`, `--max-gap`).
    #[staticmethod]
    fn from_netcdf_bytes(
        py: Python<'_>,
        name: String,
        data: &[u8],
        argv: Vec<String>,
    ) -> PyResult<Field> {
        let setup = Field::reading(argv)?;
        let name = octcd::input::escape(&name);
        let raw = quick(py, || Ok(RawRecord::from_netcdf_bytes(&name, data, &setup.read)?))?;
        Ok(Field::new(raw, setup.read.resample))
    }

    /// The record's name, as reports and messages give it.
    #[getter]
    fn name(&self) -> String {
        self.raw.name.clone()
    }

    /// The profiles as read: (hours, whether they count from 1970 UTC, depths in m, speeds in
    /// m/s of shape (times, depths) with NaN where missing).
    #[allow(clippy::type_complexity)]
    fn profiles<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        bool,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        let p = &self.raw.profiles;
        let speeds = PyArray1::from_slice(py, &p.speed_m_s)
            .reshape([p.times_h.len(), p.bin_depths_m.len()])?;
        Ok((
            PyArray1::from_slice(py, &p.times_h),
            p.clock == Clock::Utc,
            PyArray1::from_slice(py, &p.bin_depths_m),
            speeds,
        ))
    }

    /// What the reader found, as JSON (format, variables, conventions, site).
    fn provenance_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.raw.provenance)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// The field as the planners see it, with the band of the scenario `argv` names
    /// (`--scenario`): (hours from the start, the start in hours on the record's clock, depths
    /// in m, speeds of shape (steps, depths), what the resampling did as JSON).
    #[allow(clippy::type_complexity)]
    fn planning<'py>(
        &self,
        py: Python<'py>,
        argv: Vec<String>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        f64,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray2<f64>>,
        String,
    )> {
        let setup = parsed!("currents", argv, Currents).setup();
        let loaded = quick(py, || {
            let scenario = match &setup.scenario {
                Some(path) => octcd::scenario::Scenario::from_path(path)?,
                None => octcd::scenario::Scenario::default(),
            };
            let c = &scenario.constants;
            let band = Band { min_depth_m: c.min_depth_m, max_depth_m: c.max_depth_m };
            Ok(self.loaded(Some(band))?)
        })?;
        let f = &loaded.field;
        let speeds =
            PyArray1::from_slice(py, &f.speed_m_s).reshape([f.steps(), f.bin_depths_m.len()])?;
        let resampling = serde_json::to_string(&loaded.resampling)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok((
            PyArray1::from_slice(py, &f.times_h),
            loaded.resampling.start_h,
            PyArray1::from_slice(py, &f.bin_depths_m),
            speeds,
            resampling,
        ))
    }
}

/// A plan's numbers besides its path, as `plan --json` gives them.
#[derive(serde::Serialize)]
struct PlanSummary<'a> {
    currents: &'a str,
    design: octcd::model::Design,
    mass_kg: &'a octcd::model::MassBreakdown,
    planner: octcd::scenario::PlannerName,
    horizon: usize,
    depths: usize,
    steps: usize,
    dt_h: f64,
    mean_net_power_kw: f64,
    mean_generated_kw: f64,
    mean_hold_pump_kw: f64,
    mean_change_pump_kw: f64,
    power_to_weight_kw_per_kg: f64,
    #[serde(flatten)]
    metrics: &'a octcd::model::Metrics,
    out_of_envelope_steps: usize,
    slew_overrides: usize,
    timing_s: &'a octcd::report::Timing,
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    relaxed: &'a Option<octcd::report::RelaxedReport>,
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    soft: &'a Option<octcd::report::SoftReport>,
}

/// What [`plan`] returns: the summary as JSON, the whole `plan --json` report when asked, the
/// path's columns, and the seconds spent in the command's work.
type PlanOut = (String, Option<String>, [Vec<f64>; 9], f64);

/// What [`plan`] gives Python: [`PlanOut`] with the columns as numpy arrays.
type PlanPy<'py> = (String, Option<String>, Vec<Bound<'py, PyArray1<f64>>>, f64);

/// `octcd plan` with the flags `argv` on `field`: (the summary as JSON, the whole report as
/// `plan --json` prints it if `report`, the path's columns (hours, depth m, speed m/s, fill
/// fraction, in the envelope 0/1, P_OCT, P_HD, P_CD, P_net kW) as arrays, the seconds the
/// command's own work took: reading, cells, planner and evaluation).
#[pyfunction]
fn plan<'py>(
    py: Python<'py>,
    field: &Field,
    argv: Vec<String>,
    report: bool,
) -> PyResult<PlanPy<'py>> {
    let args = parsed!("plan", argv, Plan);
    let setup = args.setup.setup(args.design.design, args.planner_name());
    let work = || -> Result<PlanOut, Error> {
        let started = Instant::now();
        let inputs = field.inputs(&setup)?;
        let plan = commands::plan(&inputs)?;
        let work_s = started.elapsed().as_secs_f64();
        let json = |e: serde_json::Error| Error::Failed(format!("cannot write JSON: {e}"));
        let summary = serde_json::to_string(&PlanSummary {
            currents: &plan.currents,
            design: plan.design,
            mass_kg: &plan.mass_kg,
            planner: plan.planner,
            horizon: plan.horizon,
            depths: plan.depths,
            steps: plan.steps,
            dt_h: plan.dt_h,
            mean_net_power_kw: plan.mean_net_power_kw,
            mean_generated_kw: plan.mean_generated_kw,
            mean_hold_pump_kw: plan.mean_hold_pump_kw,
            mean_change_pump_kw: plan.mean_change_pump_kw,
            power_to_weight_kw_per_kg: plan.power_to_weight_kw_per_kg,
            metrics: &plan.metrics,
            out_of_envelope_steps: plan.out_of_envelope_steps,
            slew_overrides: plan.slew_overrides,
            timing_s: &plan.timing_s,
            relaxed: &plan.relaxed,
            soft: &plan.soft,
        })
        .map_err(json)?;
        let whole = if report { Some(serde_json::to_string(&plan).map_err(json)?) } else { None };
        let mut columns: [Vec<f64>; 9] = Default::default();
        for column in &mut columns {
            column.reserve_exact(plan.steps);
        }
        for p in plan.path.points() {
            let row = [
                p.time_h,
                p.depth_m,
                p.speed_m_s,
                p.fill_fraction,
                if p.in_envelope { 1.0 } else { 0.0 },
                p.p_oct_kw,
                p.p_hd_kw,
                p.p_cd_kw,
                p.p_net_kw,
            ];
            for (column, value) in columns.iter_mut().zip(row) {
                column.push(value);
            }
        }
        Ok((summary, whole, columns, work_s))
    };
    // The profiles' count stands for the steps: the planning step is about the record's.
    let (steps, depths) = (field.raw.profiles.times_h.len(), args.setup.depths.unwrap_or(17));
    let window = args.setup.horizon.or(Some(2));
    let (summary, whole, columns, work_s) =
        match octcd::limits::planner_transitions(steps, depths, window) > INLINE_TRANSITIONS {
            true => run(py, work)?,
            false => quick(py, work)?,
        };
    let arrays = columns.into_iter().map(|c| PyArray1::from_vec(py, c)).collect();
    Ok((summary, whole, arrays, work_s))
}

/// What [`soft`] returns: S (kW) and dS/d(design) per unit of each variable, m_t (kg) and its
/// gradient, S/m_t (kW/kg) and its gradient.
type SoftOut = (f64, [f64; DESIGN_DIM], f64, [f64; DESIGN_DIM], f64, [f64; DESIGN_DIM]);

/// The soft DP at the design of the `plan` flags `argv` (docs/model.md §7.2): the smooth value
/// of the inner loop and its exact gradient with respect to the design, from one solve.
#[pyfunction]
fn soft(py: Python<'_>, field: &Field, argv: Vec<String>) -> PyResult<SoftOut> {
    let args = parsed!("plan", argv, Plan);
    let setup = args.setup.setup(args.design.design, None);
    quick(py, || {
        let inputs = field.inputs(&setup)?;
        let constants = &inputs.scenario.constants;
        let design = inputs.design;
        let cells = Cells::new(&inputs.grid, constants, &design);
        let solution = SoftDp::new(inputs.scenario.soft.clone())
            .and_then(|mut dp| dp.solve(&cells, constants))
            .map_err(|e| Error::input("the soft DP", e))?;
        let mass_kg = constants.mass(&design).total_kg;
        let ptw = solution.value_kw / mass_kg;
        let ptw_gradient = solution.power_to_weight_gradient(constants, &design);
        let mass_gradient = constants.mass_gradient(&design);
        let array = |v: &octcd::model::DesignVector| std::array::from_fn(|i| v[i]);
        Ok((
            solution.value_kw,
            array(&solution.gradient_kw),
            mass_kg,
            array(&mass_gradient),
            ptw,
            array(&ptw_gradient),
        ))
    })
}

/// The exact polish (a short Nelder-Mead on P/m_t by the exact planner, docs/model.md §8) from
/// the design of the `optimize` flags `argv`, over their `--vars` in their box: the exact
/// point reached and the inner solves spent, as JSON.
#[pyfunction]
fn polish(py: Python<'_>, field: &Field, argv: Vec<String>) -> PyResult<String> {
    let args = parsed!("optimize", argv, Optimize);
    let setup = args.search.setup();
    let request = args.request();
    run(py, || {
        let inputs = field.inputs(&setup)?;
        let planner = inputs.exact_planner()?;
        let space = inputs.search_space(&request.vars)?;
        let constants = &inputs.scenario.constants;
        let objective = ExactObjective::new(&inputs.grid, constants, &space, planner)
            .with_deadline(Deadline::INTERRUPTIBLE);
        let started = Instant::now();
        let start = DVector::from_vec(space.coords(&inputs.design));
        let clock = (&objective.counter, started, objective.deadline);
        let (best, _) = methods::polish(&objective, clock, &start, &request.settings)
            .map_err(|e| Error::Failed(format!("polish: {e}")))?;
        let point = objective
            .point(&space.design(best.as_slice()))
            .map_err(|e| Error::Failed(e.to_string()))?;
        let out = serde_json::json!({
            "best": point,
            "start": inputs.design,
            "inner_evaluations": objective.counter.get(),
            "wall_s": started.elapsed().as_secs_f64(),
        });
        Ok(out.to_string())
    })
}

/// `octcd optimize`, `certify` or `sensitivity` with the flags `argv` on `field` (`progress`:
/// the command line's progress lines on stderr): the report as `--json` prints it.
#[pyfunction]
fn search(py: Python<'_>, field: &Field, argv: Vec<String>, progress: bool) -> PyResult<String> {
    let command = parse(argv)?;
    let mut reporter = octcd::progress::Reporter::new(!progress);
    match command {
        Command::Optimize(a) => {
            let (setup, request) = (a.search.setup(), a.request());
            run(py, || {
                let inputs = field.inputs(&setup)?;
                let report = commands::optimize(&inputs, &request, &mut |p| reporter.report(p))?;
                to_json(&report)
            })
        }
        Command::Certify(a) => {
            let (setup, request) = (a.search.setup(), a.request());
            run(py, || {
                let inputs = field.inputs(&setup)?;
                let report = commands::certify(&inputs, &request, &mut |p| reporter.report(p))?;
                to_json(&report)
            })
        }
        Command::Sensitivity(a) => {
            let setup = a.setup.setup(a.design.design, a.planner.name());
            let (span, points) = (a.span, a.points);
            run(py, || {
                let inputs = field.inputs(&setup)?;
                to_json(&commands::sensitivity_sweep(&inputs, span, points)?)
            })
        }
        _ => Err(PyValueError::new_err("expected the flags of optimize, certify or sensitivity")),
    }
}

/// A report as `--json` prints it (compact).
fn to_json<T: serde::Serialize>(value: &T) -> Result<String, Error> {
    serde_json::to_string(value).map_err(|e| Error::Failed(format!("cannot write JSON: {e}")))
}

/// `octcd mass` with the flags `argv` (`--design`, `--scenario`): (the design, its masses in
/// kg), as JSON.
#[pyfunction]
fn mass(py: Python<'_>, argv: Vec<String>) -> PyResult<(String, String)> {
    let args = parsed!("mass", argv, Mass);
    let setup = Setup { scenario: args.scenario, design: args.design.design, ..Setup::default() };
    quick(py, || {
        let (design, mass) = commands::mass(&setup)?;
        let json = |e: serde_json::Error| Error::Failed(format!("cannot write JSON: {e}"));
        Ok((
            serde_json::to_string(&design).map_err(json)?,
            serde_json::to_string(&mass).map_err(json)?,
        ))
    })
}

/// One site of a sweep: the co-design of `field` (one water column) with the `sweep` flags
/// `argv`, as `octcd sweep` does it for each column of a region, the site's index in the
/// region and its indices and degrees of latitude and longitude given. Returns (the status's word,
/// the reason it was skipped, the values of [`quantities`], NaN where there are none).
#[pyfunction]
fn sweep_site(
    py: Python<'_>,
    field: &Field,
    argv: Vec<String>,
    at: (usize, usize, usize),
    degrees: (f64, f64),
) -> PyResult<(String, String, Vec<f64>)> {
    let ((site, lat_index, lon_index), (lat_deg, lon_deg)) = (at, degrees);
    let currents = ["--currents".to_string(), field.raw.name.clone()];
    let args = parsed!("sweep", currents.into_iter().chain(argv), Sweep);
    let request = args.request().map_err(py_err)?;
    run(py, || {
        let record = SiteRecord::at(site, lat_index, lon_index, lat_deg, lon_deg);
        let resample = field.resample;
        let record = octcd::sweep::co_design_with(&request, record, |read| {
            let how = Resample { band: read.resample.band, ..resample };
            field.raw.regularize(&how)
        })?;
        Ok((
            record.status.word().to_string(),
            record.reason.clone(),
            octcd::sweep::quantity_values(&record),
        ))
    })
}

/// Checks the `sweep` flags `argv` as `octcd sweep` does before it opens its region.
#[pyfunction]
fn sweep_site_check(argv: Vec<String>) -> PyResult<()> {
    let currents = ["--currents".to_string(), "xarray".to_string()];
    parsed!("sweep", currents.into_iter().chain(argv), Sweep).request().map(|_| ()).map_err(py_err)
}

/// The per-site quantities of a sweep, in the order of [`sweep_site`]'s values: (name,
/// long_name, units), as `sweep.nc` names them.
#[pyfunction]
fn quantities() -> Vec<(&'static str, &'static str, &'static str)> {
    octcd::sweep::quantity_table()
}

/// The statuses of a site, in the order of `sweep.nc`'s `status` codes, as (word, label).
#[pyfunction]
fn statuses() -> Vec<(&'static str, &'static str)> {
    SiteStatus::ALL.iter().map(|s| (s.word(), s.label())).collect()
}

/// The design variables, in the order of every design vector: (name, field, unit, base value
/// of the default scenario).
#[pyfunction]
fn design_vars() -> Vec<(&'static str, &'static str, &'static str, f64)> {
    let constants = octcd::model::Constants::default();
    DesignVar::ALL
        .iter()
        .map(|v| (v.name(), v.field(), v.unit_ascii(), v.base(&constants)))
        .collect()
}

/// The extension module.
#[pymodule]
fn _octcd(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Field>()?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(soft, m)?)?;
    m.add_function(wrap_pyfunction!(polish, m)?)?;
    m.add_function(wrap_pyfunction!(search, m)?)?;
    m.add_function(wrap_pyfunction!(mass, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_site, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_site_check, m)?)?;
    m.add_function(wrap_pyfunction!(quantities, m)?)?;
    m.add_function(wrap_pyfunction!(statuses, m)?)?;
    m.add_function(wrap_pyfunction!(design_vars, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
