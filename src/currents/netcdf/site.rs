//! Picking the water column of a site (docs/model.md §4, "Gridded fields"): the grid point
//! nearest `--site` by great-circle distance, longitudes compared modulo 360.

use super::column::{read_axis, whole};
use super::decode::Decoding;
use super::layout::{Axis, Layout};
use super::source::Source;
use super::{Problem, at_file};
use crate::currents::{Site, SitePick};
use crate::input::number;

/// Mean radius of the Earth, km (IUGG), for the distance to the grid point.
const EARTH_RADIUS_KM: f64 = 6371.0088;

/// Great-circle distance, km.
fn haversine_km(a: Site, b: Site) -> f64 {
    let (la1, la2) = (a.lat_deg.to_radians(), b.lat_deg.to_radians());
    let dlat = la2 - la1;
    let dlon = (b.lon_deg - a.lon_deg).to_radians();
    let h = (dlat / 2.0).sin().powi(2) + la1.cos() * la2.cos() * (dlon / 2.0).sin().powi(2);
    2.0 * EARTH_RADIUS_KM * h.sqrt().min(1.0).asin()
}

/// Longitude difference folded into [−180, 180).
pub(super) fn lon_diff(a: f64, b: f64) -> f64 {
    (a - b + 540.0).rem_euclid(360.0) - 180.0
}

/// The index nearest `want` on an axis, and whether `want` lies within the axis's extent
/// (half a spacing past its ends); `lon` folds differences by 360°.
fn nearest(values: &[f64], want: f64, lon: bool) -> Option<(usize, bool)> {
    let diff = |x: f64| if lon { lon_diff(x, want).abs() } else { (x - want).abs() };
    let (i, d) = values
        .iter()
        .enumerate()
        .filter(|(_, x)| x.is_finite())
        .map(|(i, &x)| (i, diff(x)))
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    let spacing = if values.len() > 1 {
        values
            .windows(2)
            .map(|w| if lon { lon_diff(w[1], w[0]).abs() } else { (w[1] - w[0]).abs() })
            .fold(0.0, f64::max)
    } else {
        0.0
    };
    Some((i, d <= 0.5 * spacing + 1e-9))
}

/// The latitude and longitude indices of the column read (if the velocity has those
/// dimensions), and the grid point picked for a site.
pub(super) type GridPoint = (Option<u64>, Option<u64>, Option<SitePick>);

/// Picks the grid point of `site` on the latitude and longitude axes.
pub(super) fn pick_site(
    source: &dyn Source,
    layout: &Layout<'_>,
    site: Option<Site>,
) -> Result<GridPoint, Problem> {
    let size = |axis: Axis| layout.size(axis) as u64;
    let columns = size(Axis::Lat).saturating_mul(size(Axis::Lon));
    let (lat_var, lon_var) = (layout.lat, layout.lon);
    let Some(site) = site else {
        if columns > 1 {
            return Err(at_file(format!(
                "a grid of {} × {} water columns: choose one with --site LAT,LON",
                size(Axis::Lat),
                size(Axis::Lon)
            )));
        }
        return Ok((lat_var.map(|_| 0), lon_var.map(|_| 0), None));
    };
    let scalar = |names: &[&str]| -> Option<f64> {
        let vars = source.variables().ok()?;
        let v =
            vars.iter().find(|v| v.dimensions.len() <= 1 && names.contains(&v.name.as_str()))?;
        let mut values = source.read_raw(v, &whole(v)).ok()?;
        Decoding::unpacking(v).ok()?.apply(&mut values);
        values.first().copied()
    };
    let (lats, lons) = match (lat_var, lon_var) {
        (Some(a), Some(o)) => (read_axis(source, a)?, read_axis(source, o)?),
        _ => match (scalar(&["lat", "latitude"]), scalar(&["lon", "longitude"])) {
            (Some(a), Some(o)) => (vec![a], vec![o]),
            _ => {
                return Err(at_file(
                    "--site: the file has no latitude and longitude to match the site with; \
                     leave --site out for a single water column",
                ));
            }
        },
    };
    let (Some((i, lat_inside)), Some((j, lon_inside))) =
        (nearest(&lats, site.lat_deg, false), nearest(&lons, site.lon_deg, true))
    else {
        return Err(at_file("--site: the latitude or longitude axis has no finite value"));
    };
    let grid = Site { lat_deg: lats[i], lon_deg: lons[j] };
    let gridded = lats.len() > 1 || lons.len() > 1;
    if gridded && !(lat_inside && lon_inside) {
        let extent = |v: &[f64]| {
            let (lo, hi) = v
                .iter()
                .filter(|x| x.is_finite())
                .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
            format!("{} to {}", number(lo), number(hi))
        };
        return Err(at_file(format!(
            "--site {},{} is outside the grid (latitude {}, longitude {})",
            number(site.lat_deg),
            number(site.lon_deg),
            extent(&lats),
            extent(&lons)
        )));
    }
    let pick = SitePick { requested: site, grid, distance_km: haversine_km(site, grid) };
    Ok((lat_var.map(|_| i as u64), lon_var.map(|_| j as u64), Some(pick)))
}
