//! The house style: font, colours, markers, grid, legends, panel labels and tick labels.

use std::ops::Range;

use plotters::chart::MeshStyle;
use plotters::coord::combinators::{BindKeyPoints, IntoLogRange, LogCoord, WithKeyPoints};
use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::data::Line;
use super::font::FONT;
use super::render::{Area, DrawResult};

pub(super) const TEXT: RGBColor = RGBColor(30, 30, 30);
pub(super) const TEXT_LIGHT: RGBColor = RGBColor(95, 95, 95);
pub(super) const GRID: RGBColor = RGBColor(225, 225, 225);
pub(super) const GRID_LIGHT: RGBColor = RGBColor(242, 242, 242);
pub(super) const AXIS: RGBColor = RGBColor(90, 90, 90);
pub(super) const TITLE_PX: u32 = 28;
pub(super) const PANEL_TITLE_PX: u32 = 21;
pub(super) const AXIS_TITLE_PX: u32 = 20;
pub(super) const TICK_PX: u32 = 17;
pub(super) const LEGEND_PX: u32 = 18;
pub(super) const NOTE_PX: u32 = 16;
pub(super) const X_LABELS: usize = 10;
pub(super) const Y_LABELS: usize = 8;

/// Okabe-Ito colours (safe for the common colour-vision deficiencies), strongest first.
const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];

pub(super) fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

pub(super) fn text_style(px: u32) -> TextStyle<'static> {
    (FONT, px).into_font().color(&TEXT)
}

/// `c` moved a fraction `t` of the way towards white.
pub(super) fn lighter(c: RGBColor, t: f64) -> RGBColor {
    let mix = |a: u8| (f64::from(a) + (255.0 - f64::from(a)) * t).round() as u8;
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

/// The figure's white background and title strip; returns the area below it.
pub(super) fn titled<'a>(root: &Area<'a>, title: &str) -> DrawResult<Area<'a>> {
    root.fill(&WHITE)?;
    let body = root.margin(8, 0, 0, 0);
    body.titled(title, text_style(TITLE_PX))
}

/// Lines of small grey text centred at the top of `area` (what a reader must know to read the
/// figure: a reference value, a clamp); returns the area below them.
pub(super) fn notes<'a>(area: &Area<'a>, lines: &[String]) -> DrawResult<Area<'a>> {
    if lines.is_empty() {
        return Ok(area.clone());
    }
    let row = NOTE_PX as i32 + 8;
    let (strip, rest) = area.split_vertically(row * lines.len() as i32 + 4);
    let x = strip.dim_in_pixel().0 as i32 / 2;
    let style =
        (FONT, NOTE_PX).into_font().color(&TEXT_LIGHT).pos(Pos::new(HPos::Center, VPos::Center));
    for (i, line) in lines.iter().enumerate() {
        strip.draw(&Text::new(line.clone(), (x, row * i as i32 + row / 2), style.clone()))?;
    }
    Ok(rest)
}

/// A panel's label strip: `label` in the panel-title size, then `detail` in grey after it;
/// returns the area below. The label is its own text element (figures' tests look for it).
pub(super) fn panel_label<'a>(
    area: &Area<'a>,
    left_px: i32,
    label: &str,
    detail: &str,
) -> DrawResult<Area<'a>> {
    let line = PANEL_TITLE_PX as i32 + 12;
    let anchor = Pos::new(HPos::Left, VPos::Center);
    let style = text_style(PANEL_TITLE_PX).pos(anchor);
    let detail_style = (FONT, NOTE_PX + 1).into_font().color(&TEXT_LIGHT).pos(anchor);
    let (label_w, _) = area.estimate_text_size(label, &style)?;
    let (detail_w, _) = area.estimate_text_size(detail, &detail_style)?;
    let (width, _) = area.dim_in_pixel();
    // The detail beside the label when both fit the panel's width, else on a line of its own
    // (narrow panels: four design variables side by side).
    let beside = detail.is_empty() || left_px + (label_w + 12 + detail_w) as i32 <= width as i32;
    let height = if beside { line } else { line + NOTE_PX as i32 + 6 };
    let (strip, rest) = area.split_vertically(height);
    let y = line / 2 + 2;
    strip.draw(&Text::new(label.to_string(), (left_px, y), style.clone()))?;
    if !detail.is_empty() {
        let at = if beside {
            (left_px + label_w as i32 + 12, y)
        } else {
            (left_px, line + NOTE_PX as i32 / 2)
        };
        strip.draw(&Text::new(detail.to_string(), at, detail_style))?;
    }
    Ok(rest)
}

