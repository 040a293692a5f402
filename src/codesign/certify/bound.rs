//! The bounding DP of docs/model.md §8 (module documentation, "The bounds"): the relaxation of
//! a box of designs (which cells some design of the box may occupy, what they may earn, what
//! moves cost), the per-step maxima of what its cells can earn, the bounding DP over it at one
//! corner of (d, Pg), its per-grid precomputation and its scratch space.

use super::CertifyError;
use super::ratio::{Anchor, RatioSearch, StepTable};
use crate::cells::{Cells, SpeedGrid};
use crate::deadline::{Deadline, DeadlinePassed, DeadlineTicker};
use crate::dp::StepKernel;
use crate::model::{Constants, Design, DesignBox, InvalidSetting};

/// How much each cell's interval of tank ratios is shrunk (relative) before the coverage test,
/// so that rounding cannot hide a step that some nu leaves out of the envelope.
const INTERVAL_SHRINK: f64 = 1e-12;

/// How much each cell's fill-fraction interval over a cable box is widened (relative) so that
/// rounding of kappa1 (L / L_b) cannot put an interior cable's fill fraction outside it.
const FILL_WIDEN: f64 = 1e-12;

/// Reusable scratch space of the bounds: rows of n_z values for the bounding DP, a row of
/// tank-ratio intervals for the envelope test of boxes over the cable, and the per-step maxima
/// with their table.
#[derive(Debug, Clone, Default)]
pub struct BoundWork {
    earn: Vec<f64>,
    prev: Vec<f64>,
    cur: Vec<f64>,
    kernel: StepKernel,
    possible: Vec<bool>,
    /// The step's cells' fill ranges over a box of cables.
    fills: Vec<(f64, f64)>,
    intervals: Vec<(f64, f64)>,
    /// A_k: per step, the largest power per d² of a cell some design of the box may occupy.
    pub(super) maxima: Vec<f64>,
    /// The table of sums of the maxima ([`StepTable`]).
    pub(super) table: StepTable,
}

/// The box bound of docs/model.md §8 on one speed grid, with everything that does not depend
/// on the box precomputed: per-cell power per d², fill fractions, and per step the union of the
/// cells' intervals of feasible tank ratio nu/nu_b.
#[derive(Debug, Clone)]
pub struct BoxBound<'g> {
    grid: &'g SpeedGrid,
    pub(super) steps: usize,
    pub(super) constants: Constants,
    /// ½ rho pi cp v³ / 4000 per cell: P_rotor = this x d², kW/m².
    power_kw_per_m2: Vec<f64>,
    fill_fraction: Vec<f64>,
    hold_pump_kw_per_m_s: f64,
    /// P_CD of each move, kW, `[to * n + from]` as [`Cells::change_pump_kw`].
    change_pump_kw: Vec<f64>,
    /// Per step k, `cover[cover_start[k]..cover_start[k + 1]]`: disjoint closed intervals of
    /// tank ratio, sorted, whose union is where step k has a feasible cell.
    cover_start: Vec<usize>,
    cover: Vec<(f64, f64)>,
    slew_limit_may_bind: bool,
}

/// What the relaxation of one box needs, derived once from its corners.
#[derive(Debug, Clone, Copy)]
struct Relaxation {
    ratio_lo: f64,
    ratio_hi: f64,
    fill_lo: f64,
    fill_hi: f64,
    cable: CableBox,
    /// The cable is the base one all over the box and reaches above the band: the fill
    /// fractions are the precomputed ones and every depth is reached.
    at_base: bool,
    /// P_HD per unit speed rise, kW/(m/s): at the shortest cable of the box.
    hold_pump_kw_per_m_s: f64,
}

