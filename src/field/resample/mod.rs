//! From the profiles a reader found to the field the planners see (docs/model.md §4, "Irregular
//! and gappy data"): every reader (long CSV, NetCDF) hands over [`Profiles`], speeds at fixed
//! depth bins at increasing times with NaN where a value is missing, and [`regularize`] puts
//! them on a uniform planning step through [`CurrentField::new`].
//!
//! The rules, in the order they apply:
//! 1. Profiles missing at every bin at the start or the end of the record are trimmed.
//! 2. The planning step is `--step-minutes`, else the median step between profiles, rounded to
//!    the whole minute (or second) when within 1 % of one: jittered sampling (59.9 to 60.05
//!    minutes between hourly records) plans on 60 minutes.
//! 3. Each bin is resampled linearly in time onto the steps t_0 + k dt. A run of missing values
//!    (a gap) of at most `max_gap` planning steps is filled by the same interpolation (at the
//!    record's ends, by the nearest value); a longer gap, or a bin with more than
//!    [`MAX_MISSING_FRACTION`] of its values missing, makes the bin unusable.
//! 4. An unusable bin outside the band is dropped; one the band needs (inside [z_min, z_max],
//!    or the nearest above z_min or below z_max) is refused, naming the gap's time span or its
//!    missing fraction, and every other bin the band needs that is unusable too (the first
//!    [`LISTED_BINS`], then a count). [`survey`], for a report, refuses nothing of the bins:
//!    a record without a usable bin, or with one, is a survey without a field. Valid data that end above z_max (or start below z_min) are refused,
//!    naming the depth where they end.
//!
//! A record that is already uniform and complete, on its own step, is taken as it is: its time
//! stamps as written, its values unchanged.

mod bins;
mod error;

use std::fmt;

use super::{
    Clock, CurrentField, FieldError, MAX_CELLS, MIN_TIME_STEP_H, Profiles,
    TIME_STEP_RELATIVE_TOLERANCE, time_label,
};
use crate::input::number;
use bins::{Grid, Unusable, bin_stats, check_bin, median_step_h, nice_step_h, resample_bin};
pub use error::{LISTED_BINS, RecordError};
use error::{counted, listed, time_words};

/// Most missing values a bin may have and still be used, as a fraction of the record's
/// profiles: a fifth. Past it the bin's values are more interpolation than measurement.
pub const MAX_MISSING_FRACTION: f64 = 0.2;

/// Default longest gap filled by interpolation, in planning steps: 2. At hourly steps, two
/// missing hours span 3 h, a quarter of the M2 tide's 12.42 h period; a straight line across
/// them is off by at most 1 − cos(π · 3 / 12.42) ≈ 29 % of the tidal amplitude (a few cm/s in
/// the Florida Current, docs/model.md §10), while across longer gaps it would cut off a tide.
pub const DEFAULT_MAX_GAP_STEPS: usize = 2;

/// Longest `max_gap` accepted, in steps (a week of hours): past it a gap is a different record.
pub const MAX_GAP_STEPS_LIMIT: usize = 168;

/// Two times closer than this fraction of the planning step are the same time.
const SAME_TIME_FRACTION: f64 = 1e-6;

/// The operating depth band the planners need covered, [z_min, z_max] in m (docs/model.md §1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    /// z_min, m.
    pub min_depth_m: f64,
    /// z_max, m.
    pub max_depth_m: f64,
}

impl Band {
    /// The band of one depth `depth_m`, m: what `--planner hold` needs covered
    /// (docs/model.md §7, "The fixed-depth evaluation").
    pub fn at(depth_m: f64) -> Band {
        Band { min_depth_m: depth_m, max_depth_m: depth_m }
    }
}

/// How to put profiles on the planning step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resample {
    /// The planning step, minutes; the median step of the record if `None`.
    pub step_minutes: Option<f64>,
    /// Longest gap filled, in planning steps.
    pub max_gap_steps: usize,
    /// The band the field must cover; `None` needs no bin (every unusable one is dropped) and
    /// leaves the band to the planning grid.
    pub band: Option<Band>,
}

