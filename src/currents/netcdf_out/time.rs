//! The time coordinate of a field's labels (the module documentation of `netcdf_out`, "Time"):
//! CF units since the first stamp, in the coarsest unit that holds every offset whole.

use chrono::{DateTime, Utc};

use super::NetcdfError;
use crate::currents::cf::WRITABLE_TIMES_H;
use crate::input::echo;

/// The time units, from the coarsest: name and length in nanoseconds.
pub(super) const TIME_UNITS_NS: [(&str, i128); 6] = [
    ("hours", 3_600_000_000_000),
    ("minutes", 60_000_000_000),
    ("seconds", 1_000_000_000),
    ("milliseconds", 1_000_000),
    ("microseconds", 1_000),
    ("nanoseconds", 1),
];

/// Largest whole number a double holds exactly, and its neighbours: 2^53.
pub(super) const EXACT_INTEGER_LIMIT: i128 = 1 << 53;

/// The `comment` of a time axis whose source had no dates.
pub(super) const NO_DATES_COMMENT: &str = "the source gave times as plain hours, without dates: the epoch \
     1970-01-01 is nominal, only differences of times mean anything";

/// The `time` coordinate: its units, its values and, for plain hours, a comment.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct TimeAxis {
    pub(super) units: String,
    pub(super) values: Vec<f64>,
    pub(super) comment: Option<&'static str>,
}

/// The first of `labels` a file cannot hold ([`WRITABLE_TIMES_H`]: a stamp or plain hours
/// outside the years 0 to 9999), and its step: what octcd would write and not read back.
pub(super) fn unwritable_label(labels: &[String]) -> Option<(usize, &str)> {
    let writable = |label: &str| match label.parse::<f64>() {
        Ok(hours) => WRITABLE_TIMES_H.contains(&hours),
        // An RFC 3339 stamp has a four-digit year; its offset may still move it past 9999 UTC.
        Err(_) => DateTime::parse_from_rfc3339(label).is_ok_and(|t| {
            let hours = t.timestamp() as f64 / 3600.0;
            WRITABLE_TIMES_H.contains(&hours)
        }),
    };
    labels.iter().position(|label| !writable(label)).map(|k| (k, labels[k].as_str()))
}

/// The time coordinate of a field's `labels` (module documentation): from RFC 3339 labels if
/// the first label is one, else from plain hours; each checked against `times_h`, to a
/// thousandth of the step `dt_h`.
pub(super) fn time_axis(
    labels: &[String],
    times_h: &[f64],
    dt_h: f64,
) -> Result<TimeAxis, NetcdfError> {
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
pub(super) fn dated_axis(labels: &[String]) -> Result<(TimeAxis, Vec<f64>), NetcdfError> {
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
pub(super) fn ratio(t: i128, unit: i128) -> f64 {
    (t.div_euclid(unit)) as f64 + (t.rem_euclid(unit)) as f64 / unit as f64
}

/// `YYYY-MM-DD HH:MM:SS[.fraction]` in UTC of an instant in nanoseconds since 1970, the
/// fraction without trailing zeros; None outside chrono's calendar.
pub(super) fn epoch_text(instant_ns: i128) -> Option<String> {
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
pub(super) fn hours_axis(labels: &[String]) -> Result<(TimeAxis, Vec<f64>), NetcdfError> {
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
