//! `octcd sensitivity`: each variable over ±span of the design in a number of points, the
//! others held (docs/cli.md "sensitivity").

use crate::codesign::{ExactObjective, VarSet, sensitivity, sensitivity_designs};
use crate::error::Error;
use crate::param::Param;
use crate::plan::Deadline;
use crate::report::SensitivityReport;
use crate::request::SensitivityRequest;
use crate::session::Session;

/// `octcd sensitivity`.
pub fn run(session: &Session, request: &SensitivityRequest) -> Result<SensitivityReport, Error> {
    let planner = session.exact_planner()?;
    let (span, points) = (request.span, request.points);
    let design = session.design();
    // Every design the sweep evaluates lies within the design range.
    let constants = session.constants();
    for (var, change, swept) in sensitivity_designs(&design, span, points) {
        if let Err(e) = constants.validate_design(&swept) {
            return Err(Error::value(
                Param::Span,
                crate::input::number(span),
                format_args!(
                    "the sweep of {} around {} reaches {} {} at {:+}%, which {}; narrow --span \
                     or move the design",
                    var.name(),
                    session.model.design_source,
                    e.field,
                    crate::input::rounded(e.value),
                    crate::input::rounded(100.0 * change),
                    e.reason
                ),
            ));
        }
    }
    let space = session.space(VarSet::all());
    let objective = ExactObjective::new(&session.grid, constants, &space, planner)
        .with_deadline(Deadline::INTERRUPTIBLE);
    session.powered(&objective, &design, &session.model.design_source)?;
    Ok(SensitivityReport {
        currents: session.source.clone(),
        planner: planner.name(),
        hold_depth_m: session.held_depth_m(),
        horizon: planner.horizon(session.grid.steps()),
        depths: session.grid.depth_count(),
        span,
        centre: design,
        centre_is_base: design == constants.base_design(),
        points: sensitivity(&objective, span, points)?,
    })
}
