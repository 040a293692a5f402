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
use std::sync::{Mutex, OnceLock, mpsc};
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
use octcd::model::{DESIGN_DIM, Design, DesignVar};
use octcd::plan::{Deadline, interrupt};
use octcd::report::PlanSummary;
use octcd::scenario::PlannerName;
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

/// [`readable`] for the scenario file of `setup`, if it names one: a missing scenario is an
/// `OSError` here as a missing data file is, where the command line calls both bad input.
fn scenario_readable(setup: &Setup) -> PyResult<()> {
    setup.scenario.as_deref().map_or(Ok(()), readable)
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

/// The numbers of one plan ([`Planner::plan`]), kept in Rust until they are asked for; made
/// before the plan, which fills them.
#[pyclass(frozen, module = "octcd._octcd")]
struct PlanNumbers(OnceLock<PlanSummary>);

#[pymethods]
impl PlanNumbers {
    /// The numbers as `plan --json` gives them, but the path, as JSON.
    fn json(&self) -> PyResult<String> {
        let summary = self.0.get().ok_or_else(|| {
            PyRuntimeError::new_err("octcd: internal error: a plan's numbers before the plan")
        })?;
        to_json(summary).map_err(py_err)
    }
}

/// The path's columns, in the order of [`Planner::plan`]'s rows.
const PATH_COLUMNS: usize = 9;

/// The buffer of a numpy array made for a plan's columns, written by the work with the GIL
/// released: made uninitialized (zeroing it took 0.5 % of a 720 × 17 plan), every element
/// written once.
struct Columns {
    data: *mut f64,
    len: usize,
}

// SAFETY: the array is made by the calling thread, which holds it and lets no Python code see
// it until the work has returned.
unsafe impl Send for Columns {}

impl Columns {
    fn write(&self, i: usize, value: f64) {
        assert!(i < self.len, "a column's element out of the array");
        // SAFETY: in bounds, and the buffer is an f64 array's of `len` elements, written
        // through this pointer only.
        unsafe { self.data.add(i).write(value) }
    }
}

/// `work`'s result and the seconds it took, the freeing of its temporaries included.
fn timed<T>(work: impl FnOnce() -> Result<T, Error>) -> Result<(T, f64), Error> {
    let started = Instant::now();
    let out = work()?;
    Ok((out, started.elapsed().as_secs_f64()))
}

/// What [`Planner::plan`] gives Python: its numbers, the whole report as JSON if asked, the
/// path's columns as the rows of one array, the seconds of the work.
type PlanPy<'py> = (Bound<'py, PlanNumbers>, Option<String>, Bound<'py, PyArray2<f64>>, f64);

/// What [`Planner::soft`] returns: S (kW) and dS/d(design) per unit of each variable asked for,
/// m_t (kg) and its gradient, S/m_t (kW/kg) and its gradient, the seconds of the work (cells
/// and solve).
///
/// The Python objects of a result are made before the work, which fills them: code run after
/// the work runs on the caches it has emptied (a numpy array made then took 50 µs, against 8
/// before; docs/python.md, "Call overhead").
type SoftOut<'py> = (
    f64,
    Bound<'py, PyArray1<f64>>,
    f64,
    Bound<'py, PyArray1<f64>>,
    f64,
    Bound<'py, PyArray1<f64>>,
    f64,
);

/// A field and the flags of `octcd plan`, read once: the scenario, the record on the planning
/// step and the planning grid, which every call of [`Planner::plan`] and [`Planner::soft`]
/// plans a design on, as `octcd plan` would with that design. The soft DP's workspace is kept
/// from call to call (a call while another thread uses it makes its own).
#[pyclass(frozen, module = "octcd._octcd")]
struct Planner {
    inputs: Inputs,
    soft: Mutex<SoftDp>,
    /// Seconds of the work of making it: the scenario, the record on the planning step, the
    /// planning grid.
    #[pyo3(get)]
    setup_s: f64,
}

impl Planner {
    /// `design` (default the flags' one) checked as `--design` is, the error naming `design`.
    fn design(&self, design: Option<[f64; DESIGN_DIM]>) -> PyResult<Design> {
        match design {
            None => Ok(self.inputs.design),
            Some(values) => {
                let design = Design::from_array(values);
                self.inputs.check_design(&design, "design").map_err(py_err)?;
                Ok(design)
            }
        }
    }

