//! Figure 5 of the paper: the relative change of P/m_t against the change of each design
//! variable, one panel per variable, each on its own scale.

use std::ops::Range;
use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::data::{Line, check_range, clean_all, extent_of};
use super::render::{Area, DrawResult, Figure, Raster, render};
use super::style::{
    AXIS_TITLE_PX, GRID, X_LABELS, Y_LABELS, colour, draw_line, format_kw_per_kg, house_mesh,
    marker, marker_element, notes, panel_label, reference_line, text_style, tick_formatter, titled,
};
use super::{FigureError, LINE_FIGURE_SIZE_PX, Series};

/// The y axis title of every panel's relative change.
const Y_TITLE: &str = "change of P/m_t from the base design (%)";
/// The shared x axis title.
const X_TITLE: &str = "change of the design variable from the base design (%)";

/// Figure 5 of the paper: how P/m_t changes with each design variable, as the relative change
/// `100 (y / base - 1)` in percent, one panel per series (labelled with its label and the
/// range of the change), each panel on its own y scale so that a variable with a 0.3% effect
/// is as readable as one with 16%.
///
/// `base_power_to_weight_kw_per_kg`: P/m_t of the base design in kW/kg (the value every
/// series has at 0%), stated in a note under the title; it must be finite and non-zero
/// ([`FigureError::Invalid`] otherwise). `series`: one per design variable (d, Pg, nu),
/// `x` = change of the variable from the base design in percent, `y` = P/m_t in kW/kg. Each
/// is drawn as a line with markers at the samples. Writes `sensitivity.png` and
/// `sensitivity.svg` in `dir`.
pub fn sensitivity(
    dir: &Path,
    base_power_to_weight_kw_per_kg: f64,
    series: &[Series],
) -> Result<(), FigureError> {
    const FIG: &str = "sensitivity";
    let base = base_power_to_weight_kw_per_kg;
    if !(base.is_finite() && base != 0.0) {
        return Err(FigureError::Invalid {
            figure: FIG,
            message: format!("the base design's P/m_t must be finite and non-zero, not {base}"),
        });
    }
    // The relative change, percent: y' = 100 (y / base - 1), as one map of y.
    let relative: Vec<Series> = series
        .iter()
        .map(|s| Series { y: s.y.iter().map(|y| 100.0 * (y / base - 1.0)).collect(), ..s.clone() })
        .collect();
    let lines = clean_all(FIG, &relative, 1.0)?;
    let lines: Vec<Line> = lines.into_iter().filter(|l| !l.is_empty()).collect();
    let x = extent_of(&lines, |p| p.0).padded(0.04).ok_or(FigureError::Empty { figure: FIG })?;
    check_range(FIG, "x", &x)?;
    let mut panels = Vec::with_capacity(lines.len());
    for (i, line) in lines.into_iter().enumerate() {
        let mut e = extent_of(std::slice::from_ref(&line), |p| p.1);
        e.include(0.0); // the base value, so each panel shows where 0% is
        let y = e.padded(0.1).ok_or(FigureError::Empty { figure: FIG })?;
        check_range(FIG, "y", &y)?;
        panels.push(Panel { index: i, line, y });
    }
    render(dir, &Sensitivity { base, panels, x })
}

struct Panel {
    /// Position among the drawn series (colour, marker).
    index: usize,
    line: Line,
    y: Range<f64>,
}

impl Panel {
    /// "-16.3% to +16.4%": the range of the change over the sweep.
    fn detail(&self) -> String {
        let e = extent_of(std::slice::from_ref(&self.line), |p| p.1);
        match (e.lo, e.hi) {
            (Some(lo), Some(hi)) => format!("{} to {}", signed_percent(lo), signed_percent(hi)),
            _ => String::new(),
        }
    }
}