/// Grid, axes and labels in the house style; the caller adds the axis titles and draws.
pub(super) fn house_mesh<X: Ranged, Y: Ranged>(mesh: &mut MeshStyle<'_, '_, X, Y, SVGBackend<'_>>) {
    mesh.bold_line_style(GRID)
        .light_line_style(GRID_LIGHT)
        .axis_style(AXIS)
        .label_style(text_style(TICK_PX))
        .axis_desc_style(text_style(AXIS_TITLE_PX))
        .x_labels(X_LABELS)
        .y_labels(Y_LABELS)
        .max_light_lines(1);
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Marker {
    Circle,
    Triangle,
    Square,
    Diamond,
    /// A triangle pointing down.
    InvertedTriangle,
}

pub(super) const MARKERS: [Marker; 5] =
    [Marker::Circle, Marker::Triangle, Marker::Square, Marker::Diamond, Marker::InvertedTriangle];

pub(super) fn marker(i: usize) -> Marker {
    MARKERS[i % MARKERS.len()]
}

/// A marker's outline in pixel offsets from its centre (a circle is a 16-gon), so every
/// marker is the same element type.
pub(super) fn marker_outline(marker: Marker) -> Vec<(i32, i32)> {
    let r = 7.0_f64;
    let polar = |n: usize, radius: f64, phase: f64| -> Vec<(i32, i32)> {
        (0..n)
            .map(|k| {
                let a = phase + std::f64::consts::TAU * k as f64 / n as f64;
                ((radius * a.cos()).round() as i32, (radius * a.sin()).round() as i32)
            })
            .collect()
    };
    match marker {
        Marker::Circle => polar(16, r - 1.0, 0.0),
        Marker::Triangle => polar(3, r + 1.5, -std::f64::consts::FRAC_PI_2),
        Marker::Square => polar(4, r, std::f64::consts::FRAC_PI_4),
        Marker::Diamond => polar(4, r + 1.0, 0.0),
        Marker::InvertedTriangle => polar(3, r + 1.5, std::f64::consts::FRAC_PI_2),
    }
}

/// A filled marker at `at` (data or pixel coordinates). A macro, since the composed element's
/// type cannot be named outside plotters.
macro_rules! marker_element {
    ($at:expr, $marker:expr, $colour:expr) => {
        plotters::element::EmptyElement::at($at)
            + plotters::element::Polygon::new(
                $crate::figures::style::marker_outline($marker),
                $colour.filled(),
            )
    };
}
pub(super) use marker_element;

/// A marker's outline closed on itself, for drawing it as a path.
pub(super) fn closed_outline(marker: Marker) -> Vec<(i32, i32)> {
    let mut outline = marker_outline(marker);
    if let Some(&first) = outline.first() {
        outline.push(first);
    }
    outline
}

/// A hollow marker at `at`: white inside, a 2 px outline in the colour (a value drawn at a
/// clamp rather than where it is, for instance).
macro_rules! hollow_marker_element {
    ($at:expr, $marker:expr, $colour:expr) => {
        plotters::element::EmptyElement::at($at)
            + plotters::element::Polygon::new(
                $crate::figures::style::marker_outline($marker),
                plotters::style::WHITE.filled(),
            )
            + plotters::element::PathElement::new(
                $crate::figures::style::closed_outline($marker),
                $colour.stroke_width(2),
            )
    };
}
pub(super) use hollow_marker_element;

/// How a legend entry's sample is drawn.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Swatch {
    /// A line, optionally dashed, optionally with a marker in the middle.
    Line { colour: RGBColor, width: u32, dashed: bool, marker: Option<Marker> },
    /// A coloured line on a dark halo (paths over the heatmap).
    Halo { colour: RGBColor, width: u32 },
    /// White dashes on a dark halo (the operating band).
    DashedHalo,
    /// A filled box with an outline (areas, rectangles).
    Fill { fill: RGBColor, edge: RGBColor },
    /// A box of side-by-side stripes, each a (fill, outline) as [`Swatch::Fill`]'s, left to
    /// right: one entry for bars that each have their own colour.
    Stripes(Vec<(RGBColor, RGBColor)>),
    /// A marker alone, filled or hollow.
    Marker { colour: RGBColor, marker: Marker, hollow: bool },
}

