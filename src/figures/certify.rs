//! Branch and bound (issue 12): the relative gap between the certified upper bound and the
//! incumbent closing to the tolerance, and the final partition's leaves projected on (d, nu),
//! with zooms on (d, nu) and (d, Pg) around the best design.

use std::ops::Range;
use std::path::Path;

use plotters::prelude::*;

use super::FigureError;
use super::data::{Extent, check_range, steps_of};
use super::render::{Area, DrawResult, Figure, Raster, render};
use super::style::{
    AXIS, LegendEntry, Marker, Swatch, X_LABELS, Y_LABELS, colour, format_kw_per_kg, format_sig,
    house_mesh, legend_strip, lighter, log_axis, marker_element, notes, panel_label,
    tick_formatter, tick_label, titled,
};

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

/// A leaf box of the final partition: its lower and upper value of each variable drawn.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LeafRect {
    /// Lower and upper rotor diameter of the box, m.
    pub rotor_diameter_m: (f64, f64),
    /// Lower and upper generator rating of the box, kW.
    pub generator_rating_kw: (f64, f64),
    /// Lower and upper tank volume of the box, m³.
    pub tank_volume_m3: (f64, f64),
    /// Whether the box was still open (its bound above the incumbent by more than the
    /// tolerance) when the search stopped.
    pub open: bool,
}

/// The best design the search evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CertifyBest {
    /// Rotor diameter d, m.
    pub rotor_diameter_m: f64,
    /// Generator rating Pg, kW.
    pub generator_rating_kw: f64,
    /// Tank volume nu, m³.
    pub tank_volume_m3: f64,
    /// Its exact P/m_t, kW/kg.
    pub power_to_weight_kw_per_kg: f64,
}

/// What [`certify`] draws: the search's history and leaves, its best design and tolerance.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CertifySearch {
    /// Bound and incumbent after the root and after each batch, in any order.
    pub history: Vec<BoundStep>,
    /// The final partition's leaves.
    pub leaves: Vec<LeafRect>,
    /// The best design evaluated, if any.
    pub best: Option<CertifyBest>,
    /// The relative tolerance eps of the search (a box is dropped when its bound is at most
    /// incumbent (1 + eps)), as a fraction: 1e-4 is 0.01%.
    pub tolerance: f64,
}

