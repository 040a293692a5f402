//! The planes the leaves are projected on, the rectangles they project to, and the zoom window
//! around the best design.

use std::ops::Range;

use super::LeafRect;
use crate::figures::data::Extent;
use crate::model::{DESIGN_DIM, Design, DesignVar};

/// One range per design variable, indexed by [`DesignVar::index`].
pub(super) type Ranges = [Range<f64>; DESIGN_DIM];

/// A plane the leaves are drawn on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Plane {
    /// Two free variables, x then y.
    Pair(DesignVar, DesignVar),
    /// The only free variable, against the boxes' bounds on P/m_t.
    Bound(DesignVar),
}

impl Plane {
    /// Every plane of `vars` (free, in the table's order): each pair once, or the variable
    /// against the bounds when it is alone.
    pub(super) fn all(vars: &[DesignVar]) -> Vec<Plane> {
        match vars {
            [var] => vec![Plane::Bound(*var)],
            _ => vars
                .iter()
                .enumerate()
                .flat_map(|(i, &x)| vars[i + 1..].iter().map(move |&y| Plane::Pair(x, y)))
                .collect(),
        }
    }

    /// The overview's plane: the first and the last of `vars`, or the one against the bounds.
    pub(super) fn overview(vars: &[DesignVar]) -> Option<Plane> {
        match vars {
            [] => None,
            [var] => Some(Plane::Bound(*var)),
            [first, .., last] => Some(Plane::Pair(*first, *last)),
        }
    }

    /// The variable on the x axis.
    pub(super) fn x(self) -> DesignVar {
        match self {
            Plane::Pair(x, _) | Plane::Bound(x) => x,
        }
    }

    /// As the panels name it: `(d, nu)`, or `d` against the bounds.
    pub(super) fn name(self) -> String {
        match self {
            Plane::Pair(x, y) => format!("({}, {})", x.symbol(), y.symbol()),
            Plane::Bound(x) => x.symbol().to_string(),
        }
    }

    /// The leaves' distinct rectangles in this plane (a bound scaled by `bound_factor`: a
    /// leaf of [`Plane::Bound`] is the flat rectangle at its bound). Boxes that differ only in
    /// the other variables project onto the same one (a converged search has thousands),
    /// drawn once, open if any of them is.
    pub(super) fn rectangles(self, leaves: &[LeafRect], bound_factor: f64) -> Vec<Rect> {
        let mut rects: Vec<Rect> = leaves
            .iter()
            .map(|l| {
                let y = match self {
                    Plane::Pair(_, y) => l.range(y),
                    Plane::Bound(_) => {
                        let b = l.upper_bound_kw_per_kg * bound_factor;
                        (b, b)
                    }
                };
                Rect { x: l.range(self.x()), y, open: l.open }
            })
            .collect();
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
}

/// A leaf projected on a plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Rect {
    pub x: (f64, f64),
    pub y: (f64, f64),
    pub open: bool,
}

impl Rect {
    /// The part of the rectangle inside the window, if any.
    pub(super) fn clipped(&self, x: &Range<f64>, y: &Range<f64>) -> Option<Rect> {
        let cut = |(a, b): (f64, f64), r: &Range<f64>| {
            let (a, b) = (a.max(r.start), b.min(r.end));
            (a <= b).then_some((a, b))
        };
        Some(Rect { x: cut(self.x, x)?, y: cut(self.y, y)?, open: self.open })
    }

    pub(super) fn corners(&self) -> [(f64, f64); 2] {
        [(self.x.0, self.y.0), (self.x.1, self.y.1)]
    }

    /// Of zero width or height: a variable the search held, or a leaf at its bound.
    pub(super) fn flat(&self) -> bool {
        self.x.0 == self.x.1 || self.y.0 == self.y.1
    }
}

/// The smallest share of a variable's range the zoom window spans on each side of the best.
const MIN_ZOOM_SHARE: f64 = 0.02;

