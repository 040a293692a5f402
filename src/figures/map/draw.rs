//! Drawing the map: the cells, the axes in degrees, the marks, the colour bar and the legend.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axes::{hemisphere, wrapped_lon};
use super::layout::{BAR_GAP_H, BAR_LABELS, BAR_W, GAP_W, Layout, ROW_H, SWATCH, X_AREA, Y_AREA};
use super::scale::{Fill, NO_VALUE_FILL, NO_VALUE_HATCH};
use super::{LISTED_MARKS, Map};
use crate::figures::font::FONT;
use crate::figures::render::{Area, DrawResult, Figure, Raster};
use crate::figures::style::{
    AXIS, LEGEND_PX, NOTE_PX, TEXT, TEXT_LIGHT, house_mesh, notes, text_style, tick_formatter,
    titled,
};

/// The colour bar's gradient steps.
const BAR_STEPS: usize = 128;
/// The hatch lines' spacing along x, pixels.
const HATCH_PX: i32 = 7;

/// A map with its layout: the figure [`crate::figures::render`] draws and writes (under the
/// caller's stem).
pub(super) struct Drawn<'a> {
    pub map: &'a Map<'a>,
    pub layout: Layout,
}

impl Figure for Drawn<'_> {
    const STEM: &'static str = super::FIG;

    fn size(&self) -> (u32, u32) {
        self.layout.size
    }

    fn draw(&self, root: &Area<'_>) -> DrawResult<Vec<Raster>> {
        self.map.draw(root, &self.layout)?;
        Ok(Vec::new())
    }
}