pub(super) struct LegendEntry {
    pub label: String,
    pub swatch: Swatch,
}

impl LegendEntry {
    /// A solid line of `width` pixels, with an optional marker.
    pub fn line(
        label: impl Into<String>,
        colour: RGBColor,
        width: u32,
        marker: Option<Marker>,
    ) -> Self {
        LegendEntry {
            label: label.into(),
            swatch: Swatch::Line { colour, width, dashed: false, marker },
        }
    }
}

const SWATCH_W: i32 = 44;
const LEGEND_ROW_H: i32 = 28;

/// One row of the legend: (entry index, x offset in pixels) and the row's width.
#[derive(Default)]
struct LegendRow {
    entries: Vec<(usize, i32)>,
    width: i32,
}

/// Lays the entries out left to right in rows no wider than the area (less a margin).
fn legend_layout(area: &Area<'_>, entries: &[LegendEntry]) -> DrawResult<Vec<LegendRow>> {
    let max_width = area.dim_in_pixel().0 as i32 - 40;
    let font = text_style(LEGEND_PX);
    let mut rows = vec![LegendRow::default()];
    for (i, entry) in entries.iter().enumerate() {
        let (tw, _) = area.estimate_text_size(&entry.label, &font)?;
        let w = SWATCH_W + 8 + tw as i32;
        let row = rows.last_mut().expect("rows is never empty");
        let x = if row.entries.is_empty() { 0 } else { row.width + 32 };
        if !row.entries.is_empty() && x + w > max_width {
            rows.push(LegendRow { entries: vec![(i, 0)], width: w });
        } else {
            row.entries.push((i, x));
            row.width = x + w;
        }
    }
    rows.retain(|r| !r.entries.is_empty());
    Ok(rows)
}

/// Draws a horizontal legend strip at the top of `area` and returns the area below it, so the
/// legend never covers data.
pub(super) fn legend_strip<'a>(area: &Area<'a>, entries: &[LegendEntry]) -> DrawResult<Area<'a>> {
    if entries.is_empty() {
        return Ok(area.clone());
    }
    let rows = legend_layout(area, entries)?;
    let height = rows.len() as i32 * LEGEND_ROW_H + 12;
    let (strip, rest) = area.split_vertically(height);
    let full_w = strip.dim_in_pixel().0 as i32;
    let font = text_style(LEGEND_PX).pos(Pos::new(HPos::Left, VPos::Center));
    for (r, row) in rows.iter().enumerate() {
        let x0 = (full_w - row.width) / 2;
        let y = 4 + r as i32 * LEGEND_ROW_H + LEGEND_ROW_H / 2;
        for &(i, dx) in &row.entries {
            let entry = &entries[i];
            let x = x0 + dx;
            draw_swatch(&strip, &entry.swatch, (x, y))?;
            strip.draw(&Text::new(entry.label.clone(), (x + SWATCH_W + 8, y), font.clone()))?;
        }
    }
    Ok(rest)
}

fn draw_swatch(area: &Area<'_>, swatch: &Swatch, (x, y): (i32, i32)) -> DrawResult<()> {
    let line = vec![(x, y), (x + SWATCH_W, y)];
    match *swatch {
        Swatch::Line { colour, width, dashed, marker } => {
            let style = colour.stroke_width(width);
            if dashed {
                area.draw(&DashedPathElement::new(line, 7, 5, style))?;
            } else {
                area.draw(&PathElement::new(line, style))?;
            }
            if let Some(m) = marker {
                area.draw(&marker_element!((x + SWATCH_W / 2, y), m, colour))?;
            }
        }
        Swatch::Halo { colour, width } => {
            area.draw(&PathElement::new(line.clone(), BLACK.stroke_width(width + 3)))?;
            area.draw(&PathElement::new(line, colour.stroke_width(width)))?;
        }
        Swatch::DashedHalo => {
            area.draw(&PathElement::new(line.clone(), BLACK.mix(0.8).stroke_width(5)))?;
            area.draw(&DashedPathElement::new(line, 8, 6, WHITE.stroke_width(2)))?;
        }
        Swatch::Fill { fill, edge } => {
            let corners = [(x + 4, y - 9), (x + SWATCH_W - 4, y + 9)];
            area.draw(&Rectangle::new(corners, fill.filled()))?;
            area.draw(&Rectangle::new(corners, edge.stroke_width(2)))?;
        }
        Swatch::Stripes(ref stripes) => {
            let n = stripes.len().max(1) as i32;
            let width = SWATCH_W - 8;
            for (i, &(fill, edge)) in (0..).zip(stripes) {
                let (x0, x1) = (x + 4 + width * i / n, x + 4 + width * (i + 1) / n);
                let corners = [(x0, y - 9), (x1, y + 9)];
                area.draw(&Rectangle::new(corners, fill.filled()))?;
                area.draw(&Rectangle::new(corners, edge.stroke_width(1)))?;
            }
        }
        Swatch::Marker { colour, marker, hollow } => {
            let at = (x + SWATCH_W / 2, y);
            if hollow {
                area.draw(&hollow_marker_element!(at, marker, colour))?;
            } else {
                area.draw(&marker_element!(at, marker, colour))?;
            }
        }
    }
    Ok(())
}

