//! The NetCDF reader (docs/model.md §4 "NetCDF and the CF conventions", docs/cli.md "Current
//! data"): NetCDF-3 (CDF-1, CDF-2, CDF-5) and NetCDF-4 (HDF5) through the pure-Rust
//! `netcdf-reader` crate, with the CF conventions of [`super::cf`].
//!
//! One water column is read, never the whole file: the velocity's dimensions are told apart
//! (time, depth, latitude, longitude, dolfyn's `dir`), checked against [`MAX_CELLS`] and
//! [`MAX_AXIS_LENGTH`], and only the column's hyperslab is read. The packing is undone and
//! `_FillValue`/`missing_value`/`valid_*` are masked on the raw values by the crate; units, QC
//! flags, the depth's direction and the time's epoch and calendar are applied here. The result
//! is [`Profiles`] (NaN where a value is missing), which [`crate::field::regularize`] puts
//! on the planning step.

use std::path::Path;

use netcdf_reader::{NcFile, NcFormat, NcOpenOptions, NcSliceInfo, NcSliceInfoElem, NcVariable};

use super::cf::{self, Positive};
use super::{CurrentsError, Provenance, ReadOptions, Site, SitePick, UsedVariable};
use crate::field::{Clock, MAX_CELLS, Profiles, time_label};
use crate::input::{echo, number};

/// Longest 1-D coordinate axis read (time, depth, latitude or longitude), values: ten years
/// of one-minute records. Checked before the axis is read.
pub const MAX_AXIS_LENGTH: u64 = 6_000_000;

/// Chunk cache of NetCDF-4 files, bytes: a column is read once, so the cache only has to hold
/// the chunk being decoded; the crate's 64 MiB default would be most of the memory used.
const CHUNK_CACHE_BYTES: usize = 4 << 20;

/// Mean radius of the Earth, km (IUGG), for the distance to the grid point.
const EARTH_RADIUS_KM: f64 = 6371.0088;

/// Why velocities in other than earth coordinates are refused.
const BEAM_REASON: &str = "octcd needs earth (east, north) velocities, and beam or instrument \
     coordinates turn with the instrument; rotate the file to earth first (dolfyn: \
     rotate2(ds, 'earth'))";

/// Velocity standard names (CF), lowercase.
const EASTWARD: &str = "eastward_sea_water_velocity";
const NORTHWARD: &str = "northward_sea_water_velocity";
const SPEED: &str = "sea_water_speed";

/// Velocity component names by convention, when no standard name says: HYCOM, CMEMS, plain.
const KNOWN_COMPONENTS: [(&str, &str); 4] =
    [("water_u", "water_v"), ("uo", "vo"), ("u", "v"), ("U", "V")];

/// A reading problem: the variable concerned, the reason and its kind.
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

/// The crate's error, one line, cut.
fn crate_error(e: &netcdf_reader::Error) -> String {
    echo(&crate::input::clean_message(&e.to_string()))
}

/// Reads the water column `options` names from the NetCDF file at `path`; `name` is the file
/// as messages show it.
pub(super) fn read(
    path: &Path,
    name: &str,
    options: &ReadOptions,
) -> Result<(Profiles, Provenance), CurrentsError> {
    read_column(path, options).map_err(|p| located(name, p))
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

/// A string attribute of a variable, trimmed.
fn text_attr(var: &NcVariable, attr: &str) -> Option<String> {
    var.attribute(attr).and_then(|a| a.value.as_string()).map(|s| s.trim().to_string())
}

/// A global string attribute, trimmed.
fn global_text(file: &NcFile, attr: &str) -> Option<String> {
    let attrs = file.global_attributes().ok()?;
    let a = attrs.iter().find(|a| a.name == attr)?;
    a.value.as_string().map(|s| s.trim().to_string())
}

/// The format in words.
fn format_name(format: NcFormat) -> &'static str {
    match format {
        NcFormat::Classic => "NetCDF-3 classic (CDF-1)",
        NcFormat::Offset64 => "NetCDF-3 64-bit offset (CDF-2)",
        NcFormat::Cdf5 => "NetCDF-3 64-bit data (CDF-5)",
        NcFormat::Nc4 => "NetCDF-4 (HDF5)",
        NcFormat::Nc4Classic => "NetCDF-4 classic model (HDF5)",
    }
}

/// The role of one dimension of the velocity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Axis {
    Time,
    Depth,
    Lat,
    Lon,
    /// dolfyn's velocity component axis (E, N, U1, U2).
    Dir,
    /// A dimension of size 1 that is none of the above.
    Single,
}

/// The velocity as found: two components or a speed, and how it is laid out.
struct Velocity<'f> {
    /// The variables: (u, v) or (speed,), dolfyn's `vel` as u with its dir indices.
    u: &'f NcVariable,
    v: Option<&'f NcVariable>,
    /// dolfyn: the indices of E and N along `dir`.
    dir: Option<(u64, u64)>,
}

/// Lowercase standard name of a variable.
fn standard_name(var: &NcVariable) -> Option<String> {
    text_attr(var, "standard_name").map(|s| s.to_ascii_lowercase())
}

/// The variables whose standard name is `wanted`.
fn by_standard_name<'f>(vars: &'f [NcVariable], wanted: &str) -> Vec<&'f NcVariable> {
    vars.iter().filter(|v| standard_name(v).as_deref() == Some(wanted)).collect()
}

/// The names of `vars`, listed and cut for a message.
fn listed(vars: &[NcVariable]) -> String {
    let names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
    echo(&names.join(", "))
}

