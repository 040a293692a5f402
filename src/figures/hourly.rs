//! Figure 6 of the paper, as differences: the first case's P/m_t per step and the speed at its
//! depth, then what each further case changes against the one before it, step by step.

use std::ops::Range;
use std::path::Path;

use plotters::prelude::*;

use super::data::median_step_h;
use super::data::{Extent, Line, check_len, check_range, finite_segments};
use super::render::{Area, DrawResult, Figure, Raster, render};
use super::style::{
    Decade, LegendEntry, Swatch, X_LABELS, colour, draw_line, format_kw_per_kg, format_sig,
    house_mesh, legend_strip, panel_label, per_step, pixel_columns, reference_line, tick_formatter,
    titled,
};
use super::{FigureError, STACKED_FIGURE_WIDTH_PX};

/// One case of the hourly figure, every vector as long as the figure's `time_h`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HourlyCase {
    /// The case's name, e.g. "Case II".
    pub label: String,
    /// P/m_t of each step: net power of the step over the case's total mass, kW/kg.
    pub power_to_weight_kw_per_kg: Vec<f64>,
    /// Current speed at the case's depth in each step, m/s; empty when not known.
    pub speed_m_s: Vec<f64>,
}

const PANEL_H: u32 = 250;
const FRAME_H: u32 = 190;
const X_AREA: u32 = 64;
/// The shading of the steps in which two cases are in other water.
const OTHER_WATER: RGBColor = RGBColor(200, 200, 200);
/// The colours of P/m_t, of its differences and of the speed: far apart in the palette.
const VALUE: usize = 0;
const DIFFERENCE: usize = 1;
const SPEED: usize = 2;

