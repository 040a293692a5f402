//! Branch and bound (issue 12): the certified upper bound closing on the incumbent, and the
//! final partition's leaves in the (d, nu) plane.

use std::ops::Range;
use std::path::Path;

use plotters::prelude::*;

use super::data::{Extent, Line, check_range, steps_of};
use super::render::{Area, DrawResult, Figure, Raster, render};
use super::style::{
    Decade, LegendEntry, Swatch, X_LABELS, Y_LABELS, colour, draw_line, format_kw_per_kg,
    house_mesh, legend_strip, lighter, log_axis, notes, panel_label, tick_formatter, tick_label,
    titled,
};
use super::{FigureError, LINE_FIGURE_SIZE_PX};

/// One point of the search's history (after the root, after each batch).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BoundStep {
    /// Boxes bounded so far, the root included.
    pub boxes: usize,
    /// The certified upper bound on P/m_t over the whole box so far, kW/kg.
    pub upper_bound_kw_per_kg: f64,
    /// The incumbent: the best exact P/m_t found so far, kW/kg.
    pub best_power_to_weight_kw_per_kg: f64,
}

/// A leaf box of the final partition, projected on the (d, nu) plane.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LeafRect {
    /// Lower and upper rotor diameter of the box, m.
    pub rotor_diameter_m: (f64, f64),
    /// Lower and upper tank volume of the box, m³.
    pub tank_volume_m3: (f64, f64),
    /// Whether the box was still open (its bound above the incumbent by more than the
    /// tolerance) when the search stopped.
    pub open: bool,
}

/// The branch and bound's certificate as a figure, in two panels.
///
/// Left: the certified upper bound and the incumbent (kW/kg, drawn in a power of ten named in
/// the axis title) against the boxes bounded (log axis), as steps, the gap between them
/// shaded; the panel's label gives the final relative gap. `history` points with 0 boxes or a
/// non-finite value are left out (an infinite root bound, for instance); its order does not
/// matter (it is sorted by boxes).
///
/// Right: the `leaves` as rectangles in the (rotor diameter d, tank volume nu) plane, dropped
/// boxes as grey outlines, open boxes filled orange on top, counted in the legend. Boxes that
/// differ only in the generator rating project onto the same rectangle. A leaf with a
/// non-finite corner is left out; a leaf of zero width or height draws as a line.
///
/// Both empty, or nothing finite in either, is [`FigureError::Empty`]; one of the two may be
/// empty (its panel then says so). Writes `certify.png` and `certify.svg` in `dir`.
pub fn certify(dir: &Path, history: &[BoundStep], leaves: &[LeafRect]) -> Result<(), FigureError> {
    const FIG: &str = "certify";
    let mut steps: Vec<BoundStep> = history
        .iter()
        .copied()
        .filter(|s| {
            s.boxes > 0
                && s.upper_bound_kw_per_kg.is_finite()
                && s.best_power_to_weight_kw_per_kg.is_finite()
        })
        .collect();
    steps.sort_by_key(|s| s.boxes);
    let leaves: Vec<LeafRect> = leaves
        .iter()
        .copied()
        .filter(|l| {
            [l.rotor_diameter_m.0, l.rotor_diameter_m.1, l.tank_volume_m3.0, l.tank_volume_m3.1]
                .iter()
                .all(|v| v.is_finite())
        })
        .map(|l| LeafRect {
            rotor_diameter_m: ordered(l.rotor_diameter_m),
            tank_volume_m3: ordered(l.tank_volume_m3),
            open: l.open,
        })
        .collect();
    let (open_count, dropped_count) =
        (leaves.iter().filter(|l| l.open).count(), leaves.iter().filter(|l| !l.open).count());
    let leaves = distinct_rectangles(leaves);
    if steps.is_empty() && leaves.is_empty() {
        return Err(FigureError::Empty { figure: FIG });
    }

    let values = Extent::of(
        steps.iter().flat_map(|s| [s.upper_bound_kw_per_kg, s.best_power_to_weight_kw_per_kg]),
    );
    let decade = Decade::of(values.magnitude());
    let scale = decade.factor();
    let as_line = |label: &str, pick: fn(&BoundStep) -> f64| Line {
        label: label.to_string(),
        segments: if steps.is_empty() {
            Vec::new()
        } else {
            vec![steps.iter().map(|s| (s.boxes as f64, pick(s) * scale)).collect()]
        },
    };
    let bound = as_line("certified upper bound", |s| s.upper_bound_kw_per_kg);
    let best = as_line("incumbent (best exact P/m_t)", |s| s.best_power_to_weight_kw_per_kg);
    let x_boxes =
        Extent::of(steps.iter().map(|s| s.boxes as f64)).log_padded(1.25).unwrap_or(1.0..10.0);
    let y_value = Extent::of(values.lo.into_iter().chain(values.hi).map(|v| v * scale))
        .padded(0.08)
        .unwrap_or(0.0..1.0);
    check_range(FIG, "boxes", &x_boxes)?;
    check_range(FIG, "P/m_t", &y_value)?;

    let mut d = Extent::default();
    let mut nu = Extent::default();
    for l in &leaves {
        for v in [l.rotor_diameter_m.0, l.rotor_diameter_m.1] {
            d.include(v);
        }
        for v in [l.tank_volume_m3.0, l.tank_volume_m3.1] {
            nu.include(v);
        }
    }
    let d = d.padded(0.03).unwrap_or(0.0..1.0);
    let nu = nu.padded(0.03).unwrap_or(0.0..1.0);
    check_range(FIG, "rotor diameter", &d)?;
    check_range(FIG, "tank volume", &nu)?;
    let last = steps.last().copied();
    let counts = (dropped_count, open_count);
    render(dir, &Certify { decade, bound, best, last, x_boxes, y_value, leaves, counts, d, nu })
}

