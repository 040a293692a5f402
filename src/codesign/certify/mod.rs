//! A certified global optimum of the co-design problem by branch and bound (docs/model.md §8,
//! "Certified global optimum"): the best design found, and an upper bound that no design of the
//! box beats.
//!
//! # The bounds
//!
//! For a box X = [lo, hi] of designs (held variables at base, lo = hi there), the *relaxation*
//! of X lets a cell be occupied where some design of X may occupy it and earn what the rotor
//! and generator of a design may earn there (docs/model.md §8 has each rule and its proof):
//!
//! - a cell is *possibly feasible* when some (nu, L) of the box makes it feasible: with
//!   B_min >= 0 the cell's feasible ratios r = nu/nu_b form an interval, and it meets the box
//!   exactly when B_min r_lo <= B_kj <= B_max r_hi; over a box of cables, each cell's fill
//!   fraction lies between its values at the two ends and the reach is that of L_hi;
//! - a step is *possibly out of envelope* when some design leaves it with no feasible cell (the
//!   union of the cells' intervals, merged once per grid, does not cover [r_lo, r_hi]; over a
//!   box of cables, conservatively): then every cell may be occupied there, earning nothing;
//! - every move is allowed (no slew limit) and costs P_HD (at the shortest cable's kappa1) +
//!   P_CD.
//!
//! On it, three upper bounds on P_DP/m_t over X, each valid on its own:
//!
//! - the *step bound*: what the best possibly feasible cell of each step earns, with no move
//!   costs, A_k the largest power per d² of step k: P_DP(x) <= (1/K) sum_k min(A_k d², Pg);
//! - the *bounding DP* at a corner (d_a, Pg_a) of rotor and generator (an [`Anchor`]): its
//!   optimum bounds P_DP of every design of X with d = d_a and Pg = Pg_a;
//! - the *anchored bound*: an anchor plus what a larger rotor and generator can add over it,
//!   step by step at most the increase of the step's best cell:
//!   P_DP(x) <= U_a + (1/K) sum_k [(1 - d_a²/d²) min(A_k d², Pg) + min(A_k d_a², Pg) -
//!   min(A_k d_a², Pg_a)] for d >= d_a, Pg >= Pg_a.
//!
//! Each numerator grows with d and Pg and the mass grows with every variable, so a bound on the
//! ratio over a rectangle of (d, Pg) is the numerator at its upper corner over the lightest mass
//! of the rectangle (with nu and L at the box's lower corner): a small branch and bound over
//! (d, Pg) maximizes it jointly, far tighter than the largest power over the smallest mass. The
//! sums over steps are bounded in O(1) by a table of binned sums (ratio.rs). [`BoxBound`] also
//! keeps the classic bound of one bounding DP at (d_hi, Pg_hi) over the lightest mass
//! ([`BoxBound::power_to_weight_bound`]), which the tests compare with.
//!
//! For the MPC objective the same bounds cover P_MPC/m_t wherever the MPC path used no slew
//! override (then DP >= MPC, docs/model.md §7); [`Certificate::best_slew_overrides`] and
//! [`Certificate::slew_limit_may_bind`] say where that holds.
//!
//! # The search
//!
//! Best first, in batches. The incumbent is the best exact P/m_t seen: the seeds, the L-BFGS +
//! polish design on the soft DP when no seed is given ([`CertifySettings::gradient_seed`]), the
//! root's most promising design, and in each batch the most promising designs of the first
//! [`CertifySettings::evaluations_per_batch`] boxes split. A batch pops up to
//! [`CertifySettings::batch_boxes`] open boxes above the threshold incumbent (1 + eps) and
//! splits each at the midpoint of the side where its bound has most slack; each child is bounded
//! first by the step bound and the parent's anchored bound, which cost no DP, and only if those
//! leave it above the threshold by a bounding DP of its own at its lower corner (then the
//! anchored bound of that anchor). The children's bounds and the exact evaluations run in
//! parallel (rayon); the merge is in a fixed order, so the result does not depend on the number
//! of threads. A child's bound is never above its parent's. The search stops when every open box
//! is at or below the threshold, or at a limit on boxes or wall time; the reported upper bound is
//! the largest bound over all leaves (dropped or open) and at least the incumbent, so a search
//! stopped by a limit still reports a valid bound and the gap it reached.
//!
//! The bounds hold up to the rounding of the sums over K steps (relative 1e-13 or so), far
//! below any tolerance the search accepts.
//!
//! ```
//! use octcd::cells::SpeedGrid;
//! use octcd::codesign::DesignSpace;
//! use octcd::codesign::certify::{CertifySettings, certify};
//! use octcd::model::Constants;
//! use octcd::plan::PlannerKind;
//! use octcd::synth::{SynthSettings, generate};
//!
//! let constants = Constants::default();
//! let field = generate(&SynthSettings { days: 2.0, ..Default::default() }).unwrap();
//! let grid = SpeedGrid::new(&field, &constants, 5).unwrap();
//! let space = DesignSpace::new(&constants, "d".parse().unwrap());
//! let settings = CertifySettings { tolerance: 1e-2, ..Default::default() };
//! let result =
//!     certify(&grid, &constants, &space, PlannerKind::Dp, &[], &settings, &mut |_| {}).unwrap();
//! assert!(result.converged && result.gap <= 1e-2);
//! assert!(result.upper_bound_kw_per_kg >= result.best.power_to_weight_kw_per_kg);
//! ```

