//! `octcd.Planner`'s core: a field and a [`PlanRequest`] opened once as a [`Session`] (the
//! scenario, the record on the planning step, the planning grid), on which every call of
//! [`Planner::plan`] and [`Planner::soft`] plans one design, as `octcd plan` would.

use std::sync::Mutex;
use std::time::Instant;

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use octcd::cells::Cells;
use octcd::error::Error;
use octcd::model::{DESIGN_DIM, Design, DesignVar};
use octcd::param::Param;
use octcd::plan::Deadline;
use octcd::request::PlanRequest;
use octcd::scenario::PlannerName;
use octcd::session::Session;
use octcd::soft::{SoftDp, SoftError};

use crate::errors::{internal, py_err};
use crate::field::Field;
use crate::request::scenario_readable;
use crate::result::{Columns, PATH_COLUMNS, PlanResult, report_object};
use crate::work::{quick, run_if, timed};

/// Plans of more transitions than this (about 20 ms) run on their own thread, so that Ctrl-C
/// can stop them; shorter ones run on the calling thread, which costs nothing extra.
const INLINE_TRANSITIONS: u64 = 20_000_000;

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

/// A field and the parameters of `octcd plan`, opened once. The soft DP's workspace is kept
/// from call to call (a call while another thread uses it makes its own).
#[pyclass(frozen, module = "octcd._octcd")]
pub struct Planner {
    session: Session,
    soft: Mutex<SoftDp>,
    /// Seconds of the work of making it: the scenario, the record on the planning step, the
    /// planning grid.
    #[pyo3(get)]
    setup_s: f64,
}

impl Planner {
    /// `design` (default the request's) checked as the request's design is, the error naming
    /// `design`.
    fn design(&self, design: Option<[f64; DESIGN_DIM]>) -> PyResult<Design> {
        match design {
            None => Ok(self.session.design()),
            Some(values) => {
                let design = Design::from_array(values);
                self.session.check_design(&design, Param::Design).map_err(py_err)?;
                Ok(design)
            }
        }
    }

    /// Whether planning with a window of `window` steps (none: the DP's) takes long enough to
    /// run on a thread of its own, where Ctrl-C can stop it.
    fn long(&self, window: Option<usize>) -> bool {
        let grid = &self.session.grid;
        octcd::limits::planner_transitions(grid.steps(), grid.depth_count(), window)
            > INLINE_TRANSITIONS
    }
}

