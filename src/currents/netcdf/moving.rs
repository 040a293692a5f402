//! Moving platforms (docs/cli.md, "Current data (NetCDF)"): a record from a ship's ADCP or a
//! drifter is no site's. It is told by CF's `featureType` (`trajectory`, `trajectoryProfile`)
//! or by a latitude or longitude over the time axis that varies; it is refused unless
//! `--allow-moving` is given, and then read at the platform's mean position, with a note.

use super::column::read_axis;
use super::layout::Layout;
use super::site::lon_diff;
use super::source::{Source, Variable};
use super::{Problem, at_file, global_text, standard_name};
use crate::currents::{Provenance, ReadOptions, Site, SitePick};
use crate::input::{approx, echo};

/// A position that moves less than this, degrees, is a fixed one: about 1 km, more than a
/// mooring's watch circle or a GPS's scatter, far less than a transit.
const FIXED_POSITION_DEG: f64 = 0.01;

/// The platform's track: latitudes and longitudes over the time axis, each with its variable.
struct Track {
    lat_name: String,
    lats: Vec<f64>,
    lon_name: String,
    lons: Vec<f64>,
}

/// The variable over the time dimension `time_dim` alone with standard name `axis`, or named
/// like one (`lat`, `latitude`).
fn over_time<'f>(
    vars: &'f [Variable],
    time_dim: &str,
    axis: &str,
    names: &[&str],
) -> Option<&'f Variable> {
    vars.iter().find(|v| {
        v.dimensions.len() == 1
            && v.dimensions[0].name == time_dim
            && v.dimensions[0].size > 1
            && (standard_name(v).as_deref() == Some(axis)
                || names.contains(&v.name.to_ascii_lowercase().as_str()))
    })
}

/// The extent of `values` as `lo to hi`, and its width (longitudes folded about the first).
fn extent(values: &[f64], lon: bool) -> Option<(f64, f64, f64)> {
    let first = *values.iter().find(|x| x.is_finite())?;
    let offsets = values.iter().filter(|x| x.is_finite()).map(|&x| match lon {
        true => lon_diff(x, first),
        false => x - first,
    });
    let (lo, hi) = offsets.fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
    Some((first + lo, first + hi, hi - lo))
}

/// The mean of the finite `values` (longitudes about the first, folded back into [−180, 360)).
fn mean(values: &[f64], lon: bool) -> Option<f64> {
    let first = *values.iter().find(|x| x.is_finite())?;
    let offsets: Vec<f64> = values
        .iter()
        .filter(|x| x.is_finite())
        .map(|&x| if lon { lon_diff(x, first) } else { x - first })
        .collect();
    let m = first + offsets.iter().sum::<f64>() / offsets.len() as f64;
    Some(if lon && m < -180.0 { m + 360.0 } else { m })
}

/// Refuses a moving platform's record (the module's documentation), or, with
/// `--allow-moving`, reads it at the mean position: set as `provenance.site`, with a note.
pub(super) fn check_moving(
    source: &dyn Source,
    vars: &[Variable],
    layout: &Layout<'_>,
    options: &ReadOptions,
    provenance: &mut Provenance,
) -> Result<(), Problem> {
    let feature = global_text(source, "featureType")
        .filter(|f| matches!(f.to_ascii_lowercase().as_str(), "trajectory" | "trajectoryprofile"));
    let track = match layout.time.dimensions.first() {
        Some(dim) => {
            let lat = over_time(vars, &dim.name, "latitude", &["lat", "latitude"]);
            let lon = over_time(vars, &dim.name, "longitude", &["lon", "longitude"]);
            match (lat, lon) {
                (Some(a), Some(o)) => Some(Track {
                    lat_name: a.name.clone(),
                    lats: read_axis(source, a)?,
                    lon_name: o.name.clone(),
                    lons: read_axis(source, o)?,
                }),
                _ => None,
            }
        }
        None => None,
    };
    let mut evidence = Vec::new();
    if let Some(f) = &feature {
        evidence.push(format!("featureType = {}", echo(f)));
    }
    if let Some(t) = &track {
        for (name, values, lon, what) in
            [(&t.lat_name, &t.lats, false, "latitude"), (&t.lon_name, &t.lons, true, "longitude")]
        {
            if let Some((lo, hi, width)) = extent(values, lon)
                && width > FIXED_POSITION_DEG
            {
                evidence.push(format!(
                    "{what} {} to {} (variable `{}`)",
                    approx(lo),
                    approx(hi),
                    echo(name)
                ));
            }
        }
    }
    if evidence.is_empty() {
        return Ok(());
    }
    let evidence = evidence.join(", ");
    if !options.allow_moving {
        return Err(at_file(format!(
            "a moving platform ({evidence}): the planners need the currents of one fixed site; \
             give --allow-moving to read the record at the platform's mean position"
        )));
    }
    let position = track.as_ref().and_then(|t| Some((mean(&t.lats, false)?, mean(&t.lons, true)?)));
    match position {
        Some((lat_deg, lon_deg)) => {
            let site = Site { lat_deg, lon_deg };
            provenance.site = Some(SitePick { requested: site, grid: site, distance_km: 0.0 });
            provenance.notes.push(format!(
                "a moving platform ({evidence}): read at its mean position {}, {} \
                 (--allow-moving), its currents taken as one site's",
                approx(lat_deg),
                approx(lon_deg)
            ));
        }
        None => provenance.notes.push(format!(
            "a moving platform ({evidence}), without a position over time: its currents taken \
             as one site's (--allow-moving)"
        )),
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_track_across_the_antimeridian_has_its_width_and_mean_there() {
        let lons = [179.5, -179.5, 179.9];
        let (_, _, width) = extent(&lons, true).unwrap();
        assert!((width - 1.0).abs() < 1e-9, "{width}");
        let m = mean(&lons, true).unwrap();
        assert!((lon_diff(m, 179.9667)).abs() < 1e-3, "{m}");
        assert_eq!(extent(&[26.0, 26.0, f64::NAN], false).unwrap().2, 0.0);
        assert!(mean(&[f64::NAN], false).is_none());
    }
}
