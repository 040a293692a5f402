//! The (d, Pg) half of the bounds (module documentation, "The bounds"): what a box's cells can
//! earn as a function of the rotor diameter and the generator rating, from the per-step maxima
//! A_k or from an anchor (a bounding DP at one corner) plus what a larger rotor or generator can
//! add on top of it, maximized jointly with the mass over the box's (d, Pg) rectangle by a small
//! branch and bound of its own.
//!
//! Everything here rests on one function of the maxima, G(t) = sum_k min(A_k, t): the step
//! bound's numerator is d² G(Pg/d²) / K and the anchored bound's increments are written with
//! it too (docs/model.md §8). [`StepTable`] bounds G from above in O(1) from a table of binned
//! sums, so that the search can evaluate it at many (d, Pg).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use serde::Serialize;

use crate::model::{Constants, Design, DesignVar};

/// A bounding DP's optimum at one corner (d_a, Pg_a) of rotor diameter and generator rating,
/// over the relaxation of a box (`BoxBound::anchor` in bound.rs). It bounds, with the increments of the
/// anchored bound, every design of every box inside that box whose d and Pg are at least the
/// anchor's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Anchor {
    /// d_a, m.
    pub rotor_diameter_m: f64,
    /// Pg_a, kW.
    pub generator_rating_kw: f64,
    /// The bounding DP's optimal mean P_net at (d_a, Pg_a), kW.
    pub power_kw: f64,
}

/// Bins of [`StepTable`]: each line of the table is off G by at most the bin's width times the
/// maxima in the bin, about 3e-6 of G on a year of hourly steps (docs/model.md §8).
const TABLE_BINS: usize = 2048;

/// An upper bound on G(t) = sum_k min(A_k, t) for every t >= 0 in O(1): with the maxima binned
/// by value, S_i the sum of those in the bins below i and C_i the count of those in bin i or
/// above, every line S_i + C_i t is at least G(t) (each maximum counts once, as itself or as t,
/// and either is at least min(A_k, t)), whatever bin rounding put it in; the two lines of the
/// bins around t are the tightest.
#[derive(Debug, Clone, Default)]
pub struct StepTable {
    inv_width: f64,
    /// S_i, i = 0..=TABLE_BINS.
    below: Vec<f64>,
    /// C_i, i = 0..=TABLE_BINS (counts, held as f64 for the products).
    above: Vec<f64>,
}

impl StepTable {
    /// The table of `maxima` (each finite and >= 0).
    pub(super) fn build(&mut self, maxima: &[f64]) {
        let bins = TABLE_BINS;
        let top = maxima.iter().fold(0.0, |a: f64, &b| a.max(b));
        self.inv_width = if top > 0.0 { bins as f64 / top } else { 0.0 };
        self.below.clear();
        self.below.resize(bins + 1, 0.0);
        self.above.clear();
        self.above.resize(bins + 1, 0.0);
        for &a in maxima {
            let bin = ((a * self.inv_width) as usize).min(bins - 1);
            self.below[bin + 1] += a;
            self.above[bin] += 1.0;
        }
        for i in 1..=bins {
            self.below[i] += self.below[i - 1];
        }
        let mut rest = 0.0;
        for count in self.above.iter_mut().rev() {
            rest += *count;
            *count = rest;
        }
    }

    /// At least G(t) for t >= 0.
    #[inline]
    pub(super) fn upper(&self, t: f64) -> f64 {
        let bins = self.below.len().saturating_sub(1);
        let line = |i: usize| self.below[i] + self.above[i] * t;
        // `as` saturates: a t beyond the table lands on its last line, G's plateau.
        let i = ((t * self.inv_width) as usize).min(bins);
        if i < bins { line(i).min(line(i + 1)) } else { line(bins) }
    }
}

/// G(t) = sum_k min(A_k, t), summed directly (the anchored bound subtracts it, so it must not
/// be an upper bound), and the number of maxima above t (G's slope just above t).
fn sum_min(maxima: &[f64], t: f64) -> (f64, f64) {
    maxima.iter().fold((0.0, 0.0), |(sum, above), &a| match a > t {
        true => (sum + t, above + 1.0),
        false => (sum + a, above),
    })
}