/// Draws each segment of `line` as a polyline on `chart`'s coordinates.
pub(super) fn draw_line<X, Y>(
    chart: &mut ChartContext<'_, SVGBackend<'_>, Cartesian2d<X, Y>>,
    line: &Line,
    style: ShapeStyle,
) -> DrawResult<()>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    for segment in &line.segments {
        chart.draw_series(LineSeries::new(segment.iter().copied(), style))?;
    }
    Ok(())
}

/// A dashed horizontal line at `y` across `x` (a zero line, a reference).
pub(super) fn reference_line<X, Y>(
    chart: &mut ChartContext<'_, SVGBackend<'_>, Cartesian2d<X, Y>>,
    from: (f64, f64),
    to: (f64, f64),
) -> DrawResult<()>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    chart.draw_series(DashedLineSeries::new([from, to], 6, 6, AXIS.mix(0.6).stroke_width(2)))?;
    Ok(())
}

/// Labels for the ticks plotters puts on `range` when asked for `n_labels`: all with the same
/// number of decimals, as few as those ticks need (0.38 and 0.40, not 0.38 and 0.4).
pub(super) fn tick_formatter(
    range: &Range<f64>,
    n_labels: usize,
) -> impl Fn(&f64) -> String + use<> {
    let ticks = RangedCoordf64::from(range.clone()).key_points(n_labels);
    let exact = |d: usize| {
        ticks.iter().all(|t| {
            let shown: f64 = format!("{t:.d$}").parse().unwrap_or(f64::NAN);
            (shown - t).abs() <= 1e-9 * (1.0 + t.abs())
        })
    };
    let decimals = (0..=9).find(|&d| exact(d)).unwrap_or(9);
    move |v| {
        let v = if v.abs() < 0.5 * 10f64.powi(-(decimals as i32)) { 0.0 } else { *v };
        format!("{v:.decimals$}")
    }
}

/// A logarithmic axis over `range` with its own ticks: labelled ones at 1, 2 and 5 times a
/// power of ten (only the powers of ten when it spans more than three decades), so the labels
/// of the crowded top of each decade do not run into each other, and grid lines at the other
/// integer multiples. (plotters' own log ticks repeat each power of ten, once as the last light
/// tick of the decade below and once as a bold one, which draws its label twice.)
pub(super) fn log_axis(range: &Range<f64>) -> WithKeyPoints<LogCoord<f64>> {
    let (bold, light) = log_ticks(range);
    range.clone().log_scale().with_key_points(bold).with_light_points(light)
}

/// The labelled and the unlabelled ticks of [`log_axis`], each ascending.
pub(super) fn log_ticks(range: &Range<f64>) -> (Vec<f64>, Vec<f64>) {
    let (lo, hi) = (range.start.min(range.end), range.start.max(range.end));
    let (mut bold, mut light) = (Vec::new(), Vec::new());
    if !(lo > 0.0 && hi.is_finite()) {
        return (bold, light);
    }
    let leading: &[u32] = if (hi / lo).log10() > 3.0 { &[1] } else { &[1, 2, 5] };
    let first = lo.log10().floor() as i32;
    let last = hi.log10().ceil() as i32;
    for exponent in first..=last {
        for digit in 1..=9u32 {
            // Exact decimals (0.002, not 0.0020000000000000005) for labels and placement.
            let v: f64 = format!("{digit}e{exponent}").parse().unwrap_or(f64::NAN);
            if v >= lo && v <= hi {
                if leading.contains(&digit) { bold.push(v) } else { light.push(v) }
            }
        }
    }
    (bold, light)
}