/// The leaves' distinct rectangles: boxes that differ only in the generator rating project
/// onto the same one (a converged search has thousands), drawn once, open if any of them is.
fn distinct_rectangles(mut leaves: Vec<LeafRect>) -> Vec<LeafRect> {
    let key = |l: &LeafRect| {
        [l.rotor_diameter_m.0, l.rotor_diameter_m.1, l.tank_volume_m3.0, l.tank_volume_m3.1]
    };
    leaves.sort_by(|a, b| {
        key(a)
            .iter()
            .zip(key(b).iter())
            .map(|(p, q)| p.total_cmp(q))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let mut out: Vec<LeafRect> = Vec::with_capacity(leaves.len());
    for leaf in leaves {
        match out.last_mut() {
            Some(last) if key(last) == key(&leaf) => last.open |= leaf.open,
            _ => out.push(leaf),
        }
    }
    out
}

/// The (d, nu) corners of a leaf's rectangle.
fn corners(l: &LeafRect) -> [(f64, f64); 2] {
    [(l.rotor_diameter_m.0, l.tank_volume_m3.0), (l.rotor_diameter_m.1, l.tank_volume_m3.1)]
}

fn ordered((a, b): (f64, f64)) -> (f64, f64) {
    (a.min(b), a.max(b))
}

struct Certify {
    decade: Decade,
    bound: Line,
    best: Line,
    last: Option<BoundStep>,
    x_boxes: Range<f64>,
    y_value: Range<f64>,
    /// Distinct rectangles of the leaves.
    leaves: Vec<LeafRect>,
    /// Dropped and open leaf boxes given.
    counts: (usize, usize),
    d: Range<f64>,
    nu: Range<f64>,
}

const BOUND: RGBColor = RGBColor(213, 94, 0);
const BEST: RGBColor = RGBColor(0, 114, 178);
const OPEN: RGBColor = RGBColor(230, 159, 0);
const DROPPED: RGBColor = RGBColor(150, 150, 150);

impl Figure for Certify {
    const STEM: &'static str = "certify";

    fn size(&self) -> (u32, u32) {
        LINE_FIGURE_SIZE_PX
    }

    fn draw(&self, root: &Area<'_>) -> DrawResult<Vec<Raster>> {
        let body = titled(root, "Branch and bound: the certified bound and the final boxes")?;
        let (dropped, open) = self.counts;
        let entries = vec![
            LegendEntry::line(self.bound.label.clone(), BOUND, 3, None),
            LegendEntry::line(self.best.label.clone(), BEST, 3, None),
            LegendEntry {
                label: format!("dropped leaf boxes ({dropped})"),
                swatch: Swatch::Fill { fill: WHITE, edge: DROPPED },
            },
            LegendEntry {
                label: format!("open leaf boxes ({open})"),
                swatch: Swatch::Fill { fill: lighter(OPEN, 0.35), edge: colour(1) },
            },
        ];
        let body = legend_strip(&body, &entries)?;
        let note = match self.last {
            Some(s) => format!(
                "After {} boxes: no design beats {}; the best found is {}.",
                s.boxes,
                format_kw_per_kg(s.upper_bound_kw_per_kg),
                format_kw_per_kg(s.best_power_to_weight_kw_per_kg)
            ),
            None => "No finite bound in the history.".to_string(),
        };
        let body = notes(&body, &[note])?;
        let (left, right) = body.split_horizontally(body.dim_in_pixel().0 as i32 / 2);
        self.draw_history(&left)?;
        self.draw_leaves(&right)?;
        Ok(Vec::new())
    }
}

impl Certify {
    fn draw_history(&self, area: &Area<'_>) -> DrawResult<()> {
        let y_area = 96;
        let detail = match self.last {
            Some(s) => {
                let (u, b) = (s.upper_bound_kw_per_kg, s.best_power_to_weight_kw_per_kg);
                let gap = if b != 0.0 { 100.0 * (u - b) / b.abs() } else { f64::INFINITY };
                format!("final gap {}%", super::style::format_sig(gap, 3))
            }
            None => "no finite history".to_string(),
        };
        let area = panel_label(area, y_area + 10, "bound and incumbent", &detail)?;
        let mut chart = ChartBuilder::on(&area)
            .margin_left(10)
            .margin_right(24)
            .margin_bottom(10)
            .margin_top(4)
            .x_label_area_size(64)
            .y_label_area_size(y_area)
            .build_cartesian_2d(log_axis(&self.x_boxes), self.y_value.clone())?;
        let (fx, fy) = (tick_label, tick_formatter(&self.y_value, Y_LABELS));
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.x_desc("boxes bounded (log scale)")
            .y_desc(format!("P/m_t ({})", self.decade.unit("kW/kg")))
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .draw()?;
        if let (Some(u), Some(b)) = (self.bound.segments.first(), self.best.segments.first()) {
            // The gap, shaded: the bound's steps forward, the incumbent's back.
            let mut outline = steps_of(u);
            outline.extend(steps_of(b).into_iter().rev());
            chart.draw_series(std::iter::once(Polygon::new(
                outline,
                lighter(BOUND, 0.85).filled(),
            )))?;
        }
        let stepped = |l: &Line| Line {
            label: l.label.clone(),
            segments: l.segments.iter().map(|s| steps_of(s)).collect(),
        };
        draw_line(&mut chart, &stepped(&self.bound), BOUND.stroke_width(3))?;
        draw_line(&mut chart, &stepped(&self.best), BEST.stroke_width(3))?;
        Ok(())
    }

    fn draw_leaves(&self, area: &Area<'_>) -> DrawResult<()> {
        let y_area = 80;
        let detail = if self.leaves.is_empty() { "no leaves" } else { "projected on (d, nu)" };
        let area = panel_label(area, y_area + 10, "leaf boxes", detail)?;
        let mut chart = ChartBuilder::on(&area)
            .margin_left(10)
            .margin_right(24)
            .margin_bottom(10)
            .margin_top(4)
            .x_label_area_size(64)
            .y_label_area_size(y_area)
            .build_cartesian_2d(self.d.clone(), self.nu.clone())?;
        let (fx, fy) = (tick_formatter(&self.d, X_LABELS / 2), tick_formatter(&self.nu, Y_LABELS));
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.x_labels(X_LABELS / 2)
            .x_desc("rotor diameter d (m)")
            .y_desc("tank volume nu (m³)")
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .draw()?;
        // A box of zero width or height (a search over fewer variables) draws as a line.
        let flat = |l: &LeafRect| {
            l.rotor_diameter_m.0 == l.rotor_diameter_m.1 || l.tank_volume_m3.0 == l.tank_volume_m3.1
        };
        let (flats, boxes): (Vec<LeafRect>, Vec<LeafRect>) =
            self.leaves.iter().partition(|l| flat(l));
        let boxes = |open: bool, style: ShapeStyle| {
            boxes
                .iter()
                .filter(move |l| l.open == open)
                .map(move |l| Rectangle::new(corners(l), style))
        };
        let lines = |open: bool, style: ShapeStyle| {
            flats
                .iter()
                .filter(move |l| l.open == open)
                .map(move |l| PathElement::new(corners(l).to_vec(), style))
        };
        chart.draw_series(boxes(false, DROPPED.stroke_width(1)))?;
        chart.draw_series(lines(false, DROPPED.stroke_width(3)))?;
        chart.draw_series(boxes(true, lighter(OPEN, 0.35).mix(0.8).filled()))?;
        chart.draw_series(boxes(true, colour(1).stroke_width(2)))?;
        chart.draw_series(lines(true, colour(1).stroke_width(5)))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn leaf(d: (f64, f64), nu: (f64, f64), open: bool) -> LeafRect {
        LeafRect { rotor_diameter_m: d, tank_volume_m3: nu, open }
    }

    #[test]
    fn boxes_differing_only_in_pg_draw_once_open_if_any_is() {
        let leaves = vec![
            leaf((20.0, 22.0), (10.0, 20.0), false),
            leaf((2.0, 12.0), (3.0, 34.0), false),
            leaf((20.0, 22.0), (10.0, 20.0), true),
            leaf((20.0, 22.0), (10.0, 20.0), false),
        ];
        let distinct = distinct_rectangles(leaves);
        assert_eq!(
            distinct,
            vec![leaf((2.0, 12.0), (3.0, 34.0), false), leaf((20.0, 22.0), (10.0, 20.0), true)]
        );
    }
}