/// Finds the velocity: by standard name, then by the known names, then dolfyn's `vel`.
fn find_velocity<'f>(file: &NcFile, vars: &'f [NcVariable]) -> Result<Velocity<'f>, Problem> {
    let one = |wanted: &str| -> Result<Option<&'f NcVariable>, Problem> {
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
    match (east, north) {
        (Some(u), Some(v)) => return Ok(Velocity { u, v: Some(v), dir: None }),
        (Some(u), None) | (None, Some(u)) => {
            let missing = if east.is_some() { NORTHWARD } else { EASTWARD };
            return Err(at_var(
                &u.name,
                format!("has no partner: no variable has standard_name {missing}"),
            ));
        }
        (None, None) => {}
    }
    let find = |n: &str| vars.iter().find(|v| v.name == n);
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
        return dolfyn_velocity(file, vars, vel);
    }
    if let Some(speed) = one(SPEED)?.or_else(|| find("speed")) {
        return Ok(Velocity { u: speed, v: None, dir: None });
    }
    Err(at_file(format!(
        "no velocity variable: none has standard_name {EASTWARD}, {NORTHWARD} or {SPEED}, nor \
         a known name (water_u/water_v, uo/vo, u/v, vel); the variables are: {}{}",
        listed(vars),
        phony_hint(file)
    )))
}

/// For HDF5 that was not written as NetCDF-4 (h5py's plain datasets): no dimension is
/// declared, and the reader names each variable's axes after their sizes (`dim_48`).
fn phony_hint(file: &NcFile) -> &'static str {
    let no_dimensions = file.dimensions().is_ok_and(|dims| dims.is_empty());
    let has_variables =
        file.variables().is_ok_and(|vars| vars.iter().any(|v| !v.dimensions.is_empty()));
    if file.format() == NcFormat::Nc4 && no_dimensions && has_variables {
        " (the file declares no dimensions: HDF5 not written as NetCDF-4, e.g. by h5py; write \
         it with xarray or netCDF4)"
    } else {
        ""
    }
}

/// dolfyn's `vel(dir, range, time)`: earth coordinates only, E and N along `dir`.
fn dolfyn_velocity<'f>(
    file: &NcFile,
    vars: &'f [NcVariable],
    vel: &'f NcVariable,
) -> Result<Velocity<'f>, Problem> {
    let coord_sys = global_text(file, "coord_sys").unwrap_or_default();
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
        Some(dir) if !dir.num_elements().is_ok_and(|n| n <= 16) => {
            return Err(at_var("dir", "more than 16 entries: not dolfyn's E, N, U1, U2"));
        }
        Some(_) => {
            file.read_variable_as_strings("dir").map_err(|e| at_var("dir", crate_error(&e)))?
        }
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

/// The 1-D variable that describes dimension `dim`: its coordinate variable, else the one
/// variable over `dim` alone that has an axis, standard name or positive attribute (a
/// `depth(z)` on a `z` dimension).
fn axis_variable<'f>(vars: &'f [NcVariable], dim: &str) -> Option<&'f NcVariable> {
    let over = |v: &&NcVariable| v.dimensions.len() == 1 && v.dimensions[0].name == dim;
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
fn role_of(var: Option<&NcVariable>, dim: &str, size: u64) -> Option<Axis> {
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
struct Layout<'f> {
    roles: Vec<Axis>,
    sizes: Vec<u64>,
    time: &'f NcVariable,
    depth: &'f NcVariable,
    lat: Option<&'f NcVariable>,
    lon: Option<&'f NcVariable>,
}

/// Tells the dimensions of `var` apart: one time, one depth, at most one latitude and one
/// longitude, dolfyn's `dir`, and dimensions of size 1.
fn layout<'f>(vars: &'f [NcVariable], var: &NcVariable) -> Result<Layout<'f>, Problem> {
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

/// Reads a 1-D axis variable, unpacked and masked, after checking its length.
fn read_axis(file: &NcFile, var: &NcVariable) -> Result<Vec<f64>, Problem> {
    let n = var.dimensions.first().map_or(1, |d| d.size);
    if n > MAX_AXIS_LENGTH {
        return Err(at_var(
            &var.name,
            format!("{n} values, more than the limit of {MAX_AXIS_LENGTH} for one axis"),
        ));
    }
    let data = file
        .read_variable_unpacked_masked(&var.name)
        .map_err(|e| at_var(&var.name, crate_error(&e)))?;
    // Single precision values as their shortest decimal (0.494025, not 0.49402499198913574):
    // that is the value the file's writer meant.
    let single =
        var.dtype == netcdf_reader::NcType::Float && var.attribute("scale_factor").is_none();
    Ok(data
        .iter()
        .map(|&x| if single { (x as f32).to_string().parse().unwrap_or(x) } else { x })
        .collect())
}

/// Great-circle distance, km.
fn haversine_km(a: Site, b: Site) -> f64 {
    let (la1, la2) = (a.lat_deg.to_radians(), b.lat_deg.to_radians());
    let dlat = la2 - la1;
    let dlon = (b.lon_deg - a.lon_deg).to_radians();
    let h = (dlat / 2.0).sin().powi(2) + la1.cos() * la2.cos() * (dlon / 2.0).sin().powi(2);
    2.0 * EARTH_RADIUS_KM * h.sqrt().min(1.0).asin()
}

/// Longitude difference folded into [−180, 180).
fn lon_diff(a: f64, b: f64) -> f64 {
    (a - b + 540.0).rem_euclid(360.0) - 180.0
}

/// The index nearest `want` on an axis, and whether `want` lies within the axis's extent
/// (half a spacing past its ends); `lon` folds differences by 360°.
fn nearest(values: &[f64], want: f64, lon: bool) -> Option<(usize, bool)> {
    let diff = |x: f64| if lon { lon_diff(x, want).abs() } else { (x - want).abs() };
    let (i, d) = values
        .iter()
        .enumerate()
        .filter(|(_, x)| x.is_finite())
        .map(|(i, &x)| (i, diff(x)))
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    let spacing = if values.len() > 1 {
        values
            .windows(2)
            .map(|w| if lon { lon_diff(w[1], w[0]).abs() } else { (w[1] - w[0]).abs() })
            .fold(0.0, f64::max)
    } else {
        0.0
    };
    Some((i, d <= 0.5 * spacing + 1e-9))
}

