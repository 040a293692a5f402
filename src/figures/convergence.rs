//! Convergence of the outer optimizers: the relative gap to the best exact P/m_t against inner
//! solves and against wall time, both on log axes.

use std::ops::Range;
use std::path::Path;

use plotters::coord::combinators::{IntoLogRange, LogCoord, WithKeyPoints};
use plotters::prelude::*;

use super::data::{Extent, Line, check_len, check_range, steps_of};
use super::render::{Area, DrawResult, Figure, Raster, render};
use super::style::{
    AXIS, GRID, LegendEntry, Marker, Swatch, TEXT_LIGHT, colour, format_kw_per_kg,
    hollow_marker_element, house_mesh, legend_strip, log_axis, log_ticks, marker, marker_element,
    notes, panel_label, tick_label, titled,
};
use super::{FigureError, LINE_FIGURE_SIZE_PX};

/// The smallest gap drawn as a value, percent: positive gaps below it are drawn at it, with a
/// hollow end marker. It is the resolution of the tables' "gap to best (%)" column.
pub const GAP_FLOOR_PERCENT: f64 = 1e-4;

/// Where a gap of exactly 0 (the best value itself) is drawn: on a row labelled "exact" a
/// decade below the floor, in a grey band under a break of the axis, so that it is not read as
/// a value of the axis.
const EXACT_ROW_PERCENT: f64 = GAP_FLOOR_PERCENT / 10.0;

/// The top of the "exact" band: halfway, on the log axis, between the row and the floor.
fn exact_band_top() -> f64 {
    (EXACT_ROW_PERCENT * GAP_FLOOR_PERCENT).sqrt()
}

/// End markers closer than this, in pixels, on both axes are spread side by side.
const MARKER_SPACING_PX: i32 = 16;

/// One optimizer's history, its three vectors equally long (one entry per recorded point).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ConvergenceRun {
    /// The legend name, e.g. "L-BFGS + polish (soft)".
    pub label: String,
    /// Inner solves (planner runs and surrogate solves) spent so far.
    pub inner_solves: Vec<usize>,
    /// Wall-clock time since the run started, s.
    pub wall_s: Vec<f64>,
    /// Best exact P/m_t found so far, kW/kg.
    pub best_power_to_weight_kw_per_kg: Vec<f64>,
}

/// How close each outer optimizer gets to the best design, and at what cost: the relative gap
/// `100 (best - value) / |best|` in percent of each run's best exact P/m_t so far, where `best`
/// is the highest value of all runs (stated in a note), as step lines on a logarithmic y axis,
/// in two panels: against inner solves (left) and against wall time (right), both logarithmic.
///
/// Three kinds of gap are told apart:
///
/// - a gap of at least [`GAP_FLOOR_PERCENT`] is drawn at its value;
/// - a positive gap below it is drawn at the floor, and a line that ends there ends with a
///   hollow marker (the legend says so);
/// - a gap of exactly 0 (the run found the best value itself) is drawn on the row "exact", in
///   a grey band below a break of the axis.
///
/// So that every line stays visible where runs share their first points (the two L-BFGS runs
/// start alike), runs alternate between solid lines 5 px wide and dashed lines 3 px wide, the
/// dashed ones drawn on top; each run has its own colour and marker shape. Each line ends with
/// its marker at its last point; markers that would overlap (two runs ending at the same
/// solves and gap) are spread side by side, centred on the shared point.
///
/// Points with no inner solves (0) or no elapsed time (`wall_s <= 0`) cannot be placed on a log
/// axis and are left out of that panel; non-finite values are left out. A run's vectors of
/// different lengths are [`FigureError::LengthMismatch`]; a best value of 0 (no relative gap)
/// is [`FigureError::Invalid`]. Writes `convergence.png` and `convergence.svg` in `dir`.
pub fn convergence(dir: &Path, runs: &[ConvergenceRun]) -> Result<(), FigureError> {
    const FIG: &str = "convergence";
    for run in runs {
        let n = run.best_power_to_weight_kw_per_kg.len();
        let what = |name: &'static str| move || format!("the {name} of run `{}`", run.label);
        check_len(FIG, what("inner_solves"), n, run.inner_solves.len())?;
        check_len(FIG, what("wall_s"), n, run.wall_s.len())?;
    }
    let best =
        Extent::of(runs.iter().flat_map(|r| r.best_power_to_weight_kw_per_kg.iter().copied()))
            .hi
            .ok_or(FigureError::Empty { figure: FIG })?;
    if best == 0.0 {
        return Err(FigureError::Invalid {
            figure: FIG,
            message: "the best P/m_t is 0, so no relative gap can be drawn".into(),
        });
    }
    let mut by_solves = Vec::with_capacity(runs.len());
    let mut by_time = Vec::with_capacity(runs.len());
    for run in runs {
        let points = |x: &dyn Fn(usize) -> f64| -> RunLine {
            let mut p: Vec<(f64, Gap)> = (0..run.best_power_to_weight_kw_per_kg.len())
                .map(|i| (x(i), run.best_power_to_weight_kw_per_kg[i]))
                .filter(|(x, v)| x.is_finite() && *x > 0.0 && v.is_finite())
                .map(|(x, v)| (x, Gap::of(best, v)))
                .collect();
            p.sort_by(|a, b| a.0.total_cmp(&b.0));
            let end = p.last().copied();
            let drawn: Vec<(f64, f64)> = p.iter().map(|&(x, g)| (x, g.drawn_at())).collect();
            let segments = if drawn.is_empty() { Vec::new() } else { vec![drawn] };
            RunLine { line: Line { label: run.label.clone(), segments }, end }
        };
        by_solves.push(points(&|i| run.inner_solves[i] as f64));
        by_time.push(points(&|i| run.wall_s[i]));
    }
    let x_solves = log_extent(&by_solves);
    let x_time = log_extent(&by_time);
    if x_solves.is_none() && x_time.is_none() {
        return Err(FigureError::Empty { figure: FIG });
    }
    let mut y_top = GAP_FLOOR_PERCENT;
    for p in by_solves.iter().chain(&by_time).flat_map(|r| r.line.points()) {
        y_top = y_top.max(p.1);
    }
    // From the middle of the "exact" band (the row is centred in it) to a factor 2 above.
    let y = EXACT_ROW_PERCENT * EXACT_ROW_PERCENT / exact_band_top()..y_top * 2.0;
    // An unplaced panel still gets an axis, over a decade around 1.
    let x_solves = x_solves.unwrap_or(0.5..5.0);
    let x_time = x_time.unwrap_or(0.1..1.0);
    check_range(FIG, "inner solves", &x_solves)?;
    check_range(FIG, "wall time", &x_time)?;
    check_range(FIG, "gap", &y)?;
    render(dir, &Convergence { best, by_solves, by_time, x_solves, x_time, y })
}

