//! A certified global optimum of the co-design problem by branch and bound (docs/model.md §8, "Certified
//! global optimum"): the best design found, and an upper bound that no design of the box beats.
//!
//! # The box bound
//!
//! For a box X = [lo, hi] of designs (held variables at base, lo = hi there), the *bounding DP*
//! runs over the same cells and moves as the exact DP with three relaxations:
//!
//! - a cell is *possibly feasible* in X when some nu in [nu_lo, nu_hi] makes it feasible
//!   (docs/model.md §5: B_min nu/nu_b <= B_kj <= B_max nu/nu_b). With B_min >= 0 the cell's feasible
//!   ratios r = nu/nu_b form the interval [B_kj/B_max, B_kj/B_min] (unbounded above when
//!   B_min = 0, empty when B_kj < 0), and it meets the box exactly when
//!   B_min r_lo <= B_kj <= B_max r_hi: the lower bound is widest at nu_lo, the upper at nu_hi;
//! - a step is *possibly out of envelope* when some nu in the box leaves it with no feasible
//!   cell: when the union of its cells' intervals does not cover [r_lo, r_hi]. The union is
//!   merged once per grid, so the test is exact (each interval is shrunk by a relative 1e-12
//!   so that rounding can only make a step look out of envelope, never hide it);
//! - at step k every cell may be occupied if the step is possibly out of envelope, else only
//!   the possibly feasible cells; a cell earns min(P_rotor(d_hi, v_kj), Pg_hi) if possibly
//!   feasible, else 0; every move is allowed (no slew limit) and costs P_HD + P_CD (docs/model.md §6).
//!
//! Its optimal mean P_net, U_P(X), is at least P_DP(x) for every x in X: a path the exact DP
//! may take at x is allowed in the bounding DP (a cell feasible at x is possibly feasible; a
//! step out of envelope at x is possibly out of envelope, where every cell is open; the slew
//! rule only removes moves) and earns at least as much there (P_rotor grows with d and the cap
//! with Pg; out of envelope the exact DP earns 0; move costs do not depend on the design). Then
//! U(X) = U_P(X) / min_X m_t bounds P_DP/m_t over X (divided by max_X m_t when U_P < 0). The
//! mass is separable and monotone in each variable, so its extremes sit at corners of X (m_t
//! grows in every variable, so they are m_t(lo) and m_t(hi) for the paper's constants).
//!
//! Shrinking X shrinks every set above and every earning, so a child's bound never exceeds its
//! parent's. For the MPC objective the same U bounds P_MPC/m_t wherever the MPC path used no
//! slew override (then DP >= MPC, docs/model.md §7); [`Certificate::best_slew_overrides`] and
//! [`Certificate::slew_limit_may_bind`] say where that holds.
//!
//! # The search
//!
//! Best first, in batches: the incumbent is the best exact P/m_t seen (box centres, by the
//! configured exact planner, and any seed designs); the open box of largest bound is split in
//! two along its widest side in normalized coordinates (u = (x - lower) / (upper - lower) of the
//! [`DesignSpace`]); a box with U(X) <= incumbent (1 + eps) is dropped. The search stops when
//! every open box is at or below that threshold, or at a limit on boxes or wall time. Each batch
//! pops up to [`CertifySettings::batch_boxes`] boxes, bounds their children and evaluates
//! their centres in parallel (rayon), then merges in a fixed order: the result does not depend
//! on the number of threads. The reported upper bound is the largest U over all leaves (pruned
//! or open) and at least the incumbent, so a search stopped by a limit still reports a valid
//! bound and the gap it reached.
//!
//! The bound holds up to the rounding of the sums over K steps (relative 1e-13 or so), far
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

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::collections::binary_heap::PeekMut;
use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

pub use bound::{BoundWork, BoxBound};