impl<'g> BoxBound<'g> {
    /// Precomputes the bound on `grid` under `constants` (which must validate and have
    /// B_min >= 0) for boxes inside `search` (the box a certificate searches: it decides
    /// [`BoxBound::slew_limit_may_bind`]).
    pub fn new(
        grid: &'g SpeedGrid,
        constants: &Constants,
        search: &DesignBox,
    ) -> Result<BoxBound<'g>, CertifyError> {
        constants.validate()?;
        if constants.min_fill_fraction < 0.0 {
            return Err(InvalidSetting {
                table: "constants",
                field: "min_fill_fraction",
                value: constants.min_fill_fraction,
                reason: "must be >= 0 for the branch-and-bound box bound",
            }
            .into());
        }
        let n = grid.depth_count();
        let speeds = grid.speed_m_s.len();
        if n == 0 || speeds == 0 || !speeds.is_multiple_of(n) {
            return Err(CertifyError::GridShape { depths: n, speeds });
        }
        if let Some(at) = grid.speed_m_s.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
            return Err(CertifyError::GridSpeed {
                step: at / n,
                depth: at % n,
                speed_m_s: grid.speed_m_s[at],
            });
        }
        // Fill fractions and move costs do not depend on the design: take them from the cells
        // of the base design, so they are the planners' own numbers.
        let Cells { steps, fill_fraction, hold_pump_kw_per_m_s, change_pump_kw, .. } =
            Cells::new(grid, constants, &constants.base_design());
        let c = constants;
        let per_v3 =
            0.5 * c.water_density_kg_m3 * std::f64::consts::PI * c.power_coefficient / 4000.0;
        let power_kw_per_m2 = grid.speed_m_s.iter().map(|&v| per_v3 * v * v * v).collect();

        let (b_min, b_max) = (c.min_fill_fraction, c.max_fill_fraction);
        let mut cover_start = Vec::with_capacity(steps + 1);
        let mut cover = Vec::new();
        let mut intervals = Vec::with_capacity(n);
        for row in fill_fraction.chunks_exact(n) {
            cover_start.push(cover.len());
            intervals.clear();
            intervals.extend(row.iter().filter_map(|&b| ratio_interval((b, b), b_min, b_max)));
            merge_intervals(&mut intervals);
            cover.extend_from_slice(&intervals);
        }
        cover_start.push(cover.len());

        // Each fill-fraction difference between two cells is linear in kappa1, so the largest
        // over the search box's kappa1 range is at one of its ends (kappa1 is linear in each
        // component, so its ends are at corners of the box).
        let kappas = search.corners().map(|x| c.fill_per_speed(&x).0);
        let (kappa_lo, kappa_hi) =
            kappas.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), k| (l.min(k), h.max(k)));
        let slew_limit_may_bind = [kappa_lo, kappa_hi].into_iter().any(|kappa1| {
            if kappa1 == c.fill_per_speed_s_per_m {
                slew_may_bind(&fill_fraction, n, c.fill_slew_limit(grid.dt_h))
            } else {
                let fills: Vec<f64> = grid
                    .speed_m_s
                    .iter()
                    .enumerate()
                    .map(|(cell, &v)| c.fill_fraction_with(kappa1, v, grid.depths_m[cell % n]))
                    .collect();
                slew_may_bind(&fills, n, c.fill_slew_limit(grid.dt_h))
            }
        });

        Ok(BoxBound {
            grid,
            steps,
            constants: constants.clone(),
            power_kw_per_m2,
            fill_fraction,
            hold_pump_kw_per_m_s,
            change_pump_kw,
            cover_start,
            cover,
            slew_limit_may_bind,
        })
    }

    /// Whether some move between two cells anywhere on the grid breaks the slew limit, for any
    /// design of the search box. When not, no path ever uses a slew override and the bound covers MPC everywhere.
    pub fn slew_limit_may_bind(&self) -> bool {
        self.slew_limit_may_bind
    }

    /// The relaxation of the box [`lower`, `upper`].
    fn relaxation(&self, lower: &Design, upper: &Design) -> Relaxation {
        let c = &self.constants;
        // The ratios as `Cells` computes them: each fill bound is monotone in nu even after
        // rounding, so the box's extremes are exactly these.
        let ratio_lo = lower.tank_volume_m3() / c.base_tank_volume_m3;
        let ratio_hi = upper.tank_volume_m3() / c.base_tank_volume_m3;
        // The cable (docs/model.md §11): kappa1 grows with L, so over [L_lo, L_hi] each cell's
        // fill fraction lies between its values at the two ends; the hold pump is cheapest at
        // L_lo; the reach is widest at L_hi and narrowest at L_lo.
        let (kappa_lo, _) = c.fill_per_speed(lower);
        let (kappa_hi, _) = c.fill_per_speed(upper);
        let cable = CableBox {
            kappa_lo,
            kappa_hi,
            reach_any_m: c.reach_top_depth_m(upper),
            reach_all_m: c.reach_top_depth_m(lower),
        };
        let at_base = kappa_lo == c.fill_per_speed_s_per_m
            && kappa_hi == c.fill_per_speed_s_per_m
            && cable.reach_all_m < self.grid.depths_m[0];
        Relaxation {
            ratio_lo,
            ratio_hi,
            fill_lo: c.min_fill_fraction * ratio_lo,
            fill_hi: c.max_fill_fraction * ratio_hi,
            cable,
            at_base,
            hold_pump_kw_per_m_s: if at_base {
                self.hold_pump_kw_per_m_s
            } else {
                c.pump_energy_full_change_kwh * kappa_lo / self.grid.dt_h
            },
        }
    }

    /// Whether some tank ratio in [r_lo, r_hi] leaves step k with no feasible cell.
    #[inline]
    fn possibly_out(&self, k: usize, ratio_lo: f64, ratio_hi: f64) -> bool {
        let parts = &self.cover[self.cover_start[k]..self.cover_start[k + 1]];
        !parts.iter().any(|&(lo, hi)| lo <= ratio_lo && ratio_hi <= hi)
    }

    /// The interval of cell (k, j)'s fill fraction over the cable box, widened by
    /// [`FILL_WIDEN`].
    #[inline]
    fn fill_range(&self, k: usize, j: usize, cable: &CableBox) -> (f64, f64) {
        let c = &self.constants;
        let (v, z) = (self.grid.speed_m_s[k * self.grid.depth_count() + j], self.grid.depths_m[j]);
        let a = c.fill_fraction_with(cable.kappa_lo, v, z);
        let b = c.fill_fraction_with(cable.kappa_hi, v, z);
        let (lo, hi) = (a.min(b), a.max(b));
        let pad = FILL_WIDEN * (1.0 + lo.abs().max(hi.abs()));
        (lo - pad, hi + pad)
    }

    /// Whether some design of the box may leave step k with no feasible cell, over a box of
    /// cables: `false` only when every (tank ratio, cable) of the box has a feasible cell,
    /// shown by cells feasible for every cable of the box (within the shortest cable's reach,
    /// fill interval inside the bounds) whose tank-ratio intervals cover [r_lo, r_hi]. Exact
    /// when the cable is fixed; conservative (never wrongly `false`) otherwise.
    /// `fills` are the step's cells' fill ranges over the box ([`BoxBound::fill_range`]).
    fn possibly_out_over_cable(
        &self,
        fills: &[(f64, f64)],
        cable: &CableBox,
        (ratio_lo, ratio_hi): (f64, f64),
        intervals: &mut Vec<(f64, f64)>,
    ) -> bool {
        let (b_min, b_max) = (self.constants.min_fill_fraction, self.constants.max_fill_fraction);
        intervals.clear();
        intervals.extend(
            fills
                .iter()
                .zip(&self.grid.depths_m)
                // Out of the shortest cable's reach, a cell is not feasible for every cable.
                .filter(|&(_, &z)| z >= cable.reach_all_m)
                .filter_map(|(&range, _)| ratio_interval(range, b_min, b_max)),
        );
        merge_intervals(intervals);
        !intervals.iter().any(|&(lo, hi)| lo <= ratio_lo && ratio_hi <= hi)
    }

    /// Which cells of step k some design of the box may occupy and earn at (`possible`), and
    /// whether some design leaves the step out of the envelope (the return value: then every
    /// other cell may be occupied too, earning nothing).
    #[inline]
    fn step_cells(
        &self,
        k: usize,
        r: &Relaxation,
        possible: &mut [bool],
        fills: &mut [(f64, f64)],
        intervals: &mut Vec<(f64, f64)>,
    ) -> bool {
        let n = self.grid.depth_count();
        if r.at_base {
            let row = &self.fill_fraction[k * n..(k + 1) * n];
            for (p, &b) in possible.iter_mut().zip(row) {
                *p = r.fill_lo <= b && b <= r.fill_hi;
            }
            return self.possibly_out(k, r.ratio_lo, r.ratio_hi);
        }
        for (j, f) in fills.iter_mut().enumerate() {
            *f = self.fill_range(k, j, &r.cable);
        }
        for ((p, &(b_lo, b_hi)), &z) in
            possible.iter_mut().zip(fills.iter()).zip(&self.grid.depths_m)
        {
            *p = z >= r.cable.reach_any_m && r.fill_lo <= b_hi && b_lo <= r.fill_hi;
        }
        self.possibly_out_over_cable(fills, &r.cable, (r.ratio_lo, r.ratio_hi), intervals)
    }

    /// Sizes the scratch rows for this grid.
    fn prepare(&self, work: &mut BoundWork) {
        let n = self.grid.depth_count();
        for row in [&mut work.earn, &mut work.prev, &mut work.cur] {
            row.resize(n, 0.0);
        }
        work.possible.resize(n, false);
        work.fills.resize(n, (0.0, 0.0));
    }

    /// The bounding DP over the relaxation `r` with cells earning min(`d2` x power per d², `cap_kw`)
    /// (d2 = d², m²): its optimal mean P_net, kW, or `Err` once `deadline` passes (read every
    /// [`crate::plan::CHECK_TRANSITIONS`] transitions or so).
    fn relaxed_dp(
        &self,
        r: &Relaxation,
        (d2, cap_kw): (f64, f64),
        deadline: Deadline,
        work: &mut BoundWork,
    ) -> Result<f64, DeadlinePassed> {
        let n = self.grid.depth_count();
        let mut ticker = DeadlineTicker::new(deadline, n * n);
        self.prepare(work);
        work.kernel.prepare(n, &self.change_pump_kw);
        let hd = r.hold_pump_kw_per_m_s;
        let BoundWork { earn, prev, cur, kernel, possible, fills, intervals, .. } = work;
        for k in 0..self.steps {
            ticker.step()?;
            let row = k * n..(k + 1) * n;
            let out = self.step_cells(k, r, possible, fills, intervals);
            let idle = if out { 0.0 } else { f64::NEG_INFINITY };
            for ((e, &p), &a) in
                earn.iter_mut().zip(possible.iter()).zip(&self.power_kw_per_m2[row.clone()])
            {
                *e = if p { (a * d2).min(cap_kw) } else { idle };
            }
            if k == 0 {
                prev.copy_from_slice(earn);
                continue;
            }
            let speed = &self.grid.speed_m_s;
            let no_fill: (&[f64], &[f64]) = (&[], &[]);
            kernel.step::<false>(
                prev,
                (&speed[(k - 1) * n..k * n], no_fill.0),
                (&speed[row], no_fill.1),
                hd,
                0.0,
            );
            for ((c, &e), &b) in cur.iter_mut().zip(earn.iter()).zip(&kernel.best) {
                *c = if e == f64::NEG_INFINITY { f64::NEG_INFINITY } else { e + b };
            }
            std::mem::swap(prev, cur);
        }
        let total = prev.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b));
        Ok(if self.steps == 0 { 0.0 } else { total / self.steps as f64 })
    }

    /// Fills `work.maxima` with A_k, the largest power per d² over the cells of step k that some
    /// design of the box may occupy and earn at (0 if none), and builds their table.
    pub(super) fn step_maxima(&self, lower: &Design, upper: &Design, work: &mut BoundWork) {
        let n = self.grid.depth_count();
        let r = self.relaxation(lower, upper);
        self.prepare(work);
        work.maxima.resize(self.steps, 0.0);
        let BoundWork { possible, fills, intervals, maxima, table, .. } = work;
        for (k, m) in maxima.iter_mut().enumerate() {
            self.step_cells(k, &r, possible, fills, intervals);
            let row = &self.power_kw_per_m2[k * n..(k + 1) * n];
            *m = possible
                .iter()
                .zip(row)
                .fold(0.0, |top, (&p, &a)| if p && a > top { a } else { top });
        }
        table.build(maxima);
    }

    /// U_P(X): the optimal mean P_net of the bounding DP over the box [`lower`, `upper`]
    /// (componentwise lower <= upper) with every cell earning at d_hi and Pg_hi, kW. At least
    /// P_DP(x) for every design x in the box.
    pub fn power_bound_kw(&self, lower: &Design, upper: &Design, work: &mut BoundWork) -> f64 {
        let r = self.relaxation(lower, upper);
        let corner = (upper.rotor_diameter_m().powi(2), upper.generator_rating_kw());
        self.relaxed_dp(&r, corner, Deadline::NONE, work)
            .unwrap_or_else(|DeadlinePassed| unreachable!("Deadline::NONE never passes"))
    }

    /// The bounding DP over the box's relaxation with every cell earning at its lower corner in
    /// (d, Pg): the anchor of [`BoxBound::anchored_bound`], or `Err` once `deadline` passes.
    pub fn anchor_until(
        &self,
        lower: &Design,
        upper: &Design,
        deadline: Deadline,
        work: &mut BoundWork,
    ) -> Result<Anchor, DeadlinePassed> {
        let r = self.relaxation(lower, upper);
        let (d, pg) = (lower.rotor_diameter_m(), lower.generator_rating_kw());
        let power_kw = self.relaxed_dp(&r, (d * d, pg), deadline, work)?;
        Ok(Anchor { rotor_diameter_m: d, generator_rating_kw: pg, power_kw })
    }

    /// [`BoxBound::anchor_until`] with no deadline.
    pub fn anchor(&self, lower: &Design, upper: &Design, work: &mut BoundWork) -> Anchor {
        self.anchor_until(lower, upper, Deadline::NONE, work)
            .unwrap_or_else(|DeadlinePassed| unreachable!("Deadline::NONE never passes"))
    }

    /// The smallest and largest total mass over the box, kg: at its 2ⁿ corners, m_t being a sum
    /// of monotone functions of one variable each (docs/model.md §3).
    pub fn mass_range_kg(&self, lower: &Design, upper: &Design) -> (f64, f64) {
        DesignBox { lower: *lower, upper: *upper }
            .corners()
            .map(|x| self.constants.mass(&x).total_kg)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), m| (l.min(m), h.max(m)))
    }

    /// U(X): an upper bound on P_DP/m_t over the box, kW/kg (infinite if the mass is not
    /// positive over the whole box): U_P(X) over the lightest mass of the box.
    pub fn power_to_weight_bound(
        &self,
        lower: &Design,
        upper: &Design,
        work: &mut BoundWork,
    ) -> f64 {
        let (light_kg, heavy_kg) = self.mass_range_kg(lower, upper);
        if light_kg.is_nan() || light_kg <= 0.0 {
            return f64::INFINITY;
        }
        let power_kw = self.power_bound_kw(lower, upper, work);
        power_kw / if power_kw >= 0.0 { light_kg } else { heavy_kg }
    }

    /// The step bound (docs/model.md §8, "The step bound"): an upper bound on P_DP/m_t over the
    /// box from the per-step maxima alone, maximized jointly with the mass over (d, Pg), kW/kg.
    pub fn step_bound(&self, lower: &Design, upper: &Design, work: &mut BoundWork) -> f64 {
        self.step_maxima(lower, upper, work);
        RatioSearch::exhaustive()
            .bound(&self.constants, lower, upper, None, &work.maxima, &work.table)
            .bound
    }

    /// The anchored bound (docs/model.md §8, "The anchored bound"): an upper bound on P_DP/m_t
    /// over the box from `anchor`, a bounding DP at a corner (d_a, Pg_a) <= the box's lower
    /// one over a relaxation that contains the box's (the box's own [`BoxBound::anchor`], or
    /// one of a box that contains it), plus what the design can add on top of it, kW/kg.
    pub fn anchored_bound(
        &self,
        lower: &Design,
        upper: &Design,
        anchor: &Anchor,
        work: &mut BoundWork,
    ) -> f64 {
        self.step_maxima(lower, upper, work);
        let search = RatioSearch { step: false, ..RatioSearch::exhaustive() };
        search.bound(&self.constants, lower, upper, Some(anchor), &work.maxima, &work.table).bound
    }
}

