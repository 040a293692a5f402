//! One site of a regional sweep (`octcd.sweep_site`, and each column of `octcd.sweep`): the
//! co-design `octcd sweep` runs at every water column ([`octcd::sweep::co_design_with`]), of
//! a column handed over by xarray, from the sweep's typed request.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::PyDict;

use octcd::field::Resample;
use octcd::request::SweepRequest;
use octcd::session::Session;
use octcd::sweep::{SiteRecord, SiteStatus};

use crate::errors::py_err;
use crate::field::Field;
use crate::request::scenario_readable;
use crate::work::{quick, run};

/// The sweep's request of `kwargs`, checked as `octcd sweep` checks it before it opens its
/// region (the scenario and the overrides included).
fn checked(py: Python<'_>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<SweepRequest> {
    let request: SweepRequest = crate::request::request(kwargs)?;
    request.validate().map_err(py_err)?;
    scenario_readable(&request.model.scenario)?;
    quick(py, || octcd::sweep::band_planner(&Session::prepare(&request.model)?).map(|_| ()))?;
    Ok(request)
}

/// One site of a sweep: the co-design of `field` (one water column) with the sweep's
/// parameters `request`, the site's index in the region and its indices and degrees of
/// latitude and longitude given. Returns (the status's word, the reason it was skipped, the
/// values of [`quantities`], NaN where there are none).
#[pyfunction]
#[pyo3(signature = (field, request, at, degrees))]
pub fn sweep_site(
    py: Python<'_>,
    field: &Field,
    request: Option<&Bound<'_, PyDict>>,
    at: (usize, usize, usize),
    degrees: (f64, f64),
) -> PyResult<(String, String, Vec<f64>)> {
    let ((site, lat_index, lon_index), (lat_deg, lon_deg)) = (at, degrees);
    let mut request = checked(py, request)?;
    // The column's name is what the sweep's messages and records name as its source.
    request.read.currents = Some(PathBuf::from(&field.raw.name));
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

/// Checks the sweep's parameters `request` as `octcd sweep` does before it opens its region.
#[pyfunction]
#[pyo3(signature = (request=None))]
pub fn sweep_check(py: Python<'_>, request: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
    checked(py, request).map(|_| ())
}

/// The per-site quantities of a sweep, in the order of [`sweep_site`]'s values: (name,
/// long_name, units), as `sweep.nc` names them.
#[pyfunction]
pub fn quantities() -> Vec<(&'static str, &'static str, &'static str)> {
    octcd::sweep::quantity_table()
}

/// The statuses of a site, in the order of `sweep.nc`'s `status` codes, as (word, label).
#[pyfunction]
pub fn statuses() -> Vec<(&'static str, &'static str)> {
    SiteStatus::ALL.iter().map(|s| (s.word(), s.label())).collect()
}