mod bound;
mod ratio;
mod search;

use std::sync::Mutex;
use std::time::Instant;

use serde::Serialize;

pub use bound::{BoundWork, BoxBound};
pub use ratio::Anchor;

use super::methods::{Method, OptimizeSettings, run_smoothed};
use super::smoothed::{SoftSurrogate, Surrogate};
use super::{Counter, DesignSpace, ExactObjective, ExactPoint, VarSet};
use crate::cells::SpeedGrid;
use crate::model::{Constants, Design, DesignBox, InvalidSetting};
use crate::plan::{Deadline, PlanError, PlannerKind};
use crate::soft::SoftSettings;
use search::Search;

/// Settings of the branch and bound: a plain struct, validated once by [`certify`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CertifySettings {
    /// Relative tolerance eps: a box is dropped when its bound is at most incumbent (1 + eps)
    /// (default 1e-3, "no design does more than 0.1% better").
    pub tolerance: f64,
    /// Largest number of boxes bounded, the root included (default 1 000 000). The root is
    /// one box and every split bounds two, so a search stopped by this limit has bounded
    /// `max_boxes` boxes when it is odd and `max_boxes - 1` when it is even.
    pub max_boxes: usize,
    /// Wall-time limit, s, counted from `started` (default 600; `f64::INFINITY` for none). A
    /// search stopped by time is not reproducible to the box; one stopped by the box limit is.
    ///
    /// Every exact evaluation checks it ([`crate::plan::Deadline`]): one still running when it
    /// passes gives up, and the search stops with `stopped_by` time-limit, the bound of every
    /// box bounded so far and the best design evaluated so far. The root box's bound (one
    /// DP-sized pass) is always computed; if no design at all was evaluated by then there is
    /// no certificate ([`CertifyError::TimeLimit`]).
    pub time_limit_s: f64,
    /// When the time limit's clock started, and what `wall_s` counts from: the start of the
    /// command whose limit this is (`None`: when [`certify`] is called).
    pub started: Option<Instant>,
    /// Open boxes split per batch (default 8); their 2 x 8 children are bounded in parallel.
    /// The result depends on this, not on the number of threads.
    pub batch_boxes: usize,
    /// Of the boxes a batch splits, how many (the first, of the largest bounds) have their most
    /// promising design evaluated exactly, in parallel with the batch's bounding DPs (default
    /// 2): with a good incumbent most evaluations could not improve it, and the box of the
    /// largest bound is always among them, so the incumbent still reaches the optimum.
    pub evaluations_per_batch: usize,
    /// When no seed is given, start from the design of L-BFGS + polish on the soft DP (default
    /// smoothing and budgets, docs/model.md §8), evaluated by the exact planner as every other
    /// candidate: a good incumbent from the start, so that pruning starts at once (default
    /// true). Its exact evaluations count in `inner_evaluations`; if it fails, the search
    /// starts without it.
    pub gradient_seed: bool,
}

