//! Branch and bound (issue 12): the relative gap between the certified upper bound and the
//! incumbent closing to the tolerance, and the final partition's leaves projected on the planes
//! of the variables the search left free (from the design table: the cable too when it is
//! free), over the whole box and zoomed on the best design.
//!
//! `mod.rs` holds what callers give and the checks of it; `planes.rs` the projections and the
//! zoom window; `draw.rs` the layout and the panels.

use std::ops::Range;
use std::path::Path;

use super::FigureError;
use super::data::{Extent, check_range};
use super::render::render_as;
use super::style::Decade;
use crate::model::{Design, DesignVar};

mod draw;
mod planes;

use planes::{Ranges, zoom_window};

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

/// A leaf box of the final partition: its corners (each component's lower and upper value, in
/// either order) and its bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeafRect {
    /// One corner of the box (the variables the search held at their value).
    pub lower: Design,
    /// The opposite corner.
    pub upper: Design,
    /// The box's bound on P/m_t, kW/kg: the height it is drawn at when the search had one free
    /// variable.
    pub upper_bound_kw_per_kg: f64,
    /// Whether the box was still open (its bound above the incumbent by more than the
    /// tolerance) when the search stopped.
    pub open: bool,
}

impl LeafRect {
    /// The box's range of `var`, lowest first.
    fn range(&self, var: DesignVar) -> (f64, f64) {
        let (a, b) = (self.lower[var], self.upper[var]);
        (a.min(b), a.max(b))
    }
}

/// The best design the search evaluated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CertifyBest {
    /// The design.
    pub design: Design,
    /// Its exact P/m_t, kW/kg.
    pub power_to_weight_kw_per_kg: f64,
}

/// What [`certify`] draws: the variables searched, the search's history and leaves, its best
/// design and tolerance.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CertifySearch {
    /// The variables the search left free, in any order (drawn in the table's order).
    pub vars: Vec<DesignVar>,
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

/// The branch and bound's certificate as a figure: the gap, an overview of the leaves, and one
/// zoom per plane of the free variables.
///
/// **The gap** (first panel): the relative gap `100 (bound - incumbent) / |incumbent|` in
/// percent against the boxes bounded, both on log axes, as steps, with the tolerance `100 eps`
/// as a dashed line, so that the gap is readable down to the tolerance; the panel's label gives
/// the final gap. `history` points with 0 boxes, a non-finite value or a gap of 0 or less
/// (which a log axis cannot place) are left out; its order does not matter (it is sorted by
/// boxes).
///
/// **The planes.** With two or more free variables, a plane is a pair of them (each pair once,
/// in the table's order: 3 planes for d, Pg, nu; 6 with the cable) and a leaf is drawn as the
/// rectangle it projects on; boxes that differ only in the other variables project onto the
/// same rectangle, drawn once (open if any of them is). With one free variable, the plane is
/// that variable against the boxes' bounds on P/m_t, and a leaf is a segment over its range at
/// the height of its bound, with the incumbent (1 + eps) that every dropped box lies under as a
/// dashed line. Dropped boxes are grey outlines, open ones filled orange on top, counted in the
/// legend (a kind with no box is left out of it); the best design is a black diamond.
///
/// **The overview** (second panel): every leaf, on the plane of the first and the last free
/// variable (the variable and the bounds, with one), with the zoom window as a dashed outline.
/// **The zooms**: every plane over the window centred on the best design that holds the centres
/// of half the leaves (in each variable a share of the leaves' range, the same share for all;
/// at least 2% of it), cut to the leaves' range. Without a best design there is no zoom, and a
/// panel says so. With one plane the three panels make one row; with more, the gap and the
/// overview make the first row and the zooms rows of three below it.
///
/// A leaf with a non-finite value of a free variable is left out (and, with one free variable,
/// one with a non-finite bound); a leaf of zero width or height draws as a line. Nothing finite
/// to draw, in the history or in the leaves, is [`FigureError::Empty`]; one of the two may be
/// empty (its panel then says so). No free variable, or a tolerance that is not finite and
/// positive, is [`FigureError::Invalid`]. Writes `certify.png` and `certify.svg` in `dir`.
pub fn certify(dir: &Path, search: &CertifySearch) -> Result<(), FigureError> {
    certify_as(dir, FIG, search)
}

/// [`certify`] into `<file_stem>.png` and `<file_stem>.svg`: a second certificate's figure in
/// the same folder (`reproduce` draws one per certified case).
pub fn certify_as(dir: &Path, file_stem: &str, search: &CertifySearch) -> Result<(), FigureError> {
    render_as(dir, file_stem, &Certify::new(search)?)
}

/// The figure's stem, in its errors and by default its files.
const FIG: &str = "certify";

/// What the panels draw, checked and cleaned.
struct Certify {
    /// The free variables, in the table's order, without repeats.
    vars: Vec<DesignVar>,
    /// (boxes, gap %) with a positive gap, by boxes.
    gaps: Vec<(f64, f64)>,
    last: Option<BoundStep>,
    tolerance: f64,
    x_boxes: Range<f64>,
    y_gap: Range<f64>,
    /// The leaves with a finite value of every free variable.
    leaves: Vec<LeafRect>,
    /// Dropped and open leaf boxes given.
    counts: (usize, usize),
    best: Option<CertifyBest>,
    /// The leaves' range of each variable, padded.
    full: Ranges,
    /// The zoom window of each variable, if there is a best design.
    window: Option<Ranges>,
    /// With one free variable: the power of ten the bounds are drawn in, and the range of the
    /// bounds (scaled) of every leaf and of those in the zoom window.
    bounds: Option<BoundAxis>,
}

