//! One bin of a record on the planning steps: its statistics as read, whether it can be used
//! (no gap longer than the limit, not too sparse), and its values resampled onto the steps.

use super::{BinStats, MAX_MISSING_FRACTION, SAME_TIME_FRACTION};

/// Statistics of one bin's values.
pub(super) fn bin_stats(depth_m: f64, values: impl Iterator<Item = f64>, total: usize) -> BinStats {
    let mut valid: Vec<f64> = values.filter(|v| !v.is_nan()).collect();
    let n = valid.len();
    let (mean_m_s, p95_m_s, max_m_s) = match n {
        0 => (f64::NAN, f64::NAN, f64::NAN),
        _ => {
            let mean = valid.iter().sum::<f64>() / n as f64;
            let max = valid.iter().copied().fold(f64::MIN, f64::max);
            // The nearest rank, found by selection rather than a sort.
            let rank = ((0.95 * n as f64).ceil() as usize).clamp(1, n);
            let (_, p95, _) = valid.select_nth_unstable_by(rank - 1, f64::total_cmp);
            (mean, *p95, max)
        }
    };
    let valid_fraction = if total == 0 { 0.0 } else { n as f64 / total as f64 };
    BinStats { depth_m, valid_fraction, mean_m_s, p95_m_s, max_m_s, kept: false }
}

/// The median of the positive differences of `times_h`, h.
pub(super) fn median_step_h(times_h: &[f64]) -> f64 {
    let mut steps: Vec<f64> = times_h.windows(2).map(|w| w[1] - w[0]).collect();
    if steps.is_empty() {
        return f64::NAN;
    }
    let mid = steps.len() / 2;
    let (_, m, _) = steps.select_nth_unstable_by(mid, f64::total_cmp);
    *m
}

/// A median step of jittered records as the step they were meant to have: rounded to the
/// whole minute when within 1 % of one, else to the whole second when within 1 % of one.
pub(super) fn nice_step_h(step_h: f64) -> f64 {
    for unit_h in [1.0 / 60.0, 1.0 / 3600.0] {
        let whole = (step_h / unit_h).round() * unit_h;
        if whole > 0.0 && (step_h - whole).abs() <= 0.01 * whole {
            return whole;
        }
    }
    step_h
}

/// One bin resampled: its values on the steps, and what it took.
pub(super) struct Resampled {
    pub(super) values: Vec<f64>,
    pub(super) resampled: usize,
    pub(super) filled: usize,
    pub(super) gaps: usize,
}

/// Why a bin cannot be used.
pub(super) enum Unusable {
    Sparse(f64),
    Gap { from_h: f64, to_h: f64, missing_steps: usize },
    Empty,
}

/// The planning steps: t_0 + k dt for k < steps.
#[derive(Debug, Clone, Copy)]
pub(super) struct Grid {
    pub(super) t0_h: f64,
    pub(super) step_h: f64,
    pub(super) steps: usize,
}

impl Grid {
    /// The time of step `k`, h.
    pub(super) fn time_h(&self, k: usize) -> f64 {
        self.t0_h + k as f64 * self.step_h
    }
}

/// Whether one bin's valid `(time, value)` samples can be put on `grid`: not empty, no gap
/// longer than `max_gap` steps (the ends of the record included), at most
/// [`MAX_MISSING_FRACTION`] of the `profiles` missing. Nothing of the grid's size is held.
pub(super) fn check_bin(
    valid: &[(f64, f64)],
    profiles: usize,
    grid: Grid,
    native_h: f64,
    max_gap: usize,
) -> Result<(), Unusable> {
    let (Some(&first), Some(&last)) = (valid.first(), valid.last()) else {
        return Err(Unusable::Empty);
    };
    let step_h = grid.step_h;
    let same = SAME_TIME_FRACTION * step_h;
    // A span between two values is a gap when it misses at least one native record.
    let is_gap = |span_h: f64| span_h > 1.5 * native_h;
    let missing_steps = |span_h: f64| ((span_h / step_h) - 1.0).round().max(1.0) as usize;
    let gap_ok = |span_h: f64| span_h <= (max_gap as f64 + 1.0) * step_h + 0.1 * native_h;
    for pair in valid.windows(2) {
        let span = pair[1].0 - pair[0].0;
        if is_gap(span) && !gap_ok(span) {
            let missing_steps = missing_steps(span);
            return Err(Unusable::Gap { from_h: pair[0].0, to_h: pair[1].0, missing_steps });
        }
    }
    let missing = 1.0 - valid.len() as f64 / profiles as f64;
    if missing > MAX_MISSING_FRACTION {
        return Err(Unusable::Sparse(missing));
    }
    let (t0, t_end) = (grid.t0_h, grid.time_h(grid.steps - 1));
    for (edge, span) in [(first.0, first.0 - t0), (last.0, t_end - last.0)] {
        if span > same && span > max_gap as f64 * step_h + 0.1 * native_h {
            let (from_h, to_h) = if edge == first.0 { (t0, edge) } else { (edge, t_end) };
            return Err(Unusable::Gap {
                from_h,
                to_h,
                missing_steps: (span / step_h).round() as usize,
            });
        }
    }
    Ok(())
}

/// Resamples one usable bin's valid `(time, value)` samples onto `grid` ([`check_bin`] passed).
pub(super) fn resample_bin(valid: &[(f64, f64)], grid: Grid, native_h: f64) -> Resampled {
    let step_h = grid.step_h;
    let same = SAME_TIME_FRACTION * step_h;
    let is_gap = |span_h: f64| span_h > 1.5 * native_h;
    let mut out =
        Resampled { values: Vec::with_capacity(grid.steps), resampled: 0, filled: 0, gaps: 0 };
    let mut gap_seen: Option<usize> = None;
    let mut i = 0;
    for t in (0..grid.steps).map(|k| grid.time_h(k)) {
        while i + 1 < valid.len() && valid[i + 1].0 <= t + same {
            i += 1;
        }
        let (ta, va) = valid[i];
        if (t - ta).abs() <= same {
            out.values.push(va);
            continue;
        }
        if t < ta || i + 1 == valid.len() {
            // Before the first value or after the last: the nearest one.
            out.values.push(va);
            if (t - ta).abs() > 0.5 * native_h {
                out.filled += 1;
                if gap_seen != Some(usize::MAX - i) {
                    out.gaps += 1;
                    gap_seen = Some(usize::MAX - i);
                }
            } else {
                out.resampled += 1;
            }
            continue;
        }
        let (tb, vb) = valid[i + 1];
        let w = (t - ta) / (tb - ta);
        out.values.push(va + w * (vb - va));
        if is_gap(tb - ta) {
            out.filled += 1;
            if gap_seen != Some(i) {
                out.gaps += 1;
                gap_seen = Some(i);
            }
        } else {
            out.resampled += 1;
        }
    }
    out
}