/// The latitude and longitude indices of the column read (if the velocity has those
/// dimensions), and the grid point picked for a site.
type GridPoint = (Option<u64>, Option<u64>, Option<SitePick>);

/// Picks the grid point of `site` on the latitude and longitude axes.
fn pick_site(file: &NcFile, layout: &Layout<'_>, site: Option<Site>) -> Result<GridPoint, Problem> {
    let size =
        |axis: Axis| layout.roles.iter().position(|&r| r == axis).map_or(1, |i| layout.sizes[i]);
    let columns = size(Axis::Lat).saturating_mul(size(Axis::Lon));
    let (lat_var, lon_var) = (layout.lat, layout.lon);
    let Some(site) = site else {
        if columns > 1 {
            return Err(at_file(format!(
                "a grid of {} × {} water columns: choose one with --site LAT,LON",
                size(Axis::Lat),
                size(Axis::Lon)
            )));
        }
        return Ok((lat_var.map(|_| 0), lon_var.map(|_| 0), None));
    };
    let scalar = |names: &[&str]| -> Option<f64> {
        let vars = file.variables().ok()?;
        let v =
            vars.iter().find(|v| v.dimensions.len() <= 1 && names.contains(&v.name.as_str()))?;
        file.read_variable_unpacked(&v.name).ok()?.iter().copied().next()
    };
    let (lats, lons) = match (lat_var, lon_var) {
        (Some(a), Some(o)) => (read_axis(file, a)?, read_axis(file, o)?),
        _ => match (scalar(&["lat", "latitude"]), scalar(&["lon", "longitude"])) {
            (Some(a), Some(o)) => (vec![a], vec![o]),
            _ => {
                return Err(at_file(
                    "--site: the file has no latitude and longitude to match the site with; \
                     leave --site out for a single water column",
                ));
            }
        },
    };
    let (Some((i, lat_inside)), Some((j, lon_inside))) =
        (nearest(&lats, site.lat_deg, false), nearest(&lons, site.lon_deg, true))
    else {
        return Err(at_file("--site: the latitude or longitude axis has no finite value"));
    };
    let grid = Site { lat_deg: lats[i], lon_deg: lons[j] };
    let gridded = lats.len() > 1 || lons.len() > 1;
    if gridded && !(lat_inside && lon_inside) {
        let extent = |v: &[f64]| {
            let (lo, hi) = v
                .iter()
                .filter(|x| x.is_finite())
                .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
            format!("{} to {}", number(lo), number(hi))
        };
        return Err(at_file(format!(
            "--site {},{} is outside the grid (latitude {}, longitude {})",
            number(site.lat_deg),
            number(site.lon_deg),
            extent(&lats),
            extent(&lons)
        )));
    }
    let pick = SitePick { requested: site, grid, distance_km: haversine_km(site, grid) };
    Ok((lat_var.map(|_| i as u64), lon_var.map(|_| j as u64), Some(pick)))
}

/// How the depth axis counts: its `positive` attribute (or the misspelt `postive`), else the
/// global `geospatial_vertical_positive`, else its standard name; with a note of which.
fn positive_of(file: &NcFile, depth: &NcVariable) -> Result<(Positive, String), Problem> {
    let from = |value: String, source: String| {
        cf::positive(&value)
            .map(|p| (p, format!("{source} = {}", echo(&value))))
            .map_err(|e| at_var(&depth.name, e.to_string()))
    };
    if let Some(p) = text_attr(depth, "positive") {
        return from(p, format!("{}:positive", depth.name));
    }
    if let Some(p) = text_attr(depth, "postive") {
        return from(p, format!("{}:postive (sic)", depth.name));
    }
    if let Some(p) = global_text(file, "geospatial_vertical_positive") {
        return from(p, "geospatial_vertical_positive".into());
    }
    match standard_name(depth).as_deref() {
        Some("height" | "altitude") => {
            Ok((Positive::Up, format!("{}: standard_name height", depth.name)))
        }
        _ => Ok((
            Positive::Down,
            format!("{}: no positive attribute, depth positive down assumed", depth.name),
        )),
    }
}

/// The indices of the column read along the dimensions that are not time or depth.
#[derive(Debug, Clone, Copy)]
struct Pick {
    lat: u64,
    lon: u64,
    /// dolfyn's component along `dir`.
    dir: u64,
}

impl Pick {
    /// The index along a dimension of role `axis`.
    fn index(&self, axis: Axis) -> u64 {
        match axis {
            Axis::Lat => self.lat,
            Axis::Lon => self.lon,
            Axis::Dir => self.dir,
            _ => 0,
        }
    }
}

/// Times read at once, in cells (times × depths): the column is read in blocks of 128 kB of
/// f64, so that what is held besides the speeds stays small.
const BLOCK_CELLS: u64 = 1 << 14;

