//! `octcd reproduce`: the paper's whole study on the session's data, into one output set
//! (docs/cli.md "reproduce").

use crate::codesign::methods::OptimizeSettings;
use crate::codesign::smoothed::SurrogateKind;
use crate::codesign::{DesignSpace, ExactObjective, VarSet};
use crate::error::Error;
use crate::output::OutputSet;
use crate::progress::Progress;
use crate::request::{REPRODUCE_CERTIFY_TOLERANCE, ReproduceRequest, StudyPart};
use crate::session::{self, Session, Source};
use crate::study::{self, StudyConfig, StudyResults};

/// `octcd reproduce`: the whole study into `out`, which ends up either the complete new set of
/// tables and figures or, on any error, untouched (docs/cli.md, "Output files"). Returns the
/// results and the set's note, if it moved something of the user's aside.
pub fn run(
    session: &Session,
    request: &ReproduceRequest,
    out: OutputSet,
    progress: &mut (dyn FnMut(Progress<'_>) + Send),
) -> Result<(StudyResults, Option<String>), Error> {
    let planner = session.exact_planner()?;
    if planner == crate::plan::PlannerKind::Hold {
        return Err(session.model.planner_source.error(
            "reproduce runs the paper's cases, which move the turbine in its band with dp or mpc \
             (hold is for one record: plan, optimize, certify, sensitivity)",
        ));
    }
    let constants = session.constants();
    // The study is the paper's, on the paper's box: a box of the scenario's would be ignored.
    if session.model.bounds != constants.design_box() {
        return Err(session.model.bounds_source.error(
            "reproduce runs the paper's box, 0.1-1.1 x base; a [bounds] table applies to \
             optimize and certify",
        ));
    }
    let (pool, threads) = session::pool(request.threads)?;
    // The study runs both surrogates, one after the other.
    let surrogates = session::surrogate_bytes_per_cell(SurrogateKind::Soft)
        .max(session::surrogate_bytes_per_cell(SurrogateKind::Qp));
    session.fits_workers(threads, surrogates)?;
    // The study's sweep is around the base design (Case I): checked before any of the work.
    let space = DesignSpace::new(constants, VarSet::all());
    let objective = ExactObjective::new(&session.grid, constants, &space, planner);
    session.powered(&objective, &constants.base_design(), &Source::Default("the base design"))?;
    progress(Progress::Line(format!(
        "octcd reproduce: {} ({} steps), exact planner {planner}",
        session.source,
        session.grid.steps()
    )));
    let scenario = session.scenario();
    let config = StudyConfig {
        planner,
        relaxation: scenario.relaxation.clone(),
        soft: scenario.soft.clone(),
        optimize: OptimizeSettings { seed: request.seed, ..OptimizeSettings::default() },
        sensitivity_span: 0.1,
        sensitivity_points: 21,
        compared: study::COMPARED
            .into_iter()
            .filter(|&(_, surrogate)| {
                !(request.skips(StudyPart::Qp) && surrogate == SurrogateKind::Qp)
            })
            .collect(),
        // A 0.01% certificate, ten times finer than `certify`'s default, ended by a box
        // budget, never by time (summary.md reports its boxes and time).
        certify: (!request.skips(StudyPart::Certificate))
            .then(|| study::certify_settings(REPRODUCE_CERTIFY_TOLERANCE)),
        certify_override: study::CaseCertificate {
            tolerance: request.certify_tolerance,
            max_boxes: None,
            time_limit_s: request.certify_time_limit_s,
        },
    };
    let results = pool
        .install(|| {
            study::run_study(&session.source, &session.grid, constants, &config, |line| {
                progress(Progress::Line(format!("  {line}")))
            })
        })
        .map_err(|e| Error::Failed(e.to_string()))?;
    out.in_dir(|dir| {
        study::write_outputs(dir, &session.field, &session.grid, constants, planner, &results)
            .map_err(|e| match e {
                study::StudyError::Io { path, message } => {
                    Error::Io { what: path, source: std::io::Error::other(message) }
                }
                other => Error::Failed(other.to_string()),
            })
    })?;
    let note = out.commit()?;
    Ok((results, note))
}
