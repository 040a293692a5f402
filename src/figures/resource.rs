//! The current resource: the distribution of the speed over the record at each depth, and the
//! mean profile, with the operating band marked.

use std::ops::Range;
use std::path::Path;

use plotters::prelude::*;

use super::data::{Extent, check_range, median_step_h};
use super::heatmap::check_field;
use super::render::{Area, DrawResult, Figure, Raster, render};
use super::style::{
    AXIS, LegendEntry, Swatch, colour, house_mesh, legend_strip, lighter, notes, per_step,
    tick_formatter, tick_label, titled,
};
use super::{FigureError, RESOURCE_SIZE_PX};
use crate::field::CurrentField;

/// The percentiles drawn per depth: the outer band, the inner band, the median.
pub const RESOURCE_PERCENTILES: [f64; 5] = [5.0, 25.0, 50.0, 75.0, 95.0];

/// The speed at each depth of `field` over its whole record: the 5–95% and 25–75% percentile
/// bands and the median (over time, per bin, of the finite speeds; linear interpolation
/// between order statistics), and the mean profile, on a speed axis (m/s) from zero against
/// depth (m, the surface at the top, the whole field). `band_m` is the operating band (top,
/// bottom depth in metres, either order), shaded across the plot; a non-finite band is left
/// out. A bin with no finite speed breaks the lines and bands. The note gives the record's
/// length and step. Writes `resource.png` and `resource.svg` in `dir`.
pub fn resource(dir: &Path, field: &CurrentField, band_m: (f64, f64)) -> Result<(), FigureError> {
    const FIG: &str = "resource";
    check_field(FIG, field)?;
    let (steps, bins) = (field.steps(), field.bin_depths_m.len());
    let mut profile = Vec::with_capacity(bins);
    for b in 0..bins {
        let mut speeds: Vec<f64> =
            (0..steps).map(|k| field.speed_m_s[k * bins + b]).filter(|v| v.is_finite()).collect();
        speeds.sort_by(f64::total_cmp);
        let row = if speeds.is_empty() {
            None
        } else {
            let mean = speeds.iter().sum::<f64>() / speeds.len() as f64;
            Some(Row {
                depth_m: field.bin_depths_m[b],
                percentiles_m_s: RESOURCE_PERCENTILES.map(|p| percentile(&speeds, p)),
                mean_m_s: mean,
            })
        };
        profile.push(row);
    }
    let speeds = Extent::of(
        profile.iter().flatten().flat_map(|r| r.percentiles_m_s.into_iter().chain([r.mean_m_s])),
    );
    if speeds.is_empty() {
        return Err(FigureError::Empty { figure: FIG });
    }
    let speed = speeds.padded_from_zero(0.05);
    check_range(FIG, "speed", &speed)?;
    let band = if band_m.0.is_finite() && band_m.1.is_finite() {
        Some((band_m.0.min(band_m.1), band_m.0.max(band_m.1)))
    } else {
        None
    };
    let top = field.bin_depths_m[0].min(0.0);
    let mut z = Extent::of([top, field.bin_depths_m[bins - 1]]);
    if let Some((a, b)) = band {
        z.include(a);
        z.include(b);
    }
    let z = z.padded(0.02).ok_or(FigureError::Empty { figure: FIG })?;
    let z = if top == 0.0 { 0.0..z.end } else { z };
    check_range(FIG, "depth", &z)?;
    let note = format!(
        "Each depth bin's speeds over the {steps} steps of the record ({}, a step {}).",
        record_length(field),
        per_step(median_step_h(&field.times_h)),
    );
    render(dir, &Resource { profile, band, speed, z, note })
}

