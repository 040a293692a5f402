//! The depth axis's direction and the order of bins and times (docs/model.md §4, "Depth" and
//! "Time"): `positive` up negates depths, decreasing depths are reversed, times out of order are
//! sorted and equal ones refused.

use super::source::{Source, Variable};
use super::{Problem, at_var, global_text, standard_name, text_attr};
use crate::currents::Provenance;
use crate::currents::cf::{self, Positive};
use crate::field::{Clock, time_label};
use crate::input::{echo, number};

/// How the depth axis counts: its `positive` attribute (or the misspelt `postive`), else the
/// global `geospatial_vertical_positive`, else its standard name; with a note of which.
pub(super) fn positive_of(
    source: &dyn Source,
    depth: &Variable,
) -> Result<(Positive, String), Problem> {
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
    if let Some(p) = global_text(source, "geospatial_vertical_positive") {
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

/// Bins in increasing depth: a decreasing axis is reversed; one that is neither is refused.
pub(super) fn order_bins(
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
pub(super) fn order_times(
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
        // Equal as octcd counts time: the values may be, or closer than a double of hours
        // since 1970 tells apart (nanoseconds apart).
        let t = times_h[w[0]];
        let resolution_us = (f64::from_bits(t.abs().to_bits() + 1) - t.abs()) * 3.6e9;
        return Err(at_var(
            name,
            format!(
                "times {} and {} are one time, {}, as octcd counts time (hours since 1970 in a \
                 double, which tells apart instants {} µs apart there): their values are equal, \
                 or closer than that (nanoseconds apart)",
                w[0].min(w[1]),
                w[0].max(w[1]),
                time_label(Clock::Utc, t),
                crate::input::number(
                    format!("{resolution_us:.1e}").parse().unwrap_or(resolution_us)
                )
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
