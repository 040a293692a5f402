//! The seabed a file gives (docs/cli.md, "The seabed from the file"): a variable of the sea
//! floor's depth at the water column read (CF `sea_floor_depth_below_sea_surface`, or one
//! named `bathymetry`, `sea_floor_depth`, `deptho` or `depth` that is not the depth axis), else
//! a global attribute of the water depth (an ADCP's `water_depth`). The session takes it as the
//! seabed when neither `--seabed` nor the scenario sets one.

use super::decode::Decoding;
use super::layout::{Axis, Layout};
use super::source::{Select, Source, Variable};
use super::{standard_name, text_attr};
use crate::currents::Seabed;
use crate::currents::cf;
use crate::input::echo;
use crate::model::MAX_OCEAN_DEPTH_M;

/// The names a seabed variable goes by besides its CF standard name.
const SEABED_NAMES: [&str; 5] = ["bathymetry", "sea_floor_depth", "deptho", "bathy", "depth"];

/// The global attributes that give the water depth at a mooring or an ADCP, m.
const WATER_DEPTH_ATTRIBUTES: [&str; 4] =
    ["water_depth", "sea_floor_depth", "sea_floor_depth_below_sea_surface", "bottom_depth"];

/// A depth read as the seabed's: positive, finite, no deeper than any ocean.
fn plausible(depth_m: f64) -> Option<f64> {
    (depth_m.is_finite() && depth_m > 0.0 && depth_m <= MAX_OCEAN_DEPTH_M).then_some(depth_m)
}

/// The seabed at the water column `(lat_i, lon_i)` of `velocity` (the module's
/// documentation), if the file gives one.
pub(super) fn find_seabed(
    source: &dyn Source,
    vars: &[Variable],
    velocity: &Variable,
    layout: &Layout<'_>,
    grid_point: (Option<u64>, Option<u64>),
) -> Option<Seabed> {
    // The velocity's horizontal dimensions, by name, and the column's index on each.
    let horizontal: Vec<(&str, u64)> = velocity
        .dimensions
        .iter()
        .zip(&layout.roles)
        .filter_map(|(d, role)| match role {
            Axis::Lat => Some((d.name.as_str(), grid_point.0.unwrap_or(0))),
            Axis::Lon => Some((d.name.as_str(), grid_point.1.unwrap_or(0))),
            _ => None,
        })
        .collect();
    let named = |v: &Variable| {
        standard_name(v).as_deref() == Some("sea_floor_depth_below_sea_surface")
            || SEABED_NAMES.contains(&v.name.to_ascii_lowercase().as_str())
    };
    let candidates = vars.iter().filter(|v| {
        named(v)
            && v.name != layout.depth.name
            && v.dimensions.iter().all(|d| d.size == 1 || horizontal.iter().any(|h| h.0 == d.name))
    });
    for var in candidates {
        let selection: Vec<Select> = var
            .dimensions
            .iter()
            .map(|d| Select::Index(horizontal.iter().find(|h| h.0 == d.name).map_or(0, |h| h.1)))
            .collect();
        let (Ok(mut values), Ok(decoding)) = (source.read_raw(var, &selection), Decoding::of(var))
        else {
            continue;
        };
        decoding.apply(&mut values);
        let Some(&value) = values.first() else { continue };
        let Ok((factor, _)) = cf::depth_factor(text_attr(var, "units").as_deref()) else {
            continue;
        };
        let up = text_attr(var, "positive").is_some_and(|p| p.eq_ignore_ascii_case("up"));
        if let Some(depth_m) = plausible(if up { -value } else { value } * factor) {
            return Some(Seabed { depth_m, source: format!("variable `{}`", echo(&var.name)) });
        }
    }
    source.global_attributes().iter().find_map(|a| {
        let name = a.name.to_ascii_lowercase();
        if !WATER_DEPTH_ATTRIBUTES.contains(&name.as_str()) {
            return None;
        }
        let depth_m = plausible(a.value.first_number()?)?;
        Some(Seabed { depth_m, source: format!("global attribute `{}`", echo(&a.name)) })
    })
}
