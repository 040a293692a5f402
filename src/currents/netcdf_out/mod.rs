//! A current field as CF-1.8 NetCDF (docs/cli.md, `synth`): classic format, written in pure
//! Rust by `netcdf-writer`, readable by xarray, netCDF4-python, scipy and `ncdump`.
//!
//! The file holds dimensions `time` (the steps) and `depth` (the bins), the coordinate
//! variables `time(time)` and `depth(depth)`, and `speed(time, depth)` as doubles, the field's
//! values exactly; with a site, scalar `lat` and `lon` and `featureType = "timeSeriesProfile"`.
//!
//! **Time.** With RFC 3339 labels, `time:units` is `UNIT since` the first stamp in UTC, and the
//! values are the labels' offsets from it, computed from the labels in whole nanoseconds: in
//! hours when every offset is a whole number of hours (hourly data, the embedded record),
//! else in the coarsest of minutes, seconds, milliseconds, microseconds and nanoseconds that
//! holds every offset as a whole number. Whole numbers below 2^53 are exact in a double, so a
//! CF decoder gets the stamps back to the nanosecond; hours of a 10-minute record (1/6 h is
//! not a double) decode up to 8 ns off in xarray. Labels that are plain hours (the source had
//! no dates) are written as `hours since 1970-01-01 00:00:00`, values as written, with a
//! `comment` that the epoch is nominal.
//!
//! **A grid.** [`PackedSpeedGrid`] (`synth --region`) has dimensions `(time, depth, lat, lon)`,
//! the same `time` and `depth`, coordinate variables `lat(lat)` and `lon(lon)`, and `speed` as
//! CF-packed shorts (scale 1 mm/s, a `_FillValue` where a bin is below the seabed).
//!
//! **Format.** CDF-1 when the whole file fits in 2^31 - 1 bytes (every field octcd reads or
//! makes: a file of [`super::MAX_CELLS`] cells is 80 MB), else CDF-2 (64-bit offsets; `speed`
//! is the last variable, the one CDF-2 lets exceed 4 GiB), else CDF-5 ([`classic_format`]).
//! The writer's own automatic choice is not used: it takes CDF-1 up to 4 GiB offsets, which
//! the format stores as signed 32-bit numbers (scipy reads them negative past 2 GiB).

mod grid;
mod layout;
mod time;

pub use grid::{PackedSpeedGrid, SPEED_FILL, SPEED_SCALE_M_S};
pub(super) use layout::{classic_format, encode, encoding, lat_lon_axes, text_attributes};

use std::io;

use netcdf_writer::{NcFileBuilder, NcFormat};

use crate::field::{CurrentField, FieldError};
use crate::input::{echo, number};
use layout::{
    SPEED_ATTRIBUTES, header, text_bytes, time_and_depth_dimensions, time_and_depth_variables,
};
use time::time_axis;

/// What a NetCDF file says about its field besides the data: its origin and, if known, its
/// site. Empty strings are left out of the file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NetcdfAbout {
    /// Where the field came from (the global `source` attribute), e.g. the generator and its
    /// seed, or the file it was read from.
    pub source: String,
    /// The site as (latitude in degrees north, longitude in degrees east), if known: then the
    /// file is a CF `timeSeriesProfile` with scalar `lat` and `lon`.
    pub site: Option<(f64, f64)>,
    /// The command line that made the file (the global `history` attribute).
    pub history: String,
}

/// Why a field could not be written as NetCDF. Carried inside the [`io::Error`] that
/// [`CurrentField::write_netcdf`] returns (`get_ref` and `downcast_ref` recover it); a failed
/// write is the sink's own [`io::Error`], passed on unchanged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NetcdfError {
    /// A time label that is neither RFC 3339 nor a number of hours like the first label.
    #[error(
        "time label `{label}` of step {step} is not {expected} like the first label, so the \
         time axis has no single form"
    )]
    TimeLabel {
        /// The step, 0-based.
        step: usize,
        /// The label (echoed).
        label: String,
        /// The form of the first label, in words.
        expected: &'static str,
    },
    /// A label whose time disagrees with the field's `times_h` (a field built by hand).
    #[error(
        "time label `{label}` of step {step} is {} h from the first label, but the field's \
         times_h says {} h",
        number(*.label_h),
        number(*.times_h)
    )]
    TimeMismatch {
        /// The step, 0-based.
        step: usize,
        /// The label (echoed).
        label: String,
        /// Hours from the first label, by the labels.
        label_h: f64,
        /// `times_h[step]`.
        times_h: f64,
    },
    /// A time a file octcd writes cannot hold ([`crate::currents::cf::WRITABLE_TIMES_H`]),
    /// refused before anything is written: octcd would not read it back.
    #[error(
        "time `{label}` of step {step} {}, so octcd would not read the file back",
        crate::currents::cf::WRITABLE_TIMES_RULE
    )]
    TimeRange {
        /// The step, 0-based.
        step: usize,
        /// The label (echoed).
        label: String,
    },
    /// A site that is not on the globe.
    #[error(
        "site latitude {} °N, longitude {} °E: latitude must be within -90 to 90 and longitude \
         within -180 to 360",
        number(*.lat_deg),
        number(*.lon_deg)
    )]
    Site {
        /// Latitude, degrees north.
        lat_deg: f64,
        /// Longitude, degrees east.
        lon_deg: f64,
    },
    /// A grid whose sizes disagree (a grid assembled by hand).
    #[error("the grid has {got} {what}, expected {expected}")]
    GridShape {
        /// What was counted.
        what: &'static str,
        /// How many the other sizes imply.
        expected: usize,
        /// How many there are.
        got: usize,
    },
    /// A grid axis that is empty, off the globe or not strictly increasing.
    #[error("the grid's {what} axis is empty, out of range or not strictly increasing")]
    GridAxis {
        /// The axis.
        what: &'static str,
    },
    /// The field does not satisfy its own rules (a field assembled by hand).
    #[error("the field is not valid: {0}")]
    Field(#[from] FieldError),
    /// The encoder refused the file (its message).
    #[error("cannot encode the field as NetCDF: {0}")]
    Encode(String),
}