impl Default for Resample {
    fn default() -> Self {
        Resample { step_minutes: None, max_gap_steps: DEFAULT_MAX_GAP_STEPS, band: None }
    }
}

/// Longest planning step, minutes: a day. `--step-minutes` is at most this, and a record whose
/// own (median) step is longer is refused: no planning step resamples it.
pub const MAX_STEP_MINUTES: f64 = 1440.0;

impl Resample {
    /// Checks `--step-minutes`: at least 1 s and at most 1 day.
    pub fn check_step(&self) -> Result<(), RecordError> {
        match self.step_minutes {
            Some(m)
                if !(m.is_finite() && (MIN_TIME_STEP_H * 60.0..=MAX_STEP_MINUTES).contains(&m)) =>
            {
                Err(RecordError::Step(m))
            }
            _ => Ok(()),
        }
    }
}

/// One bin's data as read, before resampling.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BinStats {
    /// Depth, m.
    pub depth_m: f64,
    /// Fraction of the profiles with a value.
    pub valid_fraction: f64,
    /// Mean of the values, m/s (NaN if none).
    pub mean_m_s: f64,
    /// 95th percentile (nearest rank), m/s.
    pub p95_m_s: f64,
    /// Largest value, m/s.
    pub max_m_s: f64,
    /// Whether the planning field keeps the bin.
    pub kept: bool,
}

/// A bin left out of the field, and why.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DroppedBin {
    /// Depth, m.
    pub depth_m: f64,
    /// Why, in words.
    pub reason: String,
}

/// What [`regularize`] did.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Resampling {
    /// What the times count.
    #[serde(skip)]
    pub clock: Clock,
    /// The time of the field's first step on that clock, h.
    #[serde(skip)]
    pub start_h: f64,
    /// Profiles read.
    pub profiles: usize,
    /// Profiles trimmed at the start and the end, missing at every bin.
    pub trimmed_profiles: usize,
    /// Median step between profiles, minutes.
    pub native_step_minutes: f64,
    /// The planning step, minutes.
    pub planning_step_minutes: f64,
    /// Steps of the field.
    pub steps: usize,
    /// Cells interpolated between neighbouring values (their times differ from the step's).
    pub resampled_cells: usize,
    /// Cells filled across a gap.
    pub filled_cells: usize,
    /// Gaps filled.
    pub filled_gaps: usize,
    /// Whether the record was taken as it is (uniform and complete on its own step).
    pub as_read: bool,
    /// Bins left out.
    pub dropped_bins: Vec<DroppedBin>,
    /// Every bin as read.
    pub bins: Vec<BinStats>,
}

/// A record put on the planning step as far as it goes, for a report ([`survey`]): the field
/// if the record makes one, what the resampling did (every bin with its reason), and why it
/// makes none.
#[derive(Debug, Clone, PartialEq)]
pub struct Survey {
    /// The field, if the record makes one.
    pub field: Option<CurrentField>,
    /// What the resampling did, every unusable bin with its reason.
    pub resampling: Resampling,
    /// Why the record makes no field, if it makes none.
    pub refusal: Option<RecordError>,
}

impl fmt::Display for Band {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}–{} m", number(self.min_depth_m), number(self.max_depth_m))
    }
}