/// `+16.4%`, `-0.251%`, `0%` with three significant digits (ASCII signs, as the ticks).
fn signed_percent(v: f64) -> String {
    if v.abs() < 5e-7 {
        return "0%".to_string();
    }
    let digits = (2 - v.abs().log10().floor() as i32).clamp(0, 6) as usize;
    let sign = if v > 0.0 { "+" } else { "-" };
    format!("{sign}{:.digits$}%", v.abs())
}

struct Sensitivity {
    base: f64,
    panels: Vec<Panel>,
    x: Range<f64>,
}

impl Figure for Sensitivity {
    const STEM: &'static str = "sensitivity";

    fn size(&self) -> (u32, u32) {
        LINE_FIGURE_SIZE_PX
    }

    fn draw(&self, root: &Area<'_>) -> DrawResult<Vec<Raster>> {
        let body =
            titled(root, "Sensitivity of the power-to-weight ratio to each design variable")?;
        let body = notes(
            &body,
            &[format!(
                "Base design: P/m_t = {}. Each panel has its own y scale.",
                format_kw_per_kg(self.base)
            )],
        )?;
        let x_title_h = AXIS_TITLE_PX as i32 + 16;
        let (_, h) = body.dim_in_pixel();
        let (plots, x_title) = body.split_vertically(h as i32 - x_title_h);
        let n = self.panels.len().max(1);
        let (w, _) = plots.dim_in_pixel();
        // The first panel also holds the y axis title.
        let y_title_w = 40;
        let (y_title, row) = plots.split_horizontally(y_title_w);
        let areas = row.split_evenly((1, n));
        for (panel, area) in self.panels.iter().zip(&areas) {
            self.draw_panel(area, panel)?;
        }
        let style = text_style(AXIS_TITLE_PX);
        let (_, plots_h) = y_title.dim_in_pixel();
        y_title.draw(&Text::new(
            Y_TITLE,
            (y_title_w / 2, plots_h as i32 / 2),
            style
                .clone()
                .transform(FontTransform::Rotate270)
                .pos(Pos::new(HPos::Center, VPos::Center)),
        ))?;
        x_title.draw(&Text::new(
            X_TITLE,
            (y_title_w + (w as i32 - y_title_w) / 2, x_title_h / 2),
            style.pos(Pos::new(HPos::Center, VPos::Center)),
        ))?;
        Ok(Vec::new())
    }
}

impl Sensitivity {
    fn draw_panel(&self, area: &Area<'_>, panel: &Panel) -> DrawResult<()> {
        let y_area = 72;
        let area = panel_label(area, y_area + 10, &panel.line.label, &panel.detail())?;
        let mut chart = ChartBuilder::on(&area)
            .margin_left(10)
            .margin_right(24)
            .margin_bottom(4)
            .margin_top(4)
            .x_label_area_size(36)
            .y_label_area_size(y_area)
            .build_cartesian_2d(self.x.clone(), panel.y.clone())?;
        let (fx, fy) = (tick_formatter(&self.x, X_LABELS / 2), tick_formatter(&panel.y, Y_LABELS));
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.x_labels(X_LABELS / 2).x_label_formatter(&fx).y_label_formatter(&fy).draw()?;
        if self.x.start < 0.0 && self.x.end > 0.0 {
            reference_line(&mut chart, (0.0, panel.y.start), (0.0, panel.y.end))?;
        }
        chart.draw_series(LineSeries::new(
            [(self.x.start, 0.0), (self.x.end, 0.0)],
            GRID.mix(1.0).stroke_width(2),
        ))?;
        let c = colour(panel.index);
        draw_line(&mut chart, &panel.line, c.stroke_width(3))?;
        let m = marker(panel.index);
        chart.draw_series(panel.line.points().map(|&p| marker_element!(p, m, c)))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signed_percent_keeps_three_digits() {
        assert_eq!(signed_percent(16.37), "+16.4%");
        assert_eq!(signed_percent(-0.2512), "-0.251%");
        assert_eq!(signed_percent(0.0), "0%");
        assert_eq!(signed_percent(-3.0), "-3.00%");
    }
}