impl Default for CertifySettings {
    fn default() -> Self {
        CertifySettings {
            tolerance: 1e-3,
            max_boxes: 1_000_000,
            time_limit_s: 600.0,
            started: None,
            batch_boxes: 8,
            evaluations_per_batch: 2,
            gradient_seed: true,
        }
    }
}

impl CertifySettings {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), InvalidSetting> {
        let bad =
            |field, value, reason| Err(InvalidSetting { table: "certify", field, value, reason });
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return bad("tolerance", self.tolerance, "must be a positive finite number");
        }
        if self.max_boxes == 0 {
            return bad("max_boxes", 0.0, "must be at least 1");
        }
        if self.time_limit_s.is_nan() || self.time_limit_s <= 0.0 {
            return bad("time_limit_s", self.time_limit_s, "must be a positive number of seconds");
        }
        if self.batch_boxes == 0 {
            return bad("batch_boxes", 0.0, "must be at least 1");
        }
        if self.evaluations_per_batch == 0 {
            return bad("evaluations_per_batch", 0.0, "must be at least 1");
        }
        Ok(())
    }
}

/// Why [`certify`] (or [`BoxBound::new`]) refused its input, or gave no certificate.
#[derive(Debug, thiserror::Error)]
pub enum CertifyError {
    /// The time limit passed before any design was evaluated exactly: no incumbent, so no
    /// certificate.
    #[error(
        "the time limit of {} s passed before any design was evaluated exactly: no \
         certificate (a longer time limit gives one)",
        crate::input::number(*.limit_s)
    )]
    TimeLimit {
        /// The limit, s.
        limit_s: f64,
    },
    /// A search setting or model constant is out of range, or outside what the bound covers
    /// (B_min >= 0).
    #[error(transparent)]
    Setting(#[from] InvalidSetting),
    /// An exact evaluation failed.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The speed grid is empty or its arrays do not match.
    #[error(
        "the speed grid has {speeds} speeds on {depths} depths: need a whole number >= 1 of steps"
    )]
    GridShape {
        /// Number of planning depths.
        depths: usize,
        /// Number of speed values.
        speeds: usize,
    },
    /// A speed of the grid is negative or not finite (the bound needs P_rotor to grow with d).
    #[error(
        "speed {} m/s at step {step}, depth index {depth}: must be finite and >= 0",
        crate::input::approx(*.speed_m_s)
    )]
    GridSpeed {
        /// Step k.
        step: usize,
        /// Depth index j.
        depth: usize,
        /// The value.
        speed_m_s: f64,
    },
    /// A bound of the design space is not a positive finite number, or lower >= upper.
    #[error(
        "design variable {var}: lower {}, upper {}, base {}: {reason}",
        crate::input::approx(*.lower),
        crate::input::approx(*.upper),
        crate::input::approx(*.base)
    )]
    Space {
        /// The variable: `d`, `pg` or `nu`.
        var: &'static str,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
        /// Its base (held) value.
        base: f64,
        /// What is wrong.
        reason: &'static str,
    },
    /// The total mass is not positive somewhere in the box, so P/m_t has no bound.
    #[error(
        "the total mass reaches {} kg in the design box: it must stay positive",
        crate::input::approx(*.mass_kg)
    )]
    Mass {
        /// The smallest total mass over the box, kg.
        mass_kg: f64,
    },
    /// A seed design lies outside the box (held variables must equal their base).
    #[error(
        "seed {index}: {var} = {} lies outside the box [{}, {}]",
        crate::input::approx(*.value),
        crate::input::approx(*.lower),
        crate::input::approx(*.upper)
    )]
    SeedOutsideBox {
        /// Position of the seed in the list given.
        index: usize,
        /// The variable: `d`, `pg` or `nu`.
        var: &'static str,
        /// The seed's value.
        value: f64,
        /// The box's lower bound for it.
        lower: f64,
        /// The box's upper bound for it.
        upper: f64,
    },
}

