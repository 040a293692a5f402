//! Finding the velocity (docs/model.md §4, "Velocity"): by CF standard name, then by the names
//! of HYCOM, CMEMS and plain files, then dolfyn's `vel` (earth coordinates only), then a speed
//! alone.

use super::source::{Source, Variable};
use super::{Problem, at_file, at_var, global_text, standard_name};
use crate::input::echo;

/// Why velocities in other than earth coordinates are refused.
pub(super) const BEAM_REASON: &str = "octcd needs earth (east, north) velocities, and beam or \
     instrument coordinates turn with the instrument; rotate the file to earth first (dolfyn: \
     rotate2(ds, 'earth'))";

/// Velocity standard names (CF), lowercase.
const EASTWARD: &str = "eastward_sea_water_velocity";
const NORTHWARD: &str = "northward_sea_water_velocity";
const SPEED: &str = "sea_water_speed";

/// Velocity component names by convention, when no standard name says: HYCOM, CMEMS, plain.
const KNOWN_COMPONENTS: [(&str, &str); 4] =
    [("water_u", "water_v"), ("uo", "vo"), ("u", "v"), ("U", "V")];

/// The velocity as found: two components or a speed, and how it is laid out.
pub(super) struct Velocity<'f> {
    /// The variables: (u, v) or (speed,), dolfyn's `vel` as u with its dir indices.
    pub(super) u: &'f Variable,
    pub(super) v: Option<&'f Variable>,
    /// dolfyn: the indices of E and N along `dir`.
    pub(super) dir: Option<(u64, u64)>,
}

/// The variables whose standard name is `wanted`.
fn by_standard_name<'f>(vars: &'f [Variable], wanted: &str) -> Vec<&'f Variable> {
    vars.iter().filter(|v| standard_name(v).as_deref() == Some(wanted)).collect()
}

/// The names of `vars`, listed and cut for a message.
fn listed(vars: &[Variable]) -> String {
    let names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
    echo(&names.join(", "))
}

/// Finds the velocity: by standard name, then by the known names, then dolfyn's `vel`.
pub(super) fn find_velocity<'f>(
    source: &dyn Source,
    vars: &'f [Variable],
) -> Result<Velocity<'f>, Problem> {
    let one = |wanted: &str| -> Result<Option<&'f Variable>, Problem> {
        let found = by_standard_name(vars, wanted);
        match found.as_slice() {
            [] => Ok(None),
            [one] => Ok(Some(one)),
            [a, b, ..] => Err(at_file(format!(
                "two variables have standard_name {wanted}: `{}` and `{}`; keep one",
                echo(&a.name),
                echo(&b.name)
            ))),
        }
    };
    let (east, north) = (one(EASTWARD)?, one(NORTHWARD)?);
    let find = |n: &str| vars.iter().find(|v| v.name == n);
    match (east, north) {
        (Some(u), Some(v)) => {
            // A pair by name that is not the standard names' pair is a second candidate.
            let other = KNOWN_COMPONENTS.iter().find_map(|&(un, vn)| match (find(un), find(vn)) {
                (Some(a), Some(b)) if (a.name.as_str(), b.name.as_str()) != (&u.name, &v.name) => {
                    Some((a, b))
                }
                _ => None,
            });
            if let Some((a, b)) = other {
                return Err(at_file(format!(
                    "two velocity candidates: `{}`/`{}` by standard_name ({EASTWARD}, \
                     {NORTHWARD}) and `{}`/`{}` by name; no flag picks one: keep one pair in \
                     the file (or rename the other)",
                    echo(&u.name),
                    echo(&v.name),
                    echo(&a.name),
                    echo(&b.name)
                )));
            }
            return Ok(Velocity { u, v: Some(v), dir: None });
        }
        (Some(u), None) | (None, Some(u)) => {
            let missing = if east.is_some() { NORTHWARD } else { EASTWARD };
            return Err(at_var(
                &u.name,
                format!("has no partner: no variable has standard_name {missing}"),
            ));
        }
        (None, None) => {}
    }
    for (un, vn) in KNOWN_COMPONENTS {
        match (find(un), find(vn)) {
            (Some(u), Some(v)) => return Ok(Velocity { u, v: Some(v), dir: None }),
            (Some(only), None) | (None, Some(only)) => {
                let partner = if only.name == un { vn } else { un };
                return Err(at_var(&only.name, format!("has no partner `{partner}`")));
            }
            (None, None) => {}
        }
    }
    if let Some(vel) = find("vel") {
        return dolfyn_velocity(source, vars, vel);
    }
    if let Some(speed) = one(SPEED)?.or_else(|| find("speed")) {
        return Ok(Velocity { u: speed, v: None, dir: None });
    }
    Err(at_file(format!(
        "no velocity variable: none has standard_name {EASTWARD}, {NORTHWARD} or {SPEED}, nor \
         a known name (water_u/water_v, uo/vo, u/v, vel); {}{}{}",
        match vars.is_empty() {
            true => "the file has no variables at its root".to_string(),
            false => format!("the variables are: {}", listed(vars)),
        },
        groups_hint(source),
        phony_hint(source, vars)
    )))
}