/// The paper's Figure 6, made to show what differs between the cases, one panel each on a
/// shared time axis: the first case's P/m_t per step (kW/kg); the current speed at its depth
/// (m/s, on an axis from zero, when `speed_m_s` is given); then one panel per further case
/// with its P/m_t per step minus that of the case before it (so with Cases I, II, III:
/// "Case II − Case I", what the rotor changes, and "Case III − Case II", what the generator
/// and tank change), each labelled with the mean difference (the difference of the two cases'
/// P/m_t, as in the tables) and its percentage of the earlier case's. A difference panel shades
/// the steps in which the two cases are in other water (their speeds at the turbine differ;
/// each column at least 2 pixels wide, so one step shows on a long record) and says in how
/// many steps that is and by how much at most, so a difference of 0.0005 m/s reads as tiny.
/// Every panel has one y axis. The titles name the step, taken from `time_h` (the median
/// spacing): "per hour", "per 15 min".
///
/// `time_h`: the step times in hours. `cases`: in order; each vector of a case must be as long
/// as `time_h` ([`FigureError::LengthMismatch`]), except `speed_m_s`, which may be empty.
/// Writes `power_to_weight_hourly.png` and `.svg` in `dir` (the stem keeps the paper's name
/// whatever the step).
pub fn power_to_weight_hourly(
    dir: &Path,
    time_h: &[f64],
    cases: &[HourlyCase],
) -> Result<(), FigureError> {
    const FIG: &str = "power_to_weight_hourly";
    for case in cases {
        let what = |name: &'static str| move || format!("the {name} of case `{}`", case.label);
        check_len(
            FIG,
            what("power_to_weight_kw_per_kg"),
            time_h.len(),
            case.power_to_weight_kw_per_kg.len(),
        )?;
        if !case.speed_m_s.is_empty() {
            check_len(FIG, what("speed_m_s"), time_h.len(), case.speed_m_s.len())?;
        }
    }
    let Some(first) = cases.first() else { return Err(FigureError::Empty { figure: FIG }) };
    let magnitude =
        Extent::of(cases.iter().flat_map(|c| c.power_to_weight_kw_per_kg.iter().copied()));
    if magnitude.is_empty() {
        return Err(FigureError::Empty { figure: FIG });
    }
    // The decade of the first case's mean, so the top axis reads in the tables' mantissas
    // (a mean of 4.35e-4 kW/kg is drawn as 4.35 on an axis of 10⁻⁴ kW/kg).
    let typical = mean(&first.power_to_weight_kw_per_kg).map(f64::abs).filter(|m| *m > 0.0);
    let decade = Decade::of(typical.or(magnitude.magnitude()));
    let scale = decade.factor();

    let value = Line {
        label: first.label.clone(),
        segments: finite_segments(time_h, &first.power_to_weight_kw_per_kg, scale),
    };
    let x =
        Extent::of(time_h.iter().copied()).padded(0.0).ok_or(FigureError::Empty { figure: FIG })?;
    check_range(FIG, "time", &x)?;
    let step_h = median_step_h(time_h);
    let y = Extent::of(value.points().map(|p| p.1)).padded_from_zero(0.08);
    check_range(FIG, "P/m_t", &y)?;
    let speed = Line {
        label: first.label.clone(),
        segments: finite_segments(time_h, &first.speed_m_s, 1.0),
    };
    let speed = if speed.is_empty() {
        None
    } else {
        let y = Extent::of(speed.points().map(|p| p.1)).padded_from_zero(0.08);
        check_range(FIG, "speed", &y)?;
        let mean_m_s = speed.mean_y();
        Some(Speed { line: speed, y, mean_m_s })
    };
    let top = Top { mean_kw_per_kg: mean(&first.power_to_weight_kw_per_kg), value, y };

    let mut differences = Vec::new();
    for pair in cases.windows(2) {
        let (before, after) = (&pair[0], &pair[1]);
        let d_value: Vec<f64> = before
            .power_to_weight_kw_per_kg
            .iter()
            .zip(&after.power_to_weight_kw_per_kg)
            .map(|(p, q)| q - p)
            .collect();
        let value = Line {
            label: format!("{} − {}", after.label, before.label),
            segments: finite_segments(time_h, &d_value, scale),
        };
        let mut e = Extent::of(value.points().map(|p| p.1));
        e.include(0.0);
        let y = e.padded(0.08).unwrap_or(-1.0..1.0);
        check_range(FIG, "P/m_t difference", &y)?;
        let (m_before, m_after) =
            (mean(&before.power_to_weight_kw_per_kg), mean(&after.power_to_weight_kw_per_kg));
        differences.push(Difference {
            value,
            y,
            other_water: other_water(time_h, &before.speed_m_s, &after.speed_m_s),
            mean_kw_per_kg: m_after.zip(m_before).map(|(a, b)| a - b),
            percent: m_after
                .zip(m_before)
                .filter(|(_, b)| *b != 0.0)
                .map(|(a, b)| 100.0 * (a / b - 1.0)),
        });
    }
    render(dir, &Hourly { decade, x, step_h, top, speed, differences })
}

/// The mean of the finite values, if any.
fn mean(values: &[f64]) -> Option<f64> {
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    (!finite.is_empty()).then(|| finite.iter().sum::<f64>() / finite.len() as f64)
}

/// Where two cases are in other water: the steps whose speeds at the turbine differ.
#[derive(Debug, Clone, PartialEq)]
struct OtherWater {
    /// The times of those steps, hours.
    times_h: Vec<f64>,
    /// Of how many steps with both speeds known.
    of: usize,
    /// The largest |speed difference|, m/s.
    largest_m_s: f64,
}

/// The steps in which `before` and `after` (speeds, m/s, at `time_h`) differ; `None` when
/// either case's speeds are not known.
fn other_water(time_h: &[f64], before: &[f64], after: &[f64]) -> Option<OtherWater> {
    if before.is_empty() || after.is_empty() {
        return None;
    }
    let mut out = OtherWater { times_h: Vec::new(), of: 0, largest_m_s: 0.0 };
    for ((&t, &a), &b) in time_h.iter().zip(before).zip(after) {
        if !(t.is_finite() && a.is_finite() && b.is_finite()) {
            continue;
        }
        out.of += 1;
        let d = (b - a).abs();
        if d > 1e-12 * (1.0 + a.abs()) {
            out.times_h.push(t);
            out.largest_m_s = out.largest_m_s.max(d);
        }
    }
    (out.of > 0).then_some(out)
}