/// What [`certify`] tells its progress hook after the root and after each batch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Progress {
    /// Boxes bounded so far.
    pub boxes: usize,
    /// Boxes in the queue (after an incumbent improves, some may sit below the threshold).
    pub open_boxes: usize,
    /// Best exact P/m_t so far, kW/kg.
    pub best_power_to_weight_kw_per_kg: f64,
    /// Certified upper bound so far, kW/kg.
    pub upper_bound_kw_per_kg: f64,
    /// Wall time so far, s.
    pub wall_s: f64,
}

/// One point of the search's history: after the root and after each batch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CertifyHistoryPoint {
    /// Boxes bounded so far.
    pub boxes: usize,
    /// Certified upper bound, kW/kg.
    pub upper_bound_kw_per_kg: f64,
    /// Best exact P/m_t, kW/kg.
    pub best_power_to_weight_kw_per_kg: f64,
}

/// A leaf of the final partition of the box: dropped, or still open when the search stopped.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LeafBox {
    /// Lower corner (held variables at base).
    pub lower: Design,
    /// Upper corner.
    pub upper: Design,
    /// Its bound U, kW/kg.
    pub upper_bound_kw_per_kg: f64,
    /// Whether its bound is still above incumbent (1 + eps): it would have to be split.
    pub open: bool,
}

/// How many boxes each bound dropped (docs/model.md §8): every dropped leaf is counted once, by
/// the bound that put it at or below the threshold.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct PrunedBy {
    /// The step bound, from the per-step maxima: no DP.
    pub step_bound: usize,
    /// An ancestor's anchor with the increments of the anchored bound: no DP of its own.
    pub anchored_bound: usize,
    /// Its own bounding DP (and the anchored bound on it).
    pub bounding_dp: usize,
    /// Open when bounded, dropped later because the incumbent rose.
    pub incumbent: usize,
}

/// Why the search stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopReason {
    /// Every open box is at or below incumbent (1 + eps).
    Converged,
    /// The next batch would have bounded more than `max_boxes` boxes.
    BoxLimit,
    /// The wall-time limit passed.
    TimeLimit,
}

impl std::fmt::Display for StopReason {
    /// What stopped the search, for sentences: "stopped by the box limit".
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StopReason::Converged => "the tolerance",
            StopReason::BoxLimit => "the box limit",
            StopReason::TimeLimit => "the time limit",
        })
    }
}

/// The result of [`certify`] (docs/cli.md `certify --json`, plus the history and the leaves).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Certificate {
    /// The exact planner of the reported value (serialized `dp` or `mpc`).
    pub objective: PlannerKind,
    /// Its window in steps (K for the DP).
    pub horizon: usize,
    /// The free variables (serialized `d,pg,nu`).
    pub vars: VarSet,
    /// Relative tolerance eps.
    pub tolerance: f64,
    /// Whether the gap closed to eps (every open box at or below incumbent (1 + eps)).
    pub converged: bool,
    /// Why the search stopped.
    pub stopped_by: StopReason,
    /// No design in the box beats this P/m_t, kW/kg (for MPC: see `best_slew_overrides`).
    pub upper_bound_kw_per_kg: f64,
    /// The best design, by the exact planner.
    pub best: ExactPoint,
    /// Slew overrides on the best design's path (docs/model.md §6). The bound covers P_MPC where the
    /// MPC path uses none.
    pub best_slew_overrides: usize,
    /// Whether the slew limit can bind anywhere on this grid; when not, no path uses an
    /// override and the bound covers the MPC objective over the whole box.
    pub slew_limit_may_bind: bool,
    /// (upper_bound - best) / |best| (0 when both are 0, infinite when only best is).
    pub gap: f64,
    /// Boxes bounded, the root included: always odd, since every split bounds two, so at most
    /// `max_boxes` and, stopped by the box limit, one below an even `max_boxes`.
    pub boxes: usize,
    /// The box limit it ran with ([`CertifySettings::max_boxes`]).
    pub max_boxes: usize,
    /// Which bound dropped how many boxes.
    pub pruned_by: PrunedBy,
    /// Bounding DPs run (year-long passes over the grid, as many transitions as an exact DP).
    pub bounding_dps: usize,
    /// Exact planner runs of the search: box centres and the seed designs it was given to
    /// evaluate, those cut short by the time limit included (points already evaluated, such as
    /// `octcd certify`'s seeding results, are not run again).
    pub inner_evaluations: usize,
    /// Wall time, s, from [`CertifySettings::started`] (the command's start: seeding included)
    /// to the end of the search.
    pub wall_s: f64,
    /// Bound and incumbent after the root and after each batch.
    pub history: Vec<CertifyHistoryPoint>,
    /// The final partition's leaves, in the order they became leaves (open ones last, best
    /// first). Not in the JSON (thousands of boxes): `reproduce` draws them.
    #[serde(skip_serializing)]
    pub leaves: Vec<LeafBox>,
}

