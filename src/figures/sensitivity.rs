//! The sensitivity of P/m_t to each design variable (the paper's Figure 5 as a tornado chart):
//! the relative change of P/m_t at the two ends of each variable's sweep, all on one axis,
//! sorted by size.

use std::ops::Range;
use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::data::{Extent, Line, check_range, clean_all};
use super::render::{Area, DrawResult, Figure, Raster, render};
use super::style::{
    AXIS_TITLE_PX, LegendEntry, NOTE_PX, Swatch, TEXT, X_LABELS, colour, format_kw_per_kg,
    house_mesh, legend_strip, lighter, notes, reference_line, text_style, tick_formatter, titled,
};
use super::{FigureError, LINE_FIGURE_SIZE_PX, Series};

/// How P/m_t changes with each design variable around a centre design, as a tornado chart: for
/// each series, the relative change `100 (y / centre - 1)` in percent at the lowest and at the
/// highest change of the variable it holds, as two horizontal bars from 0 (the upper half of
/// the row for the lowest, the lower half for the highest), all on one shared axis so that a
/// variable with a 16% effect dwarfs one with 0.04% at a glance, and each bar's value written
/// at its end so that the small ones stay readable. Rows are sorted by their largest change,
/// the largest on top; each row is labelled with the series' label and its sweep's range.
///
/// `centre_label`: what the sweeps are centred on, as a noun phrase ("the base design", "the
/// given design"), used in the title and axis title. `centre_power_to_weight_kw_per_kg`: its
/// P/m_t in kW/kg (the value every series has at 0%), stated in a note; it must be finite and
/// non-zero ([`FigureError::Invalid`] otherwise). `series`: one per design variable, `x` =
/// change of the variable from the centre in percent, `y` = P/m_t in kW/kg; points with a
/// non-finite value are left out, a series with none is left out. A series whose every `x` is
/// the same draws one bar over its whole row. Writes `sensitivity.png` and `sensitivity.svg`
/// in `dir`.
pub fn sensitivity(
    dir: &Path,
    centre_label: &str,
    centre_power_to_weight_kw_per_kg: f64,
    series: &[Series],
) -> Result<(), FigureError> {
    const FIG: &str = "sensitivity";
    let centre = centre_power_to_weight_kw_per_kg;
    if !(centre.is_finite() && centre != 0.0) {
        return Err(FigureError::Invalid {
            figure: FIG,
            message: format!("the centre design's P/m_t must be finite and non-zero, not {centre}"),
        });
    }
    // The relative change, percent: y' = 100 (y / centre - 1), as one map of y.
    let relative: Vec<Series> = series
        .iter()
        .map(|s| Series {
            y: s.y.iter().map(|y| 100.0 * (y / centre - 1.0)).collect(),
            ..s.clone()
        })
        .collect();
    let mut rows: Vec<Row> = clean_all(FIG, &relative, 1.0)?
        .into_iter()
        .enumerate()
        .filter_map(|(index, line)| Row::of(index, &line))
        .collect();
    // The largest change on top (the chart's y grows upwards: the last row is drawn highest).
    rows.sort_by(|a, b| a.size().total_cmp(&b.size()));
    let mut e = Extent::of(rows.iter().flat_map(|r| [r.low.1, r.high.1]));
    e.include(0.0);
    let (lo, hi) = (e.lo.ok_or(FigureError::Empty { figure: FIG })?, e.hi.unwrap_or(0.0));
    // Room at both ends for the value labels.
    let span = if hi > lo { hi - lo } else { 1.0 };
    let x = lo - LABEL_ROOM * span..hi + LABEL_ROOM * span;
    check_range(FIG, "change of P/m_t", &x)?;
    let same_ends =
        rows.windows(2).all(|w| close(w[0].low.0, w[1].low.0) && close(w[0].high.0, w[1].high.0));
    render(dir, &Sensitivity { centre_label: centre_label.to_string(), centre, rows, x, same_ends })
}

/// The fraction of the bars' span added at each end of the axis for the value labels.
const LABEL_ROOM: f64 = 0.2;

/// One variable's row: its two ends (change of the variable, change of P/m_t), percent.
#[derive(Debug, Clone, PartialEq)]
struct Row {
    /// Position among the series (colour).
    index: usize,
    label: String,
    /// The point at the lowest change of the variable.
    low: (f64, f64),
    /// The point at the highest change of the variable.
    high: (f64, f64),
}

impl Row {
    /// The row of `line`'s extreme points in x, if it has any point.
    fn of(index: usize, line: &Line) -> Option<Row> {
        let first = *line.points().next()?;
        let (low, high) = line.points().fold((first, first), |(lo, hi), &p| {
            (if p.0 < lo.0 { p } else { lo }, if p.0 > hi.0 { p } else { hi })
        });
        Some(Row { index, label: line.label.clone(), low, high })
    }

