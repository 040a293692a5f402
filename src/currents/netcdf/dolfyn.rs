//! dolfyn's and MHKiT's ADCP layout (docs/model.md §4, "dolfyn/MHKiT ADCP files"): bins at
//! `depth(t) ± range` by the instrument's orientation (`up`, `down`, or AHRS with `orientmat`),
//! each profile interpolated onto fixed bins at the median depth.

use super::column::read_axis;
use super::pressure::depth_from_pressure;
use super::source::{Select, Source, Variable};
use super::{Problem, at_var, global_text, reported_attrs};
use crate::currents::{Provenance, ReadOptions, Seabed, UsedVariable};
use crate::input::{echo, number};

/// Which way an instrument with an AHRS looks, from dolfyn's `orientmat(earth, inst, time)`:
/// the median over time of its (up, z) element, the cosine between the instrument's z axis
/// (along its beams) and the vertical. Returns +1 looking down, −1 looking up, and the cosine;
/// an instrument tilted more than 60° is refused.
fn ahrs_looks(source: &dyn Source, vars: &[Variable], steps: usize) -> Result<(f64, f64), Problem> {
    let Some(m) = vars.iter().find(|v| v.name == "orientmat") else {
        return Err(at_var(
            "vel",
            "orientation = AHRS and no `orientmat(earth, inst, time)`: which way the instrument \
             looks is unknown; keep dolfyn's `orientmat` in the file",
        ));
    };
    let shape: Vec<u64> = m.dimensions.iter().map(|d| d.size).collect();
    if shape.len() != 3 || shape[0] != 3 || shape[1] != 3 || shape[2] != steps as u64 {
        return Err(at_var("orientmat", format!("shape {shape:?}, expected (3, 3, {steps})")));
    }
    let select = [Select::Index(2), Select::Index(2), Select::Range(0..shape[2])];
    let data = source.read_raw(m, &select).map_err(|e| at_var("orientmat", e))?;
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
pub(super) fn dolfyn_depths(
    source: &dyn Source,
    vars: &[Variable],
    range_m: &[f64],
    times_h: &[f64],
    speeds: Vec<f64>,
    options: &ReadOptions,
    provenance: &mut Provenance,
) -> Result<(Vec<f64>, Vec<f64>), Problem> {
    let orientation_as_written = global_text(source, "orientation").unwrap_or_default();
    let orientation = orientation_as_written.to_ascii_lowercase();
    let mut orientation_note = String::new();
    let sign = match orientation.as_str() {
        "down" => 1.0,
        "up" => -1.0,
        "ahrs" => {
            let (sign, cos) = ahrs_looks(source, vars, times_h.len())?;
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
                     range), down (looking down, depth + range) or AHRS (which way it looks \
                     read from `orientmat`); set the global attribute orientation to one of them",
                    if other.is_empty() {
                        "missing".to_string()
                    } else {
                        echo(&orientation_as_written)
                    }
                ),
            ));
        }
    };
    // The orientation first: a missing `depth` is then refused for that alone, and its message
    // need not ask for an orientation the file already has (AHRS among them).
    let depth_var = vars.iter().find(|v| v.name == "depth");
    let pressure = vars.iter().find(|v| v.name == "pressure");
    let (depth_t, depth_attrs) = match (depth_var, pressure, options.depth_from_pressure) {
        (Some(_), _, true) => {
            return Err(at_var(
                "depth",
                "--depth-from-pressure: the file has its own `depth`, which is read; leave the \
                 flag out",
            ));
        }
        (Some(v), _, false) => (read_axis(source, v)?, reported_attrs(v, &["units", "long_name"])),
        (None, Some(p), true) => {
            let (depth, note) = depth_from_pressure(source, p, sign < 0.0, options)?;
            provenance.notes.push(note.clone());
            provenance.conventions.push(note);
            (depth, reported_attrs(p, &["units", "long_name"]))
        }
        (None, None, true) => {
            return Err(at_var(
                "vel",
                "--depth-from-pressure: the file has no `pressure` variable to compute the depth \
                 from",
            ));
        }
        (None, pressure, false) => {
            let pressure = match pressure {
                Some(_) => {
                    "; or give --depth-from-pressure to compute it from the file's `pressure` as \
                     p / (rho g) (with --water-density, default 1025 kg/m³)"
                }
                None => "",
            };
            return Err(at_var(
                "vel",
                format!(
                    "orientation = {} and no `depth` variable: the depth of each bin below the \
                     surface is unknown; add `depth(time)` in m (the instrument's depth when it \
                     looks down, the water depth when it sits on the bed looking up){pressure}",
                    echo(&orientation_as_written)
                ),
            ));
        }
    };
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
    // Half a cell: how far from a bin's centre its measurement reaches (dolfyn's `cell_size`,
    // else the spacing of the ranges).
    let half_cell_m = 0.5 * cell_size_m(source, range_m);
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
                let near = |p: &(f64, f64)| !p.1.is_nan() && (p.0 - z).abs() <= half_cell_m;
                match (i.checked_sub(1).and_then(|j| here.get(j)), here.get(i)) {
                    (_, Some(b)) if (b.0 - z).abs() < 1e-9 => b.1,
                    (Some(a), Some(b)) if !a.1.is_nan() && !b.1.is_nan() => {
                        a.1 + (z - a.0) / (b.0 - a.0) * (b.1 - a.1)
                    }
                    // Past the last bin with a value (the moving surface, a masked bin), but
                    // inside its cell: the value it measured there.
                    (Some(a), _) if near(a) => a.1,
                    (_, Some(b)) if near(b) => b.1,
                    _ => f64::NAN,
                }
            };
            out.push(value);
        }
    }
    if sign < 0.0 {
        // On the bed looking up, the depth is the water's: the seabed, as a report gives it.
        provenance.seabed = Some(Seabed {
            depth_m: median,
            source: format!(
                "the median water depth over the ADCP on the bed ({})",
                if depth_var.is_some() { "dolfyn `depth`" } else { "from `pressure`" }
            ),
        });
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
        name: match depth_var {
            Some(_) => "depth, range".into(),
            None => "pressure, range".into(),
        },
        attributes: depth_attrs,
    });
    Ok((bins, out))
}

/// The length of an ADCP's cells along its beam, m: the global attribute `cell_size` (dolfyn
/// writes it), else the median spacing of `range_m` (each bin is a cell of that length around
/// its centre); 0 when neither is known.
fn cell_size_m(source: &dyn Source, range_m: &[f64]) -> f64 {
    let written = source
        .global_attributes()
        .iter()
        .find(|a| a.name == "cell_size")
        .and_then(|a| a.value.first_number())
        .filter(|c| c.is_finite() && *c > 0.0);
    written.unwrap_or_else(|| {
        let mut steps: Vec<f64> =
            range_m.windows(2).map(|w| (w[1] - w[0]).abs()).filter(|s| s.is_finite()).collect();
        steps.sort_unstable_by(f64::total_cmp);
        steps.get(steps.len() / 2).copied().unwrap_or(0.0)
    })
}