/// Checks the free variables' bounds and the held values.
fn validate_space(space: &DesignSpace) -> Result<(), CertifyError> {
    for var in super::DesignVar::ALL {
        let (lower, upper, base) = (space.lower[var], space.upper[var], space.base[var]);
        let bad = |reason| Err(CertifyError::Space { var: var.name(), lower, upper, base, reason });
        if !(base.is_finite() && base > 0.0) {
            return bad("the base must be a positive finite number");
        }
        if space.vars.vars().contains(&var) {
            if !(lower.is_finite() && upper.is_finite() && lower > 0.0) {
                return bad("the bounds must be positive finite numbers");
            }
            if lower >= upper {
                return bad("the lower bound must be below the upper");
            }
        }
    }
    Ok(())
}

/// The box of the whole design space: free variables over their bounds, held ones at base.
fn full_box(space: &DesignSpace) -> (Design, Design) {
    let (mut lower, mut upper) = (space.base, space.base);
    for &var in space.vars.vars() {
        (lower[var], upper[var]) = (space.lower[var], space.upper[var]);
    }
    (lower, upper)
}

/// Branch and bound over the design box of `space` (docs/model.md §8): the best design by the exact
/// `planner` and a certified upper bound on P/m_t over the box, to relative tolerance
/// `settings.tolerance` unless a limit stops it first. [`CertifyProblem::new`] then
/// [`CertifyProblem::certify`], with `settings` checked first.
///
/// `seeds` (e.g. the best designs of other optimizers) join the incumbent; they must lie in the
/// box. `progress` is called after the root and after each batch. Runs on rayon's current
/// thread pool; the result is the same on any number of threads (wall times aside, and unless
/// the time limit stops it).
pub fn certify(
    grid: &SpeedGrid,
    constants: &Constants,
    space: &DesignSpace,
    planner: PlannerKind,
    seeds: &[Design],
    settings: &CertifySettings,
    progress: &mut dyn FnMut(&Progress),
) -> Result<Certificate, CertifyError> {
    settings.validate()?;
    CertifyProblem::new(grid, constants, space, planner)?.certify(seeds, settings, progress)
}

/// What the branch and bound searches: the speed grid and constants, the box and its free
/// variables, and the exact planner of the incumbent, checked once by [`CertifyProblem::new`]
/// together with the bound precomputed on the grid.
#[derive(Debug, Clone)]
pub struct CertifyProblem<'a> {
    grid: &'a SpeedGrid,
    constants: &'a Constants,
    space: &'a DesignSpace,
    planner: PlannerKind,
    bounder: BoxBound<'a>,
    /// The whole box: free variables over their bounds, held ones at base.
    full: (Design, Design),
    /// Counts the search's exact evaluations as they happen, for a caller's progress
    /// ([`CertifyProblem::with_counter`]).
    counter: Counter,
}

