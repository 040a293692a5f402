//! The certificate figure's layout and panels: the gap, the overview of the leaves and the
//! zooms, one per plane of the free variables.

use std::ops::Range;

use plotters::prelude::*;

use super::planes::{Plane, Ranges, Rect};
use super::{Certify, gap_percent};
use crate::figures::data::steps_of;
use crate::figures::render::{Area, DrawResult, Figure, Raster};
use crate::figures::style::{
    AXIS, LegendEntry, Marker, Swatch, Y_LABELS, colour, format_kw_per_kg, format_sig, house_mesh,
    legend_strip, lighter, log_axis, marker_element, notes, panel_label, tick_formatter,
    tick_label, titled,
};

const GAP: RGBColor = RGBColor(213, 94, 0);
const OPEN: RGBColor = RGBColor(230, 159, 0);
const DROPPED: RGBColor = RGBColor(150, 150, 150);
const BEST: RGBColor = RGBColor(0, 0, 0);
const BEST_MARKER: Marker = Marker::Diamond;

/// Width of the figure, and the heights of its title, legend and notes, of its first row (the
/// gap and the overview) and of each row of zooms, pixels.
const WIDTH_PX: u32 = 1400;
const HEAD_PX: u32 = 160;
const FIRST_ROW_PX: u32 = 500;
const ZOOM_ROW_PX: u32 = 440;
/// Zoom panels per row below the first.
const ZOOMS_PER_ROW: usize = 3;
/// The y label area of every panel, pixels.
const Y_AREA_PX: u32 = 96;

impl Certify {
    fn planes(&self) -> Vec<Plane> {
        Plane::all(&self.vars)
    }

    /// Rows of zooms below the first row: none when one plane shares the first row.
    fn zoom_rows(&self) -> usize {
        match self.planes().len() {
            1 => 0,
            n => n.div_ceil(ZOOMS_PER_ROW),
        }
    }
}

impl Figure for Certify {
    const STEM: &'static str = "certify";

    fn size(&self) -> (u32, u32) {
        (WIDTH_PX, HEAD_PX + FIRST_ROW_PX + ZOOM_ROW_PX * self.zoom_rows() as u32)
    }

    fn draw(&self, root: &Area<'_>) -> DrawResult<Vec<Raster>> {
        let body = titled(root, "Branch and bound: the gap to the tolerance and the final boxes")?;
        let body = legend_strip(&body, &self.legend())?;
        let body = notes(&body, &self.notes())?;
        let planes = self.planes();
        let rows = self.zoom_rows();
        let first_px = body.dim_in_pixel().1 as i32 - (ZOOM_ROW_PX as usize * rows) as i32;
        let (first, mut rest) = body.split_vertically(first_px);
        let columns = if rows == 0 { 3 } else { 2 };
        let cells = first.split_evenly((1, columns));
        self.draw_gap(&cells[0])?;
        let Some(overview) = Plane::overview(&self.vars) else {
            return Ok(Vec::new());
        };
        let detail = if self.leaves.is_empty() {
            "no leaves".to_string()
        } else {
            match overview {
                Plane::Pair(..) => format!("all, projected on {}", overview.name()),
                Plane::Bound(_) => format!("all, on {} at their bound", overview.name()),
            }
        };
        self.draw_plane(&cells[1], "leaf boxes", &detail, overview, &self.full, true)?;
        let mut zoom_cells: Vec<Area<'_>> = cells[2..].to_vec();
        for _ in 0..rows {
            let (row, below) = rest.split_vertically(ZOOM_ROW_PX as i32);
            zoom_cells.extend(row.split_evenly((1, ZOOMS_PER_ROW)));
            rest = below;
        }
        match &self.window {
            Some(w) => {
                for (plane, area) in planes.iter().zip(&zoom_cells) {
                    let near = format!("near the best design, on {}", plane.name());
                    self.draw_plane(area, "zoom", &near, *plane, w, false)?;
                }
            }
            None => {
                if let Some(area) = zoom_cells.first() {
                    panel_label(area, Y_AREA_PX as i32 + 10, "zoom", "no best design to zoom on")?;
                }
            }
        }
        Ok(Vec::new())
    }
}