/// The tank ratios r for which a cell whose fill fraction lies in [b_lo, b_hi] (over the box's
/// cables; one value for a fixed cable) is feasible at every such fill: B_min r <= b_lo and
/// b_hi <= B_max r, shrunk by [`INTERVAL_SHRINK`] so that rounding cannot hide a step some
/// ratio leaves out of the envelope. `None` when no r > 0 works.
fn ratio_interval((b_lo, b_hi): (f64, f64), b_min: f64, b_max: f64) -> Option<(f64, f64)> {
    if b_lo < 0.0 {
        return None; // B_min r <= B fails for every r > 0
    }
    let lo = b_hi / b_max * (1.0 + INTERVAL_SHRINK);
    let hi = if b_min > 0.0 { b_lo / b_min * (1.0 - INTERVAL_SHRINK) } else { f64::INFINITY };
    (lo <= hi).then_some((lo, hi))
}

/// Sorts `intervals` and merges the overlapping ones in place: disjoint, increasing.
fn merge_intervals(intervals: &mut Vec<(f64, f64)>) {
    intervals.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut merged = 0;
    for i in 0..intervals.len() {
        let (lo, hi) = intervals[i];
        if merged > 0 && lo <= intervals[merged - 1].1 {
            let end = &mut intervals[merged - 1].1;
            *end = end.max(hi);
        } else {
            intervals[merged] = (lo, hi);
            merged += 1;
        }
    }
    intervals.truncate(merged);
}