#[pymethods]
impl Planner {
    /// Reads the `plan` parameters `request` (the scenario, `depths`, the planner and its
    /// settings, `design` for the default design) and puts `field` on their planning grid.
    #[new]
    #[pyo3(signature = (field, request=None))]
    fn new(
        py: Python<'_>,
        field: &Field,
        request: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Planner> {
        let request: PlanRequest = crate::request::request(request)?;
        request.validate().map_err(py_err)?;
        scenario_readable(&request.model.scenario)?;
        quick(py, || {
            let started = Instant::now();
            let session = Session::open_with(&request.model, field.loader())?;
            let soft = SoftDp::new(session.scenario().soft.clone())
                .map_err(|e| Error::usage(format_args!("the soft DP: {e}")))?;
            let setup_s = started.elapsed().as_secs_f64();
            Ok(Planner { session, soft: Mutex::new(soft), setup_s })
        })
    }

    /// The request's design (`design`, the scenario's or the base): every variable in the
    /// order of the design table.
    #[getter]
    fn default_design(&self) -> [f64; DESIGN_DIM] {
        self.session.design().to_array()
    }

    /// `octcd plan` of `design` (default the request's): the result, with the whole report as
    /// `plan --json` gives it if `report`.
    #[pyo3(signature = (design=None, report=false))]
    fn plan(
        &self,
        py: Python<'_>,
        design: Option<[f64; DESIGN_DIM]>,
        report: bool,
    ) -> PyResult<PlanResult> {
        let design = self.design(design)?;
        let session = &self.session;
        let steps = session.grid.steps();
        // SAFETY: the work writes every element before Python sees the array (below); on an
        // error the array is dropped unread.
        let array = unsafe { PyArray2::<f64>::new(py, [PATH_COLUMNS, steps], false) };
        let columns = Columns::of(&array);
        let work = move || {
            let plan = octcd::commands::plan::plan_design(session, design)?;
            if plan.summary.steps != steps || plan.path.len() != steps {
                return Err(Error::Failed(format!(
                    "internal error: a plan of {} steps on a grid of {steps}",
                    plan.path.len()
                )));
            }
            columns.fill(&plan.path, steps);
            Ok(plan)
        };
        let planner = &session.scenario().planner;
        let window = (planner.kind == PlannerName::Mpc).then_some(planner.horizon_steps);
        let (plan, work_s) = run_if(py, self.long(window), || timed(work))?;
        let whole = match report {
            true => {
                let labels = &session.field.time_labels;
                Some(report_object(py, &plan.summary, &array, labels)?.unbind())
            }
            false => None,
        };
        Ok(PlanResult::new(plan.summary, array.unbind(), whole, work_s, session))
    }

    /// The soft DP (docs/model.md §7.2) at `design` (every variable), or with the values `x`
    /// of the variables `vars` (indices in the order of the design table) and the request's
    /// design for the others, or at the request's design: the smooth value of the inner loop
    /// and its exact gradient with respect to `vars`, from one solve ([`SoftOut`]).
    #[pyo3(signature = (design, x, vars))]
    fn soft<'py>(
        &self,
        py: Python<'py>,
        design: Option<[f64; DESIGN_DIM]>,
        x: Option<Vec<f64>>,
        vars: Vec<usize>,
    ) -> PyResult<SoftOut<'py>> {
        if let Some(&i) = vars.iter().find(|&&i| i >= DESIGN_DIM) {
            return Err(py_err(Error::input(
                Param::Vars,
                format_args!("{i} is not a design variable's index (0 to {})", DESIGN_DIM - 1),
            )));
        }
        let design = match x {
            Some(x) if x.len() != vars.len() => {
                let names: Vec<_> = vars.iter().map(|&i| DesignVar::ALL[i].name()).collect();
                return Err(py_err(Error::input(
                    Param::Design,
                    format_args!(
                        "{} values for the {} variables {}",
                        x.len(),
                        vars.len(),
                        names.join(",")
                    ),
                )));
            }
            Some(x) => {
                let mut values = self.session.design().to_array();
                for (&i, value) in vars.iter().zip(x) {
                    values[i] = value;
                }
                Some(values)
            }
            None => design,
        };
        let design = self.design(design)?;
        let session = &self.session;
        // Under hold the grid is the one depth held: the soft DP's value there is the held
        // path's, smoothed, as the gradient methods of optimize use it.
        if session.scenario().planner.kind != PlannerName::Soft {
            session.fits_memory(PlannerName::Soft).map_err(py_err)?;
        }
        let arrays: [Bound<'py, PyArray1<f64>>; 3] =
            std::array::from_fn(|_| PyArray1::zeros(py, vars.len(), false));
        let mut slices = Vec::with_capacity(3);
        for array in &arrays {
            // SAFETY: the arrays were just made, and nothing else refers to their buffers
            // until they are returned.
            slices.push(unsafe { array.as_slice_mut() }.map_err(internal)?);
        }
        let work = || {
            let constants = session.constants();
            let cells = Cells::new(&session.grid, constants, &design);
            // The kept workspace, or a new one while another thread has it.
            let mut own = None;
            let mut kept = self.soft.try_lock();
            let soft_error = |e: SoftError| match e {
                SoftError::DeadlinePassed(_) => Error::Interrupted(format!("the soft DP: {e}")),
                e => Error::usage(format_args!("the soft DP: {e}")),
            };
            let dp = match kept.as_deref_mut() {
                Ok(dp) => dp,
                Err(_) => {
                    own.insert(SoftDp::new(session.scenario().soft.clone()).map_err(soft_error)?)
                }
            };
            let solution =
                dp.solve(&cells, constants, Deadline::INTERRUPTIBLE).map_err(soft_error)?;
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
        let ((value, mass_kg, ptw), work_s) = run_if(py, self.long(None), || timed(work))?;
        let [gradient, mass_gradient, ptw_gradient] = arrays;
        Ok((value, gradient, mass_kg, mass_gradient, ptw, ptw_gradient, work_s))
    }
}
