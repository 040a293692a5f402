//! `octcd.PlanResult`: one plan's numbers, kept in Rust and given as attributes (in `dir()`,
//! typed by `_octcd.pyi`), and its path as numpy arrays over a `datetime64[ns]` time axis
//! (hours from the start when the record has no clock). Nothing is converted until it is
//! asked for, so that a plain plan's result costs a few microseconds (docs/python.md, "Call
//! overhead").

use numpy::datetime::{Datetime, units::Nanoseconds};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyList, PyTuple};

use octcd::field::Clock;
use octcd::report::{PathRows, PlanSummary};
use octcd::session::Session;

use crate::errors::internal;

/// The path's columns, in the order of the rows of [`PlanResult`]'s array.
pub const PATH_NAMES: [&str; 9] = [
    "time_h",
    "depth_m",
    "speed_m_s",
    "fill_fraction",
    "in_envelope",
    "p_oct_kw",
    "p_hd_kw",
    "p_cd_kw",
    "p_net_kw",
];

/// Number of the path's columns.
pub const PATH_COLUMNS: usize = PATH_NAMES.len();

/// The buffer of a numpy array made for a plan's columns, written by the work with the GIL
/// released: made uninitialized (zeroing it took 0.5 % of a 720 × 17 plan), every element
/// written once.
pub struct Columns {
    data: *mut f64,
    len: usize,
}

// SAFETY: the array is made by the calling thread, which holds it and lets no Python code see
// it until the work has returned.
unsafe impl Send for Columns {}

impl Columns {
    /// The buffer of `array`, of [`PATH_COLUMNS`] rows.
    pub fn of(array: &Bound<'_, PyArray2<f64>>) -> Columns {
        Columns { data: array.data(), len: PyUntypedArrayMethods::len(array) }
    }

    fn write(&self, i: usize, value: f64) {
        if i < self.len {
            // SAFETY: in bounds, and the buffer is an f64 array's of `len` elements, written
            // through this pointer only.
            unsafe { self.data.add(i).write(value) }
        }
    }

    /// Writes the rows of `path`, of `steps` points, into the columns.
    pub fn fill(&self, path: &PathRows<'_>, steps: usize) {
        for (k, p) in path.points().enumerate() {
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
                self.write(i * steps + k, value);
            }
        }
    }
}

/// `plan --json` whole as Python objects, its path as columns: the summary by serde
/// ([`pythonize`]), and `path` a dict of one numpy array per key of a path point (the rows of
/// `columns`, `in_envelope` as bool) and its `time` labels as a list of text. A list of 720
/// dicts of ten values (the JSON's rows) took 2.3-2.7 times a plain plan to make; the columns
/// take a few microseconds.
pub fn report_object<'py>(
    py: Python<'py>,
    summary: &PlanSummary,
    columns: &Bound<'py, PyArray2<f64>>,
    labels: &[String],
) -> PyResult<Bound<'py, PyAny>> {
    let whole = pythonize::pythonize(py, summary).map_err(internal)?;
    let path = PyDict::new(py);
    let rows = columns.as_any();
    for (i, name) in PATH_NAMES.iter().enumerate() {
        let row = rows.get_item(i)?;
        if i == 0 {
            path.set_item(name, &row)?;
            path.set_item("time", PyList::new(py, labels)?)?;
        } else if *name == "in_envelope" {
            path.set_item(name, row.call_method1("astype", ("bool",))?)?;
        } else {
            path.set_item(name, row)?;
        }
    }
    whole.set_item("path", path)?;
    Ok(whole)
}

/// The Python classes a result's design and masses are made of (`octcd._design`).
struct Classes {
    design: Py<PyAny>,
    mass: Py<PyAny>,
    frames: Py<PyAny>,
}

static CLASSES: PyOnceLock<Classes> = PyOnceLock::new();

fn classes(py: Python<'_>) -> PyResult<&Classes> {
    CLASSES.get_or_try_init(py, || {
        let design = py.import("octcd._design")?;
        Ok(Classes {
            design: design.getattr("Design")?.unbind(),
            mass: design.getattr("MassBreakdown")?.unbind(),
            frames: py.import("octcd._frames")?.unbind().into_any(),
        })
    })
}

/// A planned path and its exact value (`octcd plan`).
#[pyclass(frozen, module = "octcd", name = "PlanResult")]
pub struct PlanResult {
    summary: PlanSummary,
    /// One row per column of [`PATH_NAMES`].
    columns: Py<PyArray2<f64>>,
    /// The start on the record's clock, h, when it counts from 1970 UTC.
    utc_start_h: Option<f64>,
    /// `plan --json` whole, when asked for.
    whole: Option<Py<PyAny>>,
    /// Seconds of the library's work for this result.
    #[pyo3(get)]
    work_s: f64,
}

