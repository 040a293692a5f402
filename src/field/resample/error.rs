//! Why a record cannot become a planning field, in the words of docs/model.md §4: the
//! refusals of [`super::regularize`] and how they name bins, gaps and times.

use super::{
    Band, Clock, DroppedBin, FieldError, MAX_CELLS, MAX_MISSING_FRACTION, MAX_STEP_MINUTES,
    time_label,
};
use crate::input::{approx, number};

/// A record that cannot become a planning field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RecordError {
    /// A rule of docs/model.md §4 on the resampled field.
    #[error(transparent)]
    Field(#[from] FieldError),
    /// A gap longer than the limit in a bin the band needs; `from` and `to` are times
    /// (`time_words`).
    #[error(
        "depth {} m: no data from {from} to {to} ({} of {} min missing), longer than \
         --max-gap {max_gap} steps",
        number(*.depth_m),
        counted(*.missing_steps, "step"),
        number(*.step_minutes)
    )]
    Gap {
        /// The bin, m.
        depth_m: f64,
        /// The last time with data before the gap.
        from: String,
        /// The first time with data after it.
        to: String,
        /// Planning steps missing.
        missing_steps: usize,
        /// The planning step, minutes.
        step_minutes: f64,
        /// The limit, steps.
        max_gap: usize,
    },
    /// A bin the band needs that misses too many values.
    #[error(
        "depth {} m misses {}% of its values, more than the {}% a bin the band {}–{} m needs \
         may miss",
        number(*.depth_m),
        number((1000.0 * *.missing_fraction).round() / 10.0),
        number(100.0 * MAX_MISSING_FRACTION),
        number(.band.min_depth_m),
        number(.band.max_depth_m)
    )]
    Sparse {
        /// The bin, m.
        depth_m: f64,
        /// Its missing fraction.
        missing_fraction: f64,
        /// The band.
        band: Band,
    },
    /// Usable data that end above the band's bottom or start below its top.
    #[error(
        "the data {} at {} m, {} the band {}–{} m the planners need (docs/model.md §4)",
        if *.deep_end { "end" } else { "start" },
        number(*.depth_m),
        if *.deep_end { "above the bottom of" } else { "below the top of" },
        number(.band.min_depth_m),
        number(.band.max_depth_m)
    )]
    BandNotCovered {
        /// Whether the deep end is missing (else the shallow one).
        deep_end: bool,
        /// Where the usable data end (or start), m; NaN if there are none.
        depth_m: f64,
        /// The band.
        band: Band,
    },
    /// Several bins the band needs unusable: the first one's error, and the others.
    #[error(
        "{first}; {} more {} the band needs {} unusable: {}",
        .others.len(),
        if .others.len() == 1 { "bin" } else { "bins" },
        if .others.len() == 1 { "is" } else { "are" },
        listed(.others)
    )]
    Unusable {
        /// The first unusable bin's error ([`RecordError::Gap`] or [`RecordError::Sparse`]).
        first: Box<RecordError>,
        /// The others, with their reasons.
        others: Vec<DroppedBin>,
    },
    /// No value at all.
    #[error("every value is missing")]
    NoData,
    /// Every bin unusable; the reason of each (the first few, and a count).
    #[error("no bin is usable{0}")]
    NoUsableBin(String),
    /// A planning step out of range.
    #[error(
        "--step-minutes {}: the planning step must be at least 1 s and at most 1 day",
        number(*.0)
    )]
    Step(f64),
    /// A record whose median step is longer than `MAX_STEP_MINUTES`; `plain_hours` if its
    /// times are plain numbers (of hours, unless they are seconds or milliseconds).
    #[error(
        "the record's median step is {} min ({} h), longer than the planning step's limit of \
         {} min (1 day){}",
        approx(*.native_minutes),
        approx(*.native_minutes / 60.0),
        number(MAX_STEP_MINUTES),
        if *.plain_hours {
            ": plain numbers are read as hours, so times in seconds or milliseconds read as \
             thousands of hours; give their units, e.g. --time-units \"seconds since \
             1970-01-01\""
        } else {
            ""
        }
    )]
    NativeStep {
        /// The record's median step, minutes.
        native_minutes: f64,
        /// Whether its times are plain numbers.
        plain_hours: bool,
    },
    /// Too many cells on the planning step.
    #[error(
        "{steps} steps of {} min × {bins} bins = more than the limit of {MAX_CELLS} cells; use a \
         longer --step-minutes or a shorter record",
        number(*.step_minutes)
    )]
    TooManyCells {
        /// Steps asked for.
        steps: u64,
        /// The step, minutes.
        step_minutes: f64,
        /// Bins.
        bins: usize,
    },
}

/// Bins listed by a message: the first [`LISTED_BINS`] as `depth m (reason)`, then how many
/// more.
pub(super) fn listed(bins: &[DroppedBin]) -> String {
    let mut text: Vec<String> = bins
        .iter()
        .take(LISTED_BINS)
        .map(|d| format!("{} m ({})", number(d.depth_m), d.reason))
        .collect();
    if bins.len() > LISTED_BINS {
        text.push(format!("and {} more (octcd currents lists each)", bins.len() - LISTED_BINS));
    }
    text.join("; ")
}

/// `n` and `noun`, plural unless `n` is 1: `1 step`, `2 steps`.
pub(super) fn counted(n: usize, noun: &str) -> String {
    match n {
        1 => format!("1 {noun}"),
        _ => format!("{n} {noun}s"),
    }
}

/// A time as messages name it: a date (RFC 3339 UTC), or a plain number of hours with its unit
/// (`3 h`), never a bare number that reads as a step's index.
pub(super) fn time_words(clock: Clock, t_h: f64) -> String {
    match clock {
        Clock::Hours => format!("{} h", time_label(clock, t_h)),
        Clock::Utc => time_label(clock, t_h),
    }
}

/// Unusable bins a refusal names one by one; past them it counts.
pub const LISTED_BINS: usize = 4;