/// The axis of the boxes' bounds, when the search had one free variable.
struct BoundAxis {
    decade: Decade,
    full: Range<f64>,
    zoom: Option<Range<f64>>,
}

impl Certify {
    fn new(search: &CertifySearch) -> Result<Certify, FigureError> {
        let tolerance = search.tolerance;
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(FigureError::Invalid {
                figure: FIG,
                message: format!("the tolerance must be finite and positive, not {tolerance}"),
            });
        }
        let mut vars = search.vars.clone();
        vars.sort();
        vars.dedup();
        if vars.is_empty() {
            return Err(FigureError::Invalid {
                figure: FIG,
                message: "the search has no free variable to draw".into(),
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
        let one_var = vars.len() == 1;
        let leaves: Vec<LeafRect> = search
            .leaves
            .iter()
            .filter(|l| {
                let (a, b) = (l.lower, l.upper);
                vars.iter().all(|&v| a[v].is_finite() && b[v].is_finite())
                    && (!one_var || l.upper_bound_kw_per_kg.is_finite())
            })
            .map(|l| LeafRect {
                lower: Design::from_fn(|v| l.range(v).0),
                upper: Design::from_fn(|v| l.range(v).1),
                ..*l
            })
            .collect();
        if steps.is_empty() && leaves.is_empty() {
            return Err(FigureError::Empty { figure: FIG });
        }
        let best = search.best.filter(|b| {
            vars.iter().all(|&v| b.design[v].is_finite()) && b.power_to_weight_kw_per_kg.is_finite()
        });
        let tolerance_percent = 100.0 * tolerance;
        let x_boxes = Extent::of(gaps.iter().map(|g| g.0)).log_padded(1.25).unwrap_or(1.0..10.0);
        let mut y = Extent::of(gaps.iter().map(|g| g.1));
        y.include(tolerance_percent);
        let y_gap = y.log_padded(2.0).unwrap_or(tolerance_percent / 3.0..tolerance_percent * 3.0);
        check_range(FIG, "boxes", &x_boxes)?;
        check_range(FIG, "gap", &y_gap)?;

        let full: Ranges = std::array::from_fn(|i| {
            let var = DesignVar::ALL[i];
            Extent::of(leaves.iter().flat_map(|l| [l.lower[var], l.upper[var]]))
                .padded(0.03)
                .unwrap_or(0.0..1.0)
        });
        let window = best.and_then(|b| zoom_window(&leaves, &b.design));
        for &var in &vars {
            check_range(FIG, var.label(), &full[var.index()])?;
            if let Some(w) = &window {
                check_range(FIG, var.label(), &w[var.index()])?;
            }
        }
        let bounds = match vars[..] {
            [var] => Some(BoundAxis::new(var, &leaves, best.as_ref(), tolerance, window.as_ref())?),
            _ => None,
        };
        let counts =
            (leaves.iter().filter(|l| !l.open).count(), leaves.iter().filter(|l| l.open).count());
        Ok(Certify {
            vars,
            gaps,
            last: steps.last().copied(),
            tolerance,
            x_boxes,
            y_gap,
            leaves,
            counts,
            best,
            full,
            window,
            bounds,
        })
    }
}

impl BoundAxis {
    /// The bounds' axis of a search over `var` alone: every leaf's bound, the best design's P/m_t
    /// and the incumbent (1 + `tolerance`), over all leaves and over those the zoom `window`
    /// reaches.
    fn new(
        var: DesignVar,
        leaves: &[LeafRect],
        best: Option<&CertifyBest>,
        tolerance: f64,
        window: Option<&Ranges>,
    ) -> Result<BoundAxis, FigureError> {
        let reference = best.map(|b| b.power_to_weight_kw_per_kg);
        let extent = |leaves: &mut dyn Iterator<Item = &LeafRect>| {
            let mut e = Extent::of(leaves.map(|l| l.upper_bound_kw_per_kg));
            if let Some(r) = reference {
                e.include(r);
                e.include(r * (1.0 + tolerance));
            }
            e
        };
        let all = extent(&mut leaves.iter());
        let decade = Decade::of(all.magnitude());
        let scaled = |e: Extent| {
            let f = decade.factor();
            Extent::of([e.lo, e.hi].into_iter().flatten().map(|v| v * f))
                .padded(0.05)
                .unwrap_or(0.0..1.0)
        };
        let full = scaled(all);
        let zoom = window.map(|w| {
            let x = &w[var.index()];
            let near = |l: &&LeafRect| l.lower[var] <= x.end && l.upper[var] >= x.start;
            scaled(extent(&mut leaves.iter().filter(near)))
        });
        check_range(FIG, "bound", &full)?;
        if let Some(z) = &zoom {
            check_range(FIG, "bound", z)?;
        }
        Ok(BoundAxis { decade, full, zoom })
    }
}

/// The relative gap of a step, percent (infinite when only the incumbent is 0).
fn gap_percent(s: &BoundStep) -> f64 {
    let (u, b) = (s.upper_bound_kw_per_kg, s.best_power_to_weight_kw_per_kg);
    if u == b { 0.0 } else { 100.0 * (u - b) / b.abs() }
}
