//! Input preparation shared by the figures: finite runs of points, extents, range checks.

use std::ops::Range;

use super::{FigureError, Series};

/// A cleaned line: runs of finite points (a non-finite value breaks the line), y scaled.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Line {
    pub label: String,
    pub segments: Vec<Vec<(f64, f64)>>,
}

impl Line {
    pub fn points(&self) -> impl Iterator<Item = &(f64, f64)> {
        self.segments.iter().flatten()
    }

    pub fn is_empty(&self) -> bool {
        self.segments.is_empty()
    }

    /// Mean of the finite y values, if any.
    pub fn mean_y(&self) -> Option<f64> {
        let (sum, n) = self.points().fold((0.0, 0usize), |(s, n), p| (s + p.1, n + 1));
        (n > 0).then(|| sum / n as f64)
    }
}

/// The runs of points where both `x` and `y * y_scale` are finite.
pub(super) fn finite_segments(x: &[f64], y: &[f64], y_scale: f64) -> Vec<Vec<(f64, f64)>> {
    let mut segments = Vec::new();
    let mut current = Vec::new();
    for (&xi, &yi) in x.iter().zip(y) {
        let yi = yi * y_scale;
        if xi.is_finite() && yi.is_finite() {
            current.push((xi, yi));
        } else if !current.is_empty() {
            segments.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        segments.push(current);
    }
    segments
}

/// `Err(LengthMismatch)` unless `got == expected`.
pub(super) fn check_len(
    figure: &'static str,
    what: impl FnOnce() -> String,
    expected: usize,
    got: usize,
) -> Result<(), FigureError> {
    if got == expected {
        Ok(())
    } else {
        Err(FigureError::LengthMismatch { figure, what: what(), expected, got })
    }
}

/// Every series cleaned, `y` multiplied by `y_scale`; a series may end up empty.
pub(super) fn clean_all_allow_empty(
    figure: &'static str,
    series: &[Series],
    y_scale: f64,
) -> Result<Vec<Line>, FigureError> {
    series
        .iter()
        .map(|s| {
            check_len(
                figure,
                || format!("the y values of series `{}`", s.label),
                s.x.len(),
                s.y.len(),
            )?;
            Ok(Line { label: s.label.clone(), segments: finite_segments(&s.x, &s.y, y_scale) })
        })
        .collect()
}

/// As [`clean_all_allow_empty`], but at least one series must have a finite point.
pub(super) fn clean_all(
    figure: &'static str,
    series: &[Series],
    y_scale: f64,
) -> Result<Vec<Line>, FigureError> {
    let lines = clean_all_allow_empty(figure, series, y_scale)?;
    if lines.iter().all(Line::is_empty) {
        return Err(FigureError::Empty { figure });
    }
    Ok(lines)
}

/// The smallest and largest of some finite values (none yet: both `None`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct Extent {
    pub lo: Option<f64>,
    pub hi: Option<f64>,
}

impl Extent {
    pub fn of(values: impl IntoIterator<Item = f64>) -> Extent {
        let mut e = Extent::default();
        for v in values {
            e.include(v);
        }
        e
    }

    pub fn include(&mut self, v: f64) {
        if v.is_finite() {
            self.lo = Some(self.lo.map_or(v, |lo| lo.min(v)));
            self.hi = Some(self.hi.map_or(v, |hi| hi.max(v)));
        }
    }

    pub fn merge(&mut self, other: &Extent) {
        for v in [other.lo, other.hi].into_iter().flatten() {
            self.include(v);
        }
    }

    pub fn is_empty(&self) -> bool {
        self.lo.is_none()
    }

    /// The largest absolute value, if any.
    pub fn magnitude(&self) -> Option<f64> {
        Some(self.lo?.abs().max(self.hi?.abs()))
    }

    /// The range widened by `frac` of its span on each side; a constant widened so it shows.
    pub fn padded(&self, frac: f64) -> Option<Range<f64>> {
        let (lo, hi) = (self.lo?, self.hi?);
        let scale = lo.abs().max(hi.abs());
        if hi - lo <= 1e-9 * scale || hi == lo {
            let pad = if scale == 0.0 { 1.0 } else { 0.1 * scale };
            return Some(lo - pad..hi + pad);
        }
        let pad = (hi - lo) * frac;
        Some(lo - pad..hi + pad)
    }

