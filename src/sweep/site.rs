//! One site of a sweep: its column read, then the co-design (docs/cli.md "sweep"). A column
//! the band cannot use (its data, or the seabed its file gives, above the band) is skipped with
//! its reason; any other failure stops the sweep, naming the site.

use std::sync::Mutex;
use std::time::Instant;

use super::record::{SiteRecord, SiteStatus};
use crate::cells::Cells;
use crate::codesign::certify::{CertifyError, CertifyProblem};
use crate::codesign::methods;
use crate::codesign::smoothed::Surrogate;
use crate::codesign::{ExactObjective, ExactPoint};
use crate::currents::region::Region;
use crate::currents::{CurrentsError, Loaded, ReadOptions};
use crate::error::Error;
use crate::field::RecordError;
use crate::request::SweepRequest;
use crate::session::Session;

/// Why a column is skipped, when its reading error is one a region's column may have: land,
/// a seabed above the band's bottom, gaps. `None` for errors that are the file's or the
/// user's (absurd speeds among them), which stop the sweep.
pub fn skip_reason(e: &CurrentsError) -> Option<SiteStatus> {
    match e {
        CurrentsError::NoValues { .. } => Some(SiteStatus::Land),
        CurrentsError::Record(_, record) => match record.as_ref() {
            RecordError::NoData => Some(SiteStatus::Land),
            RecordError::BandNotCovered { .. } => Some(SiteStatus::TooShallow),
            RecordError::Gap { .. }
            | RecordError::Sparse { .. }
            | RecordError::Unusable { .. }
            | RecordError::NoUsableBin(_) => Some(SiteStatus::TooManyGaps),
            _ => None,
        },
        _ => None,
    }
}

/// What a skipped column's reading error says, without the file's name (every row has it).
fn reason(e: &CurrentsError) -> String {
    match e {
        CurrentsError::NoValues { reason, .. } => reason.clone(),
        CurrentsError::Record(_, record) => record.to_string(),
        other => other.to_string(),
    }
}

/// The site at (`lat`, `lon`), index `site`: read, co-designed, verified, and certified when
/// asked.
pub fn co_design(
    region: &Region,
    request: &SweepRequest,
    site: usize,
    (lat, lon): (usize, usize),
) -> Result<SiteRecord, Error> {
    let record = SiteRecord::at(site, lat, lon, region.lats_deg[lat], region.lons_deg[lon]);
    co_design_with(request, record, |read| region.column(lat, lon, read))
}

/// The co-design of the site `record` names, its column read by `read` with the reading
/// options it is given (the band of the request's scenario set): [`co_design`]'s for a
/// region's column, the Python package's for a column handed over by xarray.
pub fn co_design_with(
    request: &SweepRequest,
    mut record: SiteRecord,
    read: impl FnOnce(&ReadOptions) -> Result<Loaded, CurrentsError>,
) -> Result<SiteRecord, Error> {
    let started = Instant::now();
    let (lat_deg, lon_deg) = (record.lat_deg, record.lon_deg);
    let mut skipped = None;
    let source = source_of(request);
    let loaded = Session::open_with(&request.model, |band| {
        let mut options = request.read.options();
        options.resample.band = band;
        match read(&options) {
            // A column whose seabed, from the file, leaves the band no room is skipped.
            Ok(loaded) if loaded.provenance.seabed.is_some() => {
                if let Err(e) =
                    Session::check_file_seabed(&request.model, &loaded.provenance, &source)?
                {
                    skipped = Some((SiteStatus::TooShallow, e.to_string()));
                    return Err(e);
                }
                Ok((loaded, source))
            }
            Ok(loaded) => Ok((loaded, source)),
            Err(e) => {
                skipped = skip_reason(&e).map(|status| (status, reason(&e)));
                Err(e.into())
            }
        }
    });
    let session = match (loaded, skipped) {
        (Ok(session), _) => session,
        (Err(_), Some((status, reason))) => {
            record.status = status;
            record.reason = reason;
            record.wall_s = started.elapsed().as_secs_f64();
            return Ok(record);
        }
        (Err(e), None) => return Err(at_site(lat_deg, lon_deg, e)),
    };
    co_design_column(&session, request, &mut record).map_err(|e| at_site(lat_deg, lon_deg, e))?;
    record.wall_s = started.elapsed().as_secs_f64();
    Ok(record)
}

/// The region's file as reports name it (escaped).
pub fn source_of(request: &SweepRequest) -> String {
    let file = request.read.currents.as_deref().unwrap_or(std::path::Path::new(""));
    crate::input::escape(&file.display().to_string())
}

/// An error at a site, naming it.
fn at_site(lat_deg: f64, lon_deg: f64, e: Error) -> Error {
    e.context(format_args!(
        "site {},{}",
        crate::input::number(lat_deg),
        crate::input::number(lon_deg)
    ))
}

