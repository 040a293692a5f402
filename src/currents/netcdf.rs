//! The NetCDF reader (docs/model.md §4 "NetCDF"). (Being written.)

use std::path::Path;

use super::profiles::Profiles;
use super::{CurrentsError, Provenance, ReadOptions};

/// Reads the water column `options` name from the NetCDF file at `path`.
pub(super) fn read(
    _path: &Path,
    name: &str,
    _options: &ReadOptions,
) -> Result<(Profiles, Provenance), CurrentsError> {
    Err(CurrentsError::Netcdf {
        file: name.to_string(),
        variable: None,
        reason: "the NetCDF reader is being written".into(),
    })
}