impl<'a> CertifyProblem<'a> {
    /// Checks the planner (an MPC window of at least one step), the grid and constants (what
    /// [`BoxBound::new`] needs), the box ([`CertifyError::Space`]) and that the total mass stays
    /// positive over it ([`CertifyError::Mass`]), and precomputes the bound.
    pub fn new(
        grid: &'a SpeedGrid,
        constants: &'a Constants,
        space: &'a DesignSpace,
        planner: PlannerKind,
    ) -> Result<CertifyProblem<'a>, CertifyError> {
        if let PlannerKind::Mpc { horizon_steps: 0 } = planner {
            return Err(InvalidSetting {
                table: "planner",
                field: "horizon_steps",
                value: 0.0,
                reason: "must be at least 1",
            }
            .into());
        }
        validate_space(space)?;
        let full = full_box(space);
        let bounder = BoxBound::new(grid, constants, &DesignBox { lower: full.0, upper: full.1 })?;
        let (light_kg, _) = bounder.mass_range_kg(&full.0, &full.1);
        if light_kg.is_nan() || light_kg <= 0.0 {
            return Err(CertifyError::Mass { mass_kg: light_kg });
        }
        let counter = Counter::default();
        Ok(CertifyProblem { grid, constants, space, planner, bounder, full, counter })
    }

    /// This problem with its searches' exact evaluations counted on `counter` as they happen
    /// (a caller's progress shows it); each certificate's `inner_evaluations` still counts its
    /// own search only.
    pub fn with_counter(self, counter: Counter) -> CertifyProblem<'a> {
        CertifyProblem { counter, ..self }
    }

    /// The branch and bound of [`certify`] on this problem.
    pub fn certify(
        &self,
        seeds: &[Design],
        settings: &CertifySettings,
        progress: &mut dyn FnMut(&Progress),
    ) -> Result<Certificate, CertifyError> {
        self.search(seeds, &[], settings, progress)
    }

    /// [`CertifyProblem::certify`] with `seeds` to evaluate and `verified` points already
    /// evaluated exactly by the same planner on the same grid (the seeding runs of `octcd
    /// certify`, which may have used up the time limit).
    pub fn search(
        &self,
        seeds: &[Design],
        verified: &[ExactPoint],
        settings: &CertifySettings,
        progress: &mut dyn FnMut(&Progress),
    ) -> Result<Certificate, CertifyError> {
        let started = settings.started.unwrap_or_else(Instant::now);
        let deadline = Deadline::after(started, settings.time_limit_s);
        settings.validate()?;
        self.check_seeds(seeds.iter().chain(verified.iter().map(|p| &p.design)))?;
        let objective = ExactObjective::new(self.grid, self.constants, self.space, self.planner)
            .with_deadline(deadline)
            .with_counter(self.counter.clone());
        let counted_before = self.counter.get();
        if settings.gradient_seed && seeds.is_empty() && verified.is_empty() {
            self.gradient_seed(&objective);
        }
        let clock = (started, deadline);
        let mut search = Search::start(self, &objective, settings, clock, (seeds, verified))?;
        search.report(progress);
        let stopped_by = loop {
            let cut = search.threshold();
            if search.open.peek().is_none_or(|b| b.bound <= cut) {
                break StopReason::Converged;
            }
            let room = (settings.max_boxes - search.boxes) / 2;
            if room == 0 {
                break StopReason::BoxLimit;
            }
            if search.timed_out || deadline.passed() {
                break StopReason::TimeLimit;
            }
            search.batch(settings.batch_boxes.min(room))?;
            search.report(progress);
        };
        Ok(search.finish(stopped_by, counted_before))
    }

    /// L-BFGS + polish on the soft DP over the box ([`CertifySettings::gradient_seed`]): its
    /// exact evaluations go through `objective`, which keeps the best of them for the search's
    /// incumbent. A failure (a soft DP beyond its range, the deadline) only leaves the search
    /// without this seed.
    fn gradient_seed(&self, objective: &ExactObjective<'_>) {
        let Ok(soft) = SoftSurrogate::new(self.grid, self.constants, SoftSettings::default())
        else {
            return;
        };
        let soft = Mutex::new(soft);
        let surrogate: &Mutex<dyn Surrogate + '_> = &soft;
        let _ = run_smoothed(Method::Lbfgs, objective, surrogate, &OptimizeSettings::default());
    }

    /// Checks that every design of `designs` lies in the box (held variables at base).
    fn check_seeds<'d>(
        &self,
        designs: impl Iterator<Item = &'d Design>,
    ) -> Result<(), CertifyError> {
        let (full_lower, full_upper) = self.full;
        for (index, seed) in designs.enumerate() {
            for var in super::DesignVar::ALL {
                let (lower, upper, value) = (full_lower[var], full_upper[var], seed[var]);
                if !(lower <= value && value <= upper) {
                    return Err(CertifyError::SeedOutsideBox {
                        index,
                        var: var.name(),
                        value,
                        lower,
                        upper,
                    });
                }
            }
        }
        Ok(())
    }
}