impl Certify {
    fn legend(&self) -> Vec<LegendEntry> {
        let (dropped, open) = self.counts;
        let mut entries = vec![
            LegendEntry::line("relative gap (bound − incumbent) / incumbent", GAP, 3, None),
            LegendEntry {
                label: format!("tolerance {}%", format_sig(100.0 * self.tolerance, 3)),
                swatch: Swatch::Line { colour: AXIS, width: 2, dashed: true, marker: None },
            },
        ];
        if dropped > 0 {
            entries.push(LegendEntry {
                label: format!("dropped leaf boxes ({dropped})"),
                swatch: Swatch::Fill { fill: WHITE, edge: DROPPED },
            });
        }
        if open > 0 {
            entries.push(LegendEntry {
                label: format!("open leaf boxes ({open})"),
                swatch: Swatch::Fill { fill: lighter(OPEN, 0.35), edge: colour(1) },
            });
        }
        if self.best.is_some() {
            entries.push(LegendEntry {
                label: "best design".into(),
                swatch: Swatch::Marker { colour: BEST, marker: BEST_MARKER, hollow: false },
            });
        }
        entries
    }

    /// The final bound and incumbent, and the best design's free variables.
    fn notes(&self) -> Vec<String> {
        let mut lines = vec![match self.last {
            Some(s) => format!(
                "After {} boxes: no design beats {}; the best found is {}.",
                s.boxes,
                format_kw_per_kg(s.upper_bound_kw_per_kg),
                format_kw_per_kg(s.best_power_to_weight_kw_per_kg)
            ),
            None => "No finite bound in the history.".to_string(),
        }];
        if let Some(b) = &self.best {
            let values: Vec<String> = self
                .vars
                .iter()
                .map(|&v| format!("{} = {} {}", v.symbol(), v.format(b.design[v]), v.unit()))
                .collect();
            lines.push(format!(
                "Best design: {} (P/m_t = {}).",
                values.join(", "),
                format_kw_per_kg(b.power_to_weight_kw_per_kg)
            ));
        }
        lines
    }

    fn draw_gap(&self, area: &Area<'_>) -> DrawResult<()> {
        let detail = match self.last {
            Some(s) => format!("final gap {}%", format_sig(gap_percent(&s), 3)),
            None => "no finite history".to_string(),
        };
        let area = panel_label(area, Y_AREA_PX as i32 + 10, "gap", &detail)?;
        let mut chart =
            panel(&area).build_cartesian_2d(log_axis(&self.x_boxes), log_axis(&self.y_gap))?;
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.x_desc("boxes bounded (log scale)")
            .y_desc("(bound − incumbent) / incumbent (%, log scale)")
            .x_label_formatter(&tick_label)
            .y_label_formatter(&tick_label)
            .draw()?;
        let t = 100.0 * self.tolerance;
        chart.draw_series(DashedLineSeries::new(
            [(self.x_boxes.start, t), (self.x_boxes.end, t)],
            8,
            6,
            AXIS.stroke_width(2),
        ))?;
        if !self.gaps.is_empty() {
            chart.draw_series(LineSeries::new(steps_of(&self.gaps), GAP.stroke_width(3)))?;
        }
        Ok(())
    }

    /// The y range of `plane` over `window`: the y variable's, or the bounds' (the zoom's when
    /// `window` is the zoom window).
    fn y_range(&self, plane: Plane, window: &Ranges, zoomed: bool) -> Range<f64> {
        match (plane, &self.bounds) {
            (Plane::Pair(_, y), _) => window[y.index()].clone(),
            (Plane::Bound(_), Some(b)) if zoomed => b.zoom.clone().unwrap_or(b.full.clone()),
            (Plane::Bound(_), Some(b)) => b.full.clone(),
            (Plane::Bound(_), None) => 0.0..1.0,
        }
    }

    /// The factor the bounds are drawn at (their axis's power of ten).
    fn bound_factor(&self) -> f64 {
        self.bounds.as_ref().map_or(1.0, |b| b.decade.factor())
    }

