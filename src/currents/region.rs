//! The water columns of a gridded NetCDF field, as `octcd sweep` visits them (docs/cli.md
//! "sweep"): [`Region::open`] opens the file once and reads the velocity's latitude and
//! longitude axes, and [`Region::column`] reads one water column through the reader and the
//! resampling `--site` goes through ([`super::load`]), so a column of a sweep is the column
//! `plan --site` plans. One column is read at a time, never the whole 4-D field; the threads of
//! a sweep share the one open file (and so one mapping of it).

use std::path::{Path, PathBuf};
use std::time::SystemTime;

use super::netcdf::NetcdfFile;
use super::source::{Opened, finish, open_once, refuse_csv_flags, shown_name};
use super::{CurrentsError, Loaded, ReadOptions, STDIN_PATH, Site, is_netcdf_magic};
use crate::input;

/// A file's size and modification time.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Stamp {
    bytes: u64,
    modified: Option<SystemTime>,
}

impl Stamp {
    /// The file's at `path`, `None` if it cannot be read.
    fn of(path: &Path) -> Option<Stamp> {
        let meta = std::fs::metadata(path).ok()?;
        Some(Stamp { bytes: meta.len(), modified: meta.modified().ok() })
    }
}

/// A gridded field, open, with its horizontal grid.
pub struct Region {
    /// The open file.
    file: NetcdfFile,
    /// Its path, and its size and modification time when opened: a file changed during the
    /// sweep is refused as such ([`Region::unchanged`]).
    path: PathBuf,
    stamp: Option<Stamp>,
    /// The file as messages name it (escaped).
    name: String,
    /// The velocity variable the columns are read from (echoed).
    pub velocity: String,
    /// Latitudes of the grid, degrees north, in the file's order.
    pub lats_deg: Vec<f64>,
    /// Longitudes of the grid, degrees east, in the file's order; an axis that crosses the
    /// antimeridian unwrapped to run on past ±180 (`unwrapped_longitudes`).
    pub lons_deg: Vec<f64>,
    /// Times in the file.
    pub times: usize,
    /// Depths in the file.
    pub depths: usize,
}

impl Region {
    /// Opens the NetCDF file at `path` as a region: its velocity must have latitude and
    /// longitude dimensions (a CSV or a single column is refused, naming the file). It must be
    /// a regular file: a sweep reads it again for its fingerprint and on a rerun, which a pipe
    /// cannot give.
    pub fn open(path: &Path) -> Result<Region, CurrentsError> {
        let name = shown_name(path);
        let not_regular = || CurrentsError::Netcdf {
            file: name.clone(),
            variable: None,
            reason: "is not a regular file (a pipe, a FIFO, stdin): a sweep reads its region \
                     again, for its fingerprint and on a rerun; copy it to a file"
                .into(),
        };
        // Told by its metadata, before a FIFO's open waits for a writer or stdin is read.
        let special = input::is_stream(path).unwrap_or(path.as_os_str() == STDIN_PATH);
        if special {
            return Err(not_regular());
        }
        let Opened::File { head, .. } = open_once(path, &name)? else {
            return Err(not_regular());
        };
        if !is_netcdf_magic(&head) {
            return Err(CurrentsError::Netcdf {
                file: name,
                variable: None,
                reason: "is not NetCDF: a region is a gridded (time, depth, latitude, longitude) \
                         NetCDF field"
                    .into(),
            });
        }
        let stamp = Stamp::of(path);
        let file = NetcdfFile::open(path)?;
        let axes = super::netcdf::grid_axes(&file, &name)?;
        let refuse =
            |reason: String| CurrentsError::Netcdf { file: name.clone(), variable: None, reason };
        check_latitudes(&axes.lats_deg).map_err(refuse)?;
        let lons_deg = unwrapped_longitudes(&axes.lons_deg).map_err(refuse)?;
        Ok(Region {
            file,
            path: path.to_path_buf(),
            stamp,
            name,
            velocity: axes.velocity,
            lats_deg: axes.lats_deg,
            lons_deg,
            times: axes.times,
            depths: axes.depths,
        })
    }

    /// `Ok` if the file is as it was opened (same size and modification time), else the error
    /// saying it was truncated or rewritten while the sweep read it.
    fn unchanged(&self) -> Result<(), CurrentsError> {
        let now = Stamp::of(&self.path);
        if now == self.stamp {
            return Ok(());
        }
        let size =
            |s: &Option<Stamp>| s.as_ref().map_or("gone".into(), |s| format!("{} bytes", s.bytes));
        Err(CurrentsError::Netcdf {
            file: self.name.clone(),
            variable: None,
            reason: format!(
                "the file changed while the sweep read it ({} when opened, {} now): it was \
                 truncated or rewritten; rerun the sweep once the file is whole (the journal \
                 keeps the sites done)",
                size(&self.stamp),
                size(&now)
            ),
        })
    }