/// A point's gap below the best, as the figure places it.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Gap {
    /// The best value itself (gap 0): the "exact" row.
    Exact,
    /// Above 0 but below [`GAP_FLOOR_PERCENT`]: drawn at the floor.
    BelowFloor,
    /// A gap of at least the floor, percent.
    Percent(f64),
}

impl Gap {
    /// The relative gap of `value` below `best`, `100 (best - value) / |best|` percent.
    fn of(best: f64, value: f64) -> Gap {
        let gap = 100.0 * (best - value) / best.abs();
        if gap <= 0.0 {
            Gap::Exact
        } else if gap < GAP_FLOOR_PERCENT {
            Gap::BelowFloor
        } else {
            Gap::Percent(gap)
        }
    }

    /// Where it is drawn on the gap axis, percent.
    fn drawn_at(self) -> f64 {
        match self {
            Gap::Exact => EXACT_ROW_PERCENT,
            Gap::BelowFloor => GAP_FLOOR_PERCENT,
            Gap::Percent(g) => g,
        }
    }
}

/// A run's line in one panel, and its last point with the kind of its gap.
#[derive(Debug, Clone)]
struct RunLine {
    line: Line,
    end: Option<(f64, Gap)>,
}

fn log_extent(lines: &[RunLine]) -> Option<Range<f64>> {
    Extent::of(lines.iter().flat_map(|l| l.line.points()).map(|p| p.0)).log_padded(1.25)
}

/// Run `i`'s line: solid and 5 px wide for even `i`, dashed and 3 px wide for odd `i` (drawn
/// on top, so that a run following another stays visible).
fn line_look(i: usize) -> (u32, bool) {
    if i.is_multiple_of(2) { (5, false) } else { (3, true) }
}

/// `points` (pixels) moved so that none overlaps another: points within `spacing` of a
/// group's first point on both axes join that group, and each group is spread horizontally,
/// `spacing` apart, centred on its first point. Returns the moved points in input order.
fn dodge(points: &[(i32, i32)], spacing: i32) -> Vec<(i32, i32)> {
    let mut groups: Vec<((i32, i32), Vec<usize>)> = Vec::new();
    for (i, &p) in points.iter().enumerate() {
        let near = |a: (i32, i32)| (a.0 - p.0).abs() < spacing && (a.1 - p.1).abs() < spacing;
        match groups.iter_mut().find(|(anchor, _)| near(*anchor)) {
            Some((_, members)) => members.push(i),
            None => groups.push((p, vec![i])),
        }
    }
    let mut out = points.to_vec();
    for (anchor, members) in groups {
        let n = members.len() as i32;
        for (k, &i) in members.iter().enumerate() {
            // Offsets -(n-1)/2 .. (n-1)/2 spacings, in half spacings to stay integral.
            let offset = (2 * k as i32 - (n - 1)) * spacing / 2;
            out[i] = (anchor.0 + offset, anchor.1);
        }
    }
    out
}

