//! `octcd plan`: one design, one dataset, one planner (docs/cli.md "plan").

use std::time::Instant;

use crate::cells::Cells;
use crate::error::Error;
use crate::model::Design;
use crate::plan::{self, Deadline, Planner};
use crate::relax::{RelaxMode, RelaxedPlanner};
use crate::report::{
    GradientReport, PlanContext, PlanReport, RelaxedReport, SoftReport, SolverReport, Timing,
};
use crate::request::PlanRequest;
use crate::scenario::PlannerName;
use crate::session::Session;
use crate::soft::SoftPlanner;

/// `octcd plan` of the session's design with its planner.
pub fn run<'s>(session: &'s Session, _request: &PlanRequest) -> Result<PlanReport<'s>, Error> {
    plan_design(session, session.design())
}

/// [`run`] of `design` instead of the session's own, which the caller has checked
/// ([`Session::check_design`]): the Python package's planner plans a new design at each call.
pub fn plan_design(session: &Session, design: Design) -> Result<PlanReport<'_>, Error> {
    let constants = session.constants();
    let scenario = session.scenario();
    let settings = &scenario.planner;
    let started = Instant::now();
    let cells = Cells::new(&session.grid, constants, &design);
    let steps = session.grid.steps();
    let (path, horizon, relaxed, soft) = match (settings.kind, settings.exact_kind()) {
        (_, Some(kind)) => {
            let path = kind.planner_until(Deadline::INTERRUPTIBLE).plan(&cells)?;
            (path, kind.horizon(steps), None, None)
        }
        (PlannerName::Hold, None) => (plan::HoldPlanner.plan(&cells)?, steps, None, None),
        (PlannerName::Soft, None) => {
            let mut planner = SoftPlanner::new(constants.clone(), scenario.soft.clone())
                .map_err(|e| Error::usage(e.to_string()))?;
            let path = planner.plan(&cells)?;
            let solution =
                planner.last().ok_or_else(|| Error::Failed("no soft solution".into()))?;
            let report = SoftReport {
                soft_kw: solution.value_kw,
                gradient: GradientReport::from(solution.gradient_kw),
                exact_dp_kw: plan::evaluate(&cells, &path).mean_net_power_kw,
                smoothing: planner.settings().into(),
                log_kernel_steps: solution.log_kernel_steps,
            };
            (path, steps, None, Some(report))
        }
        (_, None) => {
            let mut planner = RelaxedPlanner::new(
                constants.clone(),
                design,
                scenario.relaxation.clone(),
                RelaxMode::Smoothed,
            );
            let (path, summary) =
                planner.plan_with_summary(&cells).map_err(|e| match Error::from(e) {
                    // A setting or a size is refused where the planner was chosen.
                    input @ Error::Input(_) => input.context(&session.model.planner_source),
                    other => other,
                })?;
            let solve = |s: &crate::relax::SolveSummary| SolverReport {
                status: s.status.to_string(),
                iterations: s.iterations,
                solve_s: s.solve_s,
                bound: None,
                smoothed: None,
            };
            let report = RelaxedReport {
                bound_kw: summary.bound_kw,
                smoothed_kw: summary.smoothed_kw,
                gradient: GradientReport::from(summary.gradient_kw),
                exact_dp_kw: summary.exact_dp_kw,
                solver: SolverReport {
                    status: summary.status().to_string(),
                    iterations: summary.iterations(),
                    solve_s: summary.solve_s(),
                    bound: Some(Box::new(solve(&summary.bound_solve))),
                    smoothed: Some(Box::new(solve(&summary.smoothed_solve))),
                },
            };
            (path, steps, Some(report), None)
        }
    };
    let summary = plan::evaluate(&cells, &path);
    let context = PlanContext {
        currents: &session.source,
        field: &session.field,
        design,
        mass: constants.mass(&design),
        planner: settings.kind,
        horizon,
        timing: Timing { load: session.load_s, plan: started.elapsed().as_secs_f64() },
        seabed: (constants.seabed_depth_m, &session.seabed_source),
    };
    let mut report = PlanReport::new(context, cells, path, &summary);
    report.summary.relaxed = relaxed;
    report.summary.soft = soft;
    Ok(report)
}
