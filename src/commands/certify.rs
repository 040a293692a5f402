//! `octcd certify`: branch and bound over the design box (docs/model.md §8.1, docs/cli.md
//! "certify").

use crate::codesign::certify::{self, CertifySettings};
use crate::codesign::{Counter, ExactPoint};
use crate::error::Error;
use crate::plan::Deadline;
use crate::progress::Progress;
use crate::report::CertifyReport;
use crate::request::CertifyRequest;
use crate::session::{self, Session};

use super::optimize::{Search, run_until};

/// `octcd certify`: seeded by the methods of `--seed-from`, if any.
pub fn run(
    session: &Session,
    request: &CertifyRequest,
    progress: &mut (dyn FnMut(Progress<'_>) + Send),
) -> Result<CertifyReport, Error> {
    let planner = session.exact_planner()?;
    let space = session.search_space(&request.search.vars)?;
    // The time limit counts from the command's start: reading, seeding and the search. Seeding
    // cut short by it keeps each method's best exact design so far; the branch and bound then
    // bounds the root box, takes those designs as its incumbent and stops by the time limit.
    let settings = CertifySettings { started: Some(session.started), ..request.settings() };
    let deadline = Deadline::after(session.started, request.time_limit_s);
    let seeds = if request.seed_from.is_empty() {
        Vec::new()
    } else {
        let seeding = Search {
            methods: &request.seed_from,
            vars: &request.search.vars,
            surrogate: request.search.surrogate(),
            settings: request.search.settings(),
            threads: request.search.threads,
        };
        run_until(session, &seeding, deadline, progress)?.runs
    };
    let (pool, threads) = session::pool(request.search.threads)?;
    session.fits_workers(threads, 0)?;
    // The seeds' best points were evaluated exactly by this planner on this grid.
    let verified: Vec<ExactPoint> = seeds.iter().map(|r| r.best).collect();
    let counter = Counter::default();
    progress(Progress::Stage { label: "branch and bound".into(), counter: counter.clone() });
    let certificate = pool
        .install(|| {
            certify::CertifyProblem::new(&session.grid, session.constants(), &space, planner)?
                .with_counter(counter)
                .search(&[], &verified, &settings, &mut |p| progress(Progress::Certify(p)))
        })
        .map_err(certify_error)?;
    if certificate.best.power_kw <= 0.0 {
        return Err(super::optimize::no_net_power(session, &certificate.best));
    }
    Ok(CertifyReport {
        currents: session.source.clone(),
        certificate,
        seeds,
        bounds: space.bounds(),
        hold_depth_m: session.held_depth_m(),
    })
}

/// A branch and bound's error: bad input when a setting or a seed is refused, else a failure.
pub(crate) fn certify_error(e: certify::CertifyError) -> Error {
    match e {
        certify::CertifyError::Setting(_) | certify::CertifyError::SeedOutsideBox { .. } => {
            Error::usage(e)
        }
        other => Error::Failed(other.to_string()),
    }
}