impl Resampling {
    /// What was done to the record to put it on the planning step, in one line naming only
    /// what was done (trimmed profiles, a step other than the record's, cells interpolated or
    /// filled, bins dropped); `None` when nothing was, so that a record subsampled onto a
    /// longer step does not read "0 cells interpolated, 0 filled".
    pub fn note(&self) -> Option<String> {
        let mut done = Vec::new();
        if self.trimmed_profiles > 0 {
            done.push(format!("{} trimmed", counted(self.trimmed_profiles, "empty profile")));
        }
        let (planning, native) = (self.planning_step_minutes, self.native_step_minutes);
        if (planning - native).abs() > TIME_STEP_RELATIVE_TOLERANCE * native {
            done.push(format!(
                "planned on {}-minute steps from a record of {}-minute steps",
                crate::input::approx(planning),
                crate::input::approx(native)
            ));
        }
        if self.resampled_cells > 0 {
            done.push(format!("{} interpolated in time", counted(self.resampled_cells, "cell")));
        }
        if self.filled_cells > 0 {
            done.push(format!(
                "{} filled in {}",
                counted(self.filled_cells, "cell"),
                counted(self.filled_gaps, "gap")
            ));
        }
        if !self.dropped_bins.is_empty() {
            done.push(format!("{} dropped", counted(self.dropped_bins.len(), "bin")));
        }
        (!done.is_empty()).then(|| done.join(", "))
    }

    /// The field's step times as labels on its clock: RFC 3339 UTC (or numbers of hours), the
    /// form `octcd currents --out` writes whatever the source wrote.
    pub fn labels(&self, field: &CurrentField) -> Vec<String> {
        field.times_h.iter().map(|&t| time_label(self.clock, self.start_h + t)).collect()
    }
}

/// Puts `profiles` on the planning step (the rules of the module's documentation) and builds
/// the field through [`CurrentField::new`].
pub fn regularize(
    profiles: Profiles,
    how: &Resample,
) -> Result<(CurrentField, Resampling), RecordError> {
    let survey = resample(profiles, how, false)?;
    match (survey.field, survey.refusal) {
        (Some(field), None) => Ok((field, survey.resampling)),
        (_, Some(e)) => Err(e),
        (None, None) => Err(RecordError::NoData),
    }
}

/// [`regularize`] for a report (`octcd currents`): a record whose bins are all unusable, or
/// that keeps a single bin, is no error but a [`Survey`] without a field, every bin with its
/// reason, so that any record the reader can parse can be looked at. Errors are those of the
/// times (no data, too few or unordered steps, a step or a grid out of range).
pub fn survey(profiles: Profiles, how: &Resample) -> Result<Survey, RecordError> {
    resample(profiles, how, true)
}

