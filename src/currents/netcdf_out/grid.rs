//! A speed field on a latitude-longitude grid as CF-packed shorts (`synth --region`): the
//! layout of an ocean model's file.

use std::io;

use netcdf_writer::{NcAttrValue, NcFileBuilder};

use super::layout::{
    SPEED_ATTRIBUTES, classic_format, encode, encoding, header, lat_lon_axes, text_attributes,
    text_bytes, time_and_depth_dimensions, time_and_depth_variables,
};
use super::time::time_axis;
use super::{HEADER_BYTES_BOUND, NetcdfAbout, NetcdfError};

/// Speed of one unit of a packed speed (m/s): [`PackedSpeedGrid::packed_speed`] holds
/// `round(speed / SPEED_SCALE_M_S)`, so values are within half of it (0.5 mm/s) of the speed.
pub const SPEED_SCALE_M_S: f64 = 0.001;

/// The packed value of a missing speed (below the seabed, or on land): the `_FillValue`, the
/// netCDF library's default fill of a `short`.
pub const SPEED_FILL: i16 = -32767;

/// A speed field on a regular latitude–longitude grid, packed as CF shorts as ocean models
/// publish theirs (HYCOM's `water_u`): the file of `octcd synth --region` (docs/cli.md,
/// `synth`).
///
/// The file has dimensions `(time, depth, lat, lon)`, the coordinate variables `time`,
/// `depth` (as a single column's file), `lat(lat)` in degrees_north and `lon(lon)` in
/// degrees_east, and `speed(time, depth, lat, lon)` as `short` with `scale_factor`
/// [`SPEED_SCALE_M_S`], `add_offset` 0 and `_FillValue` [`SPEED_FILL`].
#[derive(Debug, Clone, PartialEq)]
pub struct PackedSpeedGrid {
    /// The steps' labels, as a [`CurrentField`](crate::field::CurrentField)'s (RFC 3339 or plain hours).
    pub time_labels: Vec<String>,
    /// Hours of each step from the first, as a [`CurrentField`](crate::field::CurrentField)'s.
    pub times_h: Vec<f64>,
    /// Depths of the bins (m, positive down), increasing.
    pub bin_depths_m: Vec<f64>,
    /// Latitudes of the grid's rows (degrees north), increasing.
    pub lat_deg: Vec<f64>,
    /// Longitudes of the grid's columns (degrees east), increasing.
    pub lon_deg: Vec<f64>,
    /// Speeds in units of [`SPEED_SCALE_M_S`] ([`SPEED_FILL`] where missing), in the file's
    /// order: index `((step × bins + bin) × rows + row) × columns + column`.
    pub packed_speed: Vec<i16>,
}

impl PackedSpeedGrid {
    /// Packs a speed (m/s) as the file stores it: `None` (missing) is [`SPEED_FILL`]; a speed is
    /// rounded to [`SPEED_SCALE_M_S`] and saturates at the short's range (±32.7 m/s, far past
    /// any ocean current).
    pub fn pack(speed_m_s: Option<f64>) -> i16 {
        match speed_m_s {
            // A float-to-integer cast saturates; NaN becomes 0, so it is sent to the fill.
            Some(v) if v.is_finite() => ((v / SPEED_SCALE_M_S).round() as i16).max(SPEED_FILL + 1),
            _ => SPEED_FILL,
        }
    }

    /// Writes the grid as CF-1.8 NetCDF (the type's documentation), the time axis as a single
    /// column's file has it (module documentation). The file is encoded in memory first, so
    /// nothing is written when the grid cannot be encoded. Errors as
    /// [`CurrentField::write_netcdf`](crate::field::CurrentField::write_netcdf)'s: the sink's own, or one carrying a [`NetcdfError`]
    /// (a grid whose sizes disagree, coordinates off the globe or not increasing, labels that
    /// disagree with `times_h`). `about.site` is not used: a grid has its own coordinates.
    pub fn write_netcdf(&self, out: &mut dyn io::Write, about: &NetcdfAbout) -> io::Result<()> {
        let builder = self.netcdf_builder(about)?;
        let (steps, bins) = (self.times_h.len() as u64, self.bin_depths_m.len() as u64);
        let (rows, columns) = (self.lat_deg.len() as u64, self.lon_deg.len() as u64);
        let doubles = |n: u64| n.saturating_mul(8);
        let format = classic_format(
            &[steps, bins, rows, columns],
            &[doubles(steps), doubles(bins), doubles(rows), doubles(columns)],
            self.packed_speed.len() as u64 * 2,
            text_bytes(about).saturating_add(HEADER_BYTES_BOUND),
        );
        encode(&builder, format, out)
    }

    /// Checks the sizes and the coordinates.
    fn validate(&self) -> Result<(), NetcdfError> {
        let shape = |what: &'static str, expected: usize, got: usize| match expected == got {
            true => Ok(()),
            false => Err(NetcdfError::GridShape { what, expected, got }),
        };
        let steps = self.times_h.len();
        shape("time labels", steps, self.time_labels.len())?;
        if steps < 2 {
            return Err(NetcdfError::GridShape {
                what: "steps (at least 2)",
                expected: 2,
                got: steps,
            });
        }
        let cells = [self.bin_depths_m.len(), self.lat_deg.len(), self.lon_deg.len()]
            .into_iter()
            .try_fold(steps, usize::checked_mul)
            .unwrap_or(usize::MAX);
        shape("packed speeds", cells, self.packed_speed.len())?;
        let increasing =
            |what: &'static str, values: &[f64], range: std::ops::RangeInclusive<f64>| {
                let inside = values.iter().all(|v| range.contains(v));
                match inside && values.windows(2).all(|w| w[0] < w[1]) && !values.is_empty() {
                    true => Ok(()),
                    false => Err(NetcdfError::GridAxis { what }),
                }
            };
        increasing("depth", &self.bin_depths_m, 0.0..=f64::MAX)?;
        increasing("latitude", &self.lat_deg, -90.0..=90.0)?;
        increasing("longitude", &self.lon_deg, -180.0..=360.0)
    }

    /// The file's definition and data, ready to encode.
    fn netcdf_builder(&self, about: &NetcdfAbout) -> Result<NcFileBuilder, NetcdfError> {
        self.validate()?;
        let dt_h = self.times_h[1] - self.times_h[0];
        let time = time_axis(&self.time_labels, &self.times_h, dt_h)?;
        let mut b = header(about, "Ocean current speed on a latitude-longitude grid", None)?;
        let (time_dim, depth_dim) = time_and_depth_dimensions(&mut b, &time, &self.bin_depths_m)?;
        time_and_depth_variables(&mut b, (time_dim, depth_dim), &time, &self.bin_depths_m)?;
        let (lat_dim, lon_dim) = lat_lon_axes(&mut b, &self.lat_deg, &self.lon_deg)?;
        // Last, so that CDF-2 may hold it past 4 GiB (classic_format).
        let dims = [time_dim, depth_dim, lat_dim, lon_dim];
        let var = b.add_variable::<i16>("speed", &dims).map_err(encoding)?;
        text_attributes(&mut b, var, &SPEED_ATTRIBUTES)?;
        for (name, value) in [("scale_factor", SPEED_SCALE_M_S), ("add_offset", 0.0)] {
            b.add_variable_attribute(var, name, NcAttrValue::Doubles(vec![value]))
                .map_err(encoding)?;
        }
        b.set_variable_fill_value(var, SPEED_FILL).map_err(encoding)?;
        b.write_variable(var, &self.packed_speed).map_err(encoding)?;
        Ok(b)
    }
}