/// The branch and bound's certificate as a figure, in four panels.
///
/// Top left: the relative gap `100 (bound - incumbent) / |incumbent|` in percent against the
/// boxes bounded, both on log axes, as steps, with the tolerance `100 eps` as a dashed line, so
/// that the gap is readable down to the tolerance; the panel's label gives the final gap.
/// `history` points with 0 boxes, a non-finite value or a gap of 0 or less (which a log axis
/// cannot place) are left out; its order does not matter (it is sorted by boxes).
///
/// Top right: the leaves as rectangles in the (rotor diameter d, tank volume nu) plane, dropped
/// boxes as grey outlines, open ones filled orange on top, counted in the legend (a kind with
/// no box is left out of it); boxes that differ only in Pg project onto the same rectangle. The
/// best design is a black diamond, and the zoom window of the bottom panels a dashed outline.
///
/// Bottom: the leaves near the best design, in (d, nu) (left) and in (d, Pg) (right), over
/// the window centred on the best design that holds the centres of half the leaves (in each
/// variable a share of the leaves' range, the same share for all three; at least 2% of it),
/// cut to the leaves' range. Without a best design there is no zoom, and those panels say so.
///
/// A leaf with a non-finite bound is left out; a leaf of zero width or height (a variable the
/// search held) draws as a line. Nothing finite to draw, in the history or in the leaves, is
/// [`FigureError::Empty`]; one of the two may be empty (its panel then says so). A tolerance
/// that is not finite and positive is [`FigureError::Invalid`]. Writes `certify.png` and
/// `certify.svg` in `dir`.
pub fn certify(dir: &Path, search: &CertifySearch) -> Result<(), FigureError> {
    const FIG: &str = "certify";
    let tolerance = search.tolerance;
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(FigureError::Invalid {
            figure: FIG,
            message: format!("the tolerance must be finite and positive, not {tolerance}"),
        });
    }
    let mut steps: Vec<BoundStep> = search
        .history
        .iter()
        .copied()
        .filter(|s| {
            s.boxes > 0
                && s.upper_bound_kw_per_kg.is_finite()
                && s.best_power_to_weight_kw_per_kg.is_finite()
        })
        .collect();
    steps.sort_by_key(|s| s.boxes);
    let gaps: Vec<(f64, f64)> = steps
        .iter()
        .filter_map(|s| {
            let g = gap_percent(s);
            (g.is_finite() && g > 0.0).then_some((s.boxes as f64, g))
        })
        .collect();
    let leaves: Vec<LeafRect> = search
        .leaves
        .iter()
        .filter(|l| Axis::ALL.iter().all(|a| [a.of(l).0, a.of(l).1].iter().all(|v| v.is_finite())))
        .map(|l| LeafRect {
            rotor_diameter_m: ordered(l.rotor_diameter_m),
            generator_rating_kw: ordered(l.generator_rating_kw),
            tank_volume_m3: ordered(l.tank_volume_m3),
            open: l.open,
        })
        .collect();
    if steps.is_empty() && leaves.is_empty() {
        return Err(FigureError::Empty { figure: FIG });
    }
    let best = search.best.filter(|b| {
        Axis::ALL.iter().all(|a| a.at(b).is_finite()) && b.power_to_weight_kw_per_kg.is_finite()
    });
    let tolerance_percent = 100.0 * tolerance;
    let x_boxes = Extent::of(gaps.iter().map(|g| g.0)).log_padded(1.25).unwrap_or(1.0..10.0);
    let mut y = Extent::of(gaps.iter().map(|g| g.1));
    y.include(tolerance_percent);
    let y_gap = y.log_padded(2.0).unwrap_or(tolerance_percent / 3.0..tolerance_percent * 3.0);
    check_range(FIG, "boxes", &x_boxes)?;
    check_range(FIG, "gap", &y_gap)?;

    let full: Vec<Range<f64>> = Axis::ALL
        .iter()
        .map(|a| Extent::of(leaves.iter().flat_map(|l| [a.of(l).0, a.of(l).1])))
        .map(|e| e.padded(0.03).unwrap_or(0.0..1.0))
        .collect();
    let window = best.and_then(|b| zoom_window(&leaves, &b));
    for (a, r) in Axis::ALL.iter().zip(&full) {
        check_range(FIG, a.title(), r)?;
    }
    if let Some(w) = &window {
        for (a, r) in Axis::ALL.iter().zip(w) {
            check_range(FIG, a.title(), r)?;
        }
    }
    let counts =
        (leaves.iter().filter(|l| !l.open).count(), leaves.iter().filter(|l| l.open).count());
    render(
        dir,
        &Certify {
            gaps,
            last: steps.last().copied(),
            tolerance_percent,
            x_boxes,
            y_gap,
            leaves,
            counts,
            best,
            full: [full[0].clone(), full[1].clone(), full[2].clone()],
            window: window.map(|w| [w[0].clone(), w[1].clone(), w[2].clone()]),
        },
    )
}

/// The relative gap of a step, percent (infinite when only the incumbent is 0).
fn gap_percent(s: &BoundStep) -> f64 {
    let (u, b) = (s.upper_bound_kw_per_kg, s.best_power_to_weight_kw_per_kg);
    if u == b { 0.0 } else { 100.0 * (u - b) / b.abs() }
}

/// A design variable the figure draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Axis {
    RotorDiameter,
    GeneratorRating,
    TankVolume,
}

impl Axis {
    const ALL: [Axis; 3] = [Axis::RotorDiameter, Axis::GeneratorRating, Axis::TankVolume];

    fn index(self) -> usize {
        self as usize
    }

    fn of(self, l: &LeafRect) -> (f64, f64) {
        match self {
            Axis::RotorDiameter => l.rotor_diameter_m,
            Axis::GeneratorRating => l.generator_rating_kw,
            Axis::TankVolume => l.tank_volume_m3,
        }
    }

    fn at(self, b: &CertifyBest) -> f64 {
        match self {
            Axis::RotorDiameter => b.rotor_diameter_m,
            Axis::GeneratorRating => b.generator_rating_kw,
            Axis::TankVolume => b.tank_volume_m3,
        }
    }

    fn title(self) -> &'static str {
        match self {
            Axis::RotorDiameter => "rotor diameter d (m)",
            Axis::GeneratorRating => "generator rating Pg (kW)",
            Axis::TankVolume => "tank volume nu (m³)",
        }
    }
}

/// The smallest share of a variable's range the zoom window spans on each side of the best.
const MIN_ZOOM_SHARE: f64 = 0.02;

