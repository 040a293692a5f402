//! Generated power against the two pumping terms over time, in three stacked panels.

use std::ops::Range;
use std::path::Path;

use plotters::coord::ranged1d::Ranged;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::data::{Extent, Line, check_len, check_range, extent_of, finite_segments};
use super::render::{Area, DrawResult, Figure, Raster, render};

use super::style::{
    LegendEntry, NOTE_PX, X_LABELS, colour, draw_line, format_sig, house_mesh, legend_strip,
    reference_line, text_style, tick_formatter, titled,
};
use super::{BREAKDOWN_SIZE_PX, FigureError};

/// One design's power over time, for [`power_breakdown`]: every series as long as `time_h`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerTrace<'a> {
    /// The design's name, shown in the title, e.g. "Case III".
    pub label: &'a str,
    /// Its generator rating Pg, kW: the rated power, marked on the generated-power panel.
    pub generator_rating_kw: f64,
    /// The step times, hours.
    pub time_h: &'a [f64],
    /// Generated power P_OCT in each step, kW.
    pub generated_kw: &'a [f64],
    /// Pumping power to hold depth P_HD in each step, kW.
    pub hold_pump_kw: &'a [f64],
    /// Pumping power to change depth P_CD in each step, kW.
    pub change_pump_kw: &'a [f64],
}

/// One design's generated power against its two pumping terms over time, as three stacked
/// panels sharing the time axis, since pumping is 100-1000 times smaller than generation:
/// P_OCT, P_HD (pumping to hold depth) and P_CD (pumping to change depth), all in kW, each at
/// `time_h` (hours). The title names the design (`trace.label`); the generated-power panel has
/// a labelled dashed line at the rated power Pg (`generator_rating_kw`, left out when it is not
/// finite and positive), where P_OCT saturates. The legend gives each term's mean over the
/// finite values. Writes `power_breakdown.png` and `power_breakdown.svg` in `dir`.
pub fn power_breakdown(dir: &Path, trace: &PowerTrace<'_>) -> Result<(), FigureError> {
    const FIG: &str = "power_breakdown";
    let names = ["generated_kw", "hold_pump_kw", "change_pump_kw"];
    let inputs = [trace.generated_kw, trace.hold_pump_kw, trace.change_pump_kw];
    let time_h = trace.time_h;
    let mut panels = Vec::with_capacity(3);
    for (name, values) in names.iter().zip(inputs) {
        check_len(FIG, || (*name).to_string(), time_h.len(), values.len())?;
        panels.push(Line {
            label: (*name).to_string(),
            segments: finite_segments(time_h, values, 1.0),
        });
    }
    let x = extent_of(&panels, |p| p.0).padded(0.0).ok_or(FigureError::Empty { figure: FIG })?;
    check_range(FIG, "time", &x)?;
    let rated_kw = Some(trace.generator_rating_kw).filter(|p| p.is_finite() && *p > 0.0);
    let mut ys = Vec::with_capacity(3);
    for (i, panel) in panels.iter().enumerate() {
        let mut e: Extent = extent_of(std::slice::from_ref(panel), |p| p.1);
        e.include(0.0);
        if let (0, Some(rated)) = (i, rated_kw) {
            e.include(rated);
        }
        let y = e.padded_from_zero(0.1);
        check_range(FIG, "power", &y)?;
        ys.push(y);
    }
    render(dir, &Breakdown { label: trace.label.to_string(), rated_kw, panels, x, ys })
}

/// The three terms, as the panels and the legend name them: (the legend's name, the axis
/// title). [`super::case_breakdown`] draws the same panels, a bar per case.
pub(super) const TERMS: [(&str, &str); 3] = [
    ("generated P_OCT", "generated (kW)"),
    ("pumping to hold depth P_HD", "hold pumping (kW)"),
    ("pumping to change depth P_CD", "change pumping (kW)"),
];

struct Breakdown {
    label: String,
    /// The rated power Pg, kW, when it can be drawn.
    rated_kw: Option<f64>,
    /// Generated, hold pumping, change pumping (kW).
    panels: Vec<Line>,
    x: Range<f64>,
    ys: Vec<Range<f64>>,
}

impl Figure for Breakdown {
    const STEM: &'static str = "power_breakdown";

    fn size(&self) -> (u32, u32) {
        BREAKDOWN_SIZE_PX
    }

    fn draw(&self, root: &Area<'_>) -> DrawResult<Vec<Raster>> {
        let title = if self.label.is_empty() {
            "Generated power and pumping power over time".to_string()
        } else {
            format!("{}: generated power and pumping power over time", self.label)
        };
        let body = titled(root, &title)?;
        let entries: Vec<LegendEntry> = self
            .panels
            .iter()
            .zip(TERMS)
            .enumerate()
            .map(|(i, (p, (name, _)))| {
                let label = match p.mean_y() {
                    Some(m) => format!("{name} (mean {} kW)", format_sig(m, 3)),
                    None => format!("{name} (no data)"),
                };
                LegendEntry::line(label, colour(i), 2, None)
            })
            .collect();
        let area = legend_strip(&body, &entries)?;
        let (_, h) = area.dim_in_pixel();
        let x_area = 64;
        let panel_h = (h.saturating_sub(x_area)) as i32;
        let top_h = panel_h * 2 / 5;
        let mid_h = panel_h * 3 / 10;
        let (top, rest) = area.split_vertically(top_h);
        let (mid, bottom) = rest.split_vertically(mid_h);
        for (i, (panel_area, panel)) in [top, mid, bottom].iter().zip(&self.panels).enumerate() {
            let last = i == 2;
            let mut chart = ChartBuilder::on(panel_area)
                .margin_left(10)
                .margin_right(30)
                .margin_top(8)
                .margin_bottom(if last { 4 } else { 8 })
                .x_label_area_size(if last { x_area } else { 0 })
                .y_label_area_size(110)
                .build_cartesian_2d(self.x.clone(), self.ys[i].clone())?;
            let n_labels = if i == 0 { 6 } else { 4 };
            let (fx, fy) =
                (tick_formatter(&self.x, X_LABELS), tick_formatter(&self.ys[i], n_labels));
            let mut mesh = chart.configure_mesh();
            house_mesh(&mut mesh);
            mesh.y_labels(n_labels)
                .y_desc(TERMS[i].1)
                .x_label_formatter(&fx)
                .y_label_formatter(&fy);
            if last {
                mesh.x_desc("time since start of data (h)");
            }
            mesh.draw()?;
            draw_line(&mut chart, panel, colour(i).stroke_width(2))?;
            if let (0, Some(rated)) = (i, self.rated_kw) {
                self.draw_rated(&mut chart, rated)?;
            }
        }
        Ok(Vec::new())
    }
}

impl Breakdown {
    /// The dashed line at the rated power, labelled above its right end.
    fn draw_rated<X, Y>(
        &self,
        chart: &mut ChartContext<'_, SVGBackend<'_>, Cartesian2d<X, Y>>,
        rated_kw: f64,
    ) -> DrawResult<()>
    where
        X: Ranged<ValueType = f64>,
        Y: Ranged<ValueType = f64>,
    {
        reference_line(chart, (self.x.start, rated_kw), (self.x.end, rated_kw))?;
        let style = text_style(NOTE_PX).pos(Pos::new(HPos::Right, VPos::Bottom));
        let label = format!("rated power Pg = {} kW", format_sig(rated_kw, 4));
        chart.draw_series(std::iter::once(
            EmptyElement::at((self.x.end, rated_kw)) + Text::new(label, (-8, -4), style),
        ))?;
        Ok(())
    }
}
