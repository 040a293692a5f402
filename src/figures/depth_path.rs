//! The planned depth paths over the current speed: one panel per distinct path (small
//! multiples), the depth axis cropped to the operating band, the steps where a panel's path
//! parts from the one above marked.

use std::ops::Range;
use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use plotters::coord::types::RangedCoordf64;

use super::data::{
    Extent, Line, check_range, clean_all_allow_empty, extent_of, median_step_h, steps_of,
};
use super::heatmap::Heat;
use super::render::{Area, DrawResult, Figure, RASTER_STAND_IN, Raster, render};
use super::style::{
    AXIS, GRID_LIGHT, LegendEntry, NOTE_PX, Swatch, TEXT_LIGHT, TICK_PX, X_LABELS, house_mesh,
    notes, panel_label, pixel_columns, text_style, tick_formatter, tick_label, titled,
};
use super::{FigureError, STACKED_FIGURE_WIDTH_PX, Series};
use crate::field::CurrentField;

/// Depth shown above and below the operating band, as a fraction of its width.
const BAND_MARGIN: f64 = 0.1;
/// Height of one panel (its label strip and plot), pixels.
const PANEL_H: u32 = 250;
/// Height of the title, legend, note and time axis together, pixels.
const FRAME_H: u32 = 200;
/// Width of the colour bar's strip, pixels.
const BAR_STRIP_W: u32 = 160;
const X_AREA: u32 = 64;

/// The current speed as a depth-time heatmap with the planned depth paths on top, one panel
/// per distinct path (paths identical step by step share a panel, labelled "Cases I and II";
/// panels in the order of their first path), each labelled with its mean and deepest depth,
/// sharing the time axis and one colour bar in m/s whose two ends are labelled with the lowest
/// and highest speed shown.
///
/// Where there are several panels, each after the first compares its path with the panel
/// above: that path is drawn in red under this one, a strip above the plot marks every step
/// in which the two differ (each mark at least 2 pixels wide, so a one-step, one-level
/// difference shows on a 8640-step axis) and the label says in how many steps. One path draws
/// one panel with none of this.
///
/// `band_m` is the operating band (top, bottom depth in metres, either order): it is marked
/// by two dashed lines and the depth axis is cropped to it plus 10% of its width above and
/// below (widened to any path that leaves it); the colours span the speeds in those depths.
/// A non-finite band draws the field's whole depth range, unmarked. Each path: `x` = time in
/// hours, `y` = depth in metres, drawn as steps (a depth is held for a step) on a dark halo;
/// where a step is narrower than 3 pixels, as the per-pixel-column envelope of the depths
/// (from the shallowest to the deepest depth the path takes in that column), so a long record
/// stays a readable band. With no paths, one panel shows the field alone. Writes
/// `depth_path.png` and `depth_path.svg` in `dir`.
///
/// The heatmap is a raster at the plot's pixel resolution: a pixel column that covers several
/// time steps shows their mean speed, so a year of hourly data draws as fast as a month. In the
/// SVG the raster is an embedded PNG `<image>`, the axes, band and paths stay vector.
pub fn depth_path(
    dir: &Path,
    field: &CurrentField,
    band_m: (f64, f64),
    paths: &[Series],
) -> Result<(), FigureError> {
    const FIG: &str = "depth_path";
    let mut heat = Heat::new(FIG, field)?;
    // Check every path's lengths before comparing them.
    clean_all_allow_empty(FIG, paths, 1.0)?;
    let groups = distinct_paths(paths);
    let representatives: Vec<Series> = groups
        .iter()
        .map(|g| Series { label: group_label(paths, g), ..paths[g[0]].clone() })
        .collect();
    let mut lines = clean_all_allow_empty(FIG, &representatives, 1.0)?;
    let band = if band_m.0.is_finite() && band_m.1.is_finite() {
        Some((band_m.0.min(band_m.1), band_m.0.max(band_m.1)))
    } else {
        None
    };
    let mut x = Extent::of([heat.time_edges[0], *heat.time_edges.last().unwrap_or(&0.0)]);
    x.merge(&extent_of(&lines, |p| p.0));
    let mut z = match band {
        Some((top, bottom)) => {
            let margin = BAND_MARGIN * (bottom - top);
            Extent::of([top - margin, bottom + margin])
        }
        None => Extent::of([heat.depth_edges[0], *heat.depth_edges.last().unwrap_or(&0.0)]),
    };
    z.merge(&extent_of(&lines, |p| p.1));
    let x = x.padded(0.0).ok_or(FigureError::Empty { figure: FIG })?;
    let z = z.padded(0.0).ok_or(FigureError::Empty { figure: FIG })?;
    check_range(FIG, "time", &x)?;
    check_range(FIG, "depth", &z)?;
    heat.scale_to(&z);
    check_range(FIG, "speed", &heat.speed)?;
    let mut panels = Vec::with_capacity(lines.len());
    for (i, line) in lines.iter_mut().enumerate() {
        let mut detail = path_detail(line);
        let differs = i
            .checked_sub(1)
            .and_then(|before| differing_steps(&representatives[before], &representatives[i]));
        if let Some(d) = &differs {
            detail.push_str(&format!(
                "; {} of {} steps at another depth than {}",
                d.times_h.len(),
                d.of,
                representatives[i - 1].label
            ));
        }
        // A depth is held for a step, then changed: draw steps, whose right angles also keep
        // the thick outlined lines free of miter spikes at sharp reversals.
        for segment in &mut line.segments {
            *segment = steps_of(segment);
        }
        panels.push(Panel { line: line.clone(), detail, differs });
    }
    let step_h = median_step_h(field.times_h.as_slice());
    render(dir, &DepthPath { heat, band, panels, step_h, x, z })
}

