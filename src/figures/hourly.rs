//! Figure 6 of the paper, as differences: the first case's hourly P/m_t, then what each further
//! case changes against the one before it, hour by hour.

use std::ops::Range;
use std::path::Path;

use plotters::prelude::*;

use super::data::{Extent, Line, check_len, check_range, finite_segments};
use super::render::{Area, DrawResult, Figure, Raster, render};
use super::style::{
    AXIS, AXIS_TITLE_PX, Decade, LegendEntry, TICK_PX, X_LABELS, colour, draw_line,
    format_kw_per_kg, house_mesh, legend_strip, lighter, panel_label, reference_line, text_style,
    tick_formatter, titled,
};
use super::{FigureError, STACKED_FIGURE_WIDTH_PX};

/// One case of the hourly figure, every vector as long as the figure's `time_h`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HourlyCase {
    /// The case's name, e.g. "Case II".
    pub label: String,
    /// Hourly P/m_t: net power of the step over the case's total mass, kW/kg.
    pub power_to_weight_kw_per_kg: Vec<f64>,
    /// Current speed at the case's depth in each step, m/s; empty when not known.
    pub speed_m_s: Vec<f64>,
}

/// How much lighter (towards white) a speed line is than the line it explains.
const SPEED_TINT: f64 = 0.55;
const PANEL_H: u32 = 250;
const FRAME_H: u32 = 190;
const X_AREA: u32 = 64;

/// The paper's Figure 6, made to show what differs between the cases: a top panel with the
/// first case's hourly P/m_t (kW/kg, left axis) and the current speed at its depth (m/s, right
/// axis), then one panel per further case with its hourly P/m_t minus that of the case before
/// it (so with Cases I, II, III: "Case II − Case I", what the rotor changes, and
/// "Case III − Case II", what the generator and tank change), each labelled with the mean
/// difference (the difference of the two cases' P/m_t, as in the tables) and its percentage of
/// the earlier case's. Where the two cases fly in different water, the difference of their
/// speeds at the turbine is drawn against the panel's right axis; where it is zero everywhere,
/// that axis is left out.
///
/// `time_h`: the step times in hours. `cases`: in order; each vector of a case must be as long
/// as `time_h` ([`FigureError::LengthMismatch`]), except `speed_m_s`, which may be empty.
/// Writes `power_to_weight_hourly.png` and `.svg` in `dir`.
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
    let speed = Line {
        label: format!("{} speed", first.label),
        segments: finite_segments(time_h, &first.speed_m_s, 1.0),
    };
    let x =
        Extent::of(time_h.iter().copied()).padded(0.0).ok_or(FigureError::Empty { figure: FIG })?;
    check_range(FIG, "time", &x)?;
    let y = Extent::of(value.points().map(|p| p.1)).padded_from_zero(0.08);
    let y_speed = Extent::of(speed.points().map(|p| p.1)).padded_from_zero(0.08);
    check_range(FIG, "P/m_t", &y)?;
    check_range(FIG, "speed", &y_speed)?;
    let top =
        Top { mean_kw_per_kg: mean(&first.power_to_weight_kw_per_kg), value, speed, y, y_speed };

    let mut differences = Vec::new();
    for pair in cases.windows(2) {
        let (before, after) = (&pair[0], &pair[1]);
        let diff = |a: &[f64], b: &[f64]| -> Vec<f64> {
            if a.is_empty() || b.is_empty() {
                return Vec::new();
            }
            a.iter().zip(b).map(|(p, q)| q - p).collect()
        };
        let d_value = diff(&before.power_to_weight_kw_per_kg, &after.power_to_weight_kw_per_kg);
        let d_speed = diff(&before.speed_m_s, &after.speed_m_s);
        let value = Line {
            label: format!("{} − {}", after.label, before.label),
            segments: finite_segments(time_h, &d_value, scale),
        };
        let speed = Line { label: String::new(), segments: finite_segments(time_h, &d_speed, 1.0) };
        let mut e = Extent::of(value.points().map(|p| p.1));
        e.include(0.0);
        let y = e.padded(0.08).unwrap_or(-1.0..1.0);
        check_range(FIG, "P/m_t difference", &y)?;
        let s = Extent::of(speed.points().map(|p| p.1));
        let y_speed = match s.magnitude() {
            Some(m) if m > 0.0 => Some(aligned_zero(&y, &s)),
            _ => None,
        };
        if let Some(r) = &y_speed {
            check_range(FIG, "speed difference", r)?;
        }
        let (m_before, m_after) =
            (mean(&before.power_to_weight_kw_per_kg), mean(&after.power_to_weight_kw_per_kg));
        differences.push(Difference {
            value,
            speed,
            y,
            y_speed,
            mean_kw_per_kg: m_after.zip(m_before).map(|(a, b)| a - b),
            percent: m_after
                .zip(m_before)
                .filter(|(_, b)| *b != 0.0)
                .map(|(a, b)| 100.0 * (a / b - 1.0)),
        });
    }
    render(dir, &Hourly { decade, x, top, differences })
}