    /// The leaves on `plane` over `window`; the overview (`overview`) draws the zoom window's
    /// outline.
    fn draw_plane(
        &self,
        area: &Area<'_>,
        label: &str,
        detail: &str,
        plane: Plane,
        window: &Ranges,
        overview: bool,
    ) -> DrawResult<()> {
        let area = panel_label(area, Y_AREA_PX as i32 + 10, label, detail)?;
        let xr = window[plane.x().index()].clone();
        let yr = self.y_range(plane, window, !overview);
        let y_title = match (plane, &self.bounds) {
            (Plane::Pair(_, y), _) => y.label_with_unit(),
            (Plane::Bound(_), b) => {
                let unit = b.as_ref().map_or("kW/kg".to_string(), |b| b.decade.unit("kW/kg"));
                format!("bound on P/m_t ({unit})")
            }
        };
        let mut chart = panel(&area).build_cartesian_2d(xr.clone(), yr.clone())?;
        // About one x label per 110 px, so that the narrow zooms' labels do not run together.
        let x_labels = (area.dim_in_pixel().0 as usize / 110).clamp(3, 5);
        let (fx, fy) = (tick_formatter(&xr, x_labels), tick_formatter(&yr, Y_LABELS));
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.x_labels(x_labels)
            .x_desc(plane.x().label_with_unit())
            .y_desc(y_title)
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .draw()?;
        let factor = self.bound_factor();
        let rects: Vec<Rect> = plane
            .rectangles(&self.leaves, factor)
            .into_iter()
            .filter_map(|r| r.clipped(&xr, &yr))
            .collect();
        // A box of zero width or height (a variable the search held, a box at its bound) draws
        // as a line.
        let (flats, boxes): (Vec<Rect>, Vec<Rect>) = rects.iter().partition(|r| r.flat());
        let boxes = |open: bool, style: ShapeStyle| {
            boxes
                .iter()
                .filter(move |r| r.open == open)
                .map(move |r| Rectangle::new(r.corners(), style))
        };
        let lines = |open: bool, style: ShapeStyle| {
            flats
                .iter()
                .filter(move |r| r.open == open)
                .map(move |r| PathElement::new(r.corners().to_vec(), style))
        };
        chart.draw_series(boxes(false, DROPPED.stroke_width(1)))?;
        chart.draw_series(lines(false, DROPPED.stroke_width(3)))?;
        chart.draw_series(boxes(true, lighter(OPEN, 0.35).mix(0.8).filled()))?;
        chart.draw_series(boxes(true, colour(1).stroke_width(2)))?;
        chart.draw_series(lines(true, colour(1).stroke_width(5)))?;
        if let (Plane::Bound(_), Some(b)) = (plane, &self.best) {
            // Every box under incumbent (1 + eps) is dropped.
            let t = b.power_to_weight_kw_per_kg * (1.0 + self.tolerance) * factor;
            let line = [(xr.start, t), (xr.end, t)];
            chart.draw_series(DashedLineSeries::new(line, 8, 6, AXIS.stroke_width(2)))?;
        }
        if let (true, Some(w)) = (overview, &self.window) {
            let (zx, zy) = (&w[plane.x().index()], self.y_range(plane, w, true));
            let corners = [
                (zx.start, zy.start),
                (zx.end, zy.start),
                (zx.end, zy.end),
                (zx.start, zy.end),
                (zx.start, zy.start),
            ];
            chart.draw_series(DashedLineSeries::new(corners, 6, 4, BEST.stroke_width(2)))?;
        }
        if let Some(b) = &self.best {
            let y = match plane {
                Plane::Pair(_, y) => b.design[y],
                Plane::Bound(_) => b.power_to_weight_kw_per_kg * factor,
            };
            let at = (b.design[plane.x()], y);
            chart.draw_series(std::iter::once(marker_element!(at, BEST_MARKER, BEST)))?;
        }
        Ok(())
    }
}

/// A panel's chart builder: its margins and label areas, the same for every panel.
fn panel<'a, 'b>(area: &'a Area<'b>) -> ChartBuilder<'a, 'b, SVGBackend<'b>> {
    let mut builder = ChartBuilder::on(area);
    builder
        .margin_left(10)
        .margin_right(24)
        .margin_bottom(10)
        .margin_top(4)
        .x_label_area_size(64)
        .y_label_area_size(Y_AREA_PX);
    builder
}