/// The paths grouped by identity (same times, same depths, non-finite where the other is),
/// each group's indices ascending, groups in the order of their first path.
fn distinct_paths(paths: &[Series]) -> Vec<Vec<usize>> {
    let same = |a: &Series, b: &Series| {
        let eq = |p: &[f64], q: &[f64]| {
            p.len() == q.len()
                && p.iter().zip(q).all(|(u, v)| u == v || !(u.is_finite() || v.is_finite()))
        };
        eq(&a.x, &b.x) && eq(&a.y, &b.y)
    };
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (i, path) in paths.iter().enumerate() {
        match groups.iter_mut().find(|g| same(&paths[g[0]], path)) {
            Some(g) => g.push(i),
            None => groups.push(vec![i]),
        }
    }
    groups
}

/// A group's label: the one path's label, or the labels joined: "Cases I and II" when they all
/// start with the same word ("Case I", "Case II"), else "A, B and C".
fn group_label(paths: &[Series], group: &[usize]) -> String {
    let labels: Vec<&str> = group.iter().map(|&i| paths[i].label.as_str()).collect();
    if let [one] = labels.as_slice() {
        return one.to_string();
    }
    let split: Vec<Option<(&str, &str)>> = labels.iter().map(|l| l.split_once(' ')).collect();
    let word = split.first().copied().flatten().map(|(w, _)| w);
    let shared = word.filter(|w| {
        split.iter().all(|s| s.is_some_and(|(v, rest)| v == *w && !rest.trim().is_empty()))
    });
    let (prefix, names): (String, Vec<&str>) = match shared {
        Some(w) => {
            let plural = if w.ends_with('s') { w.to_string() } else { format!("{w}s") };
            (format!("{plural} "), split.iter().flatten().map(|(_, rest)| rest.trim()).collect())
        }
        None => (String::new(), labels),
    };
    let (last, init) = names.split_last().expect("a group of two or more labels");
    format!("{prefix}{} and {last}", init.join(", "))
}

/// "mean depth 58 m, deepest 150 m" of a path, or why there is none.
fn path_detail(line: &Line) -> String {
    let deepest = extent_of(std::slice::from_ref(line), |p| p.1).hi;
    match (line.mean_y(), deepest) {
        (Some(mean), Some(deepest)) => {
            format!("mean depth {:.0} m, deepest {} m", mean, tick_label(&deepest.round()))
        }
        _ => "no finite depths".to_string(),
    }
}

