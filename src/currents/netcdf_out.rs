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

use std::io;

use chrono::{DateTime, Utc};
use netcdf_writer::{
    DimensionId, NcAttrValue, NcFileBuilder, NcFormat, NcWriteOptions, VariableId,
};

use super::CurrentField;
use crate::input::{echo, number};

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
    Field(#[from] super::FieldError),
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
const HEADER_BYTES_BOUND: u64 = 64 * 1024;

/// Largest variable other than the last that CDF-2 holds, bytes (the spec's 2^32 - 4).
const CDF2_MAX_VARIABLE_BYTES: u64 = (1 << 32) - 4;

/// The time units, from the coarsest: name and length in nanoseconds.
const TIME_UNITS_NS: [(&str, i128); 6] = [
    ("hours", 3_600_000_000_000),
    ("minutes", 60_000_000_000),
    ("seconds", 1_000_000_000),
    ("milliseconds", 1_000_000),
    ("microseconds", 1_000),
    ("nanoseconds", 1),
];

/// Largest whole number a double holds exactly, and its neighbours: 2^53.
const EXACT_INTEGER_LIMIT: i128 = 1 << 53;

/// The `comment` of a time axis whose source had no dates.
const NO_DATES_COMMENT: &str = "the source gave times as plain hours, without dates: the epoch \
     1970-01-01 is nominal, only differences of times mean anything";

/// The `time` coordinate: its units, its values and, for plain hours, a comment.
#[derive(Debug, Clone, PartialEq)]
struct TimeAxis {
    units: String,
    values: Vec<f64>,
    comment: Option<&'static str>,
}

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

    /// The file's definition and data, ready to encode.
    fn netcdf_builder(&self, about: &NetcdfAbout) -> Result<NcFileBuilder, NetcdfError> {
        self.validate()?;
        if let Some((lat_deg, lon_deg)) = about.site
            && !((-90.0..=90.0).contains(&lat_deg) && (-180.0..=360.0).contains(&lon_deg))
        {
            return Err(NetcdfError::Site { lat_deg, lon_deg });
        }
        let time = time_axis(&self.time_labels, &self.times_h, self.dt_h)?;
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
        text_attributes(
            &mut b,
            var,
            &[
                ("standard_name", "sea_water_speed"),
                ("long_name", "current speed"),
                ("units", "m s-1"),
            ],
        )?;
        if about.site.is_some() {
            text_attributes(&mut b, var, &[("coordinates", "lat lon")])?;
        }
        b.write_variable(var, &self.speed_m_s).map_err(encoding)?;
        Ok(b)
    }
}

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
    /// The steps' labels, as a [`CurrentField`]'s (RFC 3339 or plain hours).
    pub time_labels: Vec<String>,
    /// Hours of each step from the first, as a [`CurrentField`]'s.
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
    /// [`CurrentField::write_netcdf`]'s: the sink's own, or one carrying a [`NetcdfError`]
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
        text_attributes(
            &mut b,
            var,
            &[
                ("standard_name", "sea_water_speed"),
                ("long_name", "current speed"),
                ("units", "m s-1"),
            ],
        )?;
        for (name, value) in [("scale_factor", SPEED_SCALE_M_S), ("add_offset", 0.0)] {
            b.add_variable_attribute(var, name, NcAttrValue::Doubles(vec![value]))
                .map_err(encoding)?;
        }
        b.set_variable_fill_value(var, SPEED_FILL).map_err(encoding)?;
        b.write_variable(var, &self.packed_speed).map_err(encoding)?;
        Ok(b)
    }
}

/// Encodes `builder` as `format` into `out`: the sink's own error, or an [`NetcdfError::Encode`].
pub(super) fn encode(
    builder: &NcFileBuilder,
    format: NcFormat,
    out: &mut dyn io::Write,
) -> io::Result<()> {
    let options = match format {
        NcFormat::Classic => NcWriteOptions::classic(),
        NcFormat::Offset64 => NcWriteOptions::offset64(),
        _ => NcWriteOptions::cdf5(),
    };
    builder.write(out, options).map(|_| ()).map_err(|e| match e {
        netcdf_writer::Error::Io(e) => e,
        other => NetcdfError::Encode(other.to_string()).into(),
    })
}