impl Map<'_> {
    fn draw(&self, root: &Area<'_>, layout: &Layout) -> DrawResult<()> {
        let body = titled(root, self.layer.title)?;
        let body = notes(&body, &self.notes())?;
        let top = body.get_base_pixel().1 + 8;
        let left = layout.left as i32;
        let (plot_w, plot_h) = layout.plot;
        let chart_area = root.clone().shrink((left, top), (Y_AREA + plot_w, plot_h + X_AREA));
        let mut chart = ChartBuilder::on(&chart_area)
            .x_label_area_size(X_AREA)
            .y_label_area_size(Y_AREA)
            .build_cartesian_2d(self.lon_range.clone(), self.lat_range.clone())?;
        let x_labels = (plot_w / 120).clamp(2, 10) as usize;
        let y_labels = (plot_h / 70).clamp(2, 10) as usize;
        let (fx, fy) =
            (tick_formatter(&self.lon_range, x_labels), tick_formatter(&self.lat_range, y_labels));
        let lon_label = |v: &f64| {
            let w = wrapped_lon(*v);
            let shown = fx(&w.abs());
            hemisphere(&shown, w, 'E', 'W')
        };
        let lat_label = |v: &f64| hemisphere(&fy(&v.abs()), *v, 'N', 'S');
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.disable_mesh()
            .x_labels(x_labels)
            .y_labels(y_labels)
            .x_desc("longitude")
            .y_desc("latitude")
            .x_label_formatter(&lon_label)
            .y_label_formatter(&lat_label)
            .draw()?;

        self.draw_cells(root, &chart)?;
        let plot = chart.plotting_area();
        let (px, py) = plot.get_base_pixel();
        let (pw, ph) = plot.dim_in_pixel();
        root.draw(&Rectangle::new(
            [(px, py), (px + pw as i32 - 1, py + ph as i32 - 1)],
            AXIS.stroke_width(1),
        ))?;
        for (n, &(r, c)) in self.layer.marked.iter().enumerate() {
            let at = chart.backend_coord(&(self.layer.lons_deg[c], self.layer.lats_deg[r]));
            numbered_circle(root, at, n + 1)?;
        }

        let right = left + (Y_AREA + plot_w + GAP_W) as i32;
        self.draw_bar(root, (right, top), layout)?;
        // Without a bar, the legend takes the place under the bar's note.
        let legend_top = match self.scale {
            Some(_) => top + (layout.bar_h + BAR_GAP_H) as i32,
            None => top + BAR_GAP_H as i32 + 2 * ROW_H as i32,
        };
        self.draw_legend(root, (right, legend_top))?;
        Ok(())
    }

    /// The cells, as one rectangle per run of equal fill along a row, then the hatch of the
    /// cells without a value.
    fn draw_cells(
        &self,
        root: &Area<'_>,
        chart: &ChartContext<'_, SVGBackend<'_>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    ) -> DrawResult<()> {
        let px = |lon: f64, lat: f64| chart.backend_coord(&(lon, lat));
        for row in 0..self.rows() {
            let (lat_a, lat_b) = (self.lat_edges[row], self.lat_edges[row + 1]);
            let mut col = 0;
            while col < self.cols() {
                let fill = self.fill(row, col);
                let mut end = col + 1;
                while end < self.cols() && self.fill(row, end) == fill {
                    end += 1;
                }
                let (a, b) = (px(self.lon_edges[col], lat_a), px(self.lon_edges[end], lat_b));
                let (x0, x1, y0, y1) = (a.0.min(b.0), a.0.max(b.0), a.1.min(b.1), a.1.max(b.1));
                match fill {
                    Fill::Colour(c) => {
                        root.draw(&Rectangle::new([(x0, y0), (x1, y1)], c.filled()))?;
                    }
                    Fill::NoValue => {
                        root.draw(&Rectangle::new([(x0, y0), (x1, y1)], NO_VALUE_FILL.filled()))?;
                        hatch(root, (x0, y0), (x1, y1))?;
                    }
                }
                col = end;
            }
        }
        Ok(())
    }

    /// The colour bar at `(x, y)` (figure pixels), [`Layout::bar_h`] high, or a note that
    /// nothing has a value.
    fn draw_bar(&self, root: &Area<'_>, (x, y): (i32, i32), layout: &Layout) -> DrawResult<()> {
        let Some(scale) = &self.scale else {
            let style =
                (FONT, NOTE_PX).into_font().color(&TEXT_LIGHT).pos(Pos::new(HPos::Left, VPos::Top));
            root.draw(&Text::new(
                format!("{}:", self.layer.quantity),
                (x + 14, y + 4),
                style.clone(),
            ))?;
            root.draw(&Text::new("no cell has a value".to_string(), (x + 14, y + 26), style))?;
            return Ok(());
        };
        let strip = root.clone().shrink((x, y), (layout.bar_col_w, layout.bar_h));
        let range = scale.ticks_range();
        let label_w = layout.bar_col_w.saturating_sub(14 + BAR_W);
        let mut bar = ChartBuilder::on(&strip)
            .margin_left(14)
            .margin_top(10)
            .margin_bottom(10)
            .right_y_label_area_size(label_w)
            .build_cartesian_2d(0.0..1.0, range.clone())?;
        let (lo, hi) = (range.start, range.end);
        let factor = scale.decade.factor();
        bar.draw_series((0..BAR_STEPS).map(|i| {
            let a = lo + (hi - lo) * i as f64 / BAR_STEPS as f64;
            let b = lo + (hi - lo) * (i + 1) as f64 / BAR_STEPS as f64;
            Rectangle::new([(0.0, a), (1.0, b)], scale.colour((a + b) / 2.0 / factor).filled())
        }))?;
        bar.draw_series(std::iter::once(Rectangle::new(
            [(0.0, lo), (1.0, hi)],
            AXIS.stroke_width(1),
        )))?;
        let format = tick_formatter(&range, BAR_LABELS);
        let mut mesh = bar.configure_mesh();
        house_mesh(&mut mesh);
        mesh.disable_mesh()
            .disable_x_axis()
            .x_labels(0)
            .y_labels(BAR_LABELS)
            .y_desc(self.bar_title())
            .y_label_formatter(&format)
            .draw()?;
        Ok(())
    }

    /// The legend column at `(x, y)`: skip reasons, "no value", then the marks' list.
    fn draw_legend(&self, root: &Area<'_>, (x, y): (i32, i32)) -> DrawResult<()> {
        let style = text_style(LEGEND_PX).pos(Pos::new(HPos::Left, VPos::Center));
        let (sw, sh) = (SWATCH.0 as i32, SWATCH.1 as i32);
        let mut row_y = y + ROW_H as i32 / 2;
        let x = x + 14;
        for (label, fill) in self.legend() {
            let corners = [(x, row_y - sh / 2), (x + sw, row_y + sh / 2)];
            match fill {
                Fill::Colour(c) => root.draw(&Rectangle::new(corners, c.filled()))?,
                Fill::NoValue => {
                    root.draw(&Rectangle::new(corners, NO_VALUE_FILL.filled()))?;
                    hatch(root, corners[0], corners[1])?;
                }
            }
            root.draw(&Rectangle::new(corners, AXIS.stroke_width(1)))?;
            root.draw(&Text::new(label, (x + sw + 10, row_y), style.clone()))?;
            row_y += ROW_H as i32;
        }
        for (n, row) in self.mark_rows().into_iter().enumerate() {
            if n < LISTED_MARKS.min(self.layer.marked.len()) {
                numbered_circle(root, (x + sw / 2, row_y), n + 1)?;
            }
            root.draw(&Text::new(row, (x + sw + 10, row_y), style.clone()))?;
            row_y += ROW_H as i32;
        }
        Ok(())
    }
}