/// The steps in which two paths differ.
#[derive(Debug, Clone, PartialEq)]
struct Differing {
    /// The times of the steps at another depth (or with a depth in one path only), hours.
    times_h: Vec<f64>,
    /// Of how many steps with a finite time.
    of: usize,
}

/// The steps (same time, a depth in either path) in which the two paths' depths differ;
/// `None` when the paths are not sampled alike.
fn differing_steps(a: &Series, b: &Series) -> Option<Differing> {
    if a.x.len() != b.x.len() || a.y.len() != a.x.len() || b.y.len() != b.x.len() {
        return None;
    }
    let mut out = Differing { times_h: Vec::new(), of: 0 };
    for i in 0..a.x.len() {
        let (ta, tb, za, zb) = (a.x[i], b.x[i], a.y[i], b.y[i]);
        if !ta.is_finite() || !(za.is_finite() || zb.is_finite()) {
            continue;
        }
        if ta != tb {
            return None;
        }
        out.of += 1;
        let differ = match (za.is_finite(), zb.is_finite()) {
            (true, true) => (za - zb).abs() > 1e-9 * (1.0 + za.abs()),
            _ => true,
        };
        if differ {
            out.times_h.push(ta);
        }
    }
    (out.of > 0).then_some(out)
}

/// One panel: a distinct path, its label's detail, and how it differs from the panel above.
struct Panel {
    line: Line,
    detail: String,
    /// `None` for the first panel (or paths not sampled alike).
    differs: Option<Differing>,
}

struct DepthPath {
    heat: Heat,
    band: Option<(f64, f64)>,
    panels: Vec<Panel>,
    /// The field's time step, hours (the width of a step's mark).
    step_h: Option<f64>,
    x: Range<f64>,
    /// Depth range, top (shallow) to bottom (deep).
    z: Range<f64>,
}

/// The path colour over viridis, on a black halo.
const PATH: RGBColor = WHITE;
const PATH_W: u32 = 3;
/// The path of the panel above, under this one, and the marks of the steps where they differ.
const REFERENCE: RGBColor = RGBColor(255, 60, 60);
const REFERENCE_W: u32 = 3;
/// Below this many pixels per step a path is drawn as its per-column envelope.
const MIN_STEP_PX: f64 = 3.0;
/// Height of the strip marking the differing steps, pixels.
const MARK_STRIP_H: i32 = 14;

impl Figure for DepthPath {
    const STEM: &'static str = "depth_path";

    fn size(&self) -> (u32, u32) {
        (STACKED_FIGURE_WIDTH_PX, FRAME_H + PANEL_H * self.panels.len().max(1) as u32)
    }