struct Convergence {
    best: f64,
    by_solves: Vec<RunLine>,
    by_time: Vec<RunLine>,
    x_solves: Range<f64>,
    x_time: Range<f64>,
    y: Range<f64>,
}

/// The y axis title of both panels.
const Y_TITLE: &str = "gap to the best exact P/m_t (%, log scale)";

/// The legend's explanation of the hollow end marker.
fn hollow_legend_label() -> String {
    format!("hollow end: gap below {}%, drawn at it", tick_label(&GAP_FLOOR_PERCENT))
}

impl Figure for Convergence {
    const STEM: &'static str = "convergence";

    fn size(&self) -> (u32, u32) {
        LINE_FIGURE_SIZE_PX
    }

    fn draw(&self, root: &Area<'_>) -> DrawResult<Vec<Raster>> {
        let body = titled(root, "Convergence of the outer optimizers")?;
        // The legend from whichever panel has a line for a run (the same runs, same order).
        let mut entries = Vec::new();
        for (i, (s, t)) in self.by_solves.iter().zip(&self.by_time).enumerate() {
            if s.line.is_empty() && t.line.is_empty() {
                continue;
            }
            let (width, dashed) = line_look(i);
            entries.push(LegendEntry {
                label: s.line.label.clone(),
                swatch: Swatch::Line { colour: colour(i), width, dashed, marker: Some(marker(i)) },
            });
        }
        let below_floor = |r: &RunLine| matches!(r.end, Some((_, Gap::BelowFloor)));
        if self.by_solves.iter().chain(&self.by_time).any(below_floor) {
            entries.push(LegendEntry {
                label: hollow_legend_label(),
                swatch: Swatch::Marker { colour: TEXT_LIGHT, marker: Marker::Circle, hollow: true },
            });
        }
        let body = legend_strip(&body, &entries)?;
        let floor = tick_label(&GAP_FLOOR_PERCENT);
        let body = notes(
            &body,
            &[format!(
                "Gap = (best − P/m_t) / best, best = {}, the best exact P/m_t any run found; \
                 gaps below {floor}% (the tables' resolution) are drawn at {floor}%, a gap of 0 \
                 on the row \u{201c}exact\u{201d}.",
                format_kw_per_kg(self.best)
            )],
        )?;
        let (left, right) = body.split_horizontally(body.dim_in_pixel().0 as i32 / 2);
        let x_title = "inner solves (planner runs and surrogate solves, log scale)";
        self.draw_panel(&left, "against inner solves", &self.by_solves, &self.x_solves, x_title)?;
        self.draw_panel(
            &right,
            "against wall time",
            &self.by_time,
            &self.x_time,
            "wall time (s, log scale)",
        )?;
        Ok(Vec::new())
    }
}

/// The gap axis: labelled ticks from the floor up, and the "exact" row below the break.
fn gap_axis(y: &Range<f64>) -> WithKeyPoints<LogCoord<f64>> {
    let (mut bold, light) = log_ticks(&(GAP_FLOOR_PERCENT..y.end));
    bold.insert(0, EXACT_ROW_PERCENT);
    y.clone().log_scale().with_key_points(bold).with_light_points(light)
}

fn gap_tick_label(v: &f64) -> String {
    if (v / EXACT_ROW_PERCENT - 1.0).abs() < 1e-9 { EXACT_LABEL.to_string() } else { tick_label(v) }
}

/// The tick label of the row of gap 0.
const EXACT_LABEL: &str = "exact";