impl PlanResult {
    /// The result of a plan on `session`: its numbers, its columns, the report if asked.
    pub fn new(
        summary: PlanSummary,
        columns: Py<PyArray2<f64>>,
        whole: Option<Py<PyAny>>,
        work_s: f64,
        session: &Session,
    ) -> PlanResult {
        let r = &session.resampling;
        let utc_start_h = (r.clock == Clock::Utc).then_some(r.start_h);
        PlanResult { summary, columns, utc_start_h, whole, work_s }
    }

    fn column<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyAny>> {
        self.columns.bind(py).as_any().get_item(i)
    }

    fn value<'py, T: serde::Serialize>(
        py: Python<'py>,
        value: &Option<T>,
    ) -> PyResult<Option<Bound<'py, PyAny>>> {
        value.as_ref().map(|v| pythonize::pythonize(py, v).map_err(internal)).transpose()
    }
}

#[pymethods]
impl PlanResult {
    /// Where the current data came from.
    #[getter]
    fn currents(&self) -> &str {
        &self.summary.currents
    }

    /// The planner: `dp`, `mpc`, `relaxed`, `soft` or `hold`.
    #[getter]
    fn planner(&self) -> String {
        self.summary.planner.to_string()
    }

    /// The MPC window, steps (K for the other planners).
    #[getter]
    fn horizon(&self) -> usize {
        self.summary.horizon
    }

    /// Planning depths.
    #[getter]
    fn depths(&self) -> usize {
        self.summary.depths
    }

    /// Time steps K.
    #[getter]
    fn steps(&self) -> usize {
        self.summary.steps
    }

    /// The time step, h.
    #[getter]
    fn dt_h(&self) -> f64 {
        self.summary.dt_h
    }

    /// P, the mean net power, kW.
    #[getter]
    fn mean_net_power_kw(&self) -> f64 {
        self.summary.mean_net_power_kw
    }

    /// Mean generated power P_OCT, kW.
    #[getter]
    fn mean_generated_kw(&self) -> f64 {
        self.summary.mean_generated_kw
    }

    /// Mean pumping to hold depth P_HD, kW.
    #[getter]
    fn mean_hold_pump_kw(&self) -> f64 {
        self.summary.mean_hold_pump_kw
    }

    /// Mean pumping to change depth P_CD, kW.
    #[getter]
    fn mean_change_pump_kw(&self) -> f64 {
        self.summary.mean_change_pump_kw
    }

    /// P / m_t, kW/kg.
    #[getter]
    fn power_to_weight_kw_per_kg(&self) -> f64 {
        self.summary.power_to_weight_kw_per_kg
    }

    /// P / m_t, W/kg.
    #[getter]
    fn power_to_weight_w_per_kg(&self) -> f64 {
        self.summary.metrics.power_to_weight_w_per_kg
    }

    /// Annual energy, MWh (docs/model.md §8.2).
    #[getter]
    fn annual_energy_mwh(&self) -> f64 {
        self.summary.metrics.annual_energy_mwh
    }

    /// Capacity factor P / Pg.
    #[getter]
    fn capacity_factor(&self) -> f64 {
        self.summary.metrics.capacity_factor
    }

    /// Steps with no feasible cell (docs/model.md §5).
    #[getter]
    fn out_of_envelope_steps(&self) -> usize {
        self.summary.out_of_envelope_steps
    }

    /// Moves beyond the slew limit (docs/model.md §6).
    #[getter]
    fn slew_overrides(&self) -> usize {
        self.summary.slew_overrides
    }

    /// With `planner="hold"`: the depth held, m.
    #[getter]
    fn hold_depth_m(&self) -> Option<f64> {
        self.summary.hold_depth_m
    }

    /// With `planner="soft"`: the soft DP's value S, kW.
    #[getter]
    fn soft_kw(&self) -> Option<f64> {
        self.summary.soft.as_ref().map(|s| s.soft_kw)
    }

    /// With `planner="relaxed"`: the LP bound, kW.
    #[getter]
    fn bound_kw(&self) -> Option<f64> {
        self.summary.relaxed.as_ref().map(|r| r.bound_kw)
    }

    /// With `planner="relaxed"`: the smoothed relaxation's value, kW.
    #[getter]
    fn smoothed_kw(&self) -> Option<f64> {
        self.summary.relaxed.as_ref().map(|r| r.smoothed_kw)
    }

    /// With `planner="relaxed"` or `"soft"`: the exact DP's value at the design, kW.
    #[getter]
    fn exact_dp_kw(&self) -> Option<f64> {
        let s = &self.summary;
        s.relaxed.as_ref().map(|r| r.exact_dp_kw).or(s.soft.as_ref().map(|r| r.exact_dp_kw))
    }

