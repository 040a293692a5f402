//! The layout of a CF file and its encoding: the global attributes, the dimensions and
//! coordinate variables every file has, and the smallest classic format that holds the file.

use std::io;

use netcdf_writer::{
    DimensionId, NcAttrValue, NcFileBuilder, NcFormat, NcWriteOptions, VariableId,
};

use super::time::TimeAxis;
use super::{NetcdfAbout, NetcdfError};

/// Largest variable other than the last that CDF-2 holds, bytes (the spec's 2^32 - 4).
pub(super) const CDF2_MAX_VARIABLE_BYTES: u64 = (1 << 32) - 4;

/// Encodes `builder` as `format` into `out`: the sink's own error, or an [`NetcdfError::Encode`].
pub(in crate::currents) fn encode(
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
pub(in crate::currents) fn encoding(e: netcdf_writer::Error) -> NetcdfError {
    NetcdfError::Encode(e.to_string())
}

/// The `lat` and `lon` dimensions and their CF coordinate variables (standard name, units,
/// axis), in that order: the horizontal grid of a region (`synth --region`) and of a sweep's
/// results (`super::grid_out`).
pub(in crate::currents) fn lat_lon_axes(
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

/// The text attributes of a `speed` variable, a column's or a grid's.
pub(super) const SPEED_ATTRIBUTES: [(&str, &str); 3] =
    [("standard_name", "sea_water_speed"), ("long_name", "current speed"), ("units", "m s-1")];

/// Text attributes `list` of variable `var`.
pub(in crate::currents) fn text_attributes(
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
pub(super) fn header(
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
pub(super) fn time_and_depth_dimensions(
    b: &mut NcFileBuilder,
    time: &TimeAxis,
    bin_depths_m: &[f64],
) -> Result<(DimensionId, DimensionId), NetcdfError> {
    let time_dim = b.add_dimension("time", time.values.len() as u64).map_err(encoding)?;
    let depth_dim = b.add_dimension("depth", bin_depths_m.len() as u64).map_err(encoding)?;
    Ok((time_dim, depth_dim))
}

/// The coordinate variables `time(time)` and `depth(depth)`, with their values.
pub(super) fn time_and_depth_variables(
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
pub(super) fn text_bytes(about: &NetcdfAbout) -> u64 {
    (about.source.len() as u64).saturating_add(about.history.len() as u64)
}

/// The classic format of a file of dimensions `dimensions`, variables of `leading_bytes` and
/// a last variable of `last_bytes`, whose header is at most `header_bytes`: CDF-1 if the whole
/// file fits in 2^31 - 1 bytes (the format's offsets are signed 32-bit), else CDF-2 if every
/// variable before the last fits in 2^32 - 4 bytes and every dimension in 2^31 - 1 (its
/// offsets are 64-bit, sizes and counts still 32-bit), else CDF-5.
pub(in crate::currents) fn classic_format(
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