/// Diagonal hatch lines (rising to the right) inside the pixel rectangle `a`–`b`, on a grid
/// common to all cells so that neighbouring cells' lines meet.
fn hatch(root: &Area<'_>, a: (i32, i32), b: (i32, i32)) -> DrawResult<()> {
    for line in hatch_lines(a, b) {
        root.draw(&PathElement::new(line.to_vec(), NO_VALUE_HATCH.stroke_width(1)))?;
    }
    Ok(())
}

/// The hatch's lines `x + y = s`, `s` a multiple of [`HATCH_PX`], clipped to the rectangle.
fn hatch_lines(a: (i32, i32), b: (i32, i32)) -> Vec<[(i32, i32); 2]> {
    let (x0, x1, y0, y1) = (a.0.min(b.0), a.0.max(b.0), a.1.min(b.1), a.1.max(b.1));
    let mut lines = Vec::new();
    let mut s = (x0 + y0).div_euclid(HATCH_PX) * HATCH_PX + HATCH_PX;
    while s < x1 + y1 {
        let (xa, xb) = ((s - y1).max(x0), (s - y0).min(x1));
        if xb > xa {
            lines.push([(xa, s - xa), (xb, s - xb)]);
        }
        s += HATCH_PX;
    }
    lines
}

/// A white circle with a black rim and the number `n`, at `at` (figure pixels): readable over
/// any colour.
fn numbered_circle(root: &Area<'_>, at: (i32, i32), n: usize) -> DrawResult<()> {
    let label = n.to_string();
    let radius = if label.len() < 2 { 10 } else { 13 };
    root.draw(&Circle::new(at, radius, WHITE.filled()))?;
    root.draw(&Circle::new(at, radius, BLACK.stroke_width(2)))?;
    let style = (FONT, 15).into_font().color(&TEXT).pos(Pos::new(HPos::Center, VPos::Center));
    root.draw(&Text::new(label, at, style))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hatch_lines_stay_inside_their_cell_and_meet_the_neighbours() {
        let lines = hatch_lines((3, 4), (23, 14));
        assert!(lines.len() >= 3, "{lines:?}");
        for [(xa, ya), (xb, yb)] in &lines {
            for (x, y) in [(xa, ya), (xb, yb)] {
                assert!((3..=23).contains(x) && (4..=14).contains(y), "({x}, {y})");
            }
            assert_eq!((xa + ya) % HATCH_PX, 0, "on the common grid");
            assert_eq!(xa + ya, xb + yb, "a diagonal");
        }
        // The next cell to the right continues each line that leaves this one's right edge.
        let right = hatch_lines((23, 4), (43, 14));
        for [_, end] in lines.iter().filter(|[_, (x, _)]| *x == 23) {
            assert!(right.iter().any(|[start, _]| start == end), "{end:?} continues");
        }
        assert!(hatch_lines((5, 5), (5, 9)).is_empty(), "no line in a zero-width cell");
    }
}