    fn draw(&self, root: &Area<'_>) -> DrawResult<Vec<Raster>> {
        let title = if self.panels.len() > 1 {
            "Planned depth paths over the current speed"
        } else {
            "Planned depth path over the current speed"
        };
        let body = titled(root, title)?;
        let mut entries = vec![LegendEntry {
            label: "planned depth path".into(),
            swatch: Swatch::Halo { colour: PATH, width: PATH_W },
        }];
        if self.panels.iter().any(|p| p.differs.is_some()) {
            entries.push(LegendEntry {
                label: "path of the panel above, under this one".into(),
                swatch: Swatch::Halo { colour: REFERENCE, width: REFERENCE_W },
            });
            entries.push(LegendEntry {
                label: "steps where the two differ".into(),
                swatch: Swatch::Fill { fill: REFERENCE, edge: REFERENCE },
            });
        }
        if let Some((top, bottom)) = self.band {
            entries.push(LegendEntry {
                label: format!("operating band {}–{} m", tick_label(&top), tick_label(&bottom)),
                swatch: Swatch::DashedHalo,
            });
        }
        let body = super::style::legend_strip(&body, &entries)?;
        let note = match self.band {
            Some(_) => format!(
                "Depth axis: the operating band ± {:.0}% of its width; colours span the speeds \
                 in the depths shown.",
                100.0 * BAND_MARGIN
            ),
            None => "Depth axis: the whole field; colours span its speeds.".to_string(),
        };
        let body = notes(&body, &[note])?;
        let (w, h) = body.dim_in_pixel();
        let (main, bar) = body.split_horizontally(w.saturating_sub(BAR_STRIP_W));

        let n = self.panels.len().max(1) as i32;
        let panel_h = (h as i32 - X_AREA as i32) / n;
        let mut rasters = Vec::with_capacity(n as usize);
        let mut rest = main;
        let mut plot_top = None;
        let mut plot_bottom = 0;
        for i in 0..n as usize {
            let last = i + 1 == n as usize;
            let (panel, below) =
                if last { (rest.clone(), rest.clone()) } else { rest.split_vertically(panel_h) };
            rest = below;
            let panel = match self.panels.get(i) {
                Some(p) => panel_label(&panel, 106, &p.line.label, &p.detail)?,
                None => panel,
            };
            let panel = match self.panels.get(i).and_then(|p| p.differs.as_ref()) {
                Some(differs) => self.draw_marks(&panel, differs)?,
                None => panel,
            };
            let (raster, top, bottom) = self.draw_panel(&panel, i, last)?;
            plot_top.get_or_insert(top);
            plot_bottom = bottom;
            rasters.push(raster);
        }
        self.draw_colour_bar(&bar, plot_top.unwrap_or(0), plot_bottom)?;
        Ok(rasters)
    }
}

impl DepthPath {
    /// Plot pixels per time step, for a plot `width_px` wide (infinite when unknown).
    fn pixels_per_step(&self, width_px: u32) -> f64 {
        match self.step_h {
            Some(step) => f64::from(width_px) * step / (self.x.end - self.x.start),
            None => f64::INFINITY,
        }
    }

    /// A path on `chart`: stepped lines of `colour` on a black halo, or, where a step is
    /// narrower than [`MIN_STEP_PX`], its envelope per pixel column (filled, on a halo).
    fn draw_path(
        &self,
        chart: &mut ChartContext<'_, SVGBackend<'_>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
        line: &Line,
        colour: RGBColor,
        pixels_per_step: f64,
    ) -> DrawResult<()> {
        if pixels_per_step >= MIN_STEP_PX {
            for (style, width) in [(BLACK, PATH_W + 3), (colour, PATH_W)] {
                for segment in &line.segments {
                    let points = segment.iter().copied();
                    chart.draw_series(LineSeries::new(points, style.stroke_width(width)))?;
                }
            }
            return Ok(());
        }
        let plot = chart.plotting_area();
        let base = plot.get_base_pixel();
        let width = plot.dim_in_pixel().0 as usize;
        let to_px = |p: &(f64, f64)| {
            let (x, y) = chart.backend_coord(p);
            (x - base.0, y - base.1)
        };
        let columns = envelope(line, to_px, width);
        let pixels = plot.strip_coord_spec();
        for run in envelope_runs(&columns) {
            let outline = run_outline(&columns, run);
            let mut closed = outline.clone();
            closed.extend(outline.first().copied());
            pixels.draw(&PathElement::new(closed, BLACK.stroke_width(3)))?;
            pixels.draw(&Polygon::new(outline, colour.filled()))?;
        }
        Ok(())
    }