use super::{Counter, DesignSpace, ExactObjective, ExactPoint, VarSet};
use crate::cells::SpeedGrid;
use crate::model::{Constants, Design, DesignBox, DesignVar, InvalidSetting};
use crate::plan::{Deadline, PlanError, PlannerKind};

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
}

impl Default for CertifySettings {
    fn default() -> Self {
        CertifySettings {
            tolerance: 1e-3,
            max_boxes: 1_000_000,
            time_limit_s: 600.0,
            started: None,
            batch_boxes: 8,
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
        Ok(())
    }
}

/// Why [`certify`] (or [`BoxBound::new`]) refused its input, or gave no certificate.
#[derive(Debug, thiserror::Error)]
pub enum CertifyError {
    /// The time limit passed before any design was evaluated exactly: no incumbent, so no
    /// certificate.
    #[error(
        "the time limit of {limit_s} s passed before any design was evaluated exactly: no \
         certificate (a longer time limit gives one)"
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
    #[error("speed {speed_m_s} m/s at step {step}, depth index {depth}: must be finite and >= 0")]
    GridSpeed {
        /// Step k.
        step: usize,
        /// Depth index j.
        depth: usize,
        /// The value.
        speed_m_s: f64,
    },
    /// A bound of the design space is not a positive finite number, or lower >= upper.
    #[error("design variable {var}: lower {lower}, upper {upper}, base {base}: {reason}")]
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
    #[error("the total mass reaches {mass_kg} kg in the design box: it must stay positive")]
    Mass {
        /// The smallest total mass over the box, kg.
        mass_kg: f64,
    },
    /// A seed design lies outside the box (held variables must equal their base).
    #[error("seed {index}: {var} = {value} lies outside the box [{lower}, {upper}]")]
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

/// An open box in the best-first queue: ordered by bound, then oldest first.
struct OpenBox {
    lower: Design,
    upper: Design,
    bound: f64,
    id: usize,
}

impl PartialEq for OpenBox {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for OpenBox {}
impl PartialOrd for OpenBox {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for OpenBox {
    fn cmp(&self, other: &Self) -> Ordering {
        self.bound.total_cmp(&other.bound).then_with(|| other.id.cmp(&self.id))
    }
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
        let mut search = Search::start(self, &objective, settings, started, (seeds, verified))?;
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

    /// The free variable along which `(lower, upper)` is widest in normalized coordinates (the
    /// first of equals).
    fn widest_axis(&self, lower: &Design, upper: &Design) -> DesignVar {
        let free = self.space.vars.vars();
        let widths = self.space.upper.0 - self.space.lower.0;
        free.iter()
            .copied()
            .fold((free[0], f64::NEG_INFINITY), |(arg, w), var| {
                let wi = (upper[var] - lower[var]) / widths[var.index()];
                if wi > w { (var, wi) } else { (arg, w) }
            })
            .0
    }
}

/// The centre of the box `(lower, upper)`.
fn centre(lower: &Design, upper: &Design) -> Design {
    Design((lower.0 + upper.0) * 0.5)
}

/// The state of one branch and bound: the incumbent, the open boxes, the leaves and the
/// history.
struct Search<'p, 'o> {
    problem: &'p CertifyProblem<'p>,
    objective: &'o ExactObjective<'p>,
    eps: f64,
    max_boxes: usize,
    started: Instant,
    /// The best exact point so far.
    best: ExactPoint,
    /// Whether an exact evaluation was cut short by the deadline (no failure: the search
    /// stops after its batch).
    timed_out: bool,
    boxes: usize,
    next_id: usize,
    open: BinaryHeap<OpenBox>,
    leaves: Vec<LeafBox>,
    /// The largest bound of a dropped box.
    pruned_bound: f64,
    history: Vec<CertifyHistoryPoint>,
}

impl<'p, 'o> Search<'p, 'o> {
    /// The search at its root: the root box's bound, and the incumbent from its centre and the
    /// seeds (evaluated in parallel, in this order for ties), then the points already
    /// evaluated. No incumbent at all is [`CertifyError::TimeLimit`].
    fn start(
        problem: &'p CertifyProblem<'p>,
        objective: &'o ExactObjective<'p>,
        settings: &CertifySettings,
        started: Instant,
        (seeds, verified): (&[Design], &[ExactPoint]),
    ) -> Result<Search<'p, 'o>, CertifyError> {
        let (lower, upper) = problem.full;
        let root_bound =
            problem.bounder.power_to_weight_bound(&lower, &upper, &mut BoundWork::default());
        let mut candidates = vec![centre(&lower, &upper)];
        candidates.extend_from_slice(seeds);
        let evaluated: Vec<Result<ExactPoint, PlanError>> =
            candidates.par_iter().map(|x| objective.point(x)).collect();
        let mut timed_out = false;
        let mut best: Option<ExactPoint> = None;
        for result in evaluated {
            if let Some(point) = unless_timed_out(result, &mut timed_out)? {
                best = Some(better(best, point));
            }
        }
        for &point in verified {
            best = Some(better(best, point));
        }
        let best = best.ok_or(CertifyError::TimeLimit { limit_s: settings.time_limit_s })?;
        let mut open = BinaryHeap::new();
        open.push(OpenBox { lower, upper, bound: root_bound, id: 0 });
        Ok(Search {
            problem,
            objective,
            eps: settings.tolerance,
            max_boxes: settings.max_boxes,
            started,
            best,
            timed_out,
            boxes: 1,
            next_id: 1,
            open,
            leaves: Vec::new(),
            pruned_bound: f64::NEG_INFINITY,
            history: Vec::new(),
        })
    }