/// The numerator of the ratio bound at (d, Pg): an upper bound on the mean P_DP of every design
/// of the box with that rotor and generator, kW.
struct Numerator<'t> {
    table: &'t StepTable,
    inv_steps: f64,
    /// Use the step bound d² G(Pg/d²) / K.
    step: bool,
    /// The anchored bound: the anchor, d_a², G(t_a) and G's slope above t_a = Pg_a/d_a².
    anchor: Option<(Anchor, f64, (f64, f64))>,
}

impl Numerator<'_> {
    /// Nondecreasing in d and Pg, within the box (d >= d_a, Pg >= Pg_a).
    #[inline]
    fn at(&self, d: f64, pg: f64) -> f64 {
        let d2 = d * d;
        let g = self.table.upper(pg / d2);
        let mut power_kw = if self.step { d2 * g * self.inv_steps } else { f64::INFINITY };
        if let Some((anchor, d2_a, (g_a, slope_a))) = self.anchor {
            // What the rotor adds over d_a at Pg, and the generator over Pg_a at d_a: G rises
            // from t_a by at most the table's G less G(t_a), and (concave) by at most its slope
            // at t_a times the step, which is exact for a small one.
            let rise = pg / d2_a - anchor.generator_rating_kw / d2_a;
            let generator = (self.table.upper(pg / d2_a) - g_a).min(slope_a * rise);
            let added = (d2 - d2_a) * g + d2_a * generator;
            power_kw = power_kw.min(anchor.power_kw + added * self.inv_steps);
        }
        power_kw
    }
}

/// One rectangle of (d, Pg) inside the box, with its bound on the ratio.
#[derive(Debug, Clone, Copy)]
struct Piece {
    d: (f64, f64),
    pg: (f64, f64),
    upper: f64,
}

impl PartialEq for Piece {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Piece {}
impl PartialOrd for Piece {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Piece {
    fn cmp(&self, other: &Self) -> Ordering {
        self.upper.total_cmp(&other.upper)
    }
}

/// What [`RatioSearch::bound`] found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct RatioBound {
    /// No design of the box has a larger P_DP/m_t, kW/kg.
    pub(super) bound: f64,
    /// The (d, Pg) of the largest value of the bounded function seen: where an exact
    /// evaluation of the box is most promising.
    pub(super) best: (f64, f64),
}

/// The small branch and bound over (d, Pg) that maximizes numerator over mass: a rectangle's
/// bound is the numerator at its upper corner over the lightest mass of the rectangle (both
/// monotone), the heaviest for a negative numerator. It stops once the largest bound is at or
/// below `cut` (the box will be dropped), within `tolerance` (relative) of the best value of the
/// bounded function seen, or after `budget` splits; the bound is then the largest bound of a
/// rectangle, a valid bound whenever it stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct RatioSearch {
    pub(super) cut: f64,
    pub(super) tolerance: f64,
    pub(super) budget: usize,
    /// Use the step bound's numerator (with an anchor, the smaller of the two).
    pub(super) step: bool,
}

impl RatioSearch {
    /// Fine enough for the tests of each bound: tolerance 1e-7, 4000 splits, no cut.
    pub(super) fn exhaustive() -> RatioSearch {
        RatioSearch { cut: f64::NEG_INFINITY, tolerance: 1e-7, budget: 4000, step: true }
    }