/// A number without floating-point noise (0.30000000000000004 is "0.3").
pub(super) fn tick_label(v: &f64) -> String {
    let v = if v.abs() < 1e-12 { 0.0 } else { *v };
    let s = format!("{:.8}", v);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".to_string() } else { s.to_string() }
}

/// `v` with `sig` significant digits, without an exponent for the usual magnitudes.
pub(super) fn format_sig(v: f64, sig: i32) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let magnitude = v.abs().log10().floor() as i32;
    if !(-4..6).contains(&magnitude) {
        return format!("{:.*e}", (sig - 1).max(0) as usize, v);
    }
    let decimals = (sig - 1 - magnitude).max(0) as usize;
    format!("{v:.decimals$}")
}

/// `n` as a superscript: `-4` is "⁻⁴".
fn superscript(n: i32) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// The power of ten an axis of small values (P/m_t near 5e-4 kW/kg) is drawn in: the values
/// are multiplied by [`Decade::factor`] and the axis title names [`Decade::unit`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Decade {
    pub exponent: i32,
}

impl Decade {
    /// The decade of the largest magnitude (0 for none, zero or non-finite).
    pub fn of(magnitude: Option<f64>) -> Decade {
        let exponent = match magnitude {
            Some(m) if m.is_finite() && m > 0.0 => m.log10().floor() as i32,
            _ => 0,
        };
        // Keep the factor a finite, normal number whatever the input's magnitude.
        Decade { exponent: exponent.clamp(-300, 300) }
    }

    pub fn factor(self) -> f64 {
        10f64.powi(-self.exponent)
    }

    /// `"10⁻⁴ kW/kg"`, or just the unit for the decade 0.
    pub fn unit(self, unit: &str) -> String {
        if self.exponent == 0 {
            unit.to_string()
        } else {
            format!("10{} {unit}", superscript(self.exponent))
        }
    }

    /// `v` with its sign, in this decade: `+0.7140×10⁻⁴ kW/kg` (no `×10⁰`).
    pub fn signed(self, v: f64, unit: &str) -> String {
        let m = v * self.factor();
        if self.exponent == 0 {
            format!("{m:+.4} {unit}")
        } else {
            format!("{m:+.4}×{}", self.unit(unit))
        }
    }
}

/// A power-to-weight ratio in kW/kg for a note: `5.1479×10⁻⁴ kW/kg`.
pub(super) fn format_kw_per_kg(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v} kW/kg");
    }
    let decade = Decade::of(Some(v.abs()));
    format!("{:.4}×10{} kW/kg", v * decade.factor(), superscript(decade.exponent))
}

/// "per hour", "per 15 min", "per 2 h", "per day" for a step of `step_h` hours (whole minutes
/// below an hour, whole hours below a day); "per step" when there is no step or it is not a
/// whole number of minutes.
pub(super) fn per_step(step_h: Option<f64>) -> String {
    let Some(step_h) = step_h.filter(|s| s.is_finite() && *s > 0.0) else {
        return "per step".to_string();
    };
    let minutes = step_h * 60.0;
    let whole = |v: f64| (v - v.round()).abs() < 1e-6 * v.max(1.0);
    match minutes {
        m if whole(m) && m.round() == 60.0 => "per hour".to_string(),
        m if whole(m) && m.round() == 1440.0 => "per day".to_string(),
        m if whole(m) && m < 60.0 => format!("per {} min", m.round()),
        m if whole(m / 60.0) && m < 1440.0 => format!("per {} h", (m / 60.0).round()),
        m if whole(m) && m < 1440.0 => format!("per {} min", m.round()),
        m if whole(m / 1440.0) => format!("per {} days", (m / 1440.0).round()),
        _ => "per step".to_string(),
    }
}

/// The narrowest mark of one step, pixels, so that a single step shows on a long time axis.
pub(super) const MIN_MARK_PX: i32 = 2;

