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
    /// Longitudes of the grid, degrees east, in the file's order.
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
        let special = std::fs::metadata(path)
            .map_or(path.as_os_str() == STDIN_PATH, |m| !m.is_file() && !m.is_dir());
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
        Ok(Region {
            file,
            path: path.to_path_buf(),
            stamp,
            name,
            velocity: axes.velocity,
            lats_deg: axes.lats_deg,
            lons_deg: axes.lons_deg,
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