    /// The bound over the box [`lower`, `upper`] from its `maxima` and their `table`, with the
    /// step numerator (if `self.step`), the anchored one (if `anchor`), or the smaller of both.
    pub(super) fn bound(
        &self,
        constants: &Constants,
        lower: &Design,
        upper: &Design,
        anchor: Option<&Anchor>,
        maxima: &[f64],
        table: &StepTable,
    ) -> RatioBound {
        use DesignVar::{GeneratorRating, RotorDiameter};
        let numerator = Numerator {
            table,
            inv_steps: if maxima.is_empty() { 0.0 } else { 1.0 / maxima.len() as f64 },
            step: self.step || anchor.is_none(),
            anchor: anchor.map(|a| {
                let d2_a = a.rotor_diameter_m * a.rotor_diameter_m;
                (*a, d2_a, sum_min(maxima, a.generator_rating_kw / d2_a))
            }),
        };
        let c = constants;
        let light =
            |d: f64, pg: f64| c.mass(&lower.with(RotorDiameter, d).with(GeneratorRating, pg));
        let heavy =
            |d: f64, pg: f64| c.mass(&upper.with(RotorDiameter, d).with(GeneratorRating, pg));
        // A rectangle's bound, and the bounded function's value at its upper corner.
        let assess = |d: (f64, f64), pg: (f64, f64)| {
            let power_kw = numerator.at(d.1, pg.1);
            let (bound, value) = if power_kw >= 0.0 {
                (power_kw / light(d.0, pg.0).total_kg, power_kw / light(d.1, pg.1).total_kg)
            } else {
                let at = heavy(d.1, pg.1).total_kg;
                (power_kw / at, power_kw / at)
            };
            (Piece { d, pg, upper: bound }, value)
        };
        let d = (lower.rotor_diameter_m(), upper.rotor_diameter_m());
        let pg = (lower.generator_rating_kw(), upper.generator_rating_kw());
        let (root, value) = assess(d, pg);
        let mut best = (value, (d.1, pg.1));
        let mut pieces = BinaryHeap::from([root]);
        for _ in 0..self.budget {
            let Some(top) = pieces.peek().copied() else { break };
            let (seen, _) = best;
            if top.upper <= self.cut || top.upper <= seen + self.tolerance * seen.abs() {
                break;
            }
            pieces.pop();
            let halves = |axis_d: bool| {
                let (a, b) = if axis_d {
                    let mid = 0.5 * (top.d.0 + top.d.1);
                    (((top.d.0, mid), top.pg), ((mid, top.d.1), top.pg))
                } else {
                    let mid = 0.5 * (top.pg.0 + top.pg.1);
                    ((top.d, (top.pg.0, mid)), (top.d, (mid, top.pg.1)))
                };
                [assess(a.0, a.1), assess(b.0, b.1)]
            };
            let splittable = (top.d.0 < top.d.1, top.pg.0 < top.pg.1);
            let children = match splittable {
                (false, false) => break, // a point: nothing left to refine
                (true, false) => halves(true),
                (false, true) => halves(false),
                (true, true) => {
                    // Split where the larger half's bound falls most.
                    let (by_d, by_pg) = (halves(true), halves(false));
                    let worst = |h: &[(Piece, f64); 2]| h[0].0.upper.max(h[1].0.upper);
                    if worst(&by_pg) < worst(&by_d) { by_pg } else { by_d }
                }
            };
            for (piece, value) in children {
                if value > best.0 {
                    best = (value, (piece.d.1, piece.pg.1));
                }
                pieces.push(piece);
            }
        }
        let top = pieces.peek().map_or(f64::INFINITY, |p| p.upper);
        RatioBound { bound: top, best: best.1 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Every line of the table, and so its bound, is at least G(t), and the bound is within
        /// a bin's worth of it.
        #[test]
        fn the_table_bounds_the_sum_of_minima(
            maxima in proptest::collection::vec(0.0..5.0f64, 1..300),
            t in 0.0..6.0f64,
        ) {
            let mut table = StepTable::default();
            table.build(&maxima);
            let (exact, _) = sum_min(&maxima, t);
            let upper = table.upper(t);
            prop_assert!(upper >= exact * (1.0 - 1e-12) - 1e-12, "{upper} < {exact}");
            let top = maxima.iter().fold(0.0f64, |a, &b| a.max(b));
            let width = top / TABLE_BINS as f64;
            prop_assert!(upper <= exact + width * maxima.len() as f64 + 1e-9, "{upper} vs {exact}");
        }
    }

    #[test]
    fn all_zero_maxima_earn_nothing() {
        let mut table = StepTable::default();
        table.build(&[0.0; 5]);
        assert_eq!(table.upper(3.0), 0.0);
    }
}
