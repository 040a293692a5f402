//! One water column read from a [`Source`]: the checks of its layout and size, the site, the
//! time axis, the velocity's hyperslab block by block (the speed made as the blocks come), the
//! depth axis, and the order of bins and times.

use super::column::{BLOCK_CELLS, Component, Pick, read_axis};
use super::dolfyn::dolfyn_depths;
use super::file::unreadable;
use super::layout::{Axis, Layout, layout};
use super::moving::check_moving;
use super::order::{order_bins, order_times, positive_of};
use super::qc::find_flags;
use super::seabed::find_seabed;
use super::site::pick_site;
use super::source::{Source, Variable};
use super::velocity::{BEAM_REASON, Velocity, find_velocity};
use super::{
    MAX_AXIS_LENGTH, Problem, ProblemKind, at_file, at_var, global_text, reported_attrs, text_attr,
};
use crate::currents::cf::{self, Positive};
use crate::currents::{Provenance, ReadOptions, UsedVariable};
use crate::field::{Clock, MAX_CELLS, Profiles};
use crate::input::{echo, number};

/// The whole read of one water column of `source`, problems unlocated.
pub(super) fn read_column(
    source: &dyn Source,
    options: &ReadOptions,
) -> Result<(Profiles, Provenance), Problem> {
    let vars = match source.variables() {
        Ok(vars) => vars,
        Err(e) => {
            // A dolfyn file in beam coordinates is refused for that, even when its variables
            // cannot be listed.
            if let Some(sys) =
                global_text(source, "coord_sys").filter(|s| !s.eq_ignore_ascii_case("earth"))
            {
                return Err(at_file(format!("coord_sys = {}: {BEAM_REASON}", echo(&sys))));
            }
            return Err(at_file(unreadable(&e)));
        }
    };
    let velocity = find_velocity(source, vars)?;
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
    let (nt, nz) = (layout.size(Axis::Time) as u64, layout.size(Axis::Depth) as u64);
    for axis in [layout.time, layout.depth] {
        let n = axis.dimensions.first().map_or(1, |d| d.size);
        if n > MAX_AXIS_LENGTH {
            return Err(at_var(
                &axis.name,
                format!("{n} values, more than the limit of {MAX_AXIS_LENGTH} for one axis"),
            ));
        }
    }
    for (axis, n, what) in [(layout.time, nt, "time"), (layout.depth, nz, "depth")] {
        if n == 0 {
            let dim = axis.dimensions.first().map_or(axis.name.as_str(), |d| d.name.as_str());
            return Err(at_var(
                &velocity.u.name,
                format!(
                    "the {what} dimension `{}` has 0 records: the file holds no data (a file \
                     whose writer stopped before its first record?)",
                    echo(dim)
                ),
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
    // component and what the source holds while it reads (a chunk cache), besides a mapped
    // file.
    let column_bytes = nt.saturating_mul(nz).saturating_mul(8 * 2);
    crate::limits::fits_address_space(column_bytes.saturating_add(source.buffer_bytes())).map_err(
        |m| Problem {
            kind: ProblemKind::Machine,
            ..at_var(&velocity.u.name, format!("reading {nt} times × {nz} depths {m}"))
        },
    )?;
    let (lat_i, lon_i, site) =
        pick_site(source, &layout, options.site, options.max_site_distance_km)?;
    let mut provenance = Provenance { format: source.format(), site, ..Provenance::default() };
    if layout.lat.is_none() && layout.lon.is_none() {
        check_moving(source, vars, &layout, options, &mut provenance)?;
    }

    let times_h = read_times(source, &layout, nt, options, &mut provenance)?;
    let speeds =
        read_speeds(source, vars, &velocity, &layout, options, (lat_i, lon_i), &mut provenance)?;
    let axis_values = read_depths(source, &layout, nz, &mut provenance)?;
    let (bin_depths_m, speeds) = if velocity.dir.is_some() {
        dolfyn_depths(source, vars, &axis_values, &times_h, speeds, options, &mut provenance)?
    } else {
        if options.depth_from_pressure {
            return Err(at_file(
                "--depth-from-pressure: applies to dolfyn ADCP files (`vel(dir, range, time)`) \
                 only; this file has its own depth axis",
            ));
        }
        let (positive, note) = positive_of(source, layout.depth)?;
        provenance.conventions.push(note);
        let depths: Vec<f64> = match positive {
            Positive::Down => axis_values,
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

    if provenance.seabed.is_none() {
        provenance.seabed = find_seabed(source, vars, velocity.u, &layout, (lat_i, lon_i));
    }
    let (times_h, speed_m_s) = order_times(&layout.time.name, times_h, speeds, bin_depths_m.len())?;
    Ok((Profiles { clock: Clock::Utc, times_h, labels: None, bin_depths_m, speed_m_s }, provenance))
}

/// The time axis in hours since 1970 (CF `units` and `calendar`, every value a date), noted in
/// `provenance`.
fn read_times(
    source: &dyn Source,
    layout: &Layout<'_>,
    nt: u64,
    options: &ReadOptions,
    provenance: &mut Provenance,
) -> Result<Vec<f64>, Problem> {
    let units = text_attr(layout.time, "units")
        .ok_or_else(|| at_var(&layout.time.name, "has no units (`<unit> since <epoch>`)"))?;
    let calendar = read_calendar(layout.time, options, provenance)?;
    let time_units = cf::parse_time_units(&units, calendar.as_deref())
        .map_err(|e| at_var(&layout.time.name, e.to_string()))?;
    let raw_times = read_axis(source, layout.time)?;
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

    Ok(times_h)
}

/// The calendar the time axis `time` is read in: its own, or `--calendar`'s where its own is
/// missing or `none` (GOCD's current meters), said in a note. A `none` calendar without
/// `--calendar` is refused naming the flag; `--calendar` never overrides a calendar the file
/// names.
fn read_calendar(
    time: &Variable,
    options: &ReadOptions,
    provenance: &mut Provenance,
) -> Result<Option<String>, Problem> {
    let own = text_attr(time, "calendar");
    let is_none = own.as_deref().is_some_and(|c| c.eq_ignore_ascii_case("none"));
    match (own, options.calendar) {
        (None, Some(chosen)) => {
            provenance.notes.push(format!(
                "{}: no calendar attribute; its times read in the {chosen} calendar (--calendar)",
                echo(&time.name)
            ));
            Ok(Some(chosen.to_string()))
        }
        (Some(_), Some(chosen)) if is_none => {
            provenance.notes.push(format!(
                "{}: calendar = none; its times read as dates of the {chosen} calendar \
                 (--calendar)",
                echo(&time.name)
            ));
            Ok(Some(chosen.to_string()))
        }
        (Some(own), Some(chosen)) => Err(at_var(
            &time.name,
            format!(
                "--calendar {chosen}: the time axis names its calendar, `{}`, which --calendar \
                 does not override (only a missing or `none` one)",
                echo(&own)
            ),
        )),
        (Some(own), None) if is_none => Err(at_var(
            &time.name,
            format!(
                "calendar = {}: the times are not dates of a calendar; if they are dates of the \
                 standard calendar (as in GOCD current meter files), give --calendar standard",
                echo(&own)
            ),
        )),
        (own, None) => Ok(own),
    }
}

/// The velocity's column at the grid point, read in blocks of times, in m/s, flags applied: the
/// speed, made as the blocks come, `[time][depth]`; noted in `provenance`.
fn read_speeds<'f>(
    source: &dyn Source,
    vars: &'f [Variable],
    velocity: &Velocity<'f>,
    layout: &Layout<'_>,
    options: &ReadOptions,
    grid_point: (Option<u64>, Option<u64>),
    provenance: &mut Provenance,
) -> Result<Vec<f64>, Problem> {
    let (nt, nz) = (layout.size(Axis::Time) as u64, layout.size(Axis::Depth) as u64);
    let dolfyn = velocity.dir.is_some();
    let (lat_i, lon_i) = grid_point;
    let choice = match &options.qc {
        Some(spec) => cf::parse_qc(spec).map_err(|e| at_file(format!("--qc: {e}")))?,
        None => cf::QcChoice::Default,
    };
    let pick = Pick { lat: lat_i.unwrap_or(0), lon: lon_i.unwrap_or(0), dir: 0 };
    let mut component =
        |var: &'f Variable, dir: u64, role: &str| -> Result<Component<'f>, Problem> {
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
            let flags = find_flags(vars, var, &choice, provenance)?;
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
        let a = first.read(source, layout, times.clone())?;
        match &mut second {
            Some(c) => {
                let b = c.read(source, layout, times.clone())?;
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

    Ok(speeds)
}

/// The depth axis in m (its `units` converted), as stored: positive down or up, increasing or
/// not; noted in `provenance`.
fn read_depths(
    source: &dyn Source,
    layout: &Layout<'_>,
    nz: u64,
    provenance: &mut Provenance,
) -> Result<Vec<f64>, Problem> {
    let (depth_factor, depth_note) = cf::depth_factor(text_attr(layout.depth, "units").as_deref())
        .map_err(|e| at_var(&layout.depth.name, e.to_string()))?;
    let axis_values: Vec<f64> =
        read_axis(source, layout.depth)?.iter().map(|z| z * depth_factor).collect();
    if axis_values.len() as u64 != nz {
        return Err(at_var(
            &layout.depth.name,
            format!("{} values for {nz} depths", axis_values.len()),
        ));
    }
    if let Some(note) = depth_note {
        provenance.conventions.push(format!("{}: {note}", layout.depth.name));
    }
    Ok(axis_values)
}
