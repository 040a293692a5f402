//! The water columns of a gridded NetCDF field, as `octcd sweep` visits them (docs/cli.md
//! "sweep"): [`Region::open`] opens the file once and reads the velocity's latitude and
//! longitude axes, and [`Region::column`] reads one water column through the reader and the
//! resampling `--site` goes through ([`super::load`]), so a column of a sweep is the column
//! `plan --site` plans. One column is read at a time, never the whole 4-D field; the threads of
//! a sweep share the one open file (and so one mapping of it).

use std::path::Path;

use super::netcdf::NetcdfFile;
use super::source::{finish, in_file, refuse_csv_flags};
use super::{CurrentsError, Loaded, ReadOptions, Site, is_netcdf_magic};
use crate::input;

/// A gridded field, open, with its horizontal grid.
pub struct Region {
    /// The open file.
    file: NetcdfFile,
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
    /// longitude dimensions (a CSV or a single column is refused, naming the file).
    pub fn open(path: &Path) -> Result<Region, CurrentsError> {
        let name = input::escape(&path.display().to_string());
        let mut head = [0u8; 8];
        let n = {
            use std::io::Read;
            std::fs::File::open(path)
                .and_then(|mut f| f.read(&mut head))
                .map_err(|e| CurrentsError::Unreadable(in_file(&name), e.to_string()))?
        };
        if !is_netcdf_magic(&head[..n]) {
            return Err(CurrentsError::Netcdf {
                file: name,
                variable: None,
                reason: "is not NetCDF: a region is a gridded (time, depth, latitude, longitude) \
                         NetCDF field"
                    .into(),
            });
        }
        let file = NetcdfFile::open(path)?;
        let axes = super::netcdf::grid_axes(&file, &name)?;
        Ok(Region {
            file,
            name,
            velocity: axes.velocity,
            lats_deg: axes.lats_deg,
            lons_deg: axes.lons_deg,
            times: axes.times,
            depths: axes.depths,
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
        let options = ReadOptions { site: Some(site), ..options.clone() };
        let (profiles, provenance) = super::netcdf::read_source(&self.file, &self.name, &options)?;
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