/// The zoom window around `best`: in each variable, `best ± r ×` the leaves' range of it,
/// with `r` the smallest share that holds the centres of half the leaves (at least
/// [`MIN_ZOOM_SHARE`]), cut to the leaves' range (and the best design). A variable the leaves
/// do not vary in keeps its (zero) range, padded. `None` without leaves.
pub(super) fn zoom_window(leaves: &[LeafRect], best: &Design) -> Option<Ranges> {
    if leaves.is_empty() {
        return None;
    }
    let ranges: [(f64, f64); DESIGN_DIM] = std::array::from_fn(|i| {
        let var = DesignVar::ALL[i];
        let e = Extent::of(leaves.iter().flat_map(|l| [l.lower[var], l.upper[var]]));
        (e.lo.unwrap_or(0.0), e.hi.unwrap_or(0.0))
    });
    let mut shares: Vec<f64> = leaves
        .iter()
        .map(|l| {
            DesignVar::ALL
                .iter()
                .zip(&ranges)
                .filter(|(_, (lo, hi))| hi > lo)
                .map(|(&var, (lo, hi))| {
                    let (l0, l1) = l.range(var);
                    (0.5 * (l0 + l1) - best[var]).abs() / (hi - lo)
                })
                .fold(0.0, f64::max)
        })
        .collect();
    shares.sort_by(f64::total_cmp);
    let r = shares.get((shares.len() - 1) / 2).copied().unwrap_or(0.0).max(MIN_ZOOM_SHARE);
    Some(std::array::from_fn(|i| {
        let ((lo, hi), c) = (ranges[i], best.0[i]);
        if hi > lo {
            let w = r * (hi - lo);
            let (from, to) = ((c - w).max(lo.min(c)), (c + w).min(hi.max(c)));
            // Padded a little so a box edge on the window's edge shows.
            let pad = 0.03 * (to - from);
            from - pad..to + pad
        } else {
            let pad = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
            lo - pad..hi + pad
        }
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Constants;

    const D: DesignVar = DesignVar::RotorDiameter;
    const PG: DesignVar = DesignVar::GeneratorRating;
    const NU: DesignVar = DesignVar::TankVolume;

    /// A leaf over the given (d, Pg, nu) ranges, every other variable held at its base.
    fn leaf(d: (f64, f64), pg: (f64, f64), nu: (f64, f64), open: bool) -> LeafRect {
        let base = Constants::default().base_design();
        let corner = |pick: fn((f64, f64)) -> f64| {
            base.with(D, pick(d)).with(PG, pick(pg)).with(NU, pick(nu))
        };
        LeafRect {
            lower: corner(|r| r.0),
            upper: corner(|r| r.1),
            upper_bound_kw_per_kg: 5e-4,
            open,
        }
    }

    #[test]
    fn each_pair_of_free_variables_is_a_plane_once() {
        let all = DesignVar::ALL.to_vec();
        let planes = Plane::all(&all);
        assert_eq!(planes.len(), DesignVar::COUNT * (DesignVar::COUNT - 1) / 2);
        for (i, &x) in all.iter().enumerate() {
            for &y in &all[i + 1..] {
                assert_eq!(planes.iter().filter(|&&p| p == Plane::Pair(x, y)).count(), 1);
            }
        }
        assert_eq!(Plane::all(&[NU]), vec![Plane::Bound(NU)]);
        assert_eq!(Plane::overview(&[D, PG, NU]), Some(Plane::Pair(D, NU)));
        assert_eq!(Plane::overview(&[]), None);
    }

    #[test]
    fn boxes_differing_only_in_the_other_variables_draw_once_open_if_any_is() {
        let leaves = vec![
            leaf((20.0, 22.0), (70.0, 400.0), (10.0, 20.0), false),
            leaf((2.0, 12.0), (70.0, 770.0), (3.0, 34.0), false),
            leaf((20.0, 22.0), (400.0, 770.0), (10.0, 20.0), true),
            leaf((20.0, 22.0), (400.0, 600.0), (10.0, 20.0), false),
        ];
        let d_nu = Plane::Pair(D, NU).rectangles(&leaves, 1.0);
        let rect = |x, y, open| Rect { x, y, open };
        assert_eq!(
            d_nu,
            vec![rect((2.0, 12.0), (3.0, 34.0), false), rect((20.0, 22.0), (10.0, 20.0), true)]
        );
        // On (d, Pg) the three boxes at d 20-22 are three rectangles.
        assert_eq!(Plane::Pair(D, PG).rectangles(&leaves, 1.0).len(), 4);
        // Against the bound, each is a flat segment at its (scaled) bound.
        let segments = Plane::Bound(D).rectangles(&leaves, 1e4);
        assert!(segments.iter().all(|r| r.flat() && r.y == (5.0, 5.0)), "{segments:?}");
        assert_eq!(segments.len(), 2);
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
        let best = Constants::default().base_design().with(D, 22.0).with(PG, 510.0).with(NU, 18.0);
        let w = zoom_window(&leaves, &best).expect("a window");
        let (d, pg, nu) = (&w[D.index()], &w[PG.index()], &w[NU.index()]);
        // The window is cut at the leaves' largest d (22) plus a little padding.
        assert!(d.end < 22.1 && d.start > 20.0, "{d:?}");
        assert!(nu.start > 15.0 && nu.end < 21.0, "{nu:?}");
        assert!(d.contains(&22.0) && pg.contains(&510.0) && nu.contains(&18.0));
        // A variable the leaves hold keeps its value, padded.
        let cable = &w[DesignVar::CableLength.index()];
        assert!(cable.contains(&best[DesignVar::CableLength]) && cable.end > cable.start);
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