    /// The largest change of P/m_t of the two ends, in magnitude.
    fn size(&self) -> f64 {
        self.low.1.abs().max(self.high.1.abs())
    }

    /// Whether the sweep has a single change of the variable (one bar, not two).
    fn single(&self) -> bool {
        self.low.0 == self.high.0
    }

    /// "rotor diameter d (±10%)", "tank volume nu (-5% to +10%)".
    fn title(&self) -> String {
        let (lo, hi) = (self.low.0, self.high.0);
        let span = if self.single() {
            signed_percent_short(lo)
        } else if hi > 0.0 && close(lo, -hi) {
            format!("±{}", unsigned_percent(hi))
        } else {
            format!("{} to {}", signed_percent_short(lo), signed_percent_short(hi))
        };
        format!("{} ({span})", self.label)
    }
}

/// Whether two changes of a variable are the same sweep end (10 and 10.000000000000002).
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

/// `10%`, `2.5%`: a sweep's end without noise.
fn unsigned_percent(v: f64) -> String {
    format!("{}%", super::style::tick_label(&v.abs()))
}

/// `+10%`, `-2.5%`, `0%`.
fn signed_percent_short(v: f64) -> String {
    if v > 0.0 {
        format!("+{}", unsigned_percent(v))
    } else if v < 0.0 {
        format!("-{}", unsigned_percent(v))
    } else {
        "0%".to_string()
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
    centre_label: String,
    centre: f64,
    /// Smallest change first (drawn lowest).
    rows: Vec<Row>,
    x: Range<f64>,
    /// Whether every row's sweep has the same two ends (the legend names them then).
    same_ends: bool,
}

/// The shade of the bar of a variable's lowest change (the highest is the full colour).
fn low_shade(c: RGBColor) -> RGBColor {
    lighter(c, 0.55)
}

impl Figure for Sensitivity {
    const STEM: &'static str = "sensitivity";

    fn size(&self) -> (u32, u32) {
        LINE_FIGURE_SIZE_PX
    }

    fn draw(&self, root: &Area<'_>) -> DrawResult<Vec<Raster>> {
        let body = titled(
            root,
            &format!("Sensitivity of the power-to-weight ratio around {}", self.centre_label),
        )?;
        let entries = self.legend_entries();
        let body = legend_strip(&body, &entries)?;
        let body = notes(
            &body,
            &[format!(
                "Centre: {}, P/m_t = {}. Each variable is changed alone, the others held; the \
                 value at each bar's end is the change of P/m_t.",
                self.centre_label,
                format_kw_per_kg(self.centre)
            )],
        )?;
        self.draw_tornado(&body)?;
        Ok(Vec::new())
    }
}

impl Sensitivity {
    /// The two ends' entries, each swatch striped with the bars' own colours, top row first
    /// (the light shade of each variable for its lowest change, the full colour for its
    /// highest), so that the legend shows the bars it explains.
    fn legend_entries(&self) -> Vec<LegendEntry> {
        let ends = match (self.same_ends, self.rows.first()) {
            (true, Some(r)) if !r.single() => {
                (signed_percent_short(r.low.0), signed_percent_short(r.high.0))
            }
            _ => ("its lowest change".to_string(), "its highest change".to_string()),
        };
        let stripes = |shade: fn(RGBColor) -> RGBColor| {
            let top_first = self.rows.iter().rev();
            Swatch::Stripes(top_first.map(|r| (shade(colour(r.index)), colour(r.index))).collect())
        };
        vec![
            LegendEntry {
                label: format!("variable at {} (upper bar)", ends.0),
                swatch: stripes(low_shade),
            },
            LegendEntry {
                label: format!("variable at {} (lower bar)", ends.1),
                swatch: stripes(|c| c),
            },
        ]
    }

    fn draw_tornado(&self, area: &Area<'_>) -> DrawResult<()> {
        let n = self.rows.len();
        let titles: Vec<String> = self.rows.iter().map(Row::title).collect();
        let y = 0.0..n.max(1) as f64;
        let mut chart = ChartBuilder::on(area)
            .margin_left(16)
            .margin_right(40)
            .margin_bottom(10)
            .margin_top(8)
            .x_label_area_size(64)
            .y_label_area_size(300)
            .build_cartesian_2d(self.x.clone(), y)?;
        let fx = tick_formatter(&self.x, X_LABELS);
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.disable_y_mesh()
            .y_labels(0)
            .x_desc(format!("change of P/m_t from {} (%)", self.centre_label))
            .x_label_formatter(&fx)
            .draw()?;
        // The rows' titles, right-aligned left of the axis, in pixels of `area`.
        let (bx, by) = area.get_base_pixel();
        let title_style = text_style(AXIS_TITLE_PX).pos(Pos::new(HPos::Right, VPos::Center));
        for (i, title) in titles.iter().enumerate() {
            let (px, py) = chart.backend_coord(&(self.x.start, i as f64 + 0.5));
            area.draw(&Text::new(title.clone(), (px - bx - 14, py - by), title_style.clone()))?;
        }
        // Half a row per end, a gap between rows.
        const GAP: f64 = 0.12;
        let label_style = |anchor: HPos| {
            (super::font::FONT, NOTE_PX + 1)
                .into_font()
                .color(&TEXT)
                .pos(Pos::new(anchor, VPos::Center))
        };
        let nudge = 0.006 * (self.x.end - self.x.start);
        for (i, row) in self.rows.iter().enumerate() {
            let c = colour(row.index);
            let base = i as f64;
            // (bottom, top, change of P/m_t, fill) of each bar.
            let bars: Vec<(f64, f64, f64, RGBColor)> = if row.single() {
                vec![(base + GAP, base + 1.0 - GAP, row.high.1, c)]
            } else {
                vec![
                    (base + 0.5, base + 1.0 - GAP, row.low.1, low_shade(c)),
                    (base + GAP, base + 0.5, row.high.1, c),
                ]
            };
            for (y0, y1, v, fill) in bars {
                chart.draw_series(std::iter::once(Rectangle::new(
                    [(0.0, y0), (v, y1)],
                    fill.filled(),
                )))?;
                chart.draw_series(std::iter::once(Rectangle::new(
                    [(0.0, y0), (v, y1)],
                    c.stroke_width(1),
                )))?;
                let (at, anchor) =
                    if v >= 0.0 { (v + nudge, HPos::Left) } else { (v - nudge, HPos::Right) };
                chart.draw_series(std::iter::once(Text::new(
                    signed_percent(v),
                    (at, 0.5 * (y0 + y1)),
                    label_style(anchor),
                )))?;
            }
        }
        reference_line(&mut chart, (0.0, 0.0), (0.0, n.max(1) as f64))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::data::finite_segments;

    #[test]
    fn signed_percent_keeps_three_digits() {
        assert_eq!(signed_percent(16.37), "+16.4%");
        assert_eq!(signed_percent(-0.2512), "-0.251%");
        assert_eq!(signed_percent(0.0), "0%");
        assert_eq!(signed_percent(-3.0), "-3.00%");
        assert_eq!(signed_percent_short(-10.000000000000002), "-10%");
    }

    fn line(label: &str, x: &[f64], y: &[f64]) -> Line {
        Line { label: label.into(), segments: finite_segments(x, y, 1.0) }
    }

    /// Issue 30: the legend's swatches were grey while the bars are coloured by variable.
    #[test]
    fn the_legend_swatches_take_each_bars_colour_not_grey() {
        let rows = vec![
            Row::of(2, &line("nu", &[-10.0, 10.0], &[0.4, -0.4])).unwrap(),
            Row::of(0, &line("d", &[-10.0, 10.0], &[-16.3, 16.4])).unwrap(),
        ];
        let figure = Sensitivity {
            centre_label: "c".into(),
            centre: 1.0,
            rows,
            x: -20.0..20.0,
            same_ends: true,
        };
        let entries = figure.legend_entries();
        let swatches: Vec<&Swatch> = entries.iter().map(|e| &e.swatch).collect();
        let (d, nu) = (colour(0), colour(2));
        assert_eq!(
            swatches,
            [
                &Swatch::Stripes(vec![(low_shade(d), d), (low_shade(nu), nu)]),
                &Swatch::Stripes(vec![(d, d), (nu, nu)]),
            ]
        );
        assert_eq!(entries[0].label, "variable at -10% (upper bar)");
        assert_eq!(entries[1].label, "variable at +10% (lower bar)");
    }

    #[test]
    fn a_row_holds_the_sweeps_ends_and_its_largest_change() {
        let row = Row::of(0, &line("d", &[0.0, -10.0, 10.0, 5.0], &[0.0, -16.3, 16.4, 8.0]))
            .expect("points");
        assert_eq!((row.low, row.high), ((-10.0, -16.3), (10.0, 16.4)));
        assert_eq!(row.size(), 16.4);
        assert_eq!(row.title(), "d (±10%)");
        let noisy = Row::of(0, &line("d", &[-10.000000000000002, 10.0], &[-1.0, 1.0])).unwrap();
        assert_eq!(noisy.title(), "d (±10%)");
        let lopsided = Row::of(1, &line("nu", &[-5.0, 10.0], &[0.2, -0.4])).unwrap();
        assert_eq!(lopsided.title(), "nu (-5% to +10%)");
        let single = Row::of(2, &line("one", &[0.0], &[0.0])).unwrap();
        assert!(single.single());
        assert!(Row::of(3, &line("none", &[f64::NAN], &[1.0])).is_none());
    }
}