    /// A box is dropped when its bound is at most this: incumbent (1 + eps).
    fn threshold(&self) -> f64 {
        let p = self.best.power_to_weight_kw_per_kg;
        p + self.eps * p.abs()
    }

    /// The certified bound so far: the largest bound of any leaf, open or dropped, and at least
    /// the incumbent.
    fn upper_bound(&self) -> f64 {
        let top = self.open.peek().map_or(f64::NEG_INFINITY, |b| b.bound);
        top.max(self.pruned_bound).max(self.best.power_to_weight_kw_per_kg)
    }

    /// One batch: splits up to `parents` open boxes above the threshold, bounds the children and
    /// evaluates their centres in parallel, then merges in a fixed order.
    fn batch(&mut self, parents: usize) -> Result<(), CertifyError> {
        let children = self.split(parents);
        // Each child's bound always completes; a centre cut short by the deadline only
        // leaves the incumbent as it was, and ends the search after this batch.
        let (bounder, objective) = (&self.problem.bounder, self.objective);
        let results: Vec<(f64, Result<ExactPoint, PlanError>)> = children
            .par_iter()
            .map_init(BoundWork::default, |work, (lower, upper)| {
                let bound = bounder.power_to_weight_bound(lower, upper, work);
                (bound, objective.point(&centre(lower, upper)))
            })
            .collect();
        self.boxes += children.len();
        let mut bounds = Vec::with_capacity(results.len());
        for (bound, result) in results {
            if let Some(point) = unless_timed_out(result, &mut self.timed_out)? {
                self.best = better(Some(self.best), point);
            }
            bounds.push(bound);
        }
        let cut = self.threshold();
        for ((lower, upper), bound) in children.into_iter().zip(bounds) {
            if bound <= cut {
                self.pruned_bound = self.pruned_bound.max(bound);
                self.leaves.push(LeafBox {
                    lower,
                    upper,
                    upper_bound_kw_per_kg: bound,
                    open: false,
                });
            } else {
                self.open.push(OpenBox { lower, upper, bound, id: self.next_id });
            }
            self.next_id += 1;
        }
        Ok(())
    }