/// For NetCDF-4 whose data are in groups: the reader reads the root's variables only.
fn groups_hint(source: &dyn Source) -> String {
    let groups = source.groups();
    if groups.is_empty() {
        return String::new();
    }
    format!(
        "; its data are in groups, which octcd does not read: {} (write the group's variables \
         at the root, e.g. xarray's open_dataset(FILE, group=NAME).to_netcdf(NEW))",
        echo(&groups.join(", "))
    )
}

/// For HDF5 that was not written as NetCDF-4 (h5py's plain datasets): no dimension is
/// declared, and the reader names each variable's axes after their sizes (`dim_48`).
fn phony_hint(source: &dyn Source, vars: &[Variable]) -> &'static str {
    let has_variables = vars.iter().any(|v| !v.dimensions.is_empty());
    if source.undeclared_dimensions() && has_variables {
        " (the file declares no dimensions: HDF5 not written as NetCDF-4, e.g. by h5py; write \
         it with xarray or netCDF4)"
    } else {
        ""
    }
}

/// dolfyn's `vel(dir, range, time)`: earth coordinates only, E and N along `dir`.
fn dolfyn_velocity<'f>(
    source: &dyn Source,
    vars: &'f [Variable],
    vel: &'f Variable,
) -> Result<Velocity<'f>, Problem> {
    let coord_sys = global_text(source, "coord_sys").unwrap_or_default();
    if !coord_sys.eq_ignore_ascii_case("earth") {
        let shown = if coord_sys.is_empty() { "missing".to_string() } else { echo(&coord_sys) };
        return Err(at_var("vel", format!("coord_sys is {shown}: {BEAM_REASON}")));
    }
    let Some(dir_dim) = vel.dimensions.iter().find(|d| d.name == "dir") else {
        return Err(at_var("vel", "has no `dir` dimension (dolfyn's E, N, U1, U2)"));
    };
    if dir_dim.size > 16 {
        return Err(at_var("vel", format!("its `dir` dimension has {} entries", dir_dim.size)));
    }
    let names = match vars.iter().find(|v| v.name == "dir") {
        Some(dir) if dir.elements().is_none_or(|n| n > 16) => {
            return Err(at_var("dir", "more than 16 entries: not dolfyn's E, N, U1, U2"));
        }
        Some(dir) => source.read_strings(dir).map_err(|e| at_var("dir", e))?,
        None => return Err(at_var("vel", "has no `dir` variable naming its components")),
    };
    let index = |want: &str| names.iter().position(|n| n.trim().eq_ignore_ascii_case(want));
    match (index("E"), index("N")) {
        (Some(e), Some(n)) => Ok(Velocity { u: vel, v: None, dir: Some((e as u64, n as u64)) }),
        _ => Err(at_var(
            "dir",
            format!(
                "names {}, not E and N: the velocities are not in earth coordinates",
                echo(&names.join(", "))
            ),
        )),
    }
}
