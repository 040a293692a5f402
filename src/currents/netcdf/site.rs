//! Picking the water column of a site (docs/model.md §4, "Gridded fields"): the grid point
//! nearest `--site` by great-circle distance, longitudes compared modulo 360.

use super::column::{read_axis, whole};
use super::decode::Decoding;
use super::layout::{Axis, Layout};
use super::source::Source;
use super::{Problem, at_file};
use crate::currents::{Site, SitePick};
use crate::input::{number, rounded};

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

/// The extent of a longitude axis ordered only modulo 360 (every step the same way round, one
/// wrap), from its western end to its eastern end: "170 to -170 across the antimeridian", or
/// "359.9 to 0.1 across the prime meridian" on a 0-360 axis. `None` for an axis ordered as
/// written, or one not ordered even modulo 360 (a repeated or missing value), whose extent is
/// its least to its greatest value.
fn lon_extent(lons: &[f64]) -> Option<String> {
    let (&first, &last) = (lons.first()?, lons.last()?);
    let ascending = lons.len() < 2 || lons[0] < lons[1];
    let ordered = lons.windows(2).all(|w| if ascending { w[0] < w[1] } else { w[0] > w[1] });
    if ordered || lons.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let eastward = lon_diff(lons[1], lons[0]) > 0.0;
    let round = lons
        .windows(2)
        .all(|w| if eastward { lon_diff(w[1], w[0]) > 0.0 } else { lon_diff(w[1], w[0]) < 0.0 });
    // The wrap: the one step whose raw difference goes the other way round.
    let wrap = lons.windows(2).filter(|w| (w[1] > w[0]) != eastward).collect::<Vec<_>>();
    let [w] = wrap.as_slice() else { return None };
    if !round {
        return None;
    }
    let meridian = match w[0].max(w[1]) > 180.0 {
        true => "the prime meridian",
        false => "the antimeridian",
    };
    let (west, east) = if eastward { (first, last) } else { (last, first) };
    Some(format!("{} to {} across {meridian}", rounded(west), rounded(east)))
}

/// The latitude and longitude indices of the column read (if the velocity has those
/// dimensions), and the grid point picked for a site.
pub(super) type GridPoint = (Option<u64>, Option<u64>, Option<SitePick>);

/// The farthest a site's grid point may be by default, km, however fine the grid: the floor of
/// [`default_limit_km`].
pub const SITE_DISTANCE_FLOOR_KM: f64 = 10.0;

/// Grid spacings at the point that the default limit allows ([`default_limit_km`]).
pub const SITE_DISTANCE_SPACINGS: f64 = 3.0;

/// The spacing of the grid at point (`i`, `j`), km: the largest great-circle distance from it to
/// a neighbouring point along either axis (0 for a single point).
fn local_spacing_km(lats: &[f64], lons: &[f64], (i, j): (usize, usize)) -> f64 {
    let at = Site { lat_deg: lats[i], lon_deg: lons[j] };
    let neighbours = |k: usize, n: usize| [k.checked_sub(1), (k + 1 < n).then_some(k + 1)];
    let along_lat =
        neighbours(i, lats.len()).into_iter().flatten().map(|a| Site { lat_deg: lats[a], ..at });
    let along_lon =
        neighbours(j, lons.len()).into_iter().flatten().map(|o| Site { lon_deg: lons[o], ..at });
    along_lat
        .chain(along_lon)
        .map(|n| haversine_km(at, n))
        .filter(|d| d.is_finite())
        .fold(0.0, f64::max)
}

/// The default `--max-site-distance-km` at a point of local spacing `spacing_km`: three
/// spacings, and at least [`SITE_DISTANCE_FLOOR_KM`] (docs/cli.md, "The site's grid point").
fn default_limit_km(spacing_km: f64) -> f64 {
    (SITE_DISTANCE_SPACINGS * spacing_km).max(SITE_DISTANCE_FLOOR_KM)
}