/// Reads times `times` of the variable's column at `pick`: the values as `[time][depth]`,
/// unpacked and masked, or as stored when `raw` (flags are compared as stored).
fn read_column_values(
    file: &NcFile,
    var: &NcVariable,
    layout: &Layout<'_>,
    pick: Pick,
    raw: bool,
    times: std::ops::Range<u64>,
) -> Result<Vec<f64>, Problem> {
    let selections = layout
        .roles
        .iter()
        .map(|&r| match r {
            Axis::Time => NcSliceInfoElem::Slice { start: times.start, end: times.end, step: 1 },
            Axis::Depth => NcSliceInfoElem::Slice { start: 0, end: u64::MAX, step: 1 },
            other => NcSliceInfoElem::Index(pick.index(other)),
        })
        .collect();
    let slice = NcSliceInfo { selections };
    let data = match raw {
        true => file.read_variable_slice_as_f64(&var.name, &slice),
        false => file.read_variable_slice_unpacked_masked(&var.name, &slice),
    }
    .map_err(|e| at_var(&var.name, crate_error(&e)))?;
    // The array's own storage when it is in order (no copy), else its values in order.
    let flat: Vec<f64> = match data.is_standard_layout() {
        true => data.into_raw_vec_and_offset().0,
        false => data.iter().copied().collect(),
    };
    let (nz, nt) = (layout_size(layout, Axis::Depth), (times.end - times.start) as usize);
    if Some(flat.len()) != nz.checked_mul(nt) {
        return Err(at_var(
            &var.name,
            format!("the column read has {} values, not {nt} times × {nz} depths", flat.len()),
        ));
    }
    // The remaining axes, in the variable's order, are time and depth.
    let time_first =
        layout.roles.iter().find(|r| matches!(r, Axis::Time | Axis::Depth)) == Some(&Axis::Time);
    if time_first {
        return Ok(flat);
    }
    let mut out = vec![f64::NAN; flat.len()];
    for z in 0..nz {
        for t in 0..nt {
            if let (Some(o), Some(&v)) = (out.get_mut(t * nz + z), flat.get(z * nt + t)) {
                *o = v;
            }
        }
    }
    Ok(out)
}

/// The size of the dimension with `role`.
fn layout_size(layout: &Layout<'_>, role: Axis) -> usize {
    layout.roles.iter().position(|&r| r == role).map_or(1, |i| layout.sizes[i] as usize)
}

/// The QC flags of a component: the flag variable, the values kept, the values masked so far.
struct Flags<'f> {
    var: &'f NcVariable,
    keep: Vec<f64>,
    masked: usize,
    /// The meanings kept, for the note.
    kept_meanings: String,
}

/// The QC flags of `var` (its `ancillary_variables` with `flag_values` and `flag_meanings`)
/// under `choice`: `None` when it has none, or when they are ignored (then with a note).
fn find_flags<'f>(
    vars: &'f [NcVariable],
    var: &NcVariable,
    choice: &cf::QcChoice,
    provenance: &mut Provenance,
) -> Result<Option<Flags<'f>>, Problem> {
    let Some(list) = text_attr(var, "ancillary_variables") else { return Ok(None) };
    let flags = list
        .split_whitespace()
        .filter_map(|n| vars.iter().find(|v| v.name == n))
        .find(|v| v.attribute("flag_values").is_some() || v.attribute("flag_masks").is_some());
    let Some(flags) = flags else { return Ok(None) };
    let role = format!("flags of {}", var.name);
    if matches!(choice, cf::QcChoice::All) {
        let used = UsedVariable { role, name: flags.name.clone(), attributes: vec![] };
        provenance.variables.push(used);
        provenance.conventions.push(format!("{}: flags ignored (--qc all)", flags.name));
        return Ok(None);
    }
    let flag_values = flags.attribute("flag_values").and_then(|a| a.value.as_f64_vec());
    let meanings = text_attr(flags, "flag_meanings");
    let (Some(flag_values), Some(meanings)) = (flag_values, meanings) else {
        return Err(at_var(
            &flags.name,
            "has flag_masks or lacks flag_meanings: octcd reads flag_values with flag_meanings; \
             use --qc all to ignore the flags",
        ));
    };
    let keep = cf::good_flag_values(&flag_values, &meanings, choice)
        .map_err(|e| at_var(&flags.name, e.to_string()))?;
    let Some(keep) = keep else { return Ok(None) };
    if flags
        .dimensions
        .iter()
        .map(|d| (&d.name, d.size))
        .ne(var.dimensions.iter().map(|d| (&d.name, d.size)))
    {
        return Err(at_var(
            &flags.name,
            format!("its dimensions differ from those of `{}`", echo(&var.name)),
        ));
    }
    let kept_meanings: Vec<&str> = meanings
        .split_whitespace()
        .zip(&flag_values)
        .filter(|(_, f)| keep.contains(f))
        .map(|(m, _)| m)
        .collect();
    provenance.variables.push(UsedVariable {
        role,
        name: flags.name.clone(),
        attributes: vec![format!("flag_meanings = {}", echo(&meanings))],
    });
    Ok(Some(Flags { var: flags, keep, masked: 0, kept_meanings: echo(&kept_meanings.join(", ")) }))
}

/// One velocity component (or the speed) as it is read: the variable, where, its unit's factor
/// and its flags.
struct Component<'f> {
    var: &'f NcVariable,
    pick: Pick,
    factor: f64,
    flags: Option<Flags<'f>>,
}

impl Component<'_> {
    /// Times `times` of the component, in m/s, flagged values masked.
    fn read(
        &mut self,
        file: &NcFile,
        layout: &Layout<'_>,
        times: std::ops::Range<u64>,
    ) -> Result<Vec<f64>, Problem> {
        let mut values =
            read_column_values(file, self.var, layout, self.pick, false, times.clone())?;
        if self.factor != 1.0 {
            values.iter_mut().for_each(|v| *v *= self.factor);
        }
        if let Some(flags) = &mut self.flags {
            let raw = read_column_values(file, flags.var, layout, self.pick, true, times)?;
            for (v, f) in values.iter_mut().zip(&raw) {
                if !v.is_nan() && !flags.keep.contains(f) {
                    *v = f64::NAN;
                    flags.masked += 1;
                }
            }
        }
        Ok(values)
    }

    /// The note of the values the flags masked, once the column is read.
    fn flags_note(&self) -> Option<String> {
        self.flags.as_ref().map(|f| {
            format!(
                "{}: kept flags {}; {} values of {} flagged otherwise masked",
                f.var.name, f.kept_meanings, f.masked, self.var.name
            )
        })
    }
}