    /// Whether planning with `planner` takes long enough to run on a thread of its own, where
    /// Ctrl-C can stop it.
    fn long(&self, window: Option<usize>) -> bool {
        let grid = &self.inputs.grid;
        octcd::limits::planner_transitions(grid.steps(), grid.depth_count(), window)
            > INLINE_TRANSITIONS
    }
}

#[pymethods]
impl Planner {
    /// Reads the `plan` flags `argv` (the scenario, `--depths`, the planner and its settings,
    /// `--design` for the default design) and puts `field` on their planning grid.
    #[new]
    fn new(py: Python<'_>, field: &Field, argv: Vec<String>) -> PyResult<Planner> {
        let args = parsed!("plan", argv, Plan);
        let setup = args.setup.setup(args.design.design, args.planner_name());
        scenario_readable(&setup)?;
        quick(py, || {
            let started = Instant::now();
            let inputs = field.inputs(&setup)?;
            let soft = SoftDp::new(inputs.scenario.soft.clone())
                .map_err(|e| Error::input("the soft DP", e))?;
            let setup_s = started.elapsed().as_secs_f64();
            Ok(Planner { inputs, soft: Mutex::new(soft), setup_s })
        })
    }

    /// The design the flags give (`--design`, the scenario's or the base): every variable in
    /// the order of [`design_vars`].
    #[getter]
    fn default_design(&self) -> [f64; DESIGN_DIM] {
        self.inputs.design.to_array()
    }

    /// `octcd plan` of `design` (default the flags'): the numbers, the whole report as `plan
    /// --json` prints it if `report`, the path's columns as the rows of one array (hours, depth
    /// m, speed m/s, fill fraction, in the envelope 0/1, P_OCT, P_HD, P_CD, P_net kW) and the
    /// seconds of the work: cells, planner, evaluation and the path's rows.
    #[pyo3(signature = (design=None, report=false))]
    fn plan<'py>(
        &self,
        py: Python<'py>,
        design: Option<[f64; DESIGN_DIM]>,
        report: bool,
    ) -> PyResult<PlanPy<'py>> {
        let design = self.design(design)?;
        let steps = self.inputs.grid.steps();
        // SAFETY: the work writes every element before Python sees the array (below); on an
        // error the array is dropped unread.
        let array = unsafe { PyArray2::<f64>::new(py, [PATH_COLUMNS, steps], false) };
        let columns = Columns { data: array.data(), len: PATH_COLUMNS * steps };
        let numbers = Bound::new(py, PlanNumbers(OnceLock::new()))?;
        let summary = &numbers.get().0;
        let work = move || -> Result<Option<String>, Error> {
            let plan = commands::plan_design(&self.inputs, design)?;
            let whole = if report { Some(to_json(&plan)?) } else { None };
            if plan.summary.steps != steps || plan.path.len() != steps {
                return Err(Error::Failed(format!(
                    "internal error: a plan of {} steps on a grid of {steps}",
                    plan.path.len()
                )));
            }
            for (k, p) in plan.path.points().enumerate() {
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
                for (i, value) in row.into_iter().enumerate() {
                    columns.write(i * steps + k, value);
                }
            }
            summary
                .set(plan.summary)
                .map_err(|_| Error::Failed("internal error: a plan's numbers set twice".into()))?;
            Ok(whole)
        };
        let planner = &self.inputs.scenario.planner;
        let window = (planner.kind == PlannerName::Mpc).then_some(planner.horizon_steps);
        let (whole, work_s) =
            if self.long(window) { run(py, || timed(work))? } else { quick(py, || timed(work))? };
        Ok((numbers, whole, array, work_s))
    }

    /// The soft DP (docs/model.md §7.2) at `design` (every variable), or with the values `x`
    /// of the variables `vars` (indices in the order of [`design_vars`]) and the flags' design
    /// for the others, or at the flags' design: the smooth value of the inner loop and its
    /// exact gradient with respect to `vars`, from one solve ([`SoftOut`]).
    #[pyo3(signature = (design, x, vars))]
    fn soft<'py>(
        &self,
        py: Python<'py>,
        design: Option<[f64; DESIGN_DIM]>,
        x: Option<Vec<f64>>,
        vars: Vec<usize>,
    ) -> PyResult<SoftOut<'py>> {
        if let Some(&i) = vars.iter().find(|&&i| i >= DESIGN_DIM) {
            return Err(PyValueError::new_err(format!(
                "vars: {i} is not a design variable's index (0 to {})",
                DESIGN_DIM - 1
            )));
        }
        let design = match x {
            Some(x) if x.len() != vars.len() => {
                let names: Vec<_> = vars.iter().map(|&i| DesignVar::ALL[i].name()).collect();
                return Err(PyValueError::new_err(format!(
                    "{} values for the {} variables {}",
                    x.len(),
                    vars.len(),
                    names.join(",")
                )));
            }
            Some(x) => {
                let mut values = self.inputs.design.to_array();
                for (&i, value) in vars.iter().zip(x) {
                    values[i] = value;
                }
                Some(values)
            }
            None => design,
        };
        let design = self.design(design)?;
        let inputs = &self.inputs;
        if inputs.scenario.planner.kind != PlannerName::Soft {
            inputs.fits_memory(PlannerName::Soft).map_err(py_err)?;
        }
        let arrays: [Bound<'py, PyArray1<f64>>; 3] =
            std::array::from_fn(|_| PyArray1::zeros(py, vars.len(), false));
        let mut slices = Vec::with_capacity(3);
        for array in &arrays {
            // SAFETY: the arrays were just made, and nothing else refers to their buffers
            // until they are returned.
            slices.push(
                unsafe { array.as_slice_mut() }
                    .map_err(|e| PyRuntimeError::new_err(format!("octcd: internal error: {e}")))?,
            );
        }
        let work = || {
            let constants = &inputs.scenario.constants;
            let cells = Cells::new(&inputs.grid, constants, &design);
            // The kept workspace, or a new one while another thread has it.
            let mut own = None;
            let mut kept = self.soft.try_lock();
            let dp = match kept.as_deref_mut() {
                Ok(dp) => dp,
                Err(_) => own.insert(
                    SoftDp::new(inputs.scenario.soft.clone())
                        .map_err(|e| Error::input("the soft DP", e))?,
                ),
            };
            let solution =
                dp.solve(&cells, constants, Deadline::INTERRUPTIBLE).map_err(|e| Error::input("the soft DP", e))?;
            let mass_kg = constants.mass(&design).total_kg;
            let ptw = solution.value_kw / mass_kg;
            let ptw_gradient = solution.power_to_weight_gradient(constants, &design);
            let mass_gradient = constants.mass_gradient(&design);
            for (slice, gradient) in
                slices.into_iter().zip([solution.gradient_kw, mass_gradient, ptw_gradient])
            {
                for (x, &i) in slice.iter_mut().zip(&vars) {
                    *x = gradient[i];
                }
            }
            Ok((solution.value_kw, mass_kg, ptw))
        };
        let ((value, mass_kg, ptw), work_s) =
            if self.long(None) { run(py, || timed(work))? } else { quick(py, || timed(work))? };
        let [gradient, mass_gradient, ptw_gradient] = arrays;
        Ok((value, gradient, mass_kg, mass_gradient, ptw, ptw_gradient, work_s))
    }
}