/// [`regularize`] and [`survey`]: `for_report` keeps a record that makes no field as a survey.
fn resample(profiles: Profiles, how: &Resample, for_report: bool) -> Result<Survey, RecordError> {
    let Profiles { clock, times_h, labels, bin_depths_m, speed_m_s } = profiles;
    let bins = bin_depths_m.len();
    let total = times_h.len();
    if bins == 0 || speed_m_s.len() != total * bins {
        return Err(FieldError::Shape {
            labels: labels.as_ref().map_or(total, Vec::len),
            times: total,
            bins,
            speeds: speed_m_s.len(),
        }
        .into());
    }
    // A single-depth record is refused for that before its band or its gaps, where a band is
    // needed: it is what a user needs to know of it. Without one (`--planner hold`) it is a
    // field of one bin.
    if bins < 2 && !for_report && how.band.is_some_and(|b| b.min_depth_m < b.max_depth_m) {
        return Err(FieldError::TooFewBins(bins).into());
    }
    let column = |b: usize| speed_m_s.iter().skip(b).step_by(bins).copied();
    let mut stats: Vec<BinStats> =
        bin_depths_m.iter().enumerate().map(|(b, &z)| bin_stats(z, column(b), total)).collect();

    // 1. Trim profiles missing everywhere at both ends.
    let empty = |k: usize| speed_m_s[k * bins..(k + 1) * bins].iter().all(|v| v.is_nan());
    let Some(first) = (0..total).find(|&k| !empty(k)) else {
        return Err(RecordError::NoData);
    };
    let last = (0..total).rev().find(|&k| !empty(k)).unwrap_or(first);
    let trimmed_profiles = first + (total - 1 - last);
    let kept_times = &times_h[first..=last];
    if kept_times.len() < 2 {
        return Err(FieldError::TooFewSteps(kept_times.len()).into());
    }
    for (step, w) in kept_times.windows(2).enumerate() {
        if w[1] <= w[0] || w[1].is_nan() || w[0].is_nan() {
            let time = time_label(clock, w[0]);
            return Err(
                FieldError::NonPositiveStep { step: step + 1, time, got_h: w[1] - w[0] }.into()
            );
        }
    }

    // 2. The steps.
    let native_h = nice_step_h(median_step_h(kept_times));
    how.check_step()?;
    let step_h = match how.step_minutes {
        Some(m) => m / 60.0,
        None => native_h,
    };
    if step_h < MIN_TIME_STEP_H {
        let time = time_label(clock, kept_times[0]);
        return Err(FieldError::StepTooShort { time, got_h: step_h }.into());
    }
    if let Some(step) = kept_times.iter().position(|t| !t.is_finite()) {
        return Err(FieldError::Time { step, time_h: kept_times[step] }.into());
    }
    if native_h * 60.0 > MAX_STEP_MINUTES {
        let plain_hours = clock == Clock::Hours;
        return Err(RecordError::NativeStep { native_minutes: native_h * 60.0, plain_hours });
    }
    let (t0, t_last) = (kept_times[0], kept_times[kept_times.len() - 1]);
    let span_steps = ((t_last - t0) / step_h + SAME_TIME_FRACTION).floor();
    if !span_steps.is_finite() {
        return Err(FieldError::Time { step: kept_times.len() - 1, time_h: t_last }.into());
    }
    if span_steps < 1.0 {
        // The record is shorter than one planning step.
        return Err(FieldError::TooFewSteps(1).into());
    }
    let steps = (span_steps as u64).saturating_add(1);
    if steps.saturating_mul(bins as u64) > MAX_CELLS as u64 {
        return Err(RecordError::TooManyCells { steps, step_minutes: step_h * 60.0, bins });
    }
    let steps = steps as usize;

    // A uniform, complete record on its own step is taken as it is.
    let uniform = kept_times.windows(2).all(|w| {
        ((w[1] - w[0]) - native_h).abs()
            <= TIME_STEP_RELATIVE_TOLERANCE * native_h + 8.0 * f64::EPSILON * w[1].abs()
    });
    let complete = speed_m_s[first * bins..(last + 1) * bins].iter().all(|v| !v.is_nan());
    let same_step = (step_h - native_h).abs() <= TIME_STEP_RELATIVE_TOLERANCE * native_h;
    if uniform && complete && same_step && (bins >= 2 || !for_report) {
        for s in &mut stats {
            s.kept = true;
        }
        let labels = match labels {
            Some(mut l) => {
                l.truncate(last + 1);
                l.drain(..first);
                l
            }
            None => kept_times.iter().map(|&t| time_label(clock, t)).collect(),
        };
        // Moved, not copied, when nothing was trimmed: the field is the record.
        let speeds = match first == 0 && last + 1 == total {
            true => speed_m_s,
            false => speed_m_s[first * bins..(last + 1) * bins].to_vec(),
        };
        // The steps counted from the first, k dt exactly, as on a resampled record, when the
        // record keeps to its step to its end: differences of hours since 1970 carry their
        // rounding (a 5-minute step as 0.08333333331393078 h), which would differ between a
        // file and its copy with stamps to the microsecond (`currents --out`).
        let n = kept_times.len();
        let drift_h = (t_last - t0) - (n - 1) as f64 * native_h;
        let on_step = drift_h.abs()
            <= TIME_STEP_RELATIVE_TOLERANCE * native_h + 8.0 * f64::EPSILON * t_last.abs();
        let times_h = match on_step {
            true => (0..n).map(|k| k as f64 * native_h).collect(),
            false => kept_times.to_vec(),
        };
        let field = CurrentField::new(labels, times_h, bin_depths_m, speeds)?;
        let report = Resampling {
            clock,
            start_h: kept_times[0],
            profiles: total,
            trimmed_profiles,
            native_step_minutes: native_h * 60.0,
            planning_step_minutes: step_h * 60.0,
            steps: field.steps(),
            resampled_cells: 0,
            filled_cells: 0,
            filled_gaps: 0,
            as_read: true,
            dropped_bins: vec![],
            bins: stats,
        };
        return Ok(Survey { field: Some(field), resampling: report, refusal: None });
    }

    // 3. Check each bin, then resample the usable ones: nothing of the grid's size is made
    // before every bin has passed.
    let grid = Grid { t0_h: t0, step_h, steps };
    let needed = how.band.map_or_else(Vec::new, |band| needed_bins(&bin_depths_m, band));
    // Data that do not reach the band are refused for that first, whatever their gaps.
    if let Some(band) = how.band {
        let with_data: Vec<f64> =
            stats.iter().filter(|b| b.valid_fraction > 0.0).map(|b| b.depth_m).collect();
        if let (Some(&top), Some(&bottom)) = (with_data.first(), with_data.last()) {
            if bottom < band.max_depth_m {
                return Err(RecordError::BandNotCovered { deep_end: true, depth_m: bottom, band });
            }
            if top > band.min_depth_m {
                return Err(RecordError::BandNotCovered { deep_end: false, depth_m: top, band });
            }
        }
    }
    let mut usable: Vec<usize> = Vec::new();
    let mut dropped = Vec::new();
    // The band's bins that are unusable: each refuses the record, and the refusal names them
    // all, not only the first.
    let mut refused: Vec<RecordError> = Vec::new();
    let label = |t: f64| time_label(clock, t);
    let words = |t: f64| time_words(clock, t);
    let valid_of = |b: usize| -> Vec<(f64, f64)> {
        let values = column(b).skip(first).take(kept_times.len());
        kept_times.iter().zip(values).filter(|(_, v)| !v.is_nan()).map(|(&t, v)| (t, v)).collect()
    };
    for (b, &depth_m) in bin_depths_m.iter().enumerate() {
        match check_bin(&valid_of(b), kept_times.len(), grid, native_h, how.max_gap_steps) {
            Ok(()) => usable.push(b),
            Err(why) => {
                // The band, if it needs this bin.
                let band = how.band.filter(|_| needed.contains(&b));
                let reason = match why {
                    Unusable::Empty => "no data".to_string(),
                    Unusable::Sparse(missing_fraction) => {
                        if let Some(band) = band {
                            refused.push(RecordError::Sparse { depth_m, missing_fraction, band });
                        }
                        format!(
                            "misses {}% of its values (more than {}%)",
                            number((1000.0 * missing_fraction).round() / 10.0),
                            number(100.0 * MAX_MISSING_FRACTION)
                        )
                    }
                    Unusable::Gap { from_h, to_h, missing_steps } => {
                        if band.is_some() {
                            refused.push(RecordError::Gap {
                                depth_m,
                                from: words(from_h),
                                to: words(to_h),
                                missing_steps,
                                step_minutes: step_h * 60.0,
                                max_gap: how.max_gap_steps,
                            });
                        }
                        format!(
                            "no data from {} to {} ({} missing), longer than --max-gap {}",
                            words(from_h),
                            words(to_h),
                            counted(missing_steps, "step"),
                            how.max_gap_steps
                        )
                    }
                };
                dropped.push(DroppedBin { depth_m, reason });
            }
        }
    }
    if !refused.is_empty() {
        let mut refused = refused.into_iter();
        let first = refused.next().map(Box::new).unwrap_or_else(|| Box::new(RecordError::NoData));
        let depth = |e: &RecordError| match e {
            RecordError::Gap { depth_m, .. } | RecordError::Sparse { depth_m, .. } => *depth_m,
            _ => f64::NAN,
        };
        let others: Vec<DroppedBin> = refused
            .filter_map(|e| dropped.iter().find(|d| d.depth_m == depth(&e)).cloned())
            .collect();
        return Err(match others.is_empty() {
            true => *first,
            false => RecordError::Unusable { first, others },
        });
    }
    // 4. The band must be covered by the bins kept.
    let kept_depths: Vec<f64> = usable.iter().map(|&b| bin_depths_m[b]).collect();
    let summary = |dropped: Vec<DroppedBin>, stats: Vec<BinStats>| Resampling {
        clock,
        start_h: t0,
        profiles: total,
        trimmed_profiles,
        native_step_minutes: native_h * 60.0,
        planning_step_minutes: step_h * 60.0,
        steps,
        resampled_cells: 0,
        filled_cells: 0,
        filled_gaps: 0,
        as_read: false,
        dropped_bins: dropped,
        bins: stats,
    };
    match (kept_depths.first(), kept_depths.last(), how.band) {
        (None, _, _) | (_, None, _) => {
            let why = match dropped.as_slice() {
                [] => String::new(),
                [one] => format!(" (depth {} m: {})", number(one.depth_m), one.reason),
                all => format!(": {}", listed(all)),
            };
            let refusal = RecordError::NoUsableBin(why);
            if for_report {
                return Ok(Survey {
                    field: None,
                    resampling: summary(dropped, stats),
                    refusal: Some(refusal),
                });
            }
            return Err(refusal);
        }
        (Some(_), Some(_), _) if kept_depths.len() < 2 && for_report => {
            let refusal = RecordError::Field(FieldError::TooFewBins(kept_depths.len()));
            return Ok(Survey {
                field: None,
                resampling: summary(dropped, stats),
                refusal: Some(refusal),
            });
        }
        (_, _, None) => {}
        (Some(&top), Some(&bottom), Some(band)) => {
            if bottom < band.max_depth_m {
                return Err(RecordError::BandNotCovered { deep_end: true, depth_m: bottom, band });
            }
            if top > band.min_depth_m {
                return Err(RecordError::BandNotCovered { deep_end: false, depth_m: top, band });
            }
        }
    }
    let kept = usable.len();
    let mut speeds = vec![0.0; steps * kept];
    let (mut resampled_cells, mut filled_cells, mut filled_gaps) = (0, 0, 0);
    for (j, &b) in usable.iter().enumerate() {
        let r = resample_bin(&valid_of(b), grid, native_h);
        stats[b].kept = true;
        resampled_cells += r.resampled;
        filled_cells += r.filled;
        filled_gaps += r.gaps;
        for (k, v) in r.values.iter().enumerate() {
            speeds[k * kept + j] = *v;
        }
    }
    // The steps counted from the first, k dt exactly: from hours since 1970 the step would
    // carry their rounding (a 5-minute step as 0.08333333331393078 h).
    let labels = (0..steps).map(|k| label(grid.time_h(k))).collect();
    let grid_h: Vec<f64> = (0..steps).map(|k| k as f64 * step_h).collect();
    let field = CurrentField::new(labels, grid_h, kept_depths, speeds)?;
    let report =
        Resampling { resampled_cells, filled_cells, filled_gaps, ..summary(dropped, stats) };
    Ok(Survey { field: Some(field), resampling: report, refusal: None })
}

/// The bins the band needs: those inside it and the nearest outside each end.
fn needed_bins(depths_m: &[f64], band: Band) -> Vec<usize> {
    let above = depths_m.iter().rposition(|&z| z <= band.min_depth_m);
    let below = depths_m.iter().position(|&z| z >= band.max_depth_m);
    let inside = depths_m
        .iter()
        .enumerate()
        .filter(|(_, z)| band.min_depth_m < **z && **z < band.max_depth_m)
        .map(|(b, _)| b);
    above.into_iter().chain(inside).chain(below).collect()
}

#[cfg(test)]
mod tests;