/// The attributes of `var` worth reporting, as `name = value`.
fn reported_attrs(var: &NcVariable, names: &[&str]) -> Vec<String> {
    names
        .iter()
        .filter_map(|&n| {
            let a = var.attribute(n)?;
            let value = match &a.value {
                // Single precision as its shortest decimal (0.001, not 0.0010000000474974513).
                netcdf_reader::NcAttrValue::Floats(v) => {
                    v.iter().map(f32::to_string).collect::<Vec<_>>().join(" ")
                }
                other => other.as_string().or_else(|| {
                    other
                        .as_f64_vec()
                        .map(|v| v.iter().map(|x| number(*x)).collect::<Vec<_>>().join(" "))
                })?,
            };
            Some(format!("{n} = {}", echo(&value)))
        })
        .collect()
}

/// The options files are opened with.
fn open_options() -> NcOpenOptions {
    NcOpenOptions { chunk_cache_bytes: CHUNK_CACHE_BYTES, ..NcOpenOptions::default() }
}

/// The error of a file that does not open.
fn unopened(e: &netcdf_reader::Error) -> Problem {
    at_file(format!("cannot be read as NetCDF (a truncated or damaged file?): {}", crate_error(e)))
}

/// Reads the water column `options` names from NetCDF `bytes` (a test's or a fuzzer's file);
/// `name` is the file as messages show it.
pub(super) fn read_bytes(
    bytes: &[u8],
    name: &str,
    options: &ReadOptions,
) -> Result<(Profiles, Provenance), CurrentsError> {
    NcFile::from_bytes_with_options(bytes, open_options())
        .map_err(|e| unopened(&e))
        .and_then(|file| read_open(&file, options))
        .map_err(|p| located(name, p))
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

/// Opens the NetCDF file at `path` (`name` as messages show it) once, for
/// [`super::region::Region`] to read its columns from on every thread.
pub(super) fn open(path: &Path, name: &str) -> Result<NcFile, CurrentsError> {
    NcFile::open_with_options(path, open_options()).map_err(|e| located(name, unopened(&e)))
}

/// Reads the water column `options` names from the open `file` (`name` as messages show it):
/// [`read`]'s path, without opening the file again.
pub(super) fn read_from(
    file: &NcFile,
    name: &str,
    options: &ReadOptions,
) -> Result<(Profiles, Provenance), CurrentsError> {
    read_open(file, options).map_err(|p| located(name, p))
}

/// Reads the latitude and longitude axes of the velocity of the open `file` (`name` as
/// messages show it): a file whose velocity has no latitude or longitude dimension holds one
/// water column, not a region, and is refused.
pub(super) fn grid_axes(file: &NcFile, name: &str) -> Result<GridAxes, CurrentsError> {
    let read = || -> Result<GridAxes, Problem> {
        let vars = file.variables().map_err(|e| unopened(&e))?;
        let velocity = find_velocity(file, vars)?;
        let layout = layout(vars, velocity.u)?;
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
        let (lats_deg, lons_deg) = (read_axis(file, lat)?, read_axis(file, lon)?);
        for (axis, values) in [(lat, &lats_deg), (lon, &lons_deg)] {
            if let Some(k) = values.iter().position(|x| !x.is_finite()) {
                return Err(at_var(&axis.name, format!("value {k} is missing or not finite")));
            }
        }
        Ok(GridAxes {
            velocity: echo(&velocity.u.name),
            lats_deg,
            lons_deg,
            times: layout_size(&layout, Axis::Time),
            depths: layout_size(&layout, Axis::Depth),
        })
    };
    read().map_err(|p| located(name, p))
}

/// The whole read of the file at `path`, problems unlocated.
fn read_column(path: &Path, options: &ReadOptions) -> Result<(Profiles, Provenance), Problem> {
    let file = NcFile::open_with_options(path, open_options()).map_err(|e| unopened(&e))?;
    read_open(&file, options)
}

/// The whole read of an open file, problems unlocated.
fn read_open<'f>(
    file: &'f NcFile,
    options: &ReadOptions,
) -> Result<(Profiles, Provenance), Problem> {
    let vars = match file.variables() {
        Ok(vars) => vars,
        Err(e) => {
            // A dolfyn file in beam coordinates is refused for that, even when its variables
            // cannot be listed.
            if let Some(sys) =
                global_text(file, "coord_sys").filter(|s| !s.eq_ignore_ascii_case("earth"))
            {
                return Err(at_file(format!("coord_sys = {}: {BEAM_REASON}", echo(&sys))));
            }
            return Err(unopened(&e));
        }
    };
    let velocity = find_velocity(file, vars)?;
    let layout = layout(vars, velocity.u)?;
    if let Some(v) = velocity.v {
        let shape_u: Vec<(&str, u64)> =
            velocity.u.dimensions.iter().map(|d| (d.name.as_str(), d.size)).collect();
        let shape_v: Vec<(&str, u64)> =
            v.dimensions.iter().map(|d| (d.name.as_str(), d.size)).collect();
        if shape_u != shape_v {
            return Err(at_var(
                &v.name,
                format!("its dimensions differ from those of `{}`", echo(&velocity.u.name)),
            ));
        }
    }
    let (nt, nz) =
        (layout_size(&layout, Axis::Time) as u64, layout_size(&layout, Axis::Depth) as u64);
    for axis in [layout.time, layout.depth] {
        let n = axis.dimensions.first().map_or(1, |d| d.size);
        if n > MAX_AXIS_LENGTH {
            return Err(at_var(
                &axis.name,
                format!("{n} values, more than the limit of {MAX_AXIS_LENGTH} for one axis"),
            ));
        }
    }
    if nt.saturating_mul(nz) > MAX_CELLS as u64 {
        return Err(at_var(
            &velocity.u.name,
            format!(
                "{nt} times × {nz} depths, more than the limit of {MAX_CELLS} cells of one water column"
            ),
        ));
    }
    // The column's speeds, held twice (the profiles, then the field), a block of each
    // component and the chunk cache, besides the mapped file.
    let column_bytes = nt.saturating_mul(nz).saturating_mul(8 * 2);
    crate::limits::fits_address_space(column_bytes.saturating_add(CHUNK_CACHE_BYTES as u64))
        .map_err(|m| Problem {
            kind: ProblemKind::Machine,
            ..at_var(&velocity.u.name, format!("reading {nt} times × {nz} depths {m}"))
        })?;
    let (lat_i, lon_i, site) = pick_site(file, &layout, options.site)?;
    let mut provenance = Provenance {
        format: format_name(file.format()).to_string(),
        site,
        ..Provenance::default()
    };

    // Time.
    let units = text_attr(layout.time, "units")
        .ok_or_else(|| at_var(&layout.time.name, "has no units (`<unit> since <epoch>`)"))?;
    let calendar = text_attr(layout.time, "calendar");
    let time_units = cf::parse_time_units(&units, calendar.as_deref())
        .map_err(|e| at_var(&layout.time.name, e.to_string()))?;
    let raw_times = read_axis(file, layout.time)?;
    if raw_times.len() as u64 != nt {
        return Err(at_var(
            &layout.time.name,
            format!("{} values for {nt} times", raw_times.len()),
        ));
    }
    if let Some(k) = raw_times.iter().position(|t| !t.is_finite()) {
        return Err(at_var(
            &layout.time.name,
            format!("time {k} is missing or not a finite number"),
        ));
    }
    let times_h: Vec<f64> = raw_times.iter().map(|&t| time_units.unix_hours(t)).collect();
    // Ten thousand years either side of 1970: past it a time is not a date of any record.
    if let Some(k) = times_h.iter().position(|t| !t.is_finite() || t.abs() > 8.8e7) {
        return Err(at_var(
            &layout.time.name,
            format!(
                "time {k} ({} {}) is not a date within 10 000 years of 1970",
                number(raw_times[k]),
                echo(&units)
            ),
        ));
    }
    provenance.variables.push(UsedVariable {
        role: "time".into(),
        name: layout.time.name.clone(),
        attributes: reported_attrs(layout.time, &["units", "calendar"]),
    });
    provenance.conventions.push(format!(
        "{}: CF time `{}`{}",
        layout.time.name,
        echo(&units),
        calendar.as_deref().map_or(String::new(), |c| format!(", calendar {}", echo(c)))
    ));

    // The velocity's column, read in blocks of times; the speed is made as they come.
    let dolfyn = velocity.dir.is_some();
    let choice = match &options.qc {
        Some(spec) => cf::parse_qc(spec).map_err(|e| at_file(format!("--qc: {e}")))?,
        None => cf::QcChoice::Default,
    };
    let pick = Pick { lat: lat_i.unwrap_or(0), lon: lon_i.unwrap_or(0), dir: 0 };
    let mut component =
        |var: &'f NcVariable, dir: u64, role: &str| -> Result<Component<'f>, Problem> {
            let (factor, note) = cf::velocity_factor(text_attr(var, "units").as_deref())
                .map_err(|e| at_var(&var.name, e.to_string()))?;
            if factor != 1.0 {
                provenance.conventions.push(format!(
                    "{}: converted to m/s (× {})",
                    var.name,
                    number(factor)
                ));
            }
            if let Some(note) = note {
                provenance.conventions.push(format!("{}: {note}", var.name));
            }
            let flags = find_flags(vars, var, &choice, &mut provenance)?;
            if !dolfyn || role == "u (E)" {
                provenance.variables.push(UsedVariable {
                    role: role.into(),
                    name: var.name.clone(),
                    attributes: reported_attrs(
                        var,
                        &[
                            "standard_name",
                            "units",
                            "scale_factor",
                            "add_offset",
                            "_FillValue",
                            "missing_value",
                            "valid_min",
                            "valid_max",
                            "valid_range",
                        ],
                    ),
                });
            }
            Ok(Component { var, pick: Pick { dir, ..pick }, factor, flags })
        };
    let (mut first, mut second) = match (velocity.v, velocity.dir) {
        (_, Some((e, n))) => {
            (component(velocity.u, e, "u (E)")?, Some(component(velocity.u, n, "v (N)")?))
        }
        (Some(v), None) => (component(velocity.u, 0, "u")?, Some(component(v, 0, "v")?)),
        (None, None) => (component(velocity.u, 0, "speed")?, None),
    };
    let mut speeds: Vec<f64> = Vec::with_capacity((nt * nz) as usize);
    let block = (BLOCK_CELLS / nz.max(1)).max(1);
    let mut start = 0;
    while start < nt {
        let times = start..(start + block).min(nt);
        let a = first.read(file, &layout, times.clone())?;
        match &mut second {
            Some(c) => {
                let b = c.read(file, &layout, times.clone())?;
                speeds.extend(a.iter().zip(&b).map(|(x, y)| x.hypot(*y)));
            }
            None => speeds.extend(a),
        }
        start = times.end;
    }
    for c in std::iter::once(&first).chain(&second) {
        if let Some(note) = c.flags_note() {
            provenance.conventions.push(note);
        }
    }
    if velocity.u.attribute("scale_factor").is_some()
        || velocity.u.attribute("add_offset").is_some()
    {
        provenance
            .conventions
            .push(format!("{}: packing undone (scale_factor, add_offset)", velocity.u.name));
    }
    if speeds.iter().all(|v| v.is_nan()) {
        let at = if lat_i.is_some() { " at this grid point (land?)" } else { "" };
        return Err(Problem {
            kind: ProblemKind::NoValues,
            ..at_var(
                &velocity.u.name,
                format!(
                    "every value is missing{at} (NaN, _FillValue, missing_value, outside \
                     valid_range or flagged)"
                ),
            )
        });
    }

    // Depth.
    let (depth_factor, depth_note) = cf::depth_factor(text_attr(layout.depth, "units").as_deref())
        .map_err(|e| at_var(&layout.depth.name, e.to_string()))?;
    let axis_values: Vec<f64> =
        read_axis(file, layout.depth)?.iter().map(|z| z * depth_factor).collect();
    if axis_values.len() as u64 != nz {
        return Err(at_var(
            &layout.depth.name,
            format!("{} values for {nz} depths", axis_values.len()),
        ));
    }
    if let Some(note) = depth_note {
        provenance.conventions.push(format!("{}: {note}", layout.depth.name));
    }
    let (bin_depths_m, speeds) = if dolfyn {
        dolfyn_depths(file, vars, &axis_values, &times_h, speeds, &mut provenance)?
    } else {
        let (positive, note) = positive_of(file, layout.depth)?;
        provenance.conventions.push(note);
        let depths: Vec<f64> = match positive {
            Positive::Down => axis_values.clone(),
            Positive::Up => axis_values.iter().map(|z| -z).collect(),
        };
        provenance.variables.push(UsedVariable {
            role: "depth".into(),
            name: layout.depth.name.clone(),
            attributes: reported_attrs(
                layout.depth,
                &["units", "positive", "postive", "standard_name"],
            ),
        });
        order_bins(&layout.depth.name, depths, speeds, nt as usize, &mut provenance)?
    };

    let (times_h, speed_m_s) = order_times(&layout.time.name, times_h, speeds, bin_depths_m.len())?;
    Ok((Profiles { clock: Clock::Utc, times_h, labels: None, bin_depths_m, speed_m_s }, provenance))
}