/// The co-design of one column's session into `record`.
fn co_design_column(
    session: &Session,
    request: &SweepRequest,
    record: &mut SiteRecord,
) -> Result<(), Error> {
    let planner = super::band_planner(&session.model)?;
    let space = session.search_space(&request.search.vars)?;
    let (grid, constants) = (&session.grid, session.constants());
    let objective = ExactObjective::new(grid, constants, &space, planner)
        .with_deadline(crate::plan::Deadline::INTERRUPTIBLE);
    let base = objective.point(&session.design())?;
    let surrogate = match request.method.is_smoothed() {
        true => Some(session.surrogate(request.search.surrogate())?),
        false => None,
    };
    let surrogate = surrogate.as_ref().map(|s| s as &Mutex<dyn Surrogate + '_>);
    let run = methods::run(request.method, &objective, surrogate, &request.search.settings())
        .map_err(|e| Error::Failed(format!("{}: {e}", request.method.name())))?;
    let mut best = if run.best.power_to_weight_kw_per_kg >= base.power_to_weight_kw_per_kg {
        run.best
    } else {
        base
    };
    let mut solves = run.inner_evaluations + 1;
    if let Some(settings) = &request.certify_settings() {
        let certificate = CertifyProblem::new(grid, constants, &space, planner)
            .and_then(|p| p.search(&[], &[best, base], settings, &mut |_| {}))
            .map_err(|e| match e {
                CertifyError::Setting(_) => Error::usage(e),
                other => Error::Failed(format!("certify: {other}")),
            })?;
        // The branch and bound evaluates designs too: its best is the site's optimum.
        if certificate.best.power_to_weight_kw_per_kg > best.power_to_weight_kw_per_kg {
            best = certificate.best;
        }
        let bound_w_per_kg = 1000.0 * certificate.upper_bound_kw_per_kg;
        record.certified_bound_w_per_kg = Some(bound_w_per_kg);
        record.certified_gap_percent = Some(
            100.0 * (certificate.upper_bound_kw_per_kg - best.power_to_weight_kw_per_kg)
                / best.power_to_weight_kw_per_kg,
        );
        record.certificate_converged = Some(certificate.converged);
        solves += certificate.inner_evaluations;
    }
    fill(record, session, &best, &base);
    record.inner_solves = Some(solves);
    if best.power_kw <= 0.0 {
        record.status = SiteStatus::NoNetPower;
    }
    Ok(())
}

/// The optimum's and the baseline's numbers, the planning gain and the speed at z_min.
fn fill(record: &mut SiteRecord, session: &Session, best: &ExactPoint, base: &ExactPoint) {
    let grid = &session.grid;
    record.set_optimum(best);
    record.base_power_kw = Some(base.power_kw);
    record.base_total_mass_kg = Some(base.total_mass_kg);
    record.base_power_to_weight_w_per_kg = Some(base.metrics().power_to_weight_w_per_kg);
    // A baseline (or a hold) that makes no power has no gain to speak of.
    let gain = |new: f64, old: f64| (old > 0.0).then(|| 100.0 * (new / old - 1.0));
    record.gain_over_base_percent =
        gain(best.power_to_weight_kw_per_kg, base.power_to_weight_kw_per_kg);
    let cells = Cells::new(grid, session.constants(), &best.design);
    let hold = crate::plan::hold_depth(&cells, 0).mean_net_power_kw;
    record.hold_depth_power_kw = Some(hold);
    record.planning_gain_percent = gain(best.power_kw, hold);
    let depths = grid.depth_count();
    let steps = grid.steps();
    let sum: f64 = (0..steps).map(|k| grid.speed_m_s[k * depths]).sum();
    record.mean_speed_z_min_m_s = Some(sum / steps as f64);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::currents::Seabed;

    /// Bug (issue 31, item 11): a column whose file gives a seabed above the band stopped the
    /// sweep (the session refused it); it is skipped as `too_shallow`, with the seabed's words,
    /// and a column with a seabed below the band is co-designed.
    #[test]
    fn a_column_whose_file_seabed_is_above_the_band_is_skipped_not_fatal() {
        let request = SweepRequest::default();
        let column = |seabed_m: f64| {
            let record = SiteRecord::at(0, 0, 0, 26.09, -79.8);
            co_design_with(&request, record, |_| {
                let (mut loaded, _) = crate::session::read_currents(&request.read, None).unwrap();
                loaded.provenance.seabed =
                    Some(Seabed { depth_m: seabed_m, source: "variable `sea_floor`".into() });
                Ok(loaded)
            })
        };
        let shelf = column(120.0).unwrap();
        assert_eq!(shelf.status, SiteStatus::TooShallow, "{}", shelf.reason);
        assert!(shelf.reason.contains("variable `sea_floor`"), "{}", shelf.reason);
        assert!(shelf.reason.contains("120 m"), "{}", shelf.reason);
        assert!(shelf.power_kw.is_none());
        let deep = column(325.0).unwrap();
        assert_eq!(deep.status, SiteStatus::Computed, "{}", deep.reason);
    }
}