/// The zoom window around `best`: in each variable, `best ± r ×` the leaves' range of it,
/// with `r` the smallest share that holds the centres of half the leaves (at least
/// [`MIN_ZOOM_SHARE`]), cut to the leaves' range (and the best design). A variable the leaves do not vary in keeps
/// its (zero) range. `None` without leaves.
fn zoom_window(leaves: &[LeafRect], best: &CertifyBest) -> Option<Vec<Range<f64>>> {
    if leaves.is_empty() {
        return None;
    }
    let ranges: Vec<(f64, f64)> = Axis::ALL
        .iter()
        .map(|a| {
            let e = Extent::of(leaves.iter().flat_map(|l| [a.of(l).0, a.of(l).1]));
            (e.lo.unwrap_or(0.0), e.hi.unwrap_or(0.0))
        })
        .collect();
    let mut shares: Vec<f64> = leaves
        .iter()
        .map(|l| {
            Axis::ALL
                .iter()
                .zip(&ranges)
                .filter(|(_, (lo, hi))| hi > lo)
                .map(|(a, (lo, hi))| {
                    let (l0, l1) = a.of(l);
                    (0.5 * (l0 + l1) - a.at(best)).abs() / (hi - lo)
                })
                .fold(0.0, f64::max)
        })
        .collect();
    shares.sort_by(f64::total_cmp);
    let r = shares[(shares.len() - 1) / 2].max(MIN_ZOOM_SHARE);
    Some(
        Axis::ALL
            .iter()
            .zip(&ranges)
            .map(|(a, &(lo, hi))| {
                if hi > lo {
                    let w = r * (hi - lo);
                    let c = a.at(best);
                    let (from, to) = ((c - w).max(lo.min(c)), (c + w).min(hi.max(c)));
                    // Padded a little so a box edge on the window's edge shows.
                    let pad = 0.03 * (to - from);
                    from - pad..to + pad
                } else {
                    let pad = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
                    lo - pad..hi + pad
                }
            })
            .collect(),
    )
}