/// Bins in increasing depth: a decreasing axis is reversed; one that is neither is refused.
fn order_bins(
    name: &str,
    depths: Vec<f64>,
    speeds: Vec<f64>,
    steps: usize,
    provenance: &mut Provenance,
) -> Result<(Vec<f64>, Vec<f64>), Problem> {
    if let Some(z) = depths.iter().find(|z| !z.is_finite()) {
        return Err(at_var(name, format!("a depth of {} is not a finite number", number(*z))));
    }
    let increasing = depths.windows(2).all(|w| w[1] > w[0]);
    let decreasing = depths.windows(2).all(|w| w[1] < w[0]);
    if increasing {
        return Ok((depths, speeds));
    }
    if !decreasing {
        return Err(at_var(name, "depths neither increase nor decrease"));
    }
    provenance.conventions.push(format!("{name}: depths stored decreasing, reversed"));
    let n = depths.len();
    let mut out = Vec::with_capacity(speeds.len());
    for k in 0..steps {
        out.extend(speeds[k * n..(k + 1) * n].iter().rev());
    }
    Ok((depths.into_iter().rev().collect(), out))
}

/// Times strictly increasing: decreasing or shuffled times are sorted, equal ones refused.
fn order_times(
    name: &str,
    times_h: Vec<f64>,
    speeds: Vec<f64>,
    bins: usize,
) -> Result<(Vec<f64>, Vec<f64>), Problem> {
    if times_h.windows(2).all(|w| w[1] > w[0]) {
        return Ok((times_h, speeds));
    }
    let mut order: Vec<usize> = (0..times_h.len()).collect();
    order.sort_by(|&a, &b| times_h[a].total_cmp(&times_h[b]));
    if let Some(w) = order.windows(2).find(|w| times_h[w[0]] == times_h[w[1]]) {
        return Err(at_var(
            name,
            format!(
                "times {} and {} are equal ({})",
                w[0],
                w[1],
                time_label(Clock::Utc, times_h[w[0]])
            ),
        ));
    }
    let t = order.iter().map(|&k| times_h[k]).collect();
    let mut s = Vec::with_capacity(speeds.len());
    for &k in &order {
        s.extend_from_slice(&speeds[k * bins..(k + 1) * bins]);
    }
    Ok((t, s))
}