    /// The number of water columns, latitudes × longitudes.
    pub fn columns(&self) -> usize {
        self.lats_deg.len() * self.lons_deg.len()
    }

    /// The grid point of latitude `lat` and longitude `lon` (indices).
    pub fn site(&self, lat: usize, lon: usize) -> Option<Site> {
        Some(Site { lat_deg: *self.lats_deg.get(lat)?, lon_deg: *self.lons_deg.get(lon)? })
    }

    /// Reads the water column at indices (`lat`, `lon`) onto the planning step `options` asks
    /// for (their `site` replaced by the grid point's).
    pub fn column(
        &self,
        lat: usize,
        lon: usize,
        options: &ReadOptions,
    ) -> Result<Loaded, CurrentsError> {
        let site = self.site(lat, lon).ok_or_else(|| CurrentsError::Netcdf {
            file: self.name.clone(),
            variable: None,
            reason: format!("no grid point ({lat}, {lon})"),
        })?;
        refuse_csv_flags(options)?;
        self.unchanged()?;
        let options = ReadOptions { site: Some(site), ..options.clone() };
        let read = super::netcdf::read_source(&self.file, &self.name, &options);
        // A read that fails on a file changed meanwhile is said as such.
        let (profiles, provenance) = read.or_else(|e| {
            self.unchanged()?;
            Err(e)
        })?;
        finish(&self.name, profiles, provenance, &options.resample)
    }
}

/// Refuses a latitude axis off the globe or not strictly monotonic (a value repeated, or the
/// axis turning back), before the first site is computed: the sweep's outputs need one.
fn check_latitudes(lats_deg: &[f64]) -> Result<(), String> {
    if let Some(k) = lats_deg.iter().position(|x| !(-90.0..=90.0).contains(x)) {
        return Err(format!(
            "the latitude axis: value {k} is {}, off the globe (latitudes are within -90 to 90 \
             degrees north)",
            input::number(lats_deg[k])
        ));
    }
    match first_unordered(lats_deg) {
        Some(k) => Err(format!(
            "the latitude axis: value {k} is {} after {}: {}; a region's axes must each \
             increase or decrease strictly",
            input::number(lats_deg[k]),
            input::number(lats_deg[k - 1]),
            if lats_deg[k] == lats_deg[k - 1] { "a repeated value" } else { "the axis turns back" },
        )),
        None => Ok(()),
    }
}

/// A longitude axis as the sweep writes it (docs/cli.md "sweep", "Regions across the
/// antimeridian"): as given when it is strictly monotonic; when it is strictly monotonic only
/// modulo 360 (179.92, 180, -179.92: it crosses the antimeridian), unwrapped so that it runs on
/// continuously (179.92, 180, 180.08), within -180 to 360 as CF readers take degrees_east.
/// Refused otherwise (a value repeated, or the axis turning back), naming the value, before
/// the first site is computed. The unwrapped longitude names the same grid point: a column is
/// read at the point nearest its site with longitudes compared modulo 360.
fn unwrapped_longitudes(lons_deg: &[f64]) -> Result<Vec<f64>, String> {
    if let Some(k) = lons_deg.iter().position(|x| !(-180.0..=360.0).contains(x)) {
        return Err(format!(
            "the longitude axis: value {k} is {}, off the globe (longitudes are within -180 to \
             360 degrees east)",
            input::number(lons_deg[k])
        ));
    }
    if first_unordered(lons_deg).is_none() {
        // Ordered, but once round the globe or more (0, 72, ..., 360): a meridian twice.
        let first = lons_deg.first().copied().unwrap_or(0.0);
        if let Some(k) = lons_deg.iter().position(|&x| (x - first).abs() >= 360.0) {
            return Err(format!(
                "the longitude axis: value {k} is {}, the meridian of value 0 ({}) again: a \
                 region's longitudes must span less than 360 degrees, each meridian once",
                input::number(lons_deg[k]),
                input::number(first)
            ));
        }
        return Ok(lons_deg.to_vec());
    }
    // Each step folded into [-180, 180): the axis as it runs on the globe.
    let step = |from: f64, to: f64| (to - from + 540.0).rem_euclid(360.0) - 180.0;
    let mut unwrapped: Vec<f64> = Vec::with_capacity(lons_deg.len());
    for (k, &lon) in lons_deg.iter().enumerate() {
        // The value itself plus whole turns, so that no rounding accumulates along the axis.
        let next = match unwrapped.last() {
            None => lon,
            Some(&before) => {
                let turns = ((before + step(lons_deg[k - 1], lon) - lon) / 360.0).round();
                lon + 360.0 * turns
            }
        };
        unwrapped.push(next);
    }
    let span = unwrapped.last().copied().unwrap_or(0.0) - unwrapped[0];
    // Going round the globe once or more is not one crossing: the last value repeats one.
    let round = (span.abs() >= 360.0).then_some(lons_deg.len() - 1);
    if let Some(k) = first_unordered(&unwrapped).or(round) {
        let (at, before) = (lons_deg[k], lons_deg[k - 1]);
        return Err(format!(
            "the longitude axis: value {k} is {} after {}: {}; a region's axes must each \
             increase or decrease strictly (a longitude axis may cross the antimeridian once)",
            input::number(at),
            input::number(before),
            if step(before, at) == 0.0 { "a repeated value" } else { "the axis turns back" },
        ));
    }
    let (lo, hi) = unwrapped.iter().fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    let shift = if lo < -180.0 {
        360.0
    } else if hi > 360.0 {
        -360.0
    } else {
        0.0
    };
    Ok(unwrapped.into_iter().map(|x| x + shift).collect())
}