/// The leaves' distinct rectangles in the plane of `(x, y)`: boxes that differ only in the
/// other variable project onto the same one (a converged search has thousands), drawn once,
/// open if any of them is.
fn distinct_rectangles(leaves: &[LeafRect], (x, y): (Axis, Axis)) -> Vec<Rect> {
    let mut rects: Vec<Rect> =
        leaves.iter().map(|l| Rect { x: x.of(l), y: y.of(l), open: l.open }).collect();
    let key = |r: &Rect| [r.x.0, r.x.1, r.y.0, r.y.1];
    rects.sort_by(|a, b| {
        key(a)
            .iter()
            .zip(key(b).iter())
            .map(|(p, q)| p.total_cmp(q))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let mut out: Vec<Rect> = Vec::with_capacity(rects.len());
    for r in rects {
        match out.last_mut() {
            Some(last) if key(last) == key(&r) => last.open |= r.open,
            _ => out.push(r),
        }
    }
    out
}

/// A leaf projected on a plane.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Rect {
    x: (f64, f64),
    y: (f64, f64),
    open: bool,
}

impl Rect {
    /// The part of the rectangle inside the window, if any.
    fn clipped(&self, x: &Range<f64>, y: &Range<f64>) -> Option<Rect> {
        let cut = |(a, b): (f64, f64), r: &Range<f64>| {
            let (a, b) = (a.max(r.start), b.min(r.end));
            (a <= b).then_some((a, b))
        };
        Some(Rect { x: cut(self.x, x)?, y: cut(self.y, y)?, open: self.open })
    }

    fn corners(&self) -> [(f64, f64); 2] {
        [(self.x.0, self.y.0), (self.x.1, self.y.1)]
    }

    fn flat(&self) -> bool {
        self.x.0 == self.x.1 || self.y.0 == self.y.1
    }
}

fn ordered((a, b): (f64, f64)) -> (f64, f64) {
    (a.min(b), a.max(b))
}

struct Certify {
    /// (boxes, gap %) with a positive gap, by boxes.
    gaps: Vec<(f64, f64)>,
    last: Option<BoundStep>,
    tolerance_percent: f64,
    x_boxes: Range<f64>,
    y_gap: Range<f64>,
    leaves: Vec<LeafRect>,
    /// Dropped and open leaf boxes given.
    counts: (usize, usize),
    best: Option<CertifyBest>,
    /// The leaves' range of each variable, padded (d, Pg, nu).
    full: [Range<f64>; 3],
    /// The zoom window (d, Pg, nu), if there is a best design.
    window: Option<[Range<f64>; 3]>,
}

const GAP: RGBColor = RGBColor(213, 94, 0);
const OPEN: RGBColor = RGBColor(230, 159, 0);
const DROPPED: RGBColor = RGBColor(150, 150, 150);
const BEST: RGBColor = RGBColor(0, 0, 0);
const BEST_MARKER: Marker = Marker::Diamond;

/// Pixel size of the four-panel figure.
const SIZE_PX: (u32, u32) = (1400, 1150);

impl Figure for Certify {
    const STEM: &'static str = "certify";

    fn size(&self) -> (u32, u32) {
        SIZE_PX
    }

    fn draw(&self, root: &Area<'_>) -> DrawResult<Vec<Raster>> {
        let body = titled(root, "Branch and bound: the gap to the tolerance and the final boxes")?;
        let (dropped, open) = self.counts;
        let mut entries = vec![
            LegendEntry::line("relative gap (bound − incumbent) / incumbent", GAP, 3, None),
            LegendEntry {
                label: format!("tolerance {}%", format_sig(self.tolerance_percent, 3)),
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
        let body = legend_strip(&body, &entries)?;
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
            lines.push(format!(
                "Best design: d = {} m, Pg = {} kW, nu = {} m³ (P/m_t = {}).",
                format_sig(b.rotor_diameter_m, 5),
                format_sig(b.generator_rating_kw, 4),
                format_sig(b.tank_volume_m3, 5),
                format_kw_per_kg(b.power_to_weight_kw_per_kg)
            ));
        }
        let body = notes(&body, &lines)?;
        let (top, bottom) = body.split_vertically(body.dim_in_pixel().1 as i32 / 2);
        let half = top.dim_in_pixel().0 as i32 / 2;
        let (gap_area, leaves_area) = top.split_horizontally(half);
        let (zoom_nu, zoom_pg) = bottom.split_horizontally(half);
        self.draw_gap(&gap_area)?;
        let d_nu = (Axis::RotorDiameter, Axis::TankVolume);
        let detail = if self.leaves.is_empty() { "no leaves" } else { "all, projected on (d, nu)" };
        self.draw_leaves(&leaves_area, "leaf boxes", detail, d_nu, &self.full, true)?;
        match &self.window {
            Some(w) => {
                let near = "near the best design, on (d, nu)";
                self.draw_leaves(&zoom_nu, "zoom", near, d_nu, w, false)?;
                let d_pg = (Axis::RotorDiameter, Axis::GeneratorRating);
                let near = "near the best design, on (d, Pg)";
                self.draw_leaves(&zoom_pg, "zoom", near, d_pg, w, false)?;
            }
            None => {
                panel_label(&zoom_nu, 90, "zoom", "no best design to zoom on")?;
            }
        }
        Ok(Vec::new())
    }
}

impl Certify {
    fn draw_gap(&self, area: &Area<'_>) -> DrawResult<()> {
        let y_area = 96;
        let detail = match self.last {
            Some(s) => format!("final gap {}%", format_sig(gap_percent(&s), 3)),
            None => "no finite history".to_string(),
        };
        let area = panel_label(area, y_area + 10, "gap", &detail)?;
        let mut chart = ChartBuilder::on(&area)
            .margin_left(10)
            .margin_right(24)
            .margin_bottom(10)
            .margin_top(4)
            .x_label_area_size(64)
            .y_label_area_size(y_area)
            .build_cartesian_2d(log_axis(&self.x_boxes), log_axis(&self.y_gap))?;
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.x_desc("boxes bounded (log scale)")
            .y_desc("(bound − incumbent) / incumbent (%, log scale)")
            .x_label_formatter(&tick_label)
            .y_label_formatter(&tick_label)
            .draw()?;
        let t = self.tolerance_percent;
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

    /// The leaves on the plane `axes` over `window` (d, Pg, nu ranges); `outline_zoom` draws
    /// the zoom window's outline.
    fn draw_leaves(
        &self,
        area: &Area<'_>,
        label: &str,
        detail: &str,
        (xa, ya): (Axis, Axis),
        window: &[Range<f64>; 3],
        outline_zoom: bool,
    ) -> DrawResult<()> {
        let y_area = 96;
        let area = panel_label(area, y_area + 10, label, detail)?;
        let (xr, yr) = (window[xa.index()].clone(), window[ya.index()].clone());
        let mut chart = ChartBuilder::on(&area)
            .margin_left(10)
            .margin_right(24)
            .margin_bottom(10)
            .margin_top(4)
            .x_label_area_size(64)
            .y_label_area_size(y_area)
            .build_cartesian_2d(xr.clone(), yr.clone())?;
        let (fx, fy) = (tick_formatter(&xr, X_LABELS / 2), tick_formatter(&yr, Y_LABELS));
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.x_labels(X_LABELS / 2)
            .x_desc(xa.title())
            .y_desc(ya.title())
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .draw()?;
        let rects: Vec<Rect> = distinct_rectangles(&self.leaves, (xa, ya))
            .into_iter()
            .filter_map(|r| r.clipped(&xr, &yr))
            .collect();
        // A box of zero width or height (a variable the search held) draws as a line.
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
        if let (true, Some(w)) = (outline_zoom, &self.window) {
            let (zx, zy) = (&w[xa.index()], &w[ya.index()]);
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
            let at = (xa.at(b), ya.at(b));
            chart.draw_series(std::iter::once(marker_element!(at, BEST_MARKER, BEST)))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn leaf(d: (f64, f64), pg: (f64, f64), nu: (f64, f64), open: bool) -> LeafRect {
        LeafRect { rotor_diameter_m: d, generator_rating_kw: pg, tank_volume_m3: nu, open }
    }

    #[test]
    fn boxes_differing_only_in_the_other_variable_draw_once_open_if_any_is() {
        let leaves = vec![
            leaf((20.0, 22.0), (70.0, 400.0), (10.0, 20.0), false),
            leaf((2.0, 12.0), (70.0, 770.0), (3.0, 34.0), false),
            leaf((20.0, 22.0), (400.0, 770.0), (10.0, 20.0), true),
            leaf((20.0, 22.0), (400.0, 600.0), (10.0, 20.0), false),
        ];
        let d_nu = distinct_rectangles(&leaves, (Axis::RotorDiameter, Axis::TankVolume));
        let rect = |x, y, open| Rect { x, y, open };
        assert_eq!(
            d_nu,
            vec![rect((2.0, 12.0), (3.0, 34.0), false), rect((20.0, 22.0), (10.0, 20.0), true)]
        );
        // On (d, Pg) the three boxes at d 20-22 are three rectangles.
        let d_pg = distinct_rectangles(&leaves, (Axis::RotorDiameter, Axis::GeneratorRating));
        assert_eq!(d_pg.len(), 4);
    }

    #[test]
    fn the_zoom_window_holds_half_the_leaf_centres_around_the_best() {
        // Nine small boxes near d = 22, nu = 18 and one big box far away: half the centres lie
        // within a small share of the range of the best design.
        let mut leaves: Vec<LeafRect> = (0..9)
            .map(|k| {
                let d0 = 21.55 + 0.05 * k as f64;
                leaf((d0, d0 + 0.05), (500.0, 520.0), (17.5, 18.5), false)
            })
            .collect();
        leaves.push(leaf((2.0, 12.0), (70.0, 770.0), (3.0, 34.0), false));
        let best = CertifyBest {
            rotor_diameter_m: 22.0,
            generator_rating_kw: 510.0,
            tank_volume_m3: 18.0,
            power_to_weight_kw_per_kg: 5e-4,
        };
        let w = zoom_window(&leaves, &best).expect("a window");
        // The window is cut at the leaves' largest d (22) plus a little padding.
        assert!(w[0].end < 22.1 && w[0].start > 20.0, "{:?}", w[0]);
        assert!(w[2].start > 15.0 && w[2].end < 21.0, "{:?}", w[2]);
        assert!(w[0].contains(&22.0) && w[1].contains(&510.0) && w[2].contains(&18.0));
        assert!(zoom_window(&[], &best).is_none());
    }

    #[test]
    fn rectangles_are_cut_to_the_window() {
        let r = Rect { x: (0.0, 10.0), y: (0.0, 10.0), open: false };
        assert_eq!(
            r.clipped(&(5.0..20.0), &(-1.0..2.0)).map(|c| (c.x, c.y)),
            Some(((5.0, 10.0), (0.0, 2.0)))
        );
        assert!(r.clipped(&(11.0..20.0), &(0.0..1.0)).is_none());
    }
}