    /// For quantities drawn from zero (power, speed): when all values are >= 0 the range runs
    /// from a little below 0 (so a line at 0 does not hide in the axis) to `frac` above the top.
    pub fn padded_from_zero(&self, frac: f64) -> Range<f64> {
        match (self.lo, self.hi) {
            (Some(lo), Some(hi)) if lo >= 0.0 => {
                let hi = if hi > 0.0 { hi } else { 1.0 };
                -0.03 * hi..hi * (1.0 + frac)
            }
            (None, _) | (_, None) => -0.03..1.0 + frac,
            _ => self.padded(frac).unwrap_or(0.0..1.0),
        }
    }

    /// For a logarithmic axis of positive values: `factor` out on each side (a single value
    /// gets a decade around it).
    pub fn log_padded(&self, factor: f64) -> Option<Range<f64>> {
        let (lo, hi) = (self.lo?, self.hi?);
        if lo <= 0.0 {
            return None;
        }
        if hi / lo < 1.0 + 1e-9 { Some(lo / 3.0..hi * 3.0) } else { Some(lo / factor..hi * factor) }
    }
}

pub(super) fn extent_of(lines: &[Line], pick: impl Fn(&(f64, f64)) -> f64) -> Extent {
    Extent::of(lines.iter().flat_map(|l| l.points()).map(pick))
}

/// `Err(Range)` unless `r` is a finite, non-empty interval whose span is finite too.
pub(super) fn check_range(
    figure: &'static str,
    axis: &'static str,
    r: &Range<f64>,
) -> Result<(), FigureError> {
    if r.start.is_finite() && r.end.is_finite() && (r.end - r.start).is_finite() && r.end > r.start
    {
        Ok(())
    } else {
        Err(FigureError::Range { figure, axis })
    }
}

/// A held-then-changed quantity (a best-so-far value, a depth held for a step) as steps: the
/// value holds until the next point.
pub(super) fn steps_of(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(points.len() * 2);
    for (i, &p) in points.iter().enumerate() {
        if i > 0 {
            out.push((p.0, points[i - 1].1));
        }
        out.push(p);
    }
    out
}

/// The median spacing of consecutive finite, increasing times (hours): the record's step,
/// robust to a gap; `None` with fewer than two such times.
pub(super) fn median_step_h(time_h: &[f64]) -> Option<f64> {
    let mut steps: Vec<f64> =
        time_h.windows(2).map(|w| w[1] - w[0]).filter(|d| d.is_finite() && *d > 0.0).collect();
    if steps.is_empty() {
        return None;
    }
    steps.sort_by(f64::total_cmp);
    Some(steps[steps.len() / 2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_step_is_the_median_spacing() {
        assert_eq!(median_step_h(&[0.0, 0.25, 0.5, 3.0, 3.25]), Some(0.25));
        assert_eq!(median_step_h(&[0.0, f64::NAN, 1.0, 2.0]), Some(1.0));
        assert_eq!(median_step_h(&[5.0]), None);
        assert_eq!(median_step_h(&[2.0, 1.0]), None);
    }

    #[test]
    fn constant_extent_is_padded() {
        let r = Extent::of([5.0, 5.0]).padded(0.1).unwrap();
        assert!(r.start < 5.0 && r.end > 5.0);
        let r = Extent::of([0.0]).padded(0.1).unwrap();
        assert_eq!(r, -1.0..1.0);
        assert!(Extent::of([f64::NAN]).padded(0.1).is_none());
    }

    #[test]
    fn nan_breaks_a_line_into_segments() {
        let s = finite_segments(&[0.0, 1.0, 2.0, 3.0], &[1.0, f64::NAN, 2.0, 3.0], 1.0);
        assert_eq!(s, vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
    }

    #[test]
    fn log_ranges() {
        assert_eq!(Extent::of([2.0]).log_padded(2.0), Some(2.0 / 3.0..6.0));
        assert_eq!(Extent::of([1.0, 100.0]).log_padded(2.0), Some(0.5..200.0));
        assert_eq!(Extent::of([0.0, 1.0]).log_padded(2.0), None);
    }

    #[test]
    fn steps_hold_the_value_until_the_next_point() {
        assert_eq!(
            steps_of(&[(1.0, 5.0), (3.0, 6.0), (4.0, 2.0)]),
            vec![(1.0, 5.0), (3.0, 5.0), (3.0, 6.0), (4.0, 6.0), (4.0, 2.0)]
        );
    }

    #[test]
    fn mean_of_a_line_skips_the_holes() {
        let line = Line {
            label: "l".into(),
            segments: finite_segments(&[0.0, 1.0, 2.0], &[1.0, f64::NAN, 3.0], 1.0),
        };
        assert_eq!(line.mean_y(), Some(2.0));
    }
}
