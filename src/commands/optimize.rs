//! `octcd optimize`: the outer methods one after another on the same box (docs/cli.md
//! "optimize").

use std::sync::Mutex;

use crate::codesign::ExactObjective;
use crate::codesign::VarSet;
use crate::codesign::methods::{self, Method, OptimizeSettings};
use crate::codesign::smoothed::{Surrogate, SurrogateKind};
use crate::error::Error;
use crate::plan::Deadline;
use crate::progress::Progress;
use crate::report::OptimizeReport;
use crate::request::OptimizeRequest;
use crate::session::{self, Session};

/// `octcd optimize`.
pub fn run(
    session: &Session,
    request: &OptimizeRequest,
    progress: &mut (dyn FnMut(Progress<'_>) + Send),
) -> Result<OptimizeReport, Error> {
    let search = Search {
        methods: &request.method,
        vars: &request.search.vars,
        surrogate: request.search.surrogate(),
        settings: request.search.settings(),
        threads: request.search.threads,
    };
    let report = run_until(session, &search, Deadline::INTERRUPTIBLE, progress)?;
    let best = report
        .runs
        .iter()
        .map(|r| &r.best)
        .max_by(|a, b| a.power_to_weight_kw_per_kg.total_cmp(&b.power_to_weight_kw_per_kg));
    match best {
        Some(best) if best.power_kw <= 0.0 => Err(no_net_power(session, best)),
        _ => Ok(report),
    }
}

/// The answer of a search whose best design, `best`, makes no net power on the session's data
/// (docs/cli.md, "Exit status"): said with the best net power found, never as an optimum.
pub(crate) fn no_net_power(session: &Session, best: &crate::codesign::ExactPoint) -> Error {
    Error::NoNetPower(format!(
        "{}: no net power: no design of the box makes net power on this record; the best found, \
         {}, makes {} kW (the pumping costs at least what the current gives); check {}, or size \
         the turbine to the data with octcd site",
        session.named,
        crate::model::design_human(&best.design),
        crate::input::approx(best.power_kw),
        session.where_it_flies()
    ))
}

/// What [`run_until`] runs: `optimize`'s methods, or `certify`'s seeding methods.
pub(crate) struct Search<'r> {
    /// The methods, in order.
    pub methods: &'r [Method],
    /// The free variables.
    pub vars: &'r VarSet,
    /// The gradient methods' surrogate.
    pub surrogate: SurrogateKind,
    /// Budgets and seed.
    pub settings: OptimizeSettings,
    /// Worker threads (`None`: every core).
    pub threads: Option<usize>,
}

/// The methods of `search`, stopping at `deadline` (the seeding of `certify`): the method
/// running then is cut short and keeps the best design it evaluated exactly
/// ([`methods::run`]); one that had evaluated none, and the methods after it, are left out,
/// each said in a progress line.
pub(crate) fn run_until(
    session: &Session,
    search: &Search<'_>,
    deadline: Deadline,
    progress: &mut (dyn FnMut(Progress<'_>) + Send),
) -> Result<OptimizeReport, Error> {
    let planner = session.exact_planner()?;
    let (pool, threads) = session::pool(search.threads)?;
    let smoothed = search.methods.iter().any(|m| m.is_smoothed());
    let surrogate_bytes =
        if smoothed { session::surrogate_bytes_per_cell(search.surrogate) } else { 0 };
    session.fits_workers(threads, surrogate_bytes)?;
    let space = session.search_space(search.vars)?;
    let surrogate = match smoothed {
        true => Some(session.surrogate(search.surrogate)?),
        false => None,
    };
    let mut runs = Vec::new();
    for &method in search.methods {
        let objective = ExactObjective::new(&session.grid, session.constants(), &space, planner)
            .with_deadline(deadline);
        let kind = method.is_smoothed().then_some(search.surrogate);
        let label = methods::label(method, kind);
        if deadline.passed() {
            progress(Progress::Line(format!("{label}: not run, the time limit has passed")));
            continue;
        }
        progress(Progress::Stage { label: label.clone(), counter: objective.counter.clone() });
        let surrogate = surrogate.as_ref().map(|s| s as &Mutex<dyn Surrogate + '_>);
        match pool.install(|| methods::run(method, &objective, surrogate, &search.settings)) {
            Ok(run) => {
                if deadline.passed() {
                    progress(Progress::Line(format!(
                        "{label}: cut short by the time limit, with its best design so far"
                    )));
                }
                runs.push(run);
            }
            Err(_) if deadline.passed() => progress(Progress::Line(format!(
                "{label}: cut short by the time limit before it evaluated a design exactly"
            ))),
            Err(e) => return Err(Error::Failed(format!("{label}: {e}"))),
        }
    }
    Ok(OptimizeReport {
        currents: session.source.clone(),
        planner: planner.name(),
        hold_depth_m: session.held_depth_m(),
        horizon: planner.horizon(session.grid.steps()),
        depths: session.grid.depth_count(),
        record_h: session.grid.steps() as f64 * session.grid.dt_h,
        seed: search.settings.seed,
        threads,
        runs,
    })
}