/// Pixel columns `[from, to)` covering each step `t ± half` (`to_px` maps a time to a pixel),
/// each at least [`MIN_MARK_PX`] wide, neighbours merged.
pub(super) fn pixel_columns(
    times_h: &[f64],
    half_h: f64,
    to_px: impl Fn(f64) -> i32,
) -> Vec<(i32, i32)> {
    let mut out: Vec<(i32, i32)> = Vec::new();
    for &t in times_h {
        let (a, b) = (to_px(t - half_h), to_px(t + half_h));
        let (mut from, mut to) = (a.min(b), a.max(b));
        if to - from < MIN_MARK_PX {
            let centre = (from + to) / 2;
            from = centre - MIN_MARK_PX / 2;
            to = from + MIN_MARK_PX;
        }
        match out.last_mut() {
            Some(last) if from <= last.1 => last.1 = last.1.max(to),
            _ => out.push((from, to)),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_columns_have_a_minimum_width_and_merge() {
        // 0.1 pixel per hour: every step is narrower than a pixel.
        let cols = pixel_columns(&[10.0, 11.0, 500.0], 0.5, |t| (t / 10.0).round() as i32);
        assert_eq!(cols, vec![(0, 2), (49, 51)]);
        assert!(cols.iter().all(|(a, b)| b - a >= MIN_MARK_PX));
        // 10 pixels per hour: the steps' own width.
        assert_eq!(pixel_columns(&[2.0, 3.0], 0.5, |t| (10.0 * t) as i32), vec![(15, 35)]);
    }

    #[test]
    fn the_step_is_named_in_minutes_hours_or_days() {
        assert_eq!(per_step(Some(1.0)), "per hour");
        assert_eq!(per_step(Some(0.25)), "per 15 min");
        assert_eq!(per_step(Some(1.0 / 6.0)), "per 10 min");
        assert_eq!(per_step(Some(3.0)), "per 3 h");
        assert_eq!(per_step(Some(1.5)), "per 90 min");
        assert_eq!(per_step(Some(24.0)), "per day");
        assert_eq!(per_step(Some(48.0)), "per 2 days");
        assert_eq!(per_step(Some(0.001)), "per step");
        assert_eq!(per_step(None), "per step");
        assert_eq!(per_step(Some(f64::NAN)), "per step");
    }

    #[test]
    fn tick_labels_hide_float_noise() {
        assert_eq!(tick_label(&0.30000000000000004), "0.3");
        assert_eq!(tick_label(&-0.0), "0");
        assert_eq!(tick_label(&150.0), "150");
        assert_eq!(tick_label(&0.0001), "0.0001");
        assert_eq!(format_sig(9.4412, 3), "9.44");
        assert_eq!(format_sig(196.88, 3), "197");
    }

    #[test]
    fn log_ticks_label_1_2_5_and_thin_out_over_many_decades() {
        let (bold, light) = log_ticks(&(8.0..125.0));
        assert_eq!(bold, vec![10.0, 20.0, 50.0, 100.0], "each tick once");
        assert_eq!(light, vec![8.0, 9.0, 30.0, 40.0, 60.0, 70.0, 80.0, 90.0]);
        let (bold, _) = log_ticks(&(5e-5..40.0));
        assert_eq!(bold, vec![1e-4, 1e-3, 1e-2, 0.1, 1.0, 10.0]);
        assert_eq!(tick_label(&bold[0]), "0.0001");
        assert_eq!(log_ticks(&(0.0..1.0)), (vec![], vec![]));
    }

    #[test]
    fn decades_name_the_power_of_ten() {
        let d = Decade::of(Some(5.1479e-4));
        assert_eq!(d.exponent, -4);
        assert_eq!(d.unit("kW/kg"), "10⁻⁴ kW/kg");
        assert!((5.1479e-4 * d.factor() - 5.1479).abs() < 1e-12);
        assert_eq!(Decade::of(Some(3.0)).unit("kW/kg"), "kW/kg");
        assert_eq!(Decade::of(None).exponent, 0);
        assert_eq!(Decade::of(Some(1e300)).unit("x"), "10³⁰⁰ x");
        assert_eq!(format_kw_per_kg(4.3454e-4), "4.3454×10⁻⁴ kW/kg");
        assert_eq!(d.signed(7.14e-5, "kW/kg"), "+0.7140×10⁻⁴ kW/kg");
        assert_eq!(Decade::of(Some(2.0)).signed(-0.5, "kW/kg"), "-0.5000 kW/kg");
    }
}