/// Picks the grid point of `site` on the latitude and longitude axes: refused outside the grid
/// (unless `max_distance_km` is given) or farther than the limit from the site.
pub(super) fn pick_site(
    source: &dyn Source,
    layout: &Layout<'_>,
    site: Option<Site>,
    max_distance_km: Option<f64>,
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
    if gridded && !(lat_inside && lon_inside) && max_distance_km.is_none() {
        let extent = |v: &[f64]| {
            let (lo, hi) = v
                .iter()
                .filter(|x| x.is_finite())
                .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
            format!("{} to {}", rounded(lo), rounded(hi))
        };
        return Err(at_file(format!(
            "--site {},{} is outside the grid (latitude {}, longitude {})",
            number(site.lat_deg),
            number(site.lon_deg),
            extent(&lats),
            lon_extent(&lons).unwrap_or_else(|| extent(&lons))
        )));
    }
    let distance_km = haversine_km(site, grid);
    let limit_km =
        max_distance_km.unwrap_or_else(|| default_limit_km(local_spacing_km(&lats, &lons, (i, j))));
    if distance_km > limit_km {
        let rule = match max_distance_km {
            Some(_) => "--max-site-distance-km".to_string(),
            None => format!(
                "the default limit, {} grid spacings and at least {} km",
                number(SITE_DISTANCE_SPACINGS),
                number(SITE_DISTANCE_FLOOR_KM)
            ),
        };
        return Err(at_file(format!(
            "--site {},{}: the nearest grid point, {}, {}, is {} km away, farther than {} km \
             ({rule}); check the site, or widen the limit with --max-site-distance-km",
            number(site.lat_deg),
            number(site.lon_deg),
            rounded(grid.lat_deg),
            rounded(grid.lon_deg),
            number((distance_km * 10.0).round() / 10.0),
            number((limit_km * 10.0).round() / 10.0),
        )));
    }
    let pick = SitePick { requested: site, grid, distance_km };
    Ok((lat_var.map(|_| i as u64), lon_var.map(|_| j as u64), Some(pick)))
}

#[cfg(test)]
mod tests {
    use super::lon_extent;

    /// Bug (issue 31, item 11): a grid 170 ... -170 was said to span "-175 to 180".
    #[test]
    fn a_grid_across_the_antimeridian_spans_170_to_minus_170() {
        let east = lon_extent(&[170.0, 175.0, 180.0, -175.0, -170.0]);
        assert_eq!(east.as_deref(), Some("170 to -170 across the antimeridian"));
        let west = lon_extent(&[-170.0, -175.0, 180.0, 175.0, 170.0]);
        assert_eq!(west.as_deref(), Some("170 to -170 across the antimeridian"));
        assert_eq!(lon_extent(&[-80.0, -79.96]), None, "an ordered axis: least to greatest");
    }

    /// Bug (issue 31, last pass): a 0-360 axis across 0 was said to cross the antimeridian, in
    /// float noise ("359.9 to 0.0999999999999659"), and so was an axis with a repeated value
    /// that crosses nothing ("-79.92 to -79.72 across the antimeridian").
    #[test]
    fn only_an_axis_ordered_modulo_360_crosses_and_it_names_its_meridian() {
        let prime = lon_extent(&[359.9, 359.94, 359.98, 0.02, 0.06, 0.0999999999999659]);
        assert_eq!(prime.as_deref(), Some("359.9 to 0.1 across the prime meridian"));
        let west = lon_extent(&[-179.9, -179.94, -179.98000000000002, 179.98, 179.94]);
        assert_eq!(west.as_deref(), Some("179.94 to -179.9 across the antimeridian"));
        assert_eq!(lon_extent(&[-79.92, -79.88, -79.88, -79.8]), None, "a repeated value");
        assert_eq!(lon_extent(&[-79.92, f64::NAN, -79.8]), None, "a missing value");
        assert_eq!(lon_extent(&[179.9, -179.98, 179.95]), None, "an axis that turns back");
    }
}