/// The mean of the finite values, if any.
fn mean(values: &[f64]) -> Option<f64> {
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    (!finite.is_empty()).then(|| finite.iter().sum::<f64>() / finite.len() as f64)
}

/// A right-axis range holding `values` whose zero sits at the height of the left axis' zero:
/// `left` scaled by the smallest factor that fits.
fn aligned_zero(left: &Range<f64>, values: &Extent) -> Range<f64> {
    let (lo, hi) = (values.lo.unwrap_or(0.0).min(0.0), values.hi.unwrap_or(0.0).max(0.0));
    let mut k: f64 = 0.0;
    if left.end > 0.0 {
        k = k.max(hi / left.end);
    }
    if left.start < 0.0 {
        k = k.max(lo / left.start);
    }
    if !(k.is_finite() && k > 0.0) {
        return values.symmetric(0.1);
    }
    let k = k * 1.05;
    left.start * k..left.end * k
}

struct Top {
    mean_kw_per_kg: Option<f64>,
    value: Line,
    speed: Line,
    y: Range<f64>,
    y_speed: Range<f64>,
}

struct Difference {
    value: Line,
    speed: Line,
    y: Range<f64>,
    /// `None` when the speeds do not differ (or are not known).
    y_speed: Option<Range<f64>>,
    mean_kw_per_kg: Option<f64>,
    percent: Option<f64>,
}

struct Hourly {
    decade: Decade,
    x: Range<f64>,
    top: Top,
    differences: Vec<Difference>,
}

impl Figure for Hourly {
    const STEM: &'static str = "power_to_weight_hourly";

    fn size(&self) -> (u32, u32) {
        (STACKED_FIGURE_WIDTH_PX, FRAME_H + PANEL_H * (1 + self.differences.len() as u32))
    }

