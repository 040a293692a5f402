//! The velocity's layout (docs/model.md §4, "Depth", "Gridded fields"): which of its dimensions
//! is time, depth, latitude, longitude or dolfyn's `dir`, told by CF `axis`, `standard_name`,
//! `units` and `positive` of the variable that describes each, else by the dimension's name.

use super::source::Variable;
use super::{Problem, at_var, standard_name, text_attr};
use crate::input::echo;

/// The role of one dimension of the velocity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Axis {
    Time,
    Depth,
    Lat,
    Lon,
    /// dolfyn's velocity component axis (E, N, U1, U2).
    Dir,
    /// A dimension of size 1 that is none of the above.
    Single,
}

/// The 1-D variable that describes dimension `dim`: its coordinate variable, else the one
/// variable over `dim` alone that has an axis, standard name or positive attribute (a
/// `depth(z)` on a `z` dimension).
fn axis_variable<'f>(vars: &'f [Variable], dim: &str) -> Option<&'f Variable> {
    let over = |v: &&Variable| v.dimensions.len() == 1 && v.dimensions[0].name == dim;
    vars.iter().filter(over).find(|v| v.name == dim).or_else(|| {
        vars.iter().filter(over).find(|v| {
            ["axis", "standard_name", "positive", "postive"]
                .iter()
                .any(|a| v.attribute(a).is_some())
        })
    })
}

/// The role of a dimension, from its describing variable (CF `axis`, `standard_name`, units)
/// or, without one, its name.
fn role_of(var: Option<&Variable>, dim: &str, size: u64) -> Option<Axis> {
    let lower = dim.to_ascii_lowercase();
    if let Some(v) = var {
        let axis = text_attr(v, "axis").map(|a| a.to_ascii_uppercase());
        let sn = standard_name(v).unwrap_or_default();
        let units = text_attr(v, "units").unwrap_or_default().to_ascii_lowercase();
        let vname = v.name.to_ascii_lowercase();
        if axis.as_deref() == Some("T") || sn == "time" || units.contains(" since ") {
            return Some(Axis::Time);
        }
        if axis.as_deref() == Some("Z")
            || ["depth", "height", "altitude", "height_above_sea_floor"].contains(&sn.as_str())
            || v.attribute("positive").is_some()
            || v.attribute("postive").is_some()
            || ["depth", "z", "lev", "level", "range"].contains(&vname.as_str())
        {
            return Some(Axis::Depth);
        }
        if axis.as_deref() == Some("Y") || sn == "latitude" || units.starts_with("degrees_n") {
            return Some(Axis::Lat);
        }
        if axis.as_deref() == Some("X") || sn == "longitude" || units.starts_with("degrees_e") {
            return Some(Axis::Lon);
        }
    }
    match lower.as_str() {
        "time" | "t" => Some(Axis::Time),
        "depth" | "z" | "lev" | "level" | "range" | "bin" | "bins" => Some(Axis::Depth),
        "lat" | "latitude" | "y" => Some(Axis::Lat),
        "lon" | "longitude" | "x" => Some(Axis::Lon),
        "dir" => Some(Axis::Dir),
        _ if size == 1 => Some(Axis::Single),
        _ => None,
    }
}

/// The velocity's dimensions with their roles and describing variables.
pub(super) struct Layout<'f> {
    pub(super) roles: Vec<Axis>,
    pub(super) sizes: Vec<u64>,
    pub(super) time: &'f Variable,
    pub(super) depth: &'f Variable,
    pub(super) lat: Option<&'f Variable>,
    pub(super) lon: Option<&'f Variable>,
}

impl Layout<'_> {
    /// The size of the dimension with `role` (1 if there is none).
    pub(super) fn size(&self, role: Axis) -> usize {
        self.roles.iter().position(|&r| r == role).map_or(1, |i| self.sizes[i] as usize)
    }
}

/// Tells the dimensions of `var` apart: one time, one depth, at most one latitude and one
/// longitude, dolfyn's `dir`, and dimensions of size 1.
pub(super) fn layout<'f>(vars: &'f [Variable], var: &Variable) -> Result<Layout<'f>, Problem> {
    let dims: Vec<String> = var.dimensions.iter().map(|d| d.name.clone()).collect();
    let wrong =
        |why: String| at_var(&var.name, format!("dimensions ({}): {why}", echo(&dims.join(", "))));
    let mut roles = Vec::new();
    let (mut time, mut depth, mut lat, mut lon) = (None, None, None, None);
    for d in &var.dimensions {
        let described = axis_variable(vars, &d.name);
        let role = role_of(described, &d.name, d.size).ok_or_else(|| {
            wrong(format!(
                "`{}` (size {}) is neither time, depth, latitude nor longitude",
                echo(&d.name),
                d.size
            ))
        })?;
        let slot = match role {
            Axis::Time => &mut time,
            Axis::Depth => &mut depth,
            Axis::Lat => &mut lat,
            Axis::Lon => &mut lon,
            Axis::Dir | Axis::Single => {
                roles.push(role);
                continue;
            }
        };
        if slot.is_some() {
            return Err(wrong(format!("two dimensions are {role:?} axes").to_lowercase()));
        }
        let Some(described) = described else {
            return Err(wrong(format!(
                "no coordinate variable gives the values of `{}`",
                echo(&d.name)
            )));
        };
        *slot = Some(described);
        roles.push(role);
    }
    let time = time.ok_or_else(|| wrong("none is time".into()))?;
    let depth = depth.ok_or_else(|| {
        wrong("none is depth: octcd needs a profile, speeds at several depths".into())
    })?;
    let sizes = var.dimensions.iter().map(|d| d.size).collect();
    Ok(Layout { roles, sizes, time, depth, lat, lon })
}
