//! The planned depth paths over the current speed: one panel per path (small multiples), the
//! depth axis cropped to the operating band.

use std::ops::Range;
use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::data::{Extent, Line, check_range, clean_all_allow_empty, extent_of, steps_of};
use super::heatmap::Heat;
use super::render::{Area, DrawResult, Figure, RASTER_STAND_IN, Raster, render};
use super::style::{
    AXIS, LegendEntry, Swatch, TICK_PX, X_LABELS, house_mesh, notes, panel_label, text_style,
    tick_formatter, tick_label, titled,
};
use super::{FigureError, STACKED_FIGURE_WIDTH_PX, Series};
use crate::currents::CurrentField;

/// Depth shown above and below the operating band, as a fraction of its width.
const BAND_MARGIN: f64 = 0.1;
/// Height of one panel (its label strip and plot), pixels.
const PANEL_H: u32 = 250;
/// Height of the title, legend, note and time axis together, pixels.
const FRAME_H: u32 = 200;
/// Width of the colour bar's strip, pixels.
const BAR_STRIP_W: u32 = 160;
const X_AREA: u32 = 64;

/// The current speed as a depth-time heatmap with each planned depth path on top, one panel
/// per path (in the order given, labelled with the series' label, its mean and deepest
/// depth), sharing the time axis and one colour bar in m/s whose two ends are labelled with
/// the lowest and highest speed shown.
///
/// `band_m` is the operating band (top, bottom depth in metres, either order): it is marked
/// by two dashed lines and the depth axis is cropped to it plus 10% of its width above and
/// below (widened to any path that leaves it); the colours span the speeds in those depths.
/// A non-finite band draws the field's whole depth range, unmarked. Each path: `x` = time in
/// hours, `y` = depth in metres, drawn as steps (a depth is held for a step). With no paths,
/// one panel shows the field alone. Writes `depth_path.png` and `depth_path.svg` in `dir`.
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
    let paths_in = paths;
    let mut heat = Heat::new(FIG, field)?;
    let mut paths = clean_all_allow_empty(FIG, paths, 1.0)?;
    let band = if band_m.0.is_finite() && band_m.1.is_finite() {
        Some((band_m.0.min(band_m.1), band_m.0.max(band_m.1)))
    } else {
        None
    };
    let mut x = Extent::of([heat.time_edges[0], *heat.time_edges.last().unwrap_or(&0.0)]);
    x.merge(&extent_of(&paths, |p| p.0));
    let mut z = match band {
        Some((top, bottom)) => {
            let margin = BAND_MARGIN * (bottom - top);
            Extent::of([top - margin, bottom + margin])
        }
        None => Extent::of([heat.depth_edges[0], *heat.depth_edges.last().unwrap_or(&0.0)]),
    };
    z.merge(&extent_of(&paths, |p| p.1));
    let x = x.padded(0.0).ok_or(FigureError::Empty { figure: FIG })?;
    let z = z.padded(0.0).ok_or(FigureError::Empty { figure: FIG })?;
    check_range(FIG, "time", &x)?;
    check_range(FIG, "depth", &z)?;
    heat.scale_to(&z);
    check_range(FIG, "speed", &heat.speed)?;
    let raw = paths_in;
    let details = paths
        .iter()
        .enumerate()
        .map(|(i, line)| {
            let mut detail = path_detail(line);
            if i > 0
                && let Some((differ, of)) = differing_steps(&raw[0], &raw[i])
            {
                detail.push_str(&format!(
                    "; {differ} of {of} steps at another depth than {}",
                    raw[0].label
                ));
            }
            detail
        })
        .collect();
    // A depth is held for a step, then changed: draw steps, whose right angles also keep the
    // thick outlined lines free of miter spikes at sharp reversals.
    for line in &mut paths {
        for segment in &mut line.segments {
            *segment = steps_of(segment);
        }
    }
    render(dir, &DepthPath { heat, band, paths, details, x, z })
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

/// In how many of the steps both paths have (same time, both depths finite) the two depths
/// differ, and how many such steps there are; `None` when the paths are not sampled alike.
fn differing_steps(a: &Series, b: &Series) -> Option<(usize, usize)> {
    if a.x.len() != b.x.len() {
        return None;
    }
    let mut counts = (0, 0);
    for i in 0..a.x.len() {
        let (ta, tb, za, zb) = (a.x[i], b.x[i], a.y[i], b.y[i]);
        if !(ta.is_finite() && za.is_finite() && zb.is_finite()) {
            continue;
        }
        if ta != tb {
            return None;
        }
        counts.1 += 1;
        if (za - zb).abs() > 1e-9 * (1.0 + za.abs()) {
            counts.0 += 1;
        }
    }
    (counts.1 > 0).then_some(counts)
}

struct DepthPath {
    heat: Heat,
    band: Option<(f64, f64)>,
    paths: Vec<Line>,
    details: Vec<String>,
    x: Range<f64>,
    /// Depth range, top (shallow) to bottom (deep).
    z: Range<f64>,
}

/// The path colour over viridis, on a black halo.
const PATH: RGBColor = WHITE;
const PATH_W: u32 = 3;
/// The first path, repeated under the later ones.
const REFERENCE: RGBColor = RGBColor(255, 60, 60);
const REFERENCE_W: u32 = 3;

impl Figure for DepthPath {
    const STEM: &'static str = "depth_path";

    fn size(&self) -> (u32, u32) {
        (STACKED_FIGURE_WIDTH_PX, FRAME_H + PANEL_H * self.paths.len().max(1) as u32)
    }

    fn draw(&self, root: &Area<'_>) -> DrawResult<Vec<Raster>> {
        let body = titled(root, "Planned depth paths over the current speed")?;
        let mut entries = vec![LegendEntry {
            label: "planned depth path".into(),
            swatch: Swatch::Halo { colour: PATH, width: PATH_W },
        }];
        if let (Some(first), true) = (self.paths.first(), self.paths.len() > 1) {
            entries.push(LegendEntry {
                label: format!("{}'s path, under the later ones", first.label),
                swatch: Swatch::Halo { colour: REFERENCE, width: REFERENCE_W },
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

        let n = self.paths.len().max(1) as i32;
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
            let panel = match (self.paths.get(i), self.details.get(i)) {
                (Some(l), Some(detail)) => panel_label(&panel, 106, &l.label, detail)?,
                _ => panel,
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
    /// One panel: heatmap, band, path. Returns the heatmap raster and the plot's top and bottom
    /// pixel rows (in figure pixels).
    fn draw_panel(
        &self,
        area: &Area<'_>,
        index: usize,
        last: bool,
    ) -> DrawResult<(Raster, i32, i32)> {
        let line = self.paths.get(index);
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
        // The first path under the others, so where the paths part the first shows beside.
        if let (Some(first), true) = (self.paths.first(), index > 0) {
            for segment in &first.segments {
                let points = segment.iter().copied();
                chart.draw_series(LineSeries::new(points, BLACK.stroke_width(REFERENCE_W + 3)))?;
            }
            for segment in &first.segments {
                let points = segment.iter().copied();
                chart.draw_series(LineSeries::new(points, REFERENCE.stroke_width(REFERENCE_W)))?;
            }
        }
        if let Some(line) = line {
            for segment in &line.segments {
                let points = segment.iter().copied();
                chart.draw_series(LineSeries::new(points, BLACK.stroke_width(PATH_W + 3)))?;
            }
            for segment in &line.segments {
                let points = segment.iter().copied();
                chart.draw_series(LineSeries::new(points, PATH.stroke_width(PATH_W)))?;
            }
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