    /// The strip above a panel's plot marking the steps at another depth than the panel above
    /// (each mark at least [`super::style::MIN_MARK_PX`] wide); returns the area below it.
    fn draw_marks<'a>(&self, area: &Area<'a>, differs: &Differing) -> DrawResult<Area<'a>> {
        let (strip, rest) = area.split_vertically(MARK_STRIP_H + 4);
        let chart = ChartBuilder::on(&strip)
            .margin_left(10)
            .margin_right(10)
            .margin_top(2)
            .margin_bottom(2)
            .y_label_area_size(96)
            .build_cartesian_2d(self.x.clone(), 0.0..1.0)?;
        let plot = chart.plotting_area();
        let base = plot.get_base_pixel();
        let (w, h) = plot.dim_in_pixel();
        let pixels = plot.strip_coord_spec();
        pixels
            .draw(&Rectangle::new([(0, 0), (w as i32 - 1, h as i32 - 1)], GRID_LIGHT.filled()))?;
        let half = self.step_h.unwrap_or(0.0) / 2.0;
        let columns =
            pixel_columns(&differs.times_h, half, |t| chart.backend_coord(&(t, 0.0)).0 - base.0);
        for (from, to) in columns {
            let (from, to) = (from.max(0), to.min(w as i32));
            if to > from {
                pixels.draw(&Rectangle::new([(from, 0), (to, h as i32)], REFERENCE.filled()))?;
            }
        }
        let style = (super::font::FONT, NOTE_PX)
            .into_font()
            .color(&TEXT_LIGHT)
            .pos(Pos::new(HPos::Right, VPos::Center));
        strip.draw(&Text::new(
            "differs".to_string(),
            (
                base.0 - strip.get_base_pixel().0 - 8,
                base.1 - strip.get_base_pixel().1 + h as i32 / 2,
            ),
            style,
        ))?;
        Ok(rest)
    }

    /// One panel: heatmap, band, path. Returns the heatmap raster and the plot's top and bottom
    /// pixel rows (in figure pixels).
    fn draw_panel(
        &self,
        area: &Area<'_>,
        index: usize,
        last: bool,
    ) -> DrawResult<(Raster, i32, i32)> {
        let mut chart = ChartBuilder::on(area)
            .margin_left(10)
            .margin_right(10)
            .margin_top(2)
            .margin_bottom(if last { 6 } else { 12 })
            .x_label_area_size(if last { X_AREA } else { 0 })
            .y_label_area_size(96)
            .build_cartesian_2d(self.x.clone(), self.z.end..self.z.start)?;

        let plot = chart.plotting_area().strip_coord_spec();
        let size = plot.dim_in_pixel();
        let pos = plot.get_base_pixel();
        plot.draw(&Rectangle::new(
            [(0, 0), (size.0 as i32, size.1 as i32)],
            RASTER_STAND_IN.filled(),
        ))?;
        let raster = Raster { pos, size, rgb: self.heat.raster(size, &self.x, &self.z) };

        let (fx, fz) = (tick_formatter(&self.x, X_LABELS), tick_formatter(&self.z, 5));
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.disable_mesh()
            .y_labels(5)
            .y_desc("depth (m)")
            .x_label_formatter(&fx)
            .y_label_formatter(&fz);
        if last {
            mesh.x_desc("time since start of data (h)");
        } else {
            mesh.x_labels(0);
        }
        mesh.draw()?;

        if let Some((top, bottom)) = self.band {
            for depth in [top, bottom] {
                let line = vec![(self.x.start, depth), (self.x.end, depth)];
                chart.draw_series(LineSeries::new(line.clone(), BLACK.mix(0.8).stroke_width(5)))?;
                chart.draw_series(DashedLineSeries::new(line, 8, 6, WHITE.stroke_width(2)))?;
            }
        }
        // The path of the panel above under this one, so where the paths part it shows beside.
        let pixels_per_step = self.pixels_per_step(plot.dim_in_pixel().0);
        if let Some(above) = index.checked_sub(1).and_then(|i| self.panels.get(i))
            && self.panels.get(index).is_some_and(|p| p.differs.is_some())
        {
            self.draw_path(&mut chart, &above.line, REFERENCE, pixels_per_step)?;
        }
        if let Some(panel) = self.panels.get(index) {
            self.draw_path(&mut chart, &panel.line, PATH, pixels_per_step)?;
        }
        // The frame on top of the raster.
        plot.draw(&Rectangle::new(
            [(0, 0), (size.0 as i32 - 1, size.1 as i32 - 1)],
            AXIS.stroke_width(1),
        ))?;
        Ok((raster, pos.1, pos.1 + size.1 as i32))
    }

    /// The colour bar in `strip`, from figure pixel row `top` to `bottom`: a vertical gradient
    /// with a speed axis on its right, both ends labelled with their speed.
    fn draw_colour_bar(&self, strip: &Area<'_>, top: i32, bottom: i32) -> DrawResult<()> {
        let strip_top = strip.get_base_pixel().1;
        let (strip_w, strip_h) = strip.dim_in_pixel();
        let margin_top = (top - strip_top).max(0);
        let margin_bottom = (strip_top + strip_h as i32 - bottom).max(0);
        let mut bar = ChartBuilder::on(strip)
            .margin_left(14)
            .margin_right(0)
            .margin_top(margin_top)
            .margin_bottom(margin_bottom)
            .right_y_label_area_size(strip_w.saturating_sub(14 + 32))
            .build_cartesian_2d(0.0..1.0, self.heat.speed.clone())?;
        let (lo, hi) = (self.heat.speed.start, self.heat.speed.end);
        let strips = 128;
        bar.draw_series((0..strips).map(|i| {
            let a = lo + (hi - lo) * i as f64 / strips as f64;
            let b = lo + (hi - lo) * (i + 1) as f64 / strips as f64;
            Rectangle::new([(0.0, a), (1.0, b)], self.heat.colour((a + b) / 2.0).filled())
        }))?;
        bar.draw_series(std::iter::once(Rectangle::new(
            [(0.0, lo), (1.0, hi)],
            AXIS.stroke_width(1),
        )))?;
        // Inner ticks, but none so close to an end that it would run into the end's label.
        let inner = tick_formatter(&self.heat.speed, 6);
        let clear = 0.08 * (hi - lo);
        let fs = move |v: &f64| {
            if *v - lo < clear || hi - *v < clear { String::new() } else { inner(v) }
        };
        let mut mesh = bar.configure_mesh();
        house_mesh(&mut mesh);
        mesh.disable_mesh()
            .disable_x_axis()
            .x_labels(0)
            .y_labels(6)
            .y_desc("current speed (m/s)")
            .y_label_formatter(&fs)
            .draw()?;
        let plot = bar.plotting_area();
        let x = plot.get_base_pixel().0 - strip.get_base_pixel().0 + plot.dim_in_pixel().0 as i32;
        let style = text_style(TICK_PX);
        for (v, vpos) in [(hi, VPos::Top), (lo, VPos::Bottom)] {
            let (_, y) = bar.backend_coord(&(1.0, v));
            let y = y - strip_top;
            strip.draw(&Text::new(
                format!("{v:.2} m/s"),
                (x + 6, y),
                style.clone().pos(Pos::new(HPos::Left, vpos)),
            ))?;
            strip.draw(&PathElement::new(vec![(x, y), (x + 4, y)], AXIS.stroke_width(1)))?;
        }
        Ok(())
    }
}
/// The shallowest and deepest pixel row a path reaches in each of `width` pixel columns
/// (`None` where it has no point), from its stepped segments in pixel coordinates (`to_px`).
fn envelope(
    line: &Line,
    to_px: impl Fn(&(f64, f64)) -> (i32, i32),
    width: usize,
) -> Vec<Option<(i32, i32)>> {
    let mut columns: Vec<Option<(i32, i32)>> = vec![None; width];
    let mut cover = |from: (i32, i32), to: (i32, i32)| {
        let (c0, c1) = (from.0.min(to.0).max(0), from.0.max(to.0).min(width as i32 - 1));
        let (r0, r1) = (from.1.min(to.1), from.1.max(to.1));
        for c in c0..=c1 {
            let cell = &mut columns[c as usize];
            *cell = Some(cell.map_or((r0, r1), |(a, b)| (a.min(r0), b.max(r1))));
        }
    };
    for segment in &line.segments {
        let points: Vec<(i32, i32)> = segment.iter().map(&to_px).collect();
        match points.as_slice() {
            [one] => cover(*one, *one),
            _ => points.windows(2).for_each(|w| cover(w[0], w[1])),
        }
    }
    columns
}