struct Top {
    mean_kw_per_kg: Option<f64>,
    value: Line,
    y: Range<f64>,
}

/// The first case's speed at its depth.
struct Speed {
    line: Line,
    y: Range<f64>,
    mean_m_s: Option<f64>,
}

struct Difference {
    value: Line,
    y: Range<f64>,
    /// `None` when the speeds are not known.
    other_water: Option<OtherWater>,
    mean_kw_per_kg: Option<f64>,
    percent: Option<f64>,
}

struct Hourly {
    decade: Decade,
    x: Range<f64>,
    /// The median time step, hours, when there are two finite times.
    step_h: Option<f64>,
    top: Top,
    speed: Option<Speed>,
    differences: Vec<Difference>,
}

impl Figure for Hourly {
    const STEM: &'static str = "power_to_weight_hourly";

    fn size(&self) -> (u32, u32) {
        (STACKED_FIGURE_WIDTH_PX, FRAME_H + PANEL_H * self.panels() as u32)
    }

    fn draw(&self, root: &Area<'_>) -> DrawResult<Vec<Raster>> {
        let per_step = per_step(self.step_h);
        let title = if self.differences.is_empty() {
            format!("Power-to-weight ratio {per_step}")
        } else {
            format!("Power-to-weight ratio {per_step}: the first case, then what each case changes")
        };
        let body = titled(root, &title)?;
        let mut entries =
            vec![LegendEntry::line(format!("P/m_t {per_step}"), colour(VALUE), 2, None)];
        if self.speed.is_some() {
            entries.push(LegendEntry::line(
                "current speed at the turbine's depth",
                colour(SPEED),
                2,
                None,
            ));
        }
        if !self.differences.is_empty() {
            entries.push(LegendEntry::line(
                format!("difference of P/m_t {per_step}"),
                colour(DIFFERENCE),
                2,
                None,
            ));
        }
        if self
            .differences
            .iter()
            .any(|d| d.other_water.as_ref().is_some_and(|o| !o.times_h.is_empty()))
        {
            entries.push(LegendEntry {
                label: "steps in other water (the speeds at the turbine differ)".into(),
                swatch: Swatch::Fill { fill: OTHER_WATER, edge: OTHER_WATER },
            });
        }
        let body = legend_strip(&body, &entries)?;
        let (_, h) = body.dim_in_pixel();
        let n = self.panels();
        let panel_h = (h as i32 - X_AREA as i32) / n as i32;
        let mut rest = body;
        let mut next = |i: usize| {
            let last = i + 1 == n;
            let (panel, below) =
                if last { (rest.clone(), rest.clone()) } else { rest.split_vertically(panel_h) };
            rest = below;
            (panel, last)
        };
        let mut i = 0;

        let unit = self.decade.unit("kW/kg");
        let (panel, last) = next(i);
        i += 1;
        let detail = match self.top.mean_kw_per_kg {
            Some(m) => format!("mean {}", format_kw_per_kg(m)),
            None => String::new(),
        };
        let area = panel_label(&panel, 116, &self.top.value.label, &detail)?;
        let y_title = format!("P/m_t ({unit})");
        self.draw_panel(
            &area,
            last,
            (&self.top.value, &self.top.y, &y_title),
            None,
            colour(VALUE),
        )?;

        if let Some(speed) = &self.speed {
            let (panel, last) = next(i);
            i += 1;
            let detail = match speed.mean_m_s {
                Some(m) => format!("current speed at its depth, mean {m:.2} m/s"),
                None => "current speed at its depth".to_string(),
            };
            let area = panel_label(&panel, 116, &speed.line.label, &detail)?;
            let panel = (&speed.line, &speed.y, "speed at the turbine (m/s)");
            self.draw_panel(&area, last, panel, None, colour(SPEED))?;
        }

        for d in &self.differences {
            let (panel, last) = next(i);
            i += 1;
            let mut detail = match (d.mean_kw_per_kg, d.percent) {
                (Some(m), Some(p)) => format!("mean {} ({p:+.2}%)", self.in_decade(m)),
                (Some(m), None) => format!("mean {}", self.in_decade(m)),
                _ => String::new(),
            };
            if let Some(o) = &d.other_water {
                let sep = if detail.is_empty() { "" } else { "; " };
                if o.times_h.is_empty() {
                    detail.push_str(&format!("{sep}same water in all {} steps", o.of));
                } else {
                    detail.push_str(&format!(
                        "{sep}other water in {} of {} steps, by at most {} m/s",
                        o.times_h.len(),
                        o.of,
                        format_sig(o.largest_m_s, 2)
                    ));
                }
            }
            let area = panel_label(&panel, 116, &d.value.label, &detail)?;
            let y_title = format!("difference ({unit})");
            let shaded = d.other_water.as_ref().map(|o| o.times_h.as_slice());
            self.draw_panel(&area, last, (&d.value, &d.y, &y_title), shaded, colour(DIFFERENCE))?;
        }
        Ok(Vec::new())
    }
}

