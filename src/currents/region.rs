//! The water columns of a gridded NetCDF field, as `octcd sweep` visits them (docs/cli.md
//! "sweep"): [`Region::open`] reads the velocity's latitude and longitude axes once, and
//! [`Region::column`] reads one water column through the same path as `--site` ([`super::load`]),
//! so a column of a sweep is the column `plan --site` plans. One column is read at a time,
//! never the whole 4-D field.

use std::path::{Path, PathBuf};

use super::source::in_file;
use super::{CurrentsError, Loaded, ReadOptions, Site, is_netcdf_magic, load};
use crate::input;

/// A gridded field's horizontal grid, read once.
#[derive(Debug, Clone)]
pub struct Region {
    /// The file.
    path: PathBuf,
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
        let axes = super::netcdf::grid_axes(path, &name)?;
        Ok(Region {
            path: path.to_path_buf(),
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
            file: input::escape(&self.path.display().to_string()),
            variable: None,
            reason: format!("no grid point ({lat}, {lon})"),
        })?;
        load(&self.path, &ReadOptions { site: Some(site), ..options.clone() })
    }
}