/// The runs of consecutive covered columns, as `first..last + 1`.
fn envelope_runs(columns: &[Option<(i32, i32)>]) -> Vec<Range<usize>> {
    let mut runs = Vec::new();
    let mut start = None;
    for (c, cell) in columns.iter().enumerate() {
        match (cell, start) {
            (Some(_), None) => start = Some(c),
            (None, Some(s)) => {
                runs.push(s..c);
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        runs.push(s..columns.len());
    }
    runs
}

/// The outline of a run of columns, clockwise: the top edges left to right, then the bottom
/// edges right to left, each column a pixel wide and its rows from top to bottom inclusive.
fn run_outline(columns: &[Option<(i32, i32)>], run: Range<usize>) -> Vec<(i32, i32)> {
    let cells: Vec<(i32, i32, i32)> =
        run.filter_map(|c| columns[c].map(|(top, bottom)| (c as i32, top, bottom))).collect();
    let mut outline = Vec::with_capacity(4 * cells.len());
    for &(c, top, _) in &cells {
        outline.push((c, top));
        outline.push((c + 1, top));
    }
    for &(c, _, bottom) in cells.iter().rev() {
        outline.push((c + 1, bottom + 1));
        outline.push((c, bottom + 1));
    }
    outline
}

#[cfg(test)]
mod tests {
    use super::*;

    fn path(label: &str, depths: &[f64]) -> Series {
        Series::new(label, (0..depths.len()).map(|k| k as f64).collect(), depths.to_vec())
    }

    #[test]
    fn identical_paths_share_a_panel_and_a_label() {
        let a = [50.0, 60.0, f64::NAN];
        let paths = [
            path("Case I", &a),
            path("Case II", &[50.0, 70.0, 60.0]),
            path("Case III", &a),
            path("Case IV", &[50.0, 70.0, 60.0]),
        ];
        let groups = distinct_paths(&paths);
        assert_eq!(groups, vec![vec![0, 2], vec![1, 3]]);
        assert_eq!(group_label(&paths, &groups[0]), "Cases I and III");
        let three = [path("Case I", &a), path("Case II", &a), path("Case III", &a)];
        assert_eq!(group_label(&three, &[0, 1, 2]), "Cases I, II and III");
        let mixed = [path("base", &a), path("Case II", &a)];
        assert_eq!(group_label(&mixed, &[0, 1]), "base and Case II");
        assert_eq!(group_label(&mixed, &[1]), "Case II");
    }

    #[test]
    fn differing_steps_count_a_depth_in_one_path_only() {
        let a = path("a", &[50.0, 60.0, f64::NAN, 70.0, f64::NAN]);
        let b = path("b", &[50.0, 65.0, 60.0, 70.0, f64::NAN]);
        let d = differing_steps(&a, &b).unwrap();
        assert_eq!(d.times_h, vec![1.0, 2.0]);
        assert_eq!(d.of, 4, "the step without a depth in either is not counted");
        assert_eq!(differing_steps(&a, &path("c", &[50.0])), None);
    }

    #[test]
    fn the_envelope_spans_every_depth_a_column_reaches() {
        // Ten steps in 2 pixel columns: column 0 goes from row 10 to row 30, column 1 holds 20.
        let depths = [10.0, 30.0, 10.0, 30.0, 20.0, 20.0, 20.0, 20.0, 20.0, 20.0];
        let line = Line {
            label: "p".into(),
            segments: vec![steps_of(
                &path("p", &depths).x.iter().copied().zip(depths).collect::<Vec<_>>(),
            )],
        };
        let columns = envelope(&line, |&(t, z)| ((t / 5.0) as i32, z as i32), 2);
        assert_eq!(columns, vec![Some((10, 30)), Some((20, 20))]);
        assert_eq!(
            envelope_runs(&[None, Some((1, 2)), Some((1, 1)), None, Some((3, 3))]),
            vec![1..3, 4..5]
        );
        let outline = run_outline(&columns, 0..2);
        assert_eq!(
            outline,
            vec![(0, 10), (1, 10), (1, 20), (2, 20), (2, 21), (1, 21), (1, 31), (0, 31)]
        );
    }
}