impl From<NetcdfError> for io::Error {
    fn from(e: NetcdfError) -> io::Error {
        let kind = match e {
            NetcdfError::Encode(_) => io::ErrorKind::Other,
            _ => io::ErrorKind::InvalidInput,
        };
        io::Error::new(kind, e)
    }
}

/// Most of a header besides its free text (the `source` and `history` attributes), bytes: five
/// variables of a few short attributes take under 2 KiB.
pub(super) const HEADER_BYTES_BOUND: u64 = 64 * 1024;

impl CurrentField {
    /// Writes the field as CF-1.8 NetCDF (module documentation of `netcdf_out`): classic
    /// CDF-1 (CDF-2 or CDF-5 past 2 GiB), `speed(time, depth)` in m s-1 as exact doubles, the
    /// time axis decoded by CF readers to the labels' instants.
    ///
    /// The whole file is encoded in memory first, so nothing is written when the field cannot
    /// be encoded; the encoder holds about four copies of the speeds at its peak (README, Speed).
    /// Errors: the sink's own
    /// [`io::Error`], or one of kind `InvalidInput` or `Other` carrying a [`NetcdfError`]
    /// (labels that are neither all RFC 3339 nor all hours, or that disagree with `times_h`;
    /// a site off the globe; a field that fails [`CurrentField::validate`]).
    pub fn write_netcdf(&self, out: &mut dyn io::Write, about: &NetcdfAbout) -> io::Result<()> {
        let builder = self.netcdf_builder(about)?;
        let format = column_format(
            self.steps(),
            self.bin_depths_m.len(),
            text_bytes(about).saturating_add(HEADER_BYTES_BOUND),
        );
        encode(&builder, format, out)
    }

    /// Checks that every time of the field is one a file octcd writes holds, and reads back
    /// ([`crate::currents::cf::WRITABLE_TIMES_H`]): both writers refuse the field otherwise,
    /// before the first byte.
    pub fn check_writable_times(&self) -> Result<(), NetcdfError> {
        match time::unwritable_label(&self.time_labels) {
            Some((step, label)) => Err(NetcdfError::TimeRange { step, label: echo(label) }),
            None => Ok(()),
        }
    }

    /// The file's definition and data, ready to encode.
    fn netcdf_builder(&self, about: &NetcdfAbout) -> Result<NcFileBuilder, NetcdfError> {
        self.validate()?;
        if let Some((lat_deg, lon_deg)) = about.site
            && !((-90.0..=90.0).contains(&lat_deg) && (-180.0..=360.0).contains(&lon_deg))
        {
            return Err(NetcdfError::Site { lat_deg, lon_deg });
        }
        let time = time_axis(&self.time_labels, &self.times_h, self.dt_h)?;
        self.check_writable_times()?;
        let feature_type = about.site.map(|_| "timeSeriesProfile");
        let mut b = header(about, "Ocean current speed profiles", feature_type)?;
        let (time_dim, depth_dim) = time_and_depth_dimensions(&mut b, &time, &self.bin_depths_m)?;

        if let Some((lat_deg, lon_deg)) = about.site {
            for (name, standard_name, units, value) in [
                ("lat", "latitude", "degrees_north", lat_deg),
                ("lon", "longitude", "degrees_east", lon_deg),
            ] {
                let var = b.add_variable::<f64>(name, &[]).map_err(encoding)?;
                let long_name = format!("{standard_name} of the site");
                text_attributes(
                    &mut b,
                    var,
                    &[
                        ("standard_name", standard_name),
                        ("long_name", &long_name),
                        ("units", units),
                    ],
                )?;
                b.write_variable(var, &[value]).map_err(encoding)?;
            }
        }
        time_and_depth_variables(&mut b, (time_dim, depth_dim), &time, &self.bin_depths_m)?;

        // Last, so that CDF-2 may hold it past 4 GiB (classic_format).
        let var = b.add_variable::<f64>("speed", &[time_dim, depth_dim]).map_err(encoding)?;
        text_attributes(&mut b, var, &SPEED_ATTRIBUTES)?;
        if about.site.is_some() {
            text_attributes(&mut b, var, &[("coordinates", "lat lon")])?;
        }
        b.write_variable(var, &self.speed_m_s).map_err(encoding)?;
        Ok(b)
    }
}

/// The classic format of a single-column file of `steps` × `bins` doubles whose header is at
/// most `header_bytes` ([`classic_format`]; two scalar doubles for a site).
fn column_format(steps: usize, bins: usize, header_bytes: u64) -> NcFormat {
    let (steps, bins) = (steps as u64, bins as u64);
    let doubles = |n: u64| n.saturating_mul(8);
    classic_format(
        &[steps, bins],
        &[doubles(2), doubles(steps), doubles(bins)],
        doubles(steps.saturating_mul(bins)),
        header_bytes,
    )
}

#[cfg(test)]
mod tests;