/// Which way an instrument with an AHRS looks, from dolfyn's `orientmat(earth, inst, time)`:
/// the median over time of its (up, z) element, the cosine between the instrument's z axis
/// (along its beams) and the vertical. Returns +1 looking down, −1 looking up, and the cosine;
/// an instrument tilted more than 60° is refused.
fn ahrs_looks(file: &NcFile, vars: &[NcVariable], steps: usize) -> Result<(f64, f64), Problem> {
    let Some(m) = vars.iter().find(|v| v.name == "orientmat") else {
        return Err(at_var("vel", "orientation = AHRS and no `orientmat`"));
    };
    let shape: Vec<u64> = m.dimensions.iter().map(|d| d.size).collect();
    if shape.len() != 3 || shape[0] != 3 || shape[1] != 3 || shape[2] != steps as u64 {
        return Err(at_var("orientmat", format!("shape {shape:?}, expected (3, 3, {steps})")));
    }
    let select = NcSliceInfo {
        selections: vec![
            NcSliceInfoElem::Index(2),
            NcSliceInfoElem::Index(2),
            NcSliceInfoElem::Slice { start: 0, end: u64::MAX, step: 1 },
        ],
    };
    let data = file
        .read_variable_slice_as_f64("orientmat", &select)
        .map_err(|e| at_var("orientmat", crate_error(&e)))?;
    let mut cos: Vec<f64> = data.iter().copied().filter(|x| x.is_finite()).collect();
    if cos.is_empty() {
        return Err(at_var("orientmat", "every value is missing"));
    }
    cos.sort_unstable_by(f64::total_cmp);
    let median = cos[cos.len() / 2];
    if median.abs() < 0.5 {
        return Err(at_var(
            "orientmat",
            format!(
                "the instrument's z axis is {}° from the vertical: neither up nor down",
                number(median.clamp(-1.0, 1.0).acos().to_degrees().round())
            ),
        ));
    }
    Ok((if median > 0.0 { -1.0 } else { 1.0 }, median))
}

