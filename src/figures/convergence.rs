//! Convergence of the outer optimizers: the relative gap to the best exact P/m_t against inner
//! solves and against wall time, both on log axes.

use std::ops::Range;
use std::path::Path;

use plotters::prelude::*;

use super::data::{Extent, Line, check_len, check_range, steps_of};
use super::render::{Area, DrawResult, Figure, Raster, render};
use super::style::{
    colour, format_kw_per_kg, house_mesh, legend_strip, log_axis, marked_entries, marker,
    marker_element, notes, panel_label, tick_label, titled,
};
use super::{FigureError, LINE_FIGURE_SIZE_PX};

/// The smallest gap drawn, percent: gaps below it (the best run's own gap is exactly 0) are
/// drawn at it. It is the resolution of the tables' "gap to best (%)" column.
pub const GAP_FLOOR_PERCENT: f64 = 1e-4;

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
/// Gaps below [`GAP_FLOOR_PERCENT`] (including the best run's own gap of exactly 0) are drawn
/// at that floor, which the note says. Each line ends with a marker at its last point.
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
    let gap = |v: f64| gap_percent(best, v);
    let mut by_solves = Vec::with_capacity(runs.len());
    let mut by_time = Vec::with_capacity(runs.len());
    for run in runs {
        let points = |x: &dyn Fn(usize) -> f64| -> Line {
            let mut p: Vec<(f64, f64)> = (0..run.best_power_to_weight_kw_per_kg.len())
                .map(|i| (x(i), run.best_power_to_weight_kw_per_kg[i]))
                .filter(|(x, v)| x.is_finite() && *x > 0.0 && v.is_finite())
                .map(|(x, v)| (x, gap(v)))
                .collect();
            p.sort_by(|a, b| a.0.total_cmp(&b.0));
            let segments = if p.is_empty() { Vec::new() } else { vec![p] };
            Line { label: run.label.clone(), segments }
        };
        by_solves.push(points(&|i| run.inner_solves[i] as f64));
        by_time.push(points(&|i| run.wall_s[i]));
    }
    let x_solves = log_extent(&by_solves);
    let x_time = log_extent(&by_time);
    if x_solves.is_none() && x_time.is_none() {
        return Err(FigureError::Empty { figure: FIG });
    }
    let mut y = Extent::of(by_solves.iter().chain(&by_time).flat_map(|l| l.points()).map(|p| p.1));
    y.include(GAP_FLOOR_PERCENT);
    let y = y.log_padded(2.0).ok_or(FigureError::Empty { figure: FIG })?;
    // An unplaced panel still gets an axis, over a decade around 1.
    let x_solves = x_solves.unwrap_or(0.5..5.0);
    let x_time = x_time.unwrap_or(0.1..1.0);
    check_range(FIG, "inner solves", &x_solves)?;
    check_range(FIG, "wall time", &x_time)?;
    check_range(FIG, "gap", &y)?;
    render(dir, &Convergence { best, by_solves, by_time, x_solves, x_time, y })
}

/// The relative gap of `value` below `best` in percent, clamped below to the floor.
fn gap_percent(best: f64, value: f64) -> f64 {
    (100.0 * (best - value) / best.abs()).max(GAP_FLOOR_PERCENT)
}

fn log_extent(lines: &[Line]) -> Option<Range<f64>> {
    Extent::of(lines.iter().flat_map(|l| l.points()).map(|p| p.0)).log_padded(1.25)
}

struct Convergence {
    best: f64,
    by_solves: Vec<Line>,
    by_time: Vec<Line>,
    x_solves: Range<f64>,
    x_time: Range<f64>,
    y: Range<f64>,
}

/// The y axis title of both panels.
const Y_TITLE: &str = "gap to the best exact P/m_t (%, log scale)";

impl Figure for Convergence {
    const STEM: &'static str = "convergence";

    fn size(&self) -> (u32, u32) {
        LINE_FIGURE_SIZE_PX
    }

    fn draw(&self, root: &Area<'_>) -> DrawResult<Vec<Raster>> {
        let body = titled(root, "Convergence of the outer optimizers")?;
        // The legend from whichever panel has a line for a run (the same runs, same order).
        let mut legend_lines = self.by_solves.clone();
        for (l, t) in legend_lines.iter_mut().zip(&self.by_time) {
            if l.is_empty() {
                l.segments.clone_from(&t.segments);
            }
        }
        let body = legend_strip(&body, &marked_entries(&legend_lines))?;
        let floor = tick_label(&GAP_FLOOR_PERCENT);
        let body = notes(
            &body,
            &[format!(
                "Gap = (best − P/m_t) / best, best = {}, the best exact P/m_t any run found; \
                 gaps below {floor}% (the tables' resolution) are drawn at {floor}%.",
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

impl Convergence {
    fn draw_panel(
        &self,
        area: &Area<'_>,
        label: &str,
        lines: &[Line],
        x: &Range<f64>,
        x_title: &str,
    ) -> DrawResult<()> {
        let y_area = 96;
        let detail =
            if lines.iter().all(Line::is_empty) { "no point to place on a log axis" } else { "" };
        let area = panel_label(area, y_area + 10, label, detail)?;
        let mut chart = ChartBuilder::on(&area)
            .margin_left(10)
            .margin_right(24)
            .margin_bottom(10)
            .margin_top(4)
            .x_label_area_size(64)
            .y_label_area_size(y_area)
            .build_cartesian_2d(log_axis(x), log_axis(&self.y))?;
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.x_desc(x_title)
            .y_desc(Y_TITLE)
            .x_label_formatter(&tick_label)
            .y_label_formatter(&tick_label)
            .draw()?;
        for (i, line) in lines.iter().enumerate() {
            let Some(points) = line.segments.first() else { continue };
            let c = colour(i);
            chart.draw_series(LineSeries::new(steps_of(points), c.stroke_width(3)))?;
            if let Some(&last) = points.last() {
                chart.draw_series(std::iter::once(marker_element!(last, marker(i), c)))?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_are_relative_percent_and_zero_is_drawn_at_the_floor() {
        assert!((gap_percent(5e-4, 4.95e-4) - 1.0).abs() < 1e-9);
        assert_eq!(gap_percent(5e-4, 5e-4), GAP_FLOOR_PERCENT);
        assert_eq!(gap_percent(5e-4, 5e-4 * (1.0 - 1e-9)), GAP_FLOOR_PERCENT);
        // A negative best (every design loses power): the gap is still below-best over |best|.
        assert!((gap_percent(-1.0, -1.5) - 50.0).abs() < 1e-9);
    }
}