/// The cable's part of a box: kappa1 at its shortest and longest cable, and the reach H - L of
/// its longest (any cell below it is reachable by some cable of the box) and shortest (every
/// cable of the box reaches below it).
#[derive(Debug, Clone, Copy)]
struct CableBox {
    kappa_lo: f64,
    kappa_hi: f64,
    reach_any_m: f64,
    reach_all_m: f64,
}

/// Whether some move between two cells of consecutive steps changes the fill fraction by more
/// than `limit`: `fills` row-major with rows of `n`.
fn slew_may_bind(fills: &[f64], n: usize, limit: f64) -> bool {
    let ranges: Vec<(f64, f64)> = fills
        .chunks_exact(n)
        .map(|row| {
            row.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &b| (l.min(b), h.max(b)))
        })
        .collect();
    ranges.windows(2).any(|w| (w[1].1 - w[0].0).max(w[0].1 - w[1].0) > limit)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(500))]

        /// The envelope test is exact: a step is possibly out of envelope if and only if the
        /// rule of `Cells` finds it out of envelope at some nu of the box, searched at the box
        /// ends and just beside every cell's thresholds (where feasibility changes).
        #[test]
        fn possibly_out_is_exact(
            fills in prop_oneof![Just((0.0, 1.0)), Just((0.1, 1.0)), Just((0.3, 0.9))],
            speeds in proptest::collection::vec(0.2..2.4f64, 3 * 4),
            a in 0.1..1.1f64,
            b in 0.1..1.1f64,
        ) {
            let c = Constants {
                min_fill_fraction: fills.0,
                max_fill_fraction: fills.1,
                ..Constants::default()
            };
            let grid = SpeedGrid {
                depths_m: vec![50.0, 83.0, 117.0, 150.0],
                dt_h: 1.0,
                speed_m_s: speeds,
            };
            let bound = BoxBound::new(&grid, &c, &c.design_box()).unwrap();
            let nu_b = c.base_tank_volume_m3;
            let (nu_lo, nu_hi) = (a.min(b) * nu_b, a.max(b) * nu_b);
            let mut candidates = vec![nu_lo, nu_hi];
            for &fill in &bound.fill_fraction {
                for t in [fill / c.max_fill_fraction, fill / c.min_fill_fraction] {
                    candidates.extend([t * (1.0 - 1e-9) * nu_b, t * (1.0 + 1e-9) * nu_b]);
                }
            }
            candidates.retain(|nu| (nu_lo..=nu_hi).contains(nu));
            for k in 0..3 {
                let out_somewhere = candidates.iter().any(|&nu| {
                    let x = c.base_design().with(crate::model::DesignVar::TankVolume, nu);
                    !Cells::new(&grid, &c, &x).in_envelope[k]
                });
                prop_assert_eq!(
                    bound.possibly_out(k, nu_lo / nu_b, nu_hi / nu_b),
                    out_somewhere,
                    "step {} box [{}, {}]", k, nu_lo, nu_hi
                );
            }
        }
    }
}