/// The exact polish (a short Nelder-Mead on P/m_t by the exact planner, docs/model.md §8) from
/// the design of the `optimize` flags `argv`, over their `--vars` in their box: the exact
/// point reached and the inner solves spent, as JSON.
#[pyfunction]
fn polish(py: Python<'_>, field: &Field, argv: Vec<String>) -> PyResult<String> {
    let args = parsed!("optimize", argv, Optimize);
    let setup = args.search.setup();
    scenario_readable(&setup)?;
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
            scenario_readable(&setup)?;
            run(py, || {
                let inputs = field.inputs(&setup)?;
                let report = commands::optimize(&inputs, &request, &mut |p| reporter.report(p))?;
                to_json(&report)
            })
        }
        Command::Certify(a) => {
            let (setup, request) = (a.search.setup(), a.request());
            scenario_readable(&setup)?;
            run(py, || {
                let inputs = field.inputs(&setup)?;
                let report = commands::certify(&inputs, &request, &mut |p| reporter.report(p))?;
                to_json(&report)
            })
        }
        Command::Sensitivity(a) => {
            let setup = a.setup.setup(a.design.design, a.planner.name());
            let (span, points) = (a.span, a.points);
            scenario_readable(&setup)?;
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
    scenario_readable(&setup)?;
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
    scenario_readable(&request.setup)?;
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
    let request = parsed!("sweep", currents.into_iter().chain(argv), Sweep).request();
    scenario_readable(&request.map_err(py_err)?.setup)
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
    m.add_class::<Planner>()?;
    m.add_class::<PlanNumbers>()?;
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