impl Hourly {
    /// The P/m_t panel, the speed panel if any, one per difference.
    fn panels(&self) -> usize {
        1 + usize::from(self.speed.is_some()) + self.differences.len()
    }

    /// A signed P/m_t difference in the axes' power of ten: `+0.7140×10⁻⁴ kW/kg`.
    fn in_decade(&self, v: f64) -> String {
        self.decade.signed(v, "kW/kg")
    }

    /// One panel: `value` against its axis, over grey columns at the `shaded` step times.
    fn draw_panel(
        &self,
        area: &Area<'_>,
        last: bool,
        (value, y, y_title): (&Line, &Range<f64>, &str),
        shaded: Option<&[f64]>,
        c: RGBColor,
    ) -> DrawResult<()> {
        let mut chart = ChartBuilder::on(area)
            .margin_left(10)
            .margin_right(40)
            .margin_bottom(if last { 6 } else { 12 })
            .margin_top(2)
            .x_label_area_size(if last { X_AREA } else { 0 })
            .y_label_area_size(106)
            .build_cartesian_2d(self.x.clone(), y.clone())?;
        if let Some(times) = shaded.filter(|t| !t.is_empty()) {
            let half = self.step_h.unwrap_or(0.0) / 2.0;
            let plot = chart.plotting_area();
            let height = plot.dim_in_pixel().1 as i32;
            let columns = pixel_columns(times, half, |t| chart.backend_coord(&(t, y.start)).0);
            let base = plot.get_base_pixel().0;
            let pixels = plot.strip_coord_spec();
            for (from, to) in columns {
                pixels.draw(&Rectangle::new(
                    [(from - base, 0), (to - base, height)],
                    OTHER_WATER.filled(),
                ))?;
            }
        }
        let (fx, fy) = (tick_formatter(&self.x, X_LABELS), tick_formatter(y, 5));
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.y_labels(5).y_desc(y_title).x_label_formatter(&fx).y_label_formatter(&fy);
        if last {
            mesh.x_desc("time since start of data (h)");
        }
        mesh.draw()?;
        if y.start < 0.0 && y.end > 0.0 {
            reference_line(&mut chart, (self.x.start, 0.0), (self.x.end, 0.0))?;
        }
        draw_line(&mut chart, value, c.stroke_width(2))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn other_water_counts_the_steps_whose_speeds_differ() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let o = other_water(&t, &[1.0, 1.0, f64::NAN, 2.0], &[1.0, 1.0005, 1.0, 2.0]).unwrap();
        assert_eq!(o.times_h, vec![1.0]);
        assert_eq!(o.of, 3, "the NaN step is not counted");
        assert!((o.largest_m_s - 0.0005).abs() < 1e-12);
        assert_eq!(other_water(&t, &[], &[1.0; 4]), None);
    }
}