    /// Pops up to `parents` open boxes above the threshold and splits each in two at the
    /// midpoint of its widest side.
    fn split(&mut self, parents: usize) -> Vec<(Design, Design)> {
        let cut = self.threshold();
        let mut children = Vec::with_capacity(2 * parents);
        while children.len() < 2 * parents {
            let parent = match self.open.peek_mut() {
                Some(top) if top.bound > cut => PeekMut::pop(top),
                _ => break,
            };
            let axis = self.problem.widest_axis(&parent.lower, &parent.upper);
            let mid = 0.5 * (parent.lower[axis] + parent.upper[axis]);
            let (mut left_upper, mut right_lower) = (parent.upper, parent.lower);
            left_upper[axis] = mid;
            right_lower[axis] = mid;
            children.push((parent.lower, left_upper));
            children.push((right_lower, parent.upper));
        }
        children
    }

    /// Records the bound and the incumbent in the history and tells `progress`.
    fn report(&mut self, progress: &mut dyn FnMut(&Progress)) {
        let point = CertifyHistoryPoint {
            boxes: self.boxes,
            upper_bound_kw_per_kg: self.upper_bound(),
            best_power_to_weight_kw_per_kg: self.best.power_to_weight_kw_per_kg,
        };
        self.history.push(point);
        progress(&Progress {
            boxes: self.boxes,
            open_boxes: self.open.len(),
            best_power_to_weight_kw_per_kg: point.best_power_to_weight_kw_per_kg,
            upper_bound_kw_per_kg: point.upper_bound_kw_per_kg,
            wall_s: self.started.elapsed().as_secs_f64(),
        });
    }

    /// The certificate of a search stopped by `stopped_by`, whose counter stood at
    /// `counted_before` when it started: the open boxes join the leaves, best first.
    fn finish(self, stopped_by: StopReason, counted_before: usize) -> Certificate {
        let upper_bound_kw_per_kg = self.upper_bound();
        let cut = self.threshold();
        let Search {
            problem,
            objective,
            eps,
            max_boxes,
            started,
            best,
            boxes,
            open,
            mut leaves,
            history,
            ..
        } = self;
        leaves.extend(open.into_sorted_vec().into_iter().rev().map(|b| LeafBox {
            lower: b.lower,
            upper: b.upper,
            upper_bound_kw_per_kg: b.bound,
            open: b.bound > cut,
        }));
        let p = best.power_to_weight_kw_per_kg;
        let excess = upper_bound_kw_per_kg - p;
        let gap = if excess == 0.0 { 0.0 } else { excess / p.abs() };
        Certificate {
            objective: problem.planner,
            horizon: problem.planner.horizon(problem.bounder.steps),
            vars: problem.space.vars.clone(),
            tolerance: eps,
            converged: stopped_by == StopReason::Converged,
            stopped_by,
            upper_bound_kw_per_kg,
            best,
            best_slew_overrides: best.slew_overrides,
            slew_limit_may_bind: problem.bounder.slew_limit_may_bind(),
            gap,
            boxes,
            max_boxes,
            inner_evaluations: objective.counter.get() - counted_before,
            wall_s: started.elapsed().as_secs_f64(),
            history,
            leaves,
        }
    }
}

/// The better of the incumbent and `point` by P/m_t (the incumbent on a tie).
fn better(incumbent: Option<ExactPoint>, point: ExactPoint) -> ExactPoint {
    match incumbent {
        Some(best) if best.power_to_weight_kw_per_kg >= point.power_to_weight_kw_per_kg => best,
        _ => point,
    }
}

/// The point of an exact evaluation; `None`, and `timed_out` set, if the deadline cut it short.
fn unless_timed_out(
    result: Result<ExactPoint, PlanError>,
    timed_out: &mut bool,
) -> Result<Option<ExactPoint>, PlanError> {
    match result {
        Ok(point) => Ok(Some(point)),
        Err(e) if e.is_deadline_passed() => {
            *timed_out = true;
            Ok(None)
        }
        Err(e) => Err(e),
    }
}
