//! A current field as a depth-time raster in viridis, for the depth-path figure.

use std::ops::Range;

use plotters::style::RGBColor;

use super::FigureError;
use super::data::Extent;
use crate::field::CurrentField;

/// The 11 samples of matplotlib's viridis at 0, 0.1, ..., 1 (van der Walt and Smith, 2015).
const VIRIDIS: [(u8, u8, u8); 11] = [
    (0x44, 0x01, 0x54),
    (0x48, 0x24, 0x75),
    (0x41, 0x44, 0x87),
    (0x35, 0x5f, 0x8d),
    (0x2a, 0x78, 0x8e),
    (0x21, 0x91, 0x8c),
    (0x22, 0xa8, 0x84),
    (0x44, 0xbf, 0x70),
    (0x7a, 0xd1, 0x51),
    (0xbd, 0xdf, 0x26),
    (0xfd, 0xe7, 0x25),
];

/// Viridis at `t` in [0, 1] (clamped), linear between the table's samples.
pub(super) fn viridis(t: f64) -> RGBColor {
    sample(&VIRIDIS, t, 0.0)
}

/// The colour scale `table` (two samples or more) at `t` in [0, 1] (clamped; a `t` that is not
/// finite is `nan_at`), linear between its samples.
pub(super) fn sample<const N: usize>(table: &[(u8, u8, u8); N], t: f64, nan_at: f64) -> RGBColor {
    const { assert!(N >= 2, "a colour scale has two samples or more") };
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { nan_at };
    let s = t * (N - 1) as f64;
    let i = (s.floor() as usize).min(N - 2);
    let f = s - i as f64;
    let (a, b) = (table[i], table[i + 1]);
    let mix = |p: u8, q: u8| (f64::from(p) + (f64::from(q) - f64::from(p)) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Colour of a pixel with no data (NaN speed, or outside the field).
pub(super) const NO_DATA: RGBColor = RGBColor(215, 215, 215);

/// The field prepared for rastering: cell edges in time and depth and the colour scale.
pub(super) struct Heat {
    steps: usize,
    bins: usize,
    speed_m_s: Vec<f64>,
    /// `steps + 1` edges, halfway between step times (the first and last half a step out).
    pub time_edges: Vec<f64>,
    /// `bins + 1` edges, halfway between bin depths.
    pub depth_edges: Vec<f64>,
    /// The colour scale, m/s: the speeds of the bins shown (see [`Heat::scale_to`]).
    pub speed: Range<f64>,
}

pub(super) fn cell_edges(centres: &[f64]) -> Vec<f64> {
    let n = centres.len();
    if n == 1 {
        let c = centres[0];
        let half = if c == 0.0 { 0.5 } else { 0.05 * c.abs() };
        return vec![c - half, c + half];
    }
    let mut edges = Vec::with_capacity(n + 1);
    edges.push(centres[0] - (centres[1] - centres[0]) / 2.0);
    for w in centres.windows(2) {
        edges.push((w[0] + w[1]) / 2.0);
    }
    edges.push(centres[n - 1] + (centres[n - 1] - centres[n - 2]) / 2.0);
    edges
}

/// A field a figure can draw: at least one step and one bin, a speed per step and bin, times
/// and bin depths finite and strictly increasing.
pub(super) fn check_field(figure: &'static str, field: &CurrentField) -> Result<(), FigureError> {
    let (steps, bins) = (field.steps(), field.bin_depths_m.len());
    if steps == 0 || bins == 0 {
        return Err(FigureError::Empty { figure });
    }
    if field.speed_m_s.len() != steps * bins {
        return Err(FigureError::LengthMismatch {
            figure,
            what: "the field's speed_m_s".into(),
            expected: steps * bins,
            got: field.speed_m_s.len(),
        });
    }
    let monotone = |v: &[f64]| v.iter().all(|x| x.is_finite()) && v.windows(2).all(|w| w[1] > w[0]);
    if !monotone(&field.times_h) || !monotone(&field.bin_depths_m) {
        return Err(FigureError::Invalid {
            figure,
            message: "the field's times and bin depths must be finite and strictly increasing"
                .into(),
        });
    }
    Ok(())
}

impl Heat {
    /// Checks the field ([`check_field`]) and sets the colour scale to the whole field's
    /// speeds.
    pub fn new(figure: &'static str, field: &CurrentField) -> Result<Heat, FigureError> {
        check_field(figure, field)?;
        let (steps, bins) = (field.steps(), field.bin_depths_m.len());
        let mut depth_edges = cell_edges(&field.bin_depths_m);
        if depth_edges[0] < 0.0 && field.bin_depths_m[0] >= 0.0 {
            depth_edges[0] = 0.0; // the first cell does not reach above the surface
        }
        let speed = Extent::of(field.speed_m_s.iter().copied())
            .padded(0.0)
            .ok_or(FigureError::Empty { figure })?;
        Ok(Heat {
            steps,
            bins,
            speed_m_s: field.speed_m_s.clone(),
            time_edges: cell_edges(&field.times_h),
            depth_edges,
            speed,
        })
    }

    /// Sets the colour scale to the speeds of the bins whose cells overlap the depths `z`
    /// (top to bottom), so the colours resolve the water the figure shows; keeps the whole
    /// field's scale when no bin with a finite speed overlaps.
    pub fn scale_to(&mut self, z: &Range<f64>) {
        let (top, bottom) = (z.start.min(z.end), z.start.max(z.end));
        let shown: Vec<usize> = (0..self.bins)
            .filter(|&b| self.depth_edges[b + 1] > top && self.depth_edges[b] < bottom)
            .collect();
        let mut e = Extent::default();
        for k in 0..self.steps {
            for &b in &shown {
                e.include(self.speed_m_s[k * self.bins + b]);
            }
        }
        if let Some(speed) = e.padded(0.0) {
            self.speed = speed;
        }
    }

    pub fn colour(&self, v: f64) -> RGBColor {
        if v.is_finite() {
            viridis((v - self.speed.start) / (self.speed.end - self.speed.start))
        } else {
            NO_DATA
        }
    }

    /// The cell index whose edges bracket `v`, if any.
    pub fn locate(edges: &[f64], v: f64) -> Option<usize> {
        if !(v >= edges[0] && v <= edges[edges.len() - 1]) {
            return None;
        }
        Some(edges.partition_point(|&e| e <= v).saturating_sub(1).min(edges.len() - 2))
    }

    /// The heatmap as `w x h` RGB pixels covering `x` (hours) and `z` (metres, top to bottom).
    /// A pixel column covering several steps shows their mean speed per bin, so a year of
    /// hourly data draws as fast as a month.
    pub fn raster(&self, (w, h): (u32, u32), x: &Range<f64>, z: &Range<f64>) -> Vec<u8> {
        let (w, h) = (w as usize, h as usize);
        let col_t = |c: f64| x.start + c / w as f64 * (x.end - x.start);
        // Per column: the mean speed per bin over the steps whose time falls in the column, or
        // the step whose cell contains the column's centre.
        let mut columns: Vec<Option<Vec<f64>>> = vec![None; w];
        let mut sums = vec![0.0; w * self.bins];
        let mut counts = vec![0u32; w * self.bins];
        for k in 0..self.steps {
            let t = (self.time_edges[k] + self.time_edges[k + 1]) / 2.0;
            let c = ((t - x.start) / (x.end - x.start) * w as f64).floor();
            if !(c >= 0.0 && c < w as f64) {
                continue;
            }
            let c = c as usize;
            for b in 0..self.bins {
                let v = self.speed_m_s[k * self.bins + b];
                if v.is_finite() {
                    sums[c * self.bins + b] += v;
                    counts[c * self.bins + b] += 1;
                }
            }
        }
        for (c, column) in columns.iter_mut().enumerate() {
            let steps_here = (0..self.bins).any(|b| counts[c * self.bins + b] > 0);
            if steps_here {
                *column = Some(
                    (0..self.bins)
                        .map(|b| {
                            let n = counts[c * self.bins + b];
                            if n > 0 { sums[c * self.bins + b] / f64::from(n) } else { f64::NAN }
                        })
                        .collect(),
                );
            } else if let Some(k) = Self::locate(&self.time_edges, col_t(c as f64 + 0.5)) {
                *column = Some(self.speed_m_s[k * self.bins..(k + 1) * self.bins].to_vec());
            }
        }
        let rows: Vec<Option<usize>> = (0..h)
            .map(|r| {
                Self::locate(
                    &self.depth_edges,
                    z.start + (r as f64 + 0.5) / h as f64 * (z.end - z.start),
                )
            })
            .collect();
        let mut rgb = vec![0u8; w * h * 3];
        for (r, bin) in rows.iter().enumerate() {
            for (c, column) in columns.iter().enumerate() {
                let colour = match (bin, column) {
                    (Some(b), Some(col)) => self.colour(col[*b]),
                    _ => NO_DATA,
                };
                let i = (r * w + c) * 3;
                rgb[i..i + 3].copy_from_slice(&[colour.0, colour.1, colour.2]);
            }
        }
        rgb
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_ends_are_the_table_ends() {
        assert_eq!(viridis(0.0), RGBColor(0x44, 0x01, 0x54));
        assert_eq!(viridis(1.0), RGBColor(0xfd, 0xe7, 0x25));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        assert_eq!(viridis(2.0), viridis(1.0));
    }

    #[test]
    fn locate_finds_the_bracketing_cell() {
        let edges = cell_edges(&[0.0, 1.0, 2.0]);
        assert_eq!(edges, vec![-0.5, 0.5, 1.5, 2.5]);
        assert_eq!(Heat::locate(&edges, -0.5), Some(0));
        assert_eq!(Heat::locate(&edges, 0.7), Some(1));
        assert_eq!(Heat::locate(&edges, 2.5), Some(2));
        assert_eq!(Heat::locate(&edges, 2.6), None);
    }

    #[test]
    fn the_colour_scale_follows_the_depths_shown() {
        // Two steps, bins at 10, 20, 30 m with speeds 3, 2, 1 m/s.
        let field = CurrentField {
            time_labels: vec!["0".into(), "1".into()],
            times_h: vec![0.0, 1.0],
            dt_h: 1.0,
            bin_depths_m: vec![10.0, 20.0, 30.0],
            speed_m_s: vec![3.0, 2.0, 1.0, 3.0, 2.0, 1.0],
        };
        let mut heat = Heat::new("t", &field).unwrap();
        assert_eq!(heat.speed, 1.0..3.0);
        heat.scale_to(&(16.0..34.0)); // the 20 m and 30 m cells
        assert_eq!(heat.speed, 1.0..2.0);
        heat.scale_to(&(500.0..600.0)); // nothing there: unchanged
        assert_eq!(heat.speed, 1.0..2.0);
    }
}