/// `value` at percentile `p` (0–100) of the ascending, non-empty `sorted`: linear between the
/// order statistics at ranks (n − 1) p / 100 (Hyndman and Fan's type 7).
fn percentile(sorted: &[f64], p: f64) -> f64 {
    let rank = (sorted.len() - 1) as f64 * (p / 100.0).clamp(0.0, 1.0);
    let (lo, hi) = (rank.floor() as usize, rank.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (rank - lo as f64)
}

/// "90 days", "30 h": the span of the record's times plus one step.
fn record_length(field: &CurrentField) -> String {
    let first = field.times_h.first().copied().unwrap_or(0.0);
    let last = field.times_h.last().copied().unwrap_or(0.0);
    let span_h = last - first + median_step_h(&field.times_h).unwrap_or(0.0);
    if span_h >= 48.0 {
        format!("{} days", tick_label(&((span_h / 24.0 * 10.0).round() / 10.0)))
    } else {
        format!("{} h", tick_label(&((span_h * 100.0).round() / 100.0)))
    }
}

/// One bin of the profile.
struct Row {
    depth_m: f64,
    percentiles_m_s: [f64; 5],
    mean_m_s: f64,
}

struct Resource {
    /// Per bin, top to bottom; `None` for a bin without a finite speed.
    profile: Vec<Option<Row>>,
    band: Option<(f64, f64)>,
    speed: Range<f64>,
    /// Depth range, top (shallow) to bottom (deep).
    z: Range<f64>,
    note: String,
}

/// How much lighter than the median the outer and inner percentile bands are, and the
/// operating band's fill (drawn first, under the bands).
const OUTER: f64 = 0.78;
const INNER: f64 = 0.5;
const BAND_FILL: RGBColor = RGBColor(228, 228, 228);

impl Resource {
    /// The runs of consecutive bins with data.
    fn runs(&self) -> Vec<Vec<&Row>> {
        let mut runs = vec![Vec::new()];
        for row in &self.profile {
            match row {
                Some(r) => runs.last_mut().expect("never empty").push(r),
                None => runs.push(Vec::new()),
            }
        }
        runs.retain(|r| !r.is_empty());
        runs
    }
}

impl Figure for Resource {
    const STEM: &'static str = "resource";

    fn size(&self) -> (u32, u32) {
        RESOURCE_SIZE_PX
    }

    fn draw(&self, root: &Area<'_>) -> DrawResult<Vec<Raster>> {
        let body = titled(root, "Current speed by depth over the record")?;
        let blue = colour(0);
        let mut entries = vec![
            LegendEntry {
                label: "5–95% of the time".into(),
                swatch: Swatch::Fill { fill: lighter(blue, OUTER), edge: lighter(blue, OUTER) },
            },
            LegendEntry {
                label: "25–75%".into(),
                swatch: Swatch::Fill { fill: lighter(blue, INNER), edge: lighter(blue, INNER) },
            },
            LegendEntry::line("median", blue, 3, None),
            LegendEntry {
                label: "mean profile".into(),
                swatch: Swatch::Line { colour: colour(1), width: 3, dashed: true, marker: None },
            },
        ];
        if let Some((top, bottom)) = self.band {
            entries.push(LegendEntry {
                label: format!("operating band {}–{} m", tick_label(&top), tick_label(&bottom)),
                swatch: Swatch::Fill { fill: BAND_FILL, edge: AXIS },
            });
        }
        let body = legend_strip(&body, &entries)?;
        let body = notes(&body, std::slice::from_ref(&self.note))?;
        let mut chart = ChartBuilder::on(&body)
            .margin_left(20)
            .margin_right(40)
            .margin_top(6)
            .margin_bottom(10)
            .x_label_area_size(64)
            .y_label_area_size(96)
            .build_cartesian_2d(self.speed.clone(), self.z.end..self.z.start)?;
        // The band first, under the grid.
        if let Some((top, bottom)) = self.band {
            let (s0, s1) = (self.speed.start, self.speed.end);
            chart.draw_series(std::iter::once(Rectangle::new(
                [(s0, top), (s1, bottom)],
                BAND_FILL.filled(),
            )))?;
            for depth in [top, bottom] {
                chart.draw_series(DashedLineSeries::new(
                    [(s0, depth), (s1, depth)],
                    8,
                    6,
                    AXIS.stroke_width(2),
                ))?;
            }
        }
        let (fx, fz) = (tick_formatter(&self.speed, 10), tick_formatter(&self.z, 10));
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.x_desc("current speed (m/s)")
            .y_desc("depth (m)")
            .x_labels(10)
            .y_labels(10)
            .x_label_formatter(&fx)
            .y_label_formatter(&fz)
            .draw()?;
        for run in self.runs() {
            for ((lo, hi), t) in [((0, 4), OUTER), ((1, 3), INNER)] {
                let mut outline: Vec<(f64, f64)> =
                    run.iter().map(|r| (r.percentiles_m_s[lo], r.depth_m)).collect();
                outline.extend(run.iter().rev().map(|r| (r.percentiles_m_s[hi], r.depth_m)));
                chart.draw_series(std::iter::once(Polygon::new(
                    outline,
                    lighter(blue, t).filled(),
                )))?;
            }
            let median = run.iter().map(|r| (r.percentiles_m_s[2], r.depth_m));
            chart.draw_series(LineSeries::new(median, blue.stroke_width(3)))?;
            let mean = run.iter().map(|r| (r.mean_m_s, r.depth_m));
            chart.draw_series(DashedLineSeries::new(mean, 10, 6, colour(1).stroke_width(3)))?;
        }
        Ok(Vec::new())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_interpolate_between_order_statistics() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(percentile(&v, 0.0), 1.0);
        assert_eq!(percentile(&v, 50.0), 3.0);
        assert_eq!(percentile(&v, 100.0), 5.0);
        assert_eq!(percentile(&v, 5.0), 1.2);
        assert_eq!(percentile(&[7.0], 95.0), 7.0);
        assert_eq!(percentile(&[0.0, 10.0], 25.0), 2.5);
    }
}