/// The encoder's refusal as a [`NetcdfError`].
pub(super) fn encoding(e: netcdf_writer::Error) -> NetcdfError {
    NetcdfError::Encode(e.to_string())
}

/// The `lat` and `lon` dimensions and their CF coordinate variables (standard name, units,
/// axis), in that order: the horizontal grid of a region (`synth --region`) and of a sweep's
/// results (`super::grid_out`).
pub(super) fn lat_lon_axes(
    b: &mut NcFileBuilder,
    lats_deg: &[f64],
    lons_deg: &[f64],
) -> Result<(DimensionId, DimensionId), NetcdfError> {
    let lat_dim = b.add_dimension("lat", lats_deg.len() as u64).map_err(encoding)?;
    let lon_dim = b.add_dimension("lon", lons_deg.len() as u64).map_err(encoding)?;
    for (name, dim, standard_name, units, axis, values) in [
        ("lat", lat_dim, "latitude", "degrees_north", "Y", lats_deg),
        ("lon", lon_dim, "longitude", "degrees_east", "X", lons_deg),
    ] {
        let var = b.add_variable::<f64>(name, &[dim]).map_err(encoding)?;
        text_attributes(
            b,
            var,
            &[
                ("standard_name", standard_name),
                ("long_name", standard_name),
                ("units", units),
                ("axis", axis),
            ],
        )?;
        b.write_variable(var, values).map_err(encoding)?;
    }
    Ok((lat_dim, lon_dim))
}

/// Text attributes `list` of variable `var`.
pub(super) fn text_attributes(
    b: &mut NcFileBuilder,
    var: VariableId,
    list: &[(&str, &str)],
) -> Result<(), NetcdfError> {
    list.iter().try_for_each(|(name, value)| {
        b.add_variable_attribute(var, *name, NcAttrValue::Chars(value.to_string()))
            .map_err(encoding)
    })
}

/// A builder with the global attributes every file has: `Conventions`, `title`, `source` and
/// `history` (when not empty), then `featureType` if given.
fn header(
    about: &NetcdfAbout,
    title: &str,
    feature_type: Option<&str>,
) -> Result<NcFileBuilder, NetcdfError> {
    let text = |s: &str| NcAttrValue::Chars(s.to_string());
    let mut b = NcFileBuilder::new();
    b.add_attribute("Conventions", text("CF-1.8")).map_err(encoding)?;
    b.add_attribute("title", text(title)).map_err(encoding)?;
    for (name, value) in [("source", &about.source), ("history", &about.history)] {
        if !value.is_empty() {
            b.add_attribute(name, text(value)).map_err(encoding)?;
        }
    }
    if let Some(feature_type) = feature_type {
        b.add_attribute("featureType", text(feature_type)).map_err(encoding)?;
    }
    Ok(b)
}

/// The `time` and `depth` dimensions.
fn time_and_depth_dimensions(
    b: &mut NcFileBuilder,
    time: &TimeAxis,
    bin_depths_m: &[f64],
) -> Result<(DimensionId, DimensionId), NetcdfError> {
    let time_dim = b.add_dimension("time", time.values.len() as u64).map_err(encoding)?;
    let depth_dim = b.add_dimension("depth", bin_depths_m.len() as u64).map_err(encoding)?;
    Ok((time_dim, depth_dim))
}

/// The coordinate variables `time(time)` and `depth(depth)`, with their values.
fn time_and_depth_variables(
    b: &mut NcFileBuilder,
    (time_dim, depth_dim): (DimensionId, DimensionId),
    time: &TimeAxis,
    bin_depths_m: &[f64],
) -> Result<(), NetcdfError> {
    let var = b.add_variable::<f64>("time", &[time_dim]).map_err(encoding)?;
    text_attributes(
        b,
        var,
        &[
            ("standard_name", "time"),
            ("long_name", "time"),
            ("units", &time.units),
            ("calendar", "proleptic_gregorian"),
            ("axis", "T"),
        ],
    )?;
    if let Some(comment) = time.comment {
        text_attributes(b, var, &[("comment", comment)])?;
    }
    b.write_variable(var, &time.values).map_err(encoding)?;

    let var = b.add_variable::<f64>("depth", &[depth_dim]).map_err(encoding)?;
    text_attributes(
        b,
        var,
        &[
            ("standard_name", "depth"),
            ("long_name", "depth of the bin below the sea surface"),
            ("units", "m"),
            ("positive", "down"),
            ("axis", "Z"),
        ],
    )?;
    b.write_variable(var, bin_depths_m).map_err(encoding)
}

