//! The NetCDF reader (docs/model.md §4 "NetCDF and the CF conventions", docs/cli.md "Current
//! data"): the CF conventions of [`super::cf`] and `decode` run on a [`Source`] of variables,
//! a NetCDF-3 or NetCDF-4 file ([`NetcdfFile`]) or the arrays a host hands over.
//!
//! One water column is read, never the whole source, in two phases: first the variables'
//! names, dimensions and attributes and the small coordinate axes, from which the velocity
//! (`velocity`), its layout (`layout`: time, depth, latitude, longitude, dolfyn's `dir`) and
//! the site (`site`) are found and checked against [`MAX_CELLS`] and [`MAX_AXIS_LENGTH`];
//! then the column's hyperslab of each variable it needs ([`column`], with the QC flags of
//! `qc`). The raw values are decoded by the coders of `decode` (signedness, mask, packing,
//! in CF's order); units, the depth's direction (`order`), dolfyn's bins (`dolfyn`) and the
//! time's epoch and calendar are applied by `read`. The result is [`Profiles`] (NaN where a
//! value is missing), which [`crate::field::regularize`] puts on the planning step.

mod column;
mod decode;
mod dolfyn;
mod file;
mod layout;
mod moving;
mod order;
mod pressure;
mod qc;
mod read;
mod seabed;
mod site;
mod source;
mod velocity;

pub use file::NetcdfFile;
pub use source::{AttrValue, Attribute, Dimension, Select, Source, StoredType, Variable};

use std::path::Path;

use super::{CurrentsError, Provenance, ReadOptions};
#[cfg(doc)]
use crate::field::MAX_CELLS;
use crate::field::Profiles;
use crate::input::{echo, number};
use layout::Axis;

/// Longest 1-D coordinate axis read (time, depth, latitude or longitude), values: ten years
/// of one-minute records. Checked before the axis is read.
pub const MAX_AXIS_LENGTH: u64 = 6_000_000;

/// A reading problem: the variable concerned, the reason and its kind.
#[derive(Debug)]
struct Problem {
    variable: Option<String>,
    reason: String,
    kind: ProblemKind,
}

/// What a [`Problem`] is, for the error it becomes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ProblemKind {
    /// The file or its conventions.
    File,
    /// This machine's memory limit, not the file, stops the read.
    Machine,
    /// The column holds no value at all (land, on a model's grid).
    NoValues,
}

/// A problem with variable `name`.
fn at_var(name: &str, reason: impl Into<String>) -> Problem {
    Problem { variable: Some(echo(name)), reason: reason.into(), kind: ProblemKind::File }
}

/// A problem with the file as a whole.
fn at_file(reason: impl Into<String>) -> Problem {
    Problem { variable: None, reason: reason.into(), kind: ProblemKind::File }
}

/// The error of a problem in the file named `name`.
fn located(name: &str, p: Problem) -> CurrentsError {
    let variable = p.variable.as_ref().map_or(String::new(), |v| format!(", variable `{v}`"));
    match p.kind {
        ProblemKind::Machine => {
            CurrentsError::Memory(format!("{}{variable}: {}", crate::input::path(name), p.reason))
        }
        ProblemKind::File => {
            CurrentsError::Netcdf { file: name.to_string(), variable: p.variable, reason: p.reason }
        }
        ProblemKind::NoValues => CurrentsError::NoValues {
            file: name.to_string(),
            variable: p.variable,
            reason: p.reason,
        },
    }
}

/// A text attribute of a variable, trimmed.
fn text_attr(var: &Variable, attr: &str) -> Option<String> {
    var.attribute(attr).and_then(AttrValue::text).map(|s| s.trim().to_string())
}

/// A global text attribute, trimmed.
fn global_text(source: &dyn Source, attr: &str) -> Option<String> {
    let a = source.global_attributes().iter().find(|a| a.name == attr)?;
    a.value.text().map(|s| s.trim().to_string())
}

/// Lowercase standard name of a variable.
fn standard_name(var: &Variable) -> Option<String> {
    text_attr(var, "standard_name").map(|s| s.to_ascii_lowercase())
}