    /// With `planner="relaxed"` or `"soft"`: the gradient of the smooth value, by key
    /// (`d_kw_per_m`, ...).
    #[getter]
    fn gradient<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let s = &self.summary;
        let gradient =
            s.relaxed.as_ref().map(|r| r.gradient).or(s.soft.as_ref().map(|r| r.gradient));
        PlanResult::value(py, &gradient)
    }

    /// With `planner="soft"`: its smoothing (`temperature_kw`, ...).
    #[getter]
    fn smoothing<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        PlanResult::value(py, &self.summary.soft.as_ref().map(|s| s.smoothing))
    }

    /// With `planner="relaxed"`: Clarabel's solves (`status`, `iterations`, ...).
    #[getter]
    fn solver<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        PlanResult::value(py, &self.summary.relaxed.as_ref().map(|r| r.solver.clone()))
    }

    /// The design planned.
    #[getter]
    fn design<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let values = PyTuple::new(py, self.summary.design.to_array())?;
        classes(py)?.design.bind(py).call1(values)
    }

    /// Its masses, kg.
    #[getter]
    fn mass<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let m = &self.summary.mass_kg;
        let values: Vec<f64> = m.parts_kg.iter().copied().chain([m.total_kg]).collect();
        let values = PyTuple::new(py, values)?;
        classes(py)?.mass.bind(py).call1(values)
    }

    /// The numbers of `plan --json` but the path, as a dict.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, &self.summary).map_err(internal)
    }

    /// `plan --json` whole, its path as columns (a dict of numpy arrays by the keys of a point,
    /// `time` the labels), when asked for with `report=True`; else `None`.
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyAny>> {
        self.whole.as_ref().map(|r| r.bind(py).clone())
    }

    /// The time of each step: `datetime64[ns]` (UTC), or hours from the start when the record
    /// has no clock.
    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let hours = self.column(py, 0)?;
        let Some(start_h) = self.utc_start_h else { return Ok(hours) };
        let hours: Vec<f64> = hours.extract()?;
        let stamps: Vec<Datetime<Nanoseconds>> =
            hours.iter().map(|h| Datetime::from(((start_h + h) * 3.6e12).round() as i64)).collect();
        Ok(PyArray1::from_vec(py, stamps).into_any())
    }

    /// Hours from the first step.
    #[getter]
    fn time_h<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.column(py, 0)
    }

    /// The depth of each step, m.
    #[getter]
    fn depth_m<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.column(py, 1)
    }

    /// The current speed at that depth, m/s.
    #[getter]
    fn speed_m_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.column(py, 2)
    }

    /// The fill fraction that holds the step's cell.
    #[getter]
    fn fill_fraction<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.column(py, 3)
    }

    /// Whether each step is in the envelope (docs/model.md §5), bool.
    #[getter]
    fn in_envelope<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.column(py, 4)?.call_method1("astype", ("bool",))
    }

    /// Generated power P_OCT of each step, kW.
    #[getter]
    fn p_oct_kw<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.column(py, 5)
    }

    /// Pumping to hold depth P_HD of each step, kW.
    #[getter]
    fn p_hd_kw<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.column(py, 6)
    }

    /// Pumping to change depth P_CD of each step, kW.
    #[getter]
    fn p_cd_kw<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.column(py, 7)
    }

    /// Net power of each step, kW.
    #[getter]
    fn p_net_kw<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.column(py, 8)
    }

    /// The path's columns by name (`time` first), each a numpy array.
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        out.set_item("time", self.time(py)?)?;
        for (i, name) in PATH_NAMES.iter().enumerate() {
            let column = match i {
                4 => self.in_envelope(py)?,
                _ => self.column(py, i)?,
            };
            out.set_item(*name, column)?;
        }
        Ok(out)
    }

    /// The path as an xarray `Dataset` over `time`, each variable with its `units`, the
    /// summary's numbers as attributes; `ImportError` without xarray.
    fn to_xarray<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        classes(py)?.frames.bind(py).call_method1("plan_dataset", (slf,))
    }

    /// The path as a pandas `DataFrame` indexed by `time`; `ImportError` without pandas.
    fn to_pandas<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        classes(py)?.frames.bind(py).call_method1("plan_frame", (slf,))
    }

    fn __repr__(&self) -> String {
        let s = &self.summary;
        format!(
            "PlanResult({}, P = {:.2} kW, P/m_t = {:.4} W/kg, {} steps)",
            s.planner, s.mean_net_power_kw, s.metrics.power_to_weight_w_per_kg, s.steps
        )
    }
}