/// Bytes of the free text of `about` in the header.
fn text_bytes(about: &NetcdfAbout) -> u64 {
    (about.source.len() as u64).saturating_add(about.history.len() as u64)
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

/// The classic format of a file of dimensions `dimensions`, variables of `leading_bytes` and
/// a last variable of `last_bytes`, whose header is at most `header_bytes`: CDF-1 if the whole
/// file fits in 2^31 - 1 bytes (the format's offsets are signed 32-bit), else CDF-2 if every
/// variable before the last fits in 2^32 - 4 bytes and every dimension in 2^31 - 1 (its
/// offsets are 64-bit, sizes and counts still 32-bit), else CDF-5.
pub(super) fn classic_format(
    dimensions: &[u64],
    leading_bytes: &[u64],
    last_bytes: u64,
    header_bytes: u64,
) -> NcFormat {
    let total =
        leading_bytes.iter().copied().chain([last_bytes]).fold(header_bytes, u64::saturating_add);
    let int_max = i32::MAX as u64;
    if total <= int_max {
        NcFormat::Classic
    } else if dimensions.iter().all(|&n| n <= int_max)
        && leading_bytes.iter().all(|&n| n <= CDF2_MAX_VARIABLE_BYTES)
    {
        NcFormat::Offset64
    } else {
        NcFormat::Cdf5
    }
}

/// The time coordinate of a field's `labels` (module documentation): from RFC 3339 labels if
/// the first label is one, else from plain hours; each checked against `times_h`, to a
/// thousandth of the step `dt_h`.
fn time_axis(labels: &[String], times_h: &[f64], dt_h: f64) -> Result<TimeAxis, NetcdfError> {
    let first = labels.first().map(String::as_str).unwrap_or_default();
    let (axis, offsets_h) = if DateTime::parse_from_rfc3339(first).is_ok() {
        dated_axis(labels)?
    } else {
        hours_axis(labels)?
    };
    for (step, (&label_h, &times_h)) in offsets_h.iter().zip(times_h).enumerate() {
        // A thousandth of a step: far above the rounding of hours since 1970 (1e-10 h), far
        // below any real disagreement.
        if (label_h - times_h).abs() > 1e-3 * dt_h {
            let label = echo(&labels[step]);
            return Err(NetcdfError::TimeMismatch { step, label, label_h, times_h });
        }
    }
    Ok(axis)
}

/// A time axis from RFC 3339 labels, and each label's hours from the first.
fn dated_axis(labels: &[String]) -> Result<(TimeAxis, Vec<f64>), NetcdfError> {
    let mut instants_ns = Vec::with_capacity(labels.len());
    for (step, label) in labels.iter().enumerate() {
        let t = DateTime::parse_from_rfc3339(label).map_err(|_| NetcdfError::TimeLabel {
            step,
            label: echo(label),
            expected: "an RFC 3339 time stamp",
        })?;
        // A leap second's nanoseconds run past 1e9: it counts as the next second's start, as
        // the CSV reader counts it.
        instants_ns.push(
            i128::from(t.timestamp()) * 1_000_000_000 + i128::from(t.timestamp_subsec_nanos()),
        );
    }
    let first_ns = instants_ns.first().copied().unwrap_or(0);
    let offsets_ns: Vec<i128> = instants_ns.iter().map(|t| t - first_ns).collect();
    let (name, unit_ns) = TIME_UNITS_NS
        .into_iter()
        .find(|&(_, unit_ns)| {
            offsets_ns
                .iter()
                .all(|t| t % unit_ns == 0 && (t / unit_ns).abs() <= EXACT_INTEGER_LIMIT)
        })
        // Offsets finer than a nanosecond's whole numbers can hold (centuries of nanoseconds
        // apart): hours, rounded.
        .unwrap_or(TIME_UNITS_NS[0]);
    let values = offsets_ns.iter().map(|&t| ratio(t, unit_ns)).collect();
    let offsets_h = offsets_ns.iter().map(|&t| ratio(t, TIME_UNITS_NS[0].1)).collect();
    let epoch = epoch_text(first_ns).ok_or_else(|| NetcdfError::TimeLabel {
        step: 0,
        label: echo(labels.first().map(String::as_str).unwrap_or_default()),
        expected: "a time stamp of years 0 to 9999",
    })?;
    let units = format!("{name} since {epoch}");
    Ok((TimeAxis { units, values, comment: None }, offsets_h))
}

/// `t / unit` as a double: exact when it is a whole number below 2^53, else one rounding of
/// the whole part and the fraction each.
fn ratio(t: i128, unit: i128) -> f64 {
    (t.div_euclid(unit)) as f64 + (t.rem_euclid(unit)) as f64 / unit as f64
}

/// `YYYY-MM-DD HH:MM:SS[.fraction]` in UTC of an instant in nanoseconds since 1970, the
/// fraction without trailing zeros; None outside chrono's calendar.
fn epoch_text(instant_ns: i128) -> Option<String> {
    let secs = i64::try_from(instant_ns.div_euclid(1_000_000_000)).ok()?;
    let nanos = u32::try_from(instant_ns.rem_euclid(1_000_000_000)).ok()?;
    let t: DateTime<Utc> = DateTime::from_timestamp(secs, nanos)?;
    let mut text = t.format("%Y-%m-%d %H:%M:%S").to_string();
    if nanos != 0 {
        let fraction = format!("{nanos:09}");
        text.push('.');
        text.push_str(fraction.trim_end_matches('0'));
    }
    Some(text)
}

/// A time axis from labels that are plain hours, and each label's hours from the first.
fn hours_axis(labels: &[String]) -> Result<(TimeAxis, Vec<f64>), NetcdfError> {
    let mut values = Vec::with_capacity(labels.len());
    for (step, label) in labels.iter().enumerate() {
        match label.parse::<f64>() {
            Ok(hours) if hours.is_finite() => values.push(hours),
            _ => {
                let expected = "a number of hours";
                return Err(NetcdfError::TimeLabel { step, label: echo(label), expected });
            }
        }
    }
    let first = values.first().copied().unwrap_or(0.0);
    let offsets_h = values.iter().map(|h| h - first).collect();
    let units = "hours since 1970-01-01 00:00:00".to_string();
    Ok((TimeAxis { units, values, comment: Some(NO_DATES_COMMENT) }, offsets_h))
}

// Checked by hand with xarray 2026.9.0 (netCDF4 and scipy engines), numpy 2.4, pandas 3.1: the
// file of the embedded field opens, its time decodes to the CSV's stamps as datetime64[ns], and
// its speeds equal the CSV's exactly (`True True True`):
//
//     python -c "import xarray as xr, pandas as pd; ds = xr.open_dataset('embedded.nc'); c = pd.read_csv('data/florida_current_synthetic.csv').pivot(index='time', columns='depth_m', values='speed_m_s'); print((ds.time.values == pd.to_datetime(c.index).tz_localize(None).values).all(), (ds.depth.values == c.columns.values).all(), (ds.speed.values == c.values).all())"
//
// (`octcd synth --out x.nc` makes the same record with unrounded speeds: `ds.speed.round(4)`
// equals the CSV.) IOOS compliance-checker 6.1 `--test=cf:1.8` passes the embedded field's
// file with and without a site, and fields of plain hours and of sub-second stamps.
#[cfg(test)]
mod tests {
    use super::*;
    use netcdf_reader::{NcAttribute, NcDimension, NcFile};

    /// The file `field` makes with `about`.
    fn written(field: &CurrentField, about: &NetcdfAbout) -> Vec<u8> {
        let mut bytes = Vec::new();
        field.write_netcdf(&mut bytes, about).unwrap();
        bytes
    }

    /// Every attribute as (name, text); all of them are text.
    fn texts(attrs: &[NcAttribute]) -> Vec<(String, String)> {
        let text = |a: &NcAttribute| match &a.value {
            NcAttrValue::Chars(s) => s.clone(),
            other => panic!("attribute {} is {other:?}, not text", a.name),
        };
        attrs.iter().map(|a| (a.name.clone(), text(a))).collect()
    }

    fn pairs(list: &[(&str, &str)]) -> Vec<(String, String)> {
        list.iter().map(|(n, v)| (n.to_string(), v.to_string())).collect()
    }

    /// A variable's values, exactly as stored.
    fn values(file: &NcFile, name: &str) -> Vec<f64> {
        let var = file.variable(name).unwrap();
        assert_eq!(var.dtype(), &netcdf_reader::NcType::Double, "{name} is a double");
        let mut out = vec![0.0; var.num_elements().unwrap() as usize];
        file.read_variable_into::<f64>(name, &mut out).unwrap();
        out
    }

    fn dimension_names(var: &netcdf_reader::NcVariable) -> Vec<&str> {
        var.dimensions().iter().map(|d| d.name.as_str()).collect()
    }

    /// A field of `labels` at one second or more apart, times from `times_h`.
    fn field(labels: &[&str], times_h: Vec<f64>) -> CurrentField {
        let labels = labels.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let speeds = (0..labels.len() * 2).map(|i| 0.1 + 0.01 * i as f64).collect();
        CurrentField::new(labels, times_h, vec![10.0, 15.0], speeds).unwrap()
    }

    /// The time variable's units and values of `field`.
    fn time_of(field: &CurrentField) -> (String, Vec<f64>) {
        let file = NcFile::from_vec(written(field, &NetcdfAbout::default())).unwrap();
        let units = file.variable("time").unwrap().attribute("units").unwrap().value.clone();
        (units.as_string().unwrap(), values(&file, "time"))
    }

    #[test]
    fn the_embedded_field_is_written_whole_and_exact() {
        let field = CurrentField::embedded_default();
        let about = NetcdfAbout {
            source: "octcd synth, seed 20170901".into(),
            site: None,
            history: "octcd synth --out x.nc".into(),
        };
        let file = NcFile::from_vec(written(&field, &about)).unwrap();
        assert_eq!(file.format(), NcFormat::Classic);
        assert_eq!(
            file.dimensions().unwrap(),
            [
                NcDimension { name: "time".into(), size: 720, is_unlimited: false },
                NcDimension { name: "depth".into(), size: 79, is_unlimited: false },
            ]
        );
        assert_eq!(
            texts(file.global_attributes().unwrap()),
            pairs(&[
                ("Conventions", "CF-1.8"),
                ("title", "Ocean current speed profiles"),
                ("source", "octcd synth, seed 20170901"),
                ("history", "octcd synth --out x.nc"),
            ])
        );
        let names: Vec<&str> = file.variables().unwrap().iter().map(|v| v.name()).collect();
        assert_eq!(names, ["time", "depth", "speed"]);

        let time = file.variable("time").unwrap();
        assert_eq!(dimension_names(time), ["time"]);
        assert_eq!(
            texts(time.attributes()),
            pairs(&[
                ("standard_name", "time"),
                ("long_name", "time"),
                ("units", "hours since 2017-09-01 00:00:00"),
                ("calendar", "proleptic_gregorian"),
                ("axis", "T"),
            ])
        );
        let depth = file.variable("depth").unwrap();
        assert_eq!(dimension_names(depth), ["depth"]);
        assert_eq!(
            texts(depth.attributes()),
            pairs(&[
                ("standard_name", "depth"),
                ("long_name", "depth of the bin below the sea surface"),
                ("units", "m"),
                ("positive", "down"),
                ("axis", "Z"),
            ])
        );
        let speed = file.variable("speed").unwrap();
        assert_eq!(dimension_names(speed), ["time", "depth"]);
        assert_eq!(
            texts(speed.attributes()),
            pairs(&[
                ("standard_name", "sea_water_speed"),
                ("long_name", "current speed"),
                ("units", "m s-1"),
            ])
        );

        // Hourly: the hours since the first stamp are whole, and the field's times exactly.
        assert_eq!(values(&file, "time"), field.times_h);
        assert_eq!(values(&file, "depth"), field.bin_depths_m);
        let speeds = values(&file, "speed");
        assert_eq!(speeds.len(), field.speed_m_s.len());
        for (i, (got, want)) in speeds.iter().zip(&field.speed_m_s).enumerate() {
            assert_eq!(got.to_bits(), want.to_bits(), "speed {i}");
        }
    }

    #[test]
    fn a_site_makes_a_time_series_of_profiles() {
        let field = CurrentField::embedded_default();
        let about = NetcdfAbout { site: Some((26.09, -79.85)), ..Default::default() };
        let file = NcFile::from_vec(written(&field, &about)).unwrap();
        assert_eq!(
            texts(file.global_attributes().unwrap()),
            pairs(&[
                ("Conventions", "CF-1.8"),
                ("title", "Ocean current speed profiles"),
                ("featureType", "timeSeriesProfile"),
            ])
        );
        let names: Vec<&str> = file.variables().unwrap().iter().map(|v| v.name()).collect();
        assert_eq!(names, ["lat", "lon", "time", "depth", "speed"]);
        for (name, standard_name, units, value) in [
            ("lat", "latitude", "degrees_north", 26.09),
            ("lon", "longitude", "degrees_east", -79.85),
        ] {
            let var = file.variable(name).unwrap();
            assert!(var.dimensions().is_empty(), "{name} is a scalar");
            let long_name = format!("{standard_name} of the site");
            assert_eq!(
                texts(var.attributes()),
                pairs(&[
                    ("standard_name", standard_name),
                    ("long_name", &long_name),
                    ("units", units)
                ])
            );
            assert_eq!(values(&file, name), [value]);
        }
        let speed = file.variable("speed").unwrap();
        assert_eq!(speed.attribute("coordinates").unwrap().value.as_string().unwrap(), "lat lon");
        assert_eq!(values(&file, "speed"), field.speed_m_s);
    }

    #[test]
    fn plain_hours_are_written_since_a_nominal_epoch_with_a_comment() {
        let f = field(&["420000.5", "420001", "420001.5"], vec![420_000.5, 420_001.0, 420_001.5]);
        let file = NcFile::from_vec(written(&f, &NetcdfAbout::default())).unwrap();
        let time = file.variable("time").unwrap();
        assert_eq!(
            texts(time.attributes()),
            pairs(&[
                ("standard_name", "time"),
                ("long_name", "time"),
                ("units", "hours since 1970-01-01 00:00:00"),
                ("calendar", "proleptic_gregorian"),
                ("axis", "T"),
                ("comment", NO_DATES_COMMENT),
            ])
        );
        assert_eq!(values(&file, "time"), [420_000.5, 420_001.0, 420_001.5]);
        assert_eq!(values(&file, "speed"), f.speed_m_s);
    }

    #[test]
    fn sub_second_stamps_keep_their_fraction_in_the_epoch() {
        let s = 1.0 / 3600.0;
        let f = field(
            &["2024-03-10T12:00:00.250Z", "2024-03-10T12:00:01.250Z", "2024-03-10T12:00:02.250Z"],
            vec![0.0, s, 2.0 * s],
        );
        assert_eq!(
            time_of(&f),
            ("seconds since 2024-03-10 12:00:00.25".into(), vec![0.0, 1.0, 2.0])
        );
        // Steps of 1.5 s from a stamp with nanoseconds.
        let h = 1.5 / 3600.0;
        let f = field(
            &[
                "2024-03-10T12:00:00.000000001Z",
                "2024-03-10T12:00:01.500000001Z",
                "2024-03-10T12:00:03.000000001Z",
            ],
            vec![0.0, h, 2.0 * h],
        );
        assert_eq!(
            time_of(&f),
            ("milliseconds since 2024-03-10 12:00:00.000000001".into(), vec![0.0, 1500.0, 3000.0])
        );
    }

    #[test]
    fn the_unit_is_the_coarsest_that_keeps_every_offset_whole() {
        // Ten minutes: 1/6 h is no double, 10 min is.
        let m = 10.0 / 60.0;
        let f = field(
            &["2017-09-01T00:00:00Z", "2017-09-01T00:10:00Z", "2017-09-01T00:20:00Z"],
            vec![0.0, m, 2.0 * m],
        );
        assert_eq!(
            time_of(&f),
            ("minutes since 2017-09-01 00:00:00".into(), vec![0.0, 10.0, 20.0])
        );
        // Offsets are taken in UTC: the epoch is the first stamp's instant.
        let f = field(
            &["2017-09-01T02:00:00+02:00", "2017-09-01T01:00:00Z", "2017-09-01T03:00:00+01:00"],
            vec![0.0, 1.0, 2.0],
        );
        assert_eq!(time_of(&f), ("hours since 2017-09-01 00:00:00".into(), vec![0.0, 1.0, 2.0]));
    }

    #[test]
    fn epochs_are_utc_with_their_fraction() {
        assert_eq!(epoch_text(0).unwrap(), "1970-01-01 00:00:00");
        assert_eq!(epoch_text(-500_000_000).unwrap(), "1969-12-31 23:59:59.5");
        assert_eq!(epoch_text(1_504_224_000_123_000_000).unwrap(), "2017-09-01 00:00:00.123");
        // A leap second is the next second's start, as the CSV reader counts it.
        let f = field(
            &["2016-12-31T23:59:60Z", "2017-01-01T00:00:01Z", "2017-01-01T00:00:02Z"],
            vec![0.0, 1.0 / 3600.0, 2.0 / 3600.0],
        );
        assert_eq!(time_of(&f), ("seconds since 2017-01-01 00:00:00".into(), vec![0.0, 1.0, 2.0]));
    }

    #[test]
    fn fields_it_cannot_describe_are_refused_before_a_byte_is_written() {
        let refused = |f: &CurrentField, about: &NetcdfAbout| {
            let mut bytes = Vec::new();
            let e = f.write_netcdf(&mut bytes, about).unwrap_err();
            assert!(bytes.is_empty(), "nothing written");
            assert_eq!(e.kind(), io::ErrorKind::InvalidInput, "{e}");
            let inner = e.get_ref().and_then(|e| e.downcast_ref::<NetcdfError>()).cloned();
            (inner.unwrap(), e.to_string())
        };
        let good = field(&["0", "1", "2"], vec![0.0, 1.0, 2.0]);

        let mut mixed = good.clone();
        mixed.time_labels[2] = "2017-09-01T00:00:00Z".into();
        let (e, text) = refused(&mixed, &NetcdfAbout::default());
        assert!(matches!(e, NetcdfError::TimeLabel { step: 2, .. }), "{e:?}");
        assert!(text.contains("`2017-09-01T00:00:00Z`") && text.contains("hours"), "{text}");
        let mut mixed = field(
            &["2017-09-01T00:00:00Z", "2017-09-01T01:00:00Z", "2017-09-01T02:00:00Z"],
            vec![0.0, 1.0, 2.0],
        );
        mixed.time_labels[1] = "1\u{1b}[31m".into();
        let (e, text) = refused(&mixed, &NetcdfAbout::default());
        assert!(matches!(e, NetcdfError::TimeLabel { step: 1, .. }), "{e:?}");
        assert!(text.contains("1\\u{1b}[31m"), "escaped: {text}");

        let mut lying = good.clone();
        lying.time_labels[2] = "3".into();
        let (e, text) = refused(&lying, &NetcdfAbout::default());
        assert!(matches!(e, NetcdfError::TimeMismatch { step: 2, .. }), "{e:?}");
        assert!(text.contains("3 h") && text.contains("2 h"), "{text}");

        for site in [(91.0, 0.0), (0.0, 361.0), (f64::NAN, 0.0), (0.0, f64::INFINITY)] {
            let about = NetcdfAbout { site: Some(site), ..Default::default() };
            assert!(matches!(refused(&good, &about).0, NetcdfError::Site { .. }));
        }

        let mut broken = good.clone();
        broken.speed_m_s.pop();
        assert!(matches!(refused(&broken, &NetcdfAbout::default()).0, NetcdfError::Field(_)));
    }

    /// A 2-step, 2-bin, 2 × 3 grid whose speeds count up in millimetres per second.
    fn grid() -> PackedSpeedGrid {
        PackedSpeedGrid {
            time_labels: vec!["2017-09-01T00:00:00Z".into(), "2017-09-01T01:00:00Z".into()],
            times_h: vec![0.0, 1.0],
            bin_depths_m: vec![10.0, 15.0],
            lat_deg: vec![26.05, 26.09],
            lon_deg: vec![-79.84, -79.8, -79.76],
            packed_speed: (0..24).map(|i| if i == 5 { SPEED_FILL } else { 1000 + i }).collect(),
        }
    }

    #[test]
    fn a_grid_unpacks_to_its_speeds_and_masks_its_fill() {
        let mut bytes = Vec::new();
        grid().write_netcdf(&mut bytes, &NetcdfAbout::default()).unwrap();
        let file = NcFile::from_vec(bytes).unwrap();
        assert_eq!(file.format(), NcFormat::Classic);
        let names: Vec<&str> = file.variables().unwrap().iter().map(|v| v.name()).collect();
        assert_eq!(names, ["time", "depth", "lat", "lon", "speed"]);
        let speeds = file.read_variable_unpacked_masked("speed").unwrap();
        assert_eq!(speeds.shape(), [2, 2, 2, 3]);
        for (i, v) in speeds.iter().enumerate() {
            match i {
                5 => assert!(v.is_nan(), "the fill is masked"),
                _ => assert!((v - (1.0 + 0.001 * i as f64)).abs() < 1e-12, "{i}: {v}"),
            }
        }
        assert_eq!(values(&file, "lon"), [-79.84, -79.8, -79.76]);
    }

    #[test]
    fn grids_it_cannot_describe_are_refused_before_a_byte_is_written() {
        let refused = |g: &PackedSpeedGrid| {
            let mut bytes = Vec::new();
            let e = g.write_netcdf(&mut bytes, &NetcdfAbout::default()).unwrap_err();
            assert!(bytes.is_empty(), "nothing written");
            e.get_ref().and_then(|e| e.downcast_ref::<NetcdfError>()).cloned().unwrap()
        };
        let mut short = grid();
        short.packed_speed.pop();
        let e = refused(&short);
        assert_eq!(e, NetcdfError::GridShape { what: "packed speeds", expected: 24, got: 23 });
        let mut one_step = grid();
        one_step.times_h.pop();
        one_step.time_labels.pop();
        one_step.packed_speed.truncate(12);
        assert!(matches!(refused(&one_step), NetcdfError::GridShape { got: 1, .. }));
        let mut backwards = grid();
        backwards.lon_deg.reverse();
        assert_eq!(refused(&backwards), NetcdfError::GridAxis { what: "longitude" });
        let mut off = grid();
        off.lat_deg[1] = 91.0;
        assert_eq!(refused(&off), NetcdfError::GridAxis { what: "latitude" });
        let mut lying = grid();
        lying.times_h[1] = 2.0;
        assert!(matches!(refused(&lying), NetcdfError::TimeMismatch { step: 1, .. }));
    }

    #[test]
    fn speeds_pack_to_the_millimetre_and_missing_ones_to_the_fill() {
        assert_eq!(PackedSpeedGrid::pack(Some(1.2345)), 1235);
        assert_eq!(PackedSpeedGrid::pack(Some(0.0004)), 0);
        assert_eq!(PackedSpeedGrid::pack(None), SPEED_FILL);
        assert_eq!(PackedSpeedGrid::pack(Some(f64::NAN)), SPEED_FILL);
        assert_eq!(PackedSpeedGrid::pack(Some(1e9)), i16::MAX);
        assert_eq!(PackedSpeedGrid::pack(Some(-1e9)), SPEED_FILL + 1, "never the fill");
    }

    #[test]
    fn a_failing_sink_returns_its_own_error() {
        struct Closed;
        impl io::Write for Closed {
            fn write(&mut self, _: &[u8]) -> io::Result<usize> {
                Err(io::Error::from(io::ErrorKind::BrokenPipe))
            }
            fn flush(&mut self) -> io::Result<()> {
                Ok(())
            }
        }
        let field = field(&["0", "1"], vec![0.0, 1.0]);
        let e = field.write_netcdf(&mut Closed, &NetcdfAbout::default()).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::BrokenPipe);
    }

    #[test]
    fn the_format_is_the_smallest_classic_one_that_holds_the_file() {
        let header = HEADER_BYTES_BOUND;
        assert_eq!(column_format(720, 79, header), NcFormat::Classic);
        // The largest field a reader accepts, 10 M cells: 80 MB.
        assert_eq!(column_format(5_000_000, 2, header), NcFormat::Classic);
        // Past 2^31 - 1 bytes: 64-bit offsets.
        let cells_2gib = (1u64 << 31) / 8;
        assert_eq!(column_format((cells_2gib / 100) as usize, 98, header), NcFormat::Classic);
        assert_eq!(column_format((cells_2gib / 100) as usize, 101, header), NcFormat::Offset64);
        // speed is last, so CDF-2 holds it past 4 GiB; a time axis past 4 GiB needs CDF-5.
        assert_eq!(column_format(100_000_000, 79, header), NcFormat::Offset64);
        assert_eq!(column_format(600_000_000, 2, header), NcFormat::Cdf5);
        assert_eq!(column_format(usize::MAX, usize::MAX, u64::MAX), NcFormat::Cdf5);
    }
}