impl Convergence {
    fn draw_panel(
        &self,
        area: &Area<'_>,
        label: &str,
        lines: &[RunLine],
        x: &Range<f64>,
        x_title: &str,
    ) -> DrawResult<()> {
        let y_area = 96;
        let detail = if lines.iter().all(|l| l.line.is_empty()) {
            "no point to place on a log axis"
        } else {
            ""
        };
        let area = panel_label(area, y_area + 10, label, detail)?;
        let mut chart = ChartBuilder::on(&area)
            .margin_left(10)
            .margin_right(24)
            .margin_bottom(10)
            .margin_top(4)
            .x_label_area_size(64)
            .y_label_area_size(y_area)
            .build_cartesian_2d(log_axis(x), gap_axis(&self.y))?;
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.x_desc(x_title)
            .y_desc(Y_TITLE)
            .x_label_formatter(&tick_label)
            .y_label_formatter(&gap_tick_label)
            .draw()?;
        // The "exact" band below the axis's break, the break a dashed line.
        let top = exact_band_top();
        chart.draw_series(std::iter::once(Rectangle::new(
            [(x.start, self.y.start), (x.end, top)],
            EXACT_BAND.filled(),
        )))?;
        chart.draw_series(std::iter::once(PathElement::new(
            [(x.start, EXACT_ROW_PERCENT), (x.end, EXACT_ROW_PERCENT)],
            GRID.stroke_width(1),
        )))?;
        chart.draw_series(DashedLineSeries::new(
            [(x.start, top), (x.end, top)],
            6,
            4,
            AXIS.mix(0.7).stroke_width(1),
        ))?;
        // Solid lines first, dashed ones on top.
        let mut order: Vec<usize> = (0..lines.len()).collect();
        order.sort_by_key(|&i| line_look(i).1);
        for i in order {
            let Some(points) = lines[i].line.segments.first() else { continue };
            let (width, dashed) = line_look(i);
            let style = colour(i).stroke_width(width);
            if dashed {
                chart.draw_series(DashedLineSeries::new(steps_of(points), 10, 6, style))?;
            } else {
                chart.draw_series(LineSeries::new(steps_of(points), style))?;
            }
        }
        // End markers, in pixels, spread where they would overlap.
        let ends: Vec<(usize, (f64, f64), bool)> = lines
            .iter()
            .enumerate()
            .filter_map(|(i, l)| {
                let (x, gap) = l.end?;
                Some((i, (x, gap.drawn_at()), gap == Gap::BelowFloor))
            })
            .collect();
        let pixels: Vec<(i32, i32)> = ends.iter().map(|e| chart.backend_coord(&e.1)).collect();
        let plot = chart.plotting_area();
        let (bx, by) = plot.get_base_pixel();
        let plot = plot.strip_coord_spec();
        for (&(i, _, hollow), at) in ends.iter().zip(dodge(&pixels, MARKER_SPACING_PX)) {
            let at = (at.0 - bx, at.1 - by);
            let c = colour(i);
            if hollow {
                plot.draw(&hollow_marker_element!(at, marker(i), c))?;
            } else {
                plot.draw(&marker_element!(at, marker(i), c))?;
            }
        }
        Ok(())
    }
}

/// The fill of the "exact" band.
const EXACT_BAND: RGBColor = RGBColor(236, 236, 236);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_are_relative_percent_with_zero_and_sub_floor_told_apart() {
        let Gap::Percent(g) = Gap::of(5e-4, 4.95e-4) else { panic!("a gap of 1%") };
        assert!((g - 1.0).abs() < 1e-9);
        assert_eq!(Gap::of(5e-4, 5e-4), Gap::Exact);
        assert_eq!(Gap::of(5e-4, 5e-4 * (1.0 - 1e-9)), Gap::BelowFloor);
        assert_eq!(Gap::Exact.drawn_at(), EXACT_ROW_PERCENT);
        assert_eq!(Gap::BelowFloor.drawn_at(), GAP_FLOOR_PERCENT);
        assert!(EXACT_ROW_PERCENT < exact_band_top() && exact_band_top() < GAP_FLOOR_PERCENT);
        // A negative best (every design loses power): the gap is still below-best over |best|.
        let Gap::Percent(g) = Gap::of(-1.0, -1.5) else { panic!("a gap of 50%") };
        assert!((g - 50.0).abs() < 1e-9);
    }

    #[test]
    fn the_gap_axis_labels_the_exact_row_and_no_tick_inside_the_band() {
        assert_eq!(gap_tick_label(&EXACT_ROW_PERCENT), "exact");
        assert_eq!(gap_tick_label(&GAP_FLOOR_PERCENT), "0.0001");
        let (bold, light) = log_ticks(&(GAP_FLOOR_PERCENT..20.0));
        assert!(bold.iter().chain(&light).all(|&t| t >= GAP_FLOOR_PERCENT));
    }

    #[test]
    fn coinciding_end_markers_are_spread_side_by_side() {
        // GA and PSO end at the same pixel, L-BFGS far away.
        let moved = dodge(&[(500, 300), (503, 301), (100, 50)], 16);
        assert_eq!(moved, vec![(492, 300), (508, 300), (100, 50)]);
        let three = dodge(&[(10, 10), (10, 10), (10, 10)], 16);
        assert_eq!(three, vec![(-6, 10), (10, 10), (26, 10)]);
        // Apart on one axis is apart.
        assert_eq!(dodge(&[(0, 0), (0, 40)], 16), vec![(0, 0), (0, 40)]);
    }

    #[test]
    fn runs_alternate_solid_and_dashed() {
        assert_eq!(line_look(3), (3, true));
        assert_eq!(line_look(4), (5, false));
    }
}
