//! One site of a sweep: its column read, then the co-design (docs/cli.md "sweep"). A column
//! the band cannot use is skipped with its reason; any other failure stops the sweep, naming
//! the site.

use std::sync::Mutex;
use std::time::Instant;

use super::SweepRequest;
use super::record::{SiteRecord, SiteStatus};
use crate::cells::Cells;
use crate::codesign::certify::{CertifyError, CertifyProblem};
use crate::codesign::methods;
use crate::codesign::smoothed::Surrogate;
use crate::codesign::{ExactObjective, ExactPoint};
use crate::commands::{self, Inputs};
use crate::currents::region::Region;
use crate::currents::{CurrentsError, Loaded, ReadOptions};
use crate::error::Error;
use crate::field::RecordError;

/// Why a column is skipped, when its reading error is one a region's column may have: land,
/// a seabed above the band's bottom, gaps. `None` for errors that are the file's or the
/// user's (absurd speeds among them), which stop the sweep.
pub fn skip_reason(e: &CurrentsError) -> Option<SiteStatus> {
    match e {
        CurrentsError::NoValues { .. } => Some(SiteStatus::Land),
        CurrentsError::Record(_, record) => match record.as_ref() {
            RecordError::NoData => Some(SiteStatus::Land),
            RecordError::BandNotCovered { .. } => Some(SiteStatus::TooShallow),
            RecordError::Gap { .. } | RecordError::Sparse { .. } | RecordError::NoUsableBin(_) => {
                Some(SiteStatus::TooManyGaps)
            }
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
    let loaded = request.setup.load_with(|band| {
        let mut options = request.setup.read.clone();
        options.resample.band = Some(band);
        match read(&options) {
            Ok(loaded) => Ok((loaded, request.source.clone())),
            Err(e) => {
                skipped = skip_reason(&e).map(|status| (status, reason(&e)));
                Err(e.into())
            }
        }
    });
    let inputs = match (loaded, skipped) {
        (Ok(inputs), _) => inputs,
        (Err(_), Some((status, reason))) => {
            record.status = status;
            record.reason = reason;
            record.wall_s = started.elapsed().as_secs_f64();
            return Ok(record);
        }
        (Err(e), None) => return Err(at_site(lat_deg, lon_deg, e)),
    };
    co_design_column(&inputs, request, &mut record).map_err(|e| at_site(lat_deg, lon_deg, e))?;
    record.wall_s = started.elapsed().as_secs_f64();
    Ok(record)
}

/// An error at a site, naming it.
fn at_site(lat_deg: f64, lon_deg: f64, e: Error) -> Error {
    let site = format!("site {},{}", crate::input::number(lat_deg), crate::input::number(lon_deg));
    match e {
        Error::Input(m) => Error::Input(format!("{site}: {m}")),
        Error::Failed(m) => Error::Failed(format!("{site}: {m}")),
        other => other,
    }
}

/// The co-design of one column's inputs into `record`.
fn co_design_column(
    inputs: &Inputs,
    request: &SweepRequest,
    record: &mut SiteRecord,
) -> Result<(), Error> {
    let planner = inputs.exact_planner()?;
    let space = inputs.search_space(&request.vars)?;
    let (grid, constants) = (&inputs.grid, &inputs.scenario.constants);
    let objective = ExactObjective::new(grid, constants, &space, planner)
        .with_deadline(crate::plan::Deadline::INTERRUPTIBLE);
    let base = objective.point(&inputs.design).map_err(|e| Error::Failed(e.to_string()))?;
    let surrogate = match request.method.is_smoothed() {
        true => Some(commands::surrogate(inputs, request.surrogate)?),
        false => None,
    };
    let surrogate = surrogate.as_ref().map(|s| s as &Mutex<dyn Surrogate + '_>);
    let run = methods::run(request.method, &objective, surrogate, &request.settings)
        .map_err(|e| Error::Failed(format!("{}: {e}", request.method.name())))?;
    let mut best = if run.best.power_to_weight_kw_per_kg >= base.power_to_weight_kw_per_kg {
        run.best
    } else {
        base
    };
    let mut solves = run.inner_evaluations + 1;
    if let Some(settings) = &request.certify {
        let certificate = CertifyProblem::new(grid, constants, &space, planner)
            .and_then(|p| p.search(&[], &[best, base], settings, &mut |_| {}))
            .map_err(|e| match e {
                CertifyError::Setting(_) => Error::Input(e.to_string()),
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
    fill(record, inputs, &best, &base);
    record.inner_solves = Some(solves);
    if best.power_kw <= 0.0 {
        record.status = SiteStatus::NoNetPower;
    }
    Ok(())
}

/// The optimum's and the baseline's numbers, the planning gain and the speed at z_min.
fn fill(record: &mut SiteRecord, inputs: &Inputs, best: &ExactPoint, base: &ExactPoint) {
    let grid = &inputs.grid;
    record.set_optimum(best);
    record.base_power_kw = Some(base.power_kw);
    record.base_total_mass_kg = Some(base.total_mass_kg);
    record.base_power_to_weight_w_per_kg = Some(base.metrics().power_to_weight_w_per_kg);
    // A baseline (or a hold) that makes no power has no gain to speak of.
    let gain = |new: f64, old: f64| (old > 0.0).then(|| 100.0 * (new / old - 1.0));
    record.gain_over_base_percent =
        gain(best.power_to_weight_kw_per_kg, base.power_to_weight_kw_per_kg);
    let cells = Cells::new(grid, &inputs.scenario.constants, &best.design);
    let hold = crate::plan::hold_depth(&cells, 0).mean_net_power_kw;
    record.hold_depth_power_kw = Some(hold);
    record.planning_gain_percent = gain(best.power_kw, hold);
    let depths = grid.depth_count();
    let steps = grid.steps();
    let sum: f64 = (0..steps).map(|k| grid.speed_m_s[k * depths]).sum();
    record.mean_speed_z_min_m_s = Some(sum / steps as f64);
}