/// The first index where `values` stop being strictly monotonic in the direction of their
/// first two (a repeated value included), if any.
fn first_unordered(values: &[f64]) -> Option<usize> {
    let ascending = values.len() < 2 || values[0] < values[1];
    (1..values.len()).find(|&k| match ascending {
        true => values[k] <= values[k - 1],
        false => values[k] >= values[k - 1],
    })
}

impl std::fmt::Debug for Region {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Region")
            .field("file", &self.name)
            .field("velocity", &self.velocity)
            .field("lats_deg", &self.lats_deg)
            .field("lons_deg", &self.lons_deg)
            .field("times", &self.times)
            .field("depths", &self.depths)
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bug (issue 31, item 5): a region across the antimeridian, or with a repeated latitude,
    /// computed every site and then failed writing sweep.nc. Its longitudes are now unwrapped,
    /// and other unordered axes refused before the first site.
    #[test]
    fn an_axis_across_the_antimeridian_is_unwrapped_and_an_unordered_one_refused() {
        let east = unwrapped_longitudes(&[179.92, 180.0, -179.92, -179.84]).unwrap();
        let expected = [179.92, 180.0, 180.08, 180.16];
        assert!(east.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-9), "{east:?}");
        let west = unwrapped_longitudes(&[-179.92, 180.0, 179.92]).unwrap();
        let expected = [180.08, 180.0, 179.92];
        assert!(west.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-9), "{west:?}");
        let plain = [-80.0, -79.96, -79.92];
        assert_eq!(unwrapped_longitudes(&plain).unwrap(), plain, "kept as given");
        let repeated = unwrapped_longitudes(&[10.0, 10.04, 10.04]).unwrap_err();
        assert!(repeated.contains("value 2 is 10.04 after 10.04: a repeated value"), "{repeated}");
        let back = unwrapped_longitudes(&[179.0, -179.0, 179.5]).unwrap_err();
        assert!(back.contains("value 2 is 179.5 after -179: the axis turns back"), "{back}");
        let lat = check_latitudes(&[25.0, 25.04, 25.04]).unwrap_err();
        assert!(lat.contains("the latitude axis: value 2 is 25.04 after 25.04"), "{lat}");
        assert!(check_latitudes(&[26.0, 25.0]).is_ok());
        assert!(check_latitudes(&[95.0]).unwrap_err().contains("off the globe"));
    }

    /// Bug (issue 31, the last pass): a longitude axis 0, 72, ..., 360 was taken, its meridians
    /// 0 and 360 the same column twice. An ordered axis must span less than 360 degrees.
    #[test]
    fn an_axis_round_the_whole_globe_is_refused_as_a_meridian_twice() {
        let twice = unwrapped_longitudes(&[0.0, 72.0, 144.0, 216.0, 288.0, 360.0]).unwrap_err();
        assert!(twice.contains("value 5 is 360, the meridian of value 0 (0) again"), "{twice}");
        let almost = [0.0, 72.0, 144.0, 216.0, 288.0, 359.0];
        assert_eq!(unwrapped_longitudes(&almost).unwrap(), almost);
    }
}