/// dolfyn's bin depths: `depth(t) + range` looking down, `depth(t) − range` looking up from
/// the bed (`depth` is then the water depth); each profile is interpolated onto fixed bins at
/// the median `depth`, and bins above the surface are left out.
fn dolfyn_depths(
    file: &NcFile,
    vars: &[NcVariable],
    range_m: &[f64],
    times_h: &[f64],
    speeds: Vec<f64>,
    provenance: &mut Provenance,
) -> Result<(Vec<f64>, Vec<f64>), Problem> {
    let orientation_as_written = global_text(file, "orientation").unwrap_or_default();
    let orientation = orientation_as_written.to_ascii_lowercase();
    let Some(depth_var) = vars.iter().find(|v| v.name == "depth") else {
        let pressure = if vars.iter().any(|v| v.name == "pressure") {
            " (a `pressure` variable is present, but octcd does not turn pressure into depth: \
             that needs the water's density and the atmospheric pressure)"
        } else {
            ""
        };
        return Err(at_var(
            "vel",
            format!(
                "orientation = {} and no `depth` variable: the depth of each bin below the \
                 surface is unknown{pressure}; add `depth(time)` in m (the instrument's depth \
                 when it looks down, the water depth when it sits on the bed looking up) and set \
                 the global attribute orientation to up or down",
                if orientation.is_empty() {
                    "missing".to_string()
                } else {
                    echo(&orientation_as_written)
                }
            ),
        ));
    };
    let mut orientation_note = String::new();
    let sign = match orientation.as_str() {
        "down" => 1.0,
        "up" => -1.0,
        "ahrs" if vars.iter().any(|v| v.name == "orientmat") => {
            let (sign, cos) = ahrs_looks(file, vars, times_h.len())?;
            orientation_note = format!(
                " (orientmat: the instrument's z axis is {} from the vertical, so it looks {})",
                format_args!("{}°", number(cos.clamp(-1.0, 1.0).acos().to_degrees().round())),
                if sign > 0.0 { "down" } else { "up" }
            );
            sign
        }
        other => {
            return Err(at_var(
                "vel",
                format!(
                    "orientation = {}: octcd places bins for up (on the bed looking up, depth − \
                     range), down (looking down, depth + range) or AHRS with orientmat only",
                    if other.is_empty() {
                        "missing".to_string()
                    } else {
                        echo(&orientation_as_written)
                    }
                ),
            ));
        }
    };
    let depth_t = read_axis(file, depth_var)?;
    if depth_t.len() != times_h.len() {
        return Err(at_var(
            "depth",
            format!("{} values for {} times", depth_t.len(), times_h.len()),
        ));
    }
    let mut finite: Vec<f64> = depth_t.iter().copied().filter(|d| d.is_finite()).collect();
    if finite.is_empty() {
        return Err(at_var("depth", "every value is missing"));
    }
    finite.sort_unstable_by(f64::total_cmp);
    // To the millimetre: the bins' depths are shown and written.
    let median = (finite[finite.len() / 2] * 1000.0).round() / 1000.0;
    let nr = range_m.len();
    // Fixed bins at the median depth, in increasing depth.
    let mut fixed: Vec<(usize, f64)> = range_m
        .iter()
        .enumerate()
        .map(|(r, &range)| (r, ((median + sign * range) * 1e6).round() / 1e6))
        .collect();
    fixed.sort_by(|a, b| a.1.total_cmp(&b.1));
    let above = fixed.iter().filter(|(_, z)| *z < 0.0).count();
    fixed.retain(|(_, z)| *z >= 0.0);
    let bins: Vec<f64> = fixed.iter().map(|(_, z)| *z).collect();
    let mut out = Vec::with_capacity(times_h.len() * bins.len());
    for (k, &d) in depth_t.iter().enumerate() {
        let row = &speeds[k * nr..(k + 1) * nr];
        // This profile's bins, (depth, speed) in increasing depth.
        let mut here: Vec<(f64, f64)> = range_m
            .iter()
            .zip(row)
            .map(|(&r, &v)| (d + sign * r, if d + sign * r < 0.0 { f64::NAN } else { v }))
            .collect();
        here.sort_by(|a, b| a.0.total_cmp(&b.0));
        for &z in &bins {
            let value = if !d.is_finite() {
                f64::NAN
            } else {
                let i = here.partition_point(|p| p.0 < z);
                match (i.checked_sub(1).and_then(|j| here.get(j)), here.get(i)) {
                    (_, Some(b)) if (b.0 - z).abs() < 1e-9 => b.1,
                    (Some(a), Some(b)) => a.1 + (z - a.0) / (b.0 - a.0) * (b.1 - a.1),
                    _ => f64::NAN,
                }
            };
            out.push(value);
        }
    }
    let rule = if sign > 0.0 {
        "depth(t) + range (looking down)"
    } else {
        "depth(t) − range (on the bed looking up)"
    };
    provenance.conventions.push(format!(
        "dolfyn ADCP, coord_sys = earth, orientation = {}{orientation_note}: a bin lies at {rule}; \
         profiles interpolated onto bins at the median depth {} m; {above} bins above the surface left out",
        echo(&orientation_as_written),
        number(median)
    ));
    provenance.variables.push(UsedVariable {
        role: "depth".into(),
        name: "depth, range".into(),
        attributes: reported_attrs(depth_var, &["units", "long_name"]),
    });
    Ok((bins, out))
}