    fn draw(&self, root: &Area<'_>) -> DrawResult<Vec<Raster>> {
        let body = titled(
            root,
            "Hourly power-to-weight ratio: the first case, then what each case changes",
        )?;
        let mut entries = vec![LegendEntry::line("hourly P/m_t", colour(0), 2, None)];
        if !self.top.speed.is_empty() {
            entries.push(LegendEntry::line(
                "current speed at the turbine's depth (right axis)",
                lighter(colour(0), SPEED_TINT),
                3,
                None,
            ));
        }
        if !self.differences.is_empty() {
            entries.push(LegendEntry::line("difference of hourly P/m_t", colour(1), 2, None));
        }
        if self.differences.iter().any(|d| d.y_speed.is_some()) {
            entries.push(LegendEntry::line(
                "difference of the speed at the turbine (right axis)",
                lighter(colour(1), SPEED_TINT),
                3,
                None,
            ));
        }
        let body = legend_strip(&body, &entries)?;
        let (_, h) = body.dim_in_pixel();
        let n = 1 + self.differences.len() as i32;
        let panel_h = (h as i32 - X_AREA as i32) / n;
        let (mut panel, mut rest) =
            if n > 1 { body.split_vertically(panel_h) } else { (body.clone(), body.clone()) };
        let unit = self.decade.unit("kW/kg");
        let detail = match self.top.mean_kw_per_kg {
            Some(m) => format!("mean {}", format_kw_per_kg(m)),
            None => String::new(),
        };
        let area = panel_label(&panel, 116, &self.top.value.label, &detail)?;
        let top = &self.top;
        let speed = (!top.speed.is_empty()).then_some((
            &top.speed,
            &top.y_speed,
            "speed at the turbine (m/s)",
        ));
        self.draw_panel(
            &area,
            n == 1,
            (&top.value, &top.y, format!("P/m_t ({unit})")),
            speed,
            colour(0),
        )?;
        for (i, d) in self.differences.iter().enumerate() {
            let last = i + 2 == n as usize;
            (panel, rest) =
                if last { (rest.clone(), rest.clone()) } else { rest.split_vertically(panel_h) };
            let detail = match (d.mean_kw_per_kg, d.percent) {
                (Some(m), Some(p)) => format!("mean {} ({p:+.2}%)", self.in_decade(m)),
                (Some(m), None) => format!("mean {}", self.in_decade(m)),
                _ => String::new(),
            };
            let area = panel_label(&panel, 116, &d.value.label, &detail)?;
            let speed = d.y_speed.as_ref().map(|r| (&d.speed, r, "speed difference (m/s)"));
            self.draw_panel(
                &area,
                last,
                (&d.value, &d.y, format!("difference ({unit})")),
                speed,
                colour(1),
            )?;
        }
        Ok(Vec::new())
    }
}

impl Hourly {
    /// A signed P/m_t difference in the axes' power of ten: `+0.7140×10⁻⁴ kW/kg`.
    fn in_decade(&self, v: f64) -> String {
        self.decade.signed(v, "kW/kg")
    }

    /// One panel: `value` on the left axis, `speed` (if any) tinted on the right.
    fn draw_panel(
        &self,
        area: &Area<'_>,
        last: bool,
        (value, y, y_title): (&Line, &Range<f64>, String),
        speed: Option<(&Line, &Range<f64>, &str)>,
        c: RGBColor,
    ) -> DrawResult<()> {
        let y_right = speed.map_or(0.0..1.0, |s| s.1.clone());
        let mut chart = ChartBuilder::on(area)
            .margin_left(10)
            .margin_right(10)
            .margin_bottom(if last { 6 } else { 12 })
            .margin_top(2)
            .x_label_area_size(if last { X_AREA } else { 0 })
            .y_label_area_size(106)
            .right_y_label_area_size(106)
            .build_cartesian_2d(self.x.clone(), y.clone())?
            .set_secondary_coord(self.x.clone(), y_right.clone());
        let (fx, fy) = (tick_formatter(&self.x, X_LABELS), tick_formatter(y, 5));
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.y_labels(5).y_desc(y_title).x_label_formatter(&fx).y_label_formatter(&fy);
        if last {
            mesh.x_desc("time since start of data (h)");
        }
        mesh.draw()?;
        if let Some((line, _, title)) = speed {
            let fs = tick_formatter(&y_right, 5);
            chart
                .configure_secondary_axes()
                .axis_style(AXIS)
                .label_style(text_style(TICK_PX))
                .axis_desc_style(text_style(AXIS_TITLE_PX))
                .y_labels(5)
                .y_label_formatter(&fs)
                .y_desc(title)
                .draw()?;
            // Speeds first and lighter, so the power-to-weight line reads on top.
            let style = lighter(c, SPEED_TINT).stroke_width(2);
            for segment in &line.segments {
                chart.draw_secondary_series(LineSeries::new(segment.iter().copied(), style))?;
            }
        }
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
    fn the_right_axis_zero_lines_up_with_the_left() {
        let left = -1.0..3.0;
        let r = aligned_zero(&left, &Extent::of([-0.5, 0.2]));
        // zero at the same fraction of the height: 1/4 from the bottom
        assert!(((0.0 - r.start) / (r.end - r.start) - 0.25).abs() < 1e-12);
        assert!(r.start <= -0.5 && r.end >= 0.2);
    }
}