/// The attributes of `var` worth reporting, as `name = value`.
fn reported_attrs(var: &Variable, names: &[&str]) -> Vec<String> {
    names
        .iter()
        .filter_map(|&n| {
            let value = match var.attribute(n)? {
                // Single precision as its shortest decimal (0.001, not 0.0010000000474974513).
                AttrValue::Floats(v) => v.iter().map(f32::to_string).collect::<Vec<_>>().join(" "),
                AttrValue::Text(s) => s.clone(),
                AttrValue::Numbers(v) => v.iter().map(|x| number(*x)).collect::<Vec<_>>().join(" "),
                AttrValue::Other => return None,
            };
            Some(format!("{n} = {}", echo(&value)))
        })
        .collect()
}

/// Reads the water column `options` names from the NetCDF file at `path`; `name` is the file
/// as messages show it.
pub(super) fn read(
    path: &Path,
    name: &str,
    options: &ReadOptions,
) -> Result<(Profiles, Provenance), CurrentsError> {
    read_source(&NetcdfFile::open(path)?, name, options)
}

/// Reads the water column `options` names from NetCDF `bytes` (a test's or a fuzzer's file);
/// `name` is the file as messages show it.
pub(super) fn read_bytes(
    bytes: &[u8],
    name: &str,
    options: &ReadOptions,
) -> Result<(Profiles, Provenance), CurrentsError> {
    read_source(&NetcdfFile::from_bytes(name, bytes)?, name, options)
}

/// Reads the water column `options` names from NetCDF `bytes` read into memory (a pipe's, a
/// FIFO's, stdin's), without copying them; `name` is the input as messages show it.
pub(super) fn read_vec(
    bytes: Vec<u8>,
    name: &str,
    options: &ReadOptions,
) -> Result<(Profiles, Provenance), CurrentsError> {
    read_source(&NetcdfFile::from_vec(name, bytes)?, name, options)
}

/// Reads the water column `options` names from `source` (`name` as messages show it): the
/// path of a file, and of the arrays a host hands over.
pub(super) fn read_source(
    source: &dyn Source,
    name: &str,
    options: &ReadOptions,
) -> Result<(Profiles, Provenance), CurrentsError> {
    read::read_column(source, options).map_err(|p| located(name, p))
}

/// The horizontal grid of a gridded NetCDF file as [`super::region::Region`] reads it: the
/// velocity's latitude and longitude axes, and its numbers of times and depths.
pub(super) struct GridAxes {
    /// The velocity variable (the first component), echoed.
    pub velocity: String,
    /// Latitudes, degrees north, as stored.
    pub lats_deg: Vec<f64>,
    /// Longitudes, degrees east, as stored.
    pub lons_deg: Vec<f64>,
    /// Times in the file.
    pub times: usize,
    /// Depths in the file.
    pub depths: usize,
}

/// Reads the latitude and longitude axes of the velocity of `source` (`name` as messages show
/// it): a source whose velocity has no latitude or longitude dimension holds one water column,
/// not a region, and is refused.
pub(super) fn grid_axes(source: &dyn Source, name: &str) -> Result<GridAxes, CurrentsError> {
    let read = || -> Result<GridAxes, Problem> {
        let vars = source.variables().map_err(|e| at_file(file::unreadable(&e)))?;
        let velocity = velocity::find_velocity(source, vars)?;
        let layout = layout::layout(vars, velocity.u)?;
        let dims: Vec<&str> = velocity.u.dimensions.iter().map(|d| d.name.as_str()).collect();
        let (Some(lat), Some(lon)) = (layout.lat, layout.lon) else {
            return Err(at_var(
                &velocity.u.name,
                format!(
                    "dimensions ({}): one water column, not a region; octcd sweep needs a \
                     (time, depth, latitude, longitude) field (plan and optimize read one column)",
                    echo(&dims.join(", "))
                ),
            ));
        };
        let (lats_deg, lons_deg) =
            (column::read_axis(source, lat)?, column::read_axis(source, lon)?);
        for (axis, values) in [(lat, &lats_deg), (lon, &lons_deg)] {
            if let Some(k) = values.iter().position(|x| !x.is_finite()) {
                return Err(at_var(&axis.name, format!("value {k} is missing or not finite")));
            }
        }
        Ok(GridAxes {
            velocity: echo(&velocity.u.name),
            lats_deg,
            lons_deg,
            times: layout.size(Axis::Time),
            depths: layout.size(Axis::Depth),
        })
    };
    read().map_err(|p| located(name, p))
}
