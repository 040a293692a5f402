//! The branch and bound itself (module documentation, "The search"): the open boxes, the
//! incumbent, each batch's splits, bounds and exact evaluations, and the certificate at the end.

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::time::Instant;

use rayon::prelude::*;

use super::bound::BoundWork;
use super::ratio::{Anchor, RatioBound, RatioSearch};
use super::{
    Certificate, CertifyError, CertifyHistoryPoint, CertifyProblem, CertifySettings, LeafBox,
    Progress, PrunedBy, StopReason,
};
use crate::codesign::{DesignVar, ExactObjective, ExactPoint};
use crate::model::Design;
use crate::plan::{Deadline, PlanError};

/// Splits of the (d, Pg) search of one box's bound (ratio.rs): about 1e-5 of the bound left on
/// the box's own rectangle, at a few microseconds.
const RATIO_BUDGET: usize = 64;

/// The (d, Pg) search stops within this fraction of the tolerance of its best value.
const RATIO_TOLERANCE: f64 = 1.0 / 16.0;

/// What share of the increments of the anchored bound the splitting rule takes for slack, for
/// the rotor and the generator (the increments assume every step's best cell: the DP's path
/// gains somewhat less).
const INCREMENT_SLACK: f64 = 0.1;

/// An open box in the best-first queue: ordered by bound, then oldest first.
#[derive(Debug, Clone, Copy)]
pub(super) struct OpenBox {
    pub(super) lower: Design,
    pub(super) upper: Design,
    pub(super) bound: f64,
    id: usize,
    /// The bounding DP this box's bound rests on, if one was run for it or an ancestor.
    anchor: Option<Anchor>,
    /// Whether `anchor` is this box's own (its lower corner and its relaxation): then a bounding
    /// DP of its own would give the same.
    own_anchor: bool,
    /// The (d, Pg) of its bound's best value: where an exact evaluation is most promising.
    promising: (f64, f64),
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

/// Which bound a box's final bound came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stage {
    Step,
    Anchored,
    BoundingDp,
}

/// A child of a split, bounded without a bounding DP of its own.
#[derive(Debug, Clone, Copy)]
struct Child {
    lower: Design,
    upper: Design,
    bound: f64,
    stage: Stage,
    anchor: Option<Anchor>,
    own_anchor: bool,
    promising: (f64, f64),
}

/// One split: the two children and the parent's most promising design.
struct Split {
    children: [Child; 2],
    candidate: Design,
}

/// The state of one branch and bound: the incumbent, the open boxes, the leaves and the
/// history.
pub(super) struct Search<'p, 'o> {
    problem: &'p CertifyProblem<'p>,
    objective: &'o ExactObjective<'p>,
    eps: f64,
    max_boxes: usize,
    evaluations_per_batch: usize,
    started: Instant,
    deadline: Deadline,
    /// The best exact point so far.
    best: ExactPoint,
    /// Whether an exact evaluation was cut short by the deadline (no failure: the search
    /// stops after its batch).
    pub(super) timed_out: bool,
    pub(super) boxes: usize,
    next_id: usize,
    pub(super) open: BinaryHeap<OpenBox>,
    leaves: Vec<LeafBox>,
    /// The largest bound of a dropped box.
    pruned_bound: f64,
    pruned_by: PrunedBy,
    bounding_dps: usize,
    history: Vec<CertifyHistoryPoint>,
}

impl<'p, 'o> Search<'p, 'o> {
    /// The search at its root: the root box's bound (the step bound, then the anchored bound
    /// of its own bounding DP unless the deadline has passed), and the incumbent from the
    /// seeds and the root's most promising design (evaluated in parallel, in this order for
    /// ties), then the points already evaluated. No incumbent at all is
    /// [`CertifyError::TimeLimit`].
    pub(super) fn start(
        problem: &'p CertifyProblem<'p>,
        objective: &'o ExactObjective<'p>,
        settings: &CertifySettings,
        (started, deadline): (Instant, Deadline),
        (seeds, verified): (&[Design], &[ExactPoint]),
    ) -> Result<Search<'p, 'o>, CertifyError> {
        let (lower, upper) = problem.full;
        let mut work = BoundWork::default();
        let bounder = &problem.bounder;
        bounder.step_maxima(&lower, &upper, &mut work);
        let search = RatioSearch {
            cut: f64::NEG_INFINITY,
            tolerance: RATIO_TOLERANCE * settings.tolerance,
            budget: RATIO_BUDGET,
            step: true,
        };
        let step =
            search.bound(&bounder.constants, &lower, &upper, None, &work.maxima, &work.table);
        let mut root = OpenBox {
            lower,
            upper,
            bound: step.bound,
            id: 0,
            anchor: None,
            own_anchor: false,
            promising: step.best,
        };
        let mut bounding_dps = 0;
        if let Ok(anchor) = bounder.anchor_until(&lower, &upper, deadline, &mut work) {
            bounding_dps += 1;
            let anchored = search.bound(
                &bounder.constants,
                &lower,
                &upper,
                Some(&anchor),
                &work.maxima,
                &work.table,
            );
            if anchored.bound < root.bound {
                (root.bound, root.promising) = (anchored.bound, anchored.best);
            }
            (root.anchor, root.own_anchor) = (Some(anchor), true);
        }
        let mut candidates = seeds.to_vec();
        candidates.push(problem.candidate(&root));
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
        // The objective keeps the best of everything it evaluated, the gradient seed's runs
        // included.
        if let Some(point) = objective.best_point() {
            best = Some(better(best, point));
        }
        let best = best.ok_or(CertifyError::TimeLimit { limit_s: settings.time_limit_s })?;
        let mut search = Search {
            problem,
            objective,
            eps: settings.tolerance,
            max_boxes: settings.max_boxes,
            evaluations_per_batch: settings.evaluations_per_batch,
            started,
            deadline,
            best,
            timed_out,
            boxes: 1,
            next_id: 1,
            open: BinaryHeap::new(),
            leaves: Vec::new(),
            pruned_bound: f64::NEG_INFINITY,
            pruned_by: PrunedBy::default(),
            bounding_dps,
            history: Vec::new(),
        };
        let stage = if root.own_anchor { Stage::BoundingDp } else { Stage::Step };
        search.place(root, stage);
        Ok(search)
    }

    /// A box is dropped when its bound is at most this: incumbent (1 + eps).
    pub(super) fn threshold(&self) -> f64 {
        let p = self.best.power_to_weight_kw_per_kg;
        p + self.eps * p.abs()
    }

    /// The certified bound so far: the largest bound of any leaf, open or dropped, and at least
    /// the incumbent.
    fn upper_bound(&self) -> f64 {
        let top = self.open.peek().map_or(f64::NEG_INFINITY, |b| b.bound);
        top.max(self.pruned_bound).max(self.best.power_to_weight_kw_per_kg)
    }

    /// The (d, Pg) search of a box's bound, stopping once the box is sure to be dropped.
    fn ratio_search(&self, cut: f64) -> RatioSearch {
        RatioSearch { cut, tolerance: RATIO_TOLERANCE * self.eps, budget: RATIO_BUDGET, step: true }
    }

    /// Puts a bounded box among the leaves, dropped, if its bound is at or below the threshold,
    /// else into the queue.
    fn place(&mut self, b: OpenBox, stage: Stage) {
        if b.bound <= self.threshold() {
            self.pruned_bound = self.pruned_bound.max(b.bound);
            match stage {
                Stage::Step => self.pruned_by.step_bound += 1,
                Stage::Anchored => self.pruned_by.anchored_bound += 1,
                Stage::BoundingDp => self.pruned_by.bounding_dp += 1,
            }
            self.leaves.push(LeafBox {
                lower: b.lower,
                upper: b.upper,
                upper_bound_kw_per_kg: b.bound,
                open: false,
            });
        } else {
            self.open.push(b);
        }
    }

    /// One batch: pops up to `parents` open boxes above the threshold; splits each and bounds
    /// its children by the bounds that need no bounding DP (in parallel); then runs, in
    /// parallel, a bounding DP for each child those left above the threshold and the exact
    /// evaluations of the first `evaluations_per_batch` parents' most promising designs; then
    /// merges in a fixed order.
    pub(super) fn batch(&mut self, parents: usize) -> Result<(), CertifyError> {
        let cut = self.threshold();
        let mut popped = Vec::with_capacity(parents);
        while popped.len() < parents {
            let Some(top) = self.open.pop() else { break };
            if top.bound > cut {
                popped.push(top);
            } else {
                // Dropped since it was bounded: the incumbent rose past it, and past every box
                // still in the queue.
                self.drop_stale(top);
            }
        }
        let splits: Vec<Split> = popped
            .par_iter()
            .map_init(<(BoundWork, BoundWork)>::default, |(work, face), parent| {
                self.split(parent, cut, work, face)
            })
            .collect();

        // The second round: bounding DPs and exact evaluations, as one list of tasks.
        enum Task {
            Dp(usize),
            Exact(Design),
        }
        enum Done {
            Dp(Option<(Anchor, RatioBound)>),
            Exact(Result<ExactPoint, PlanError>),
        }
        let children: Vec<Child> = splits.iter().flat_map(|s| s.children).collect();
        let mut tasks: Vec<Task> = splits
            .iter()
            .take(self.evaluations_per_batch)
            .map(|s| Task::Exact(s.candidate))
            .collect();
        tasks.extend(
            children
                .iter()
                .enumerate()
                .filter(|(_, c)| c.bound > cut && !c.own_anchor)
                .map(|(i, _)| Task::Dp(i)),
        );
        let (bounder, objective, deadline) = (&self.problem.bounder, self.objective, self.deadline);
        let search = self.ratio_search(cut);
        let done: Vec<Done> = tasks
            .par_iter()
            .map_init(BoundWork::default, |work, task| match task {
                Task::Exact(x) => Done::Exact(objective.point(x)),
                Task::Dp(i) => {
                    let c = &children[*i];
                    // Past the deadline the child keeps the bound it has.
                    Done::Dp(bounder.anchor_until(&c.lower, &c.upper, deadline, work).ok().map(
                        |anchor| {
                            bounder.step_maxima(&c.lower, &c.upper, work);
                            let bound = search.bound(
                                &bounder.constants,
                                &c.lower,
                                &c.upper,
                                Some(&anchor),
                                &work.maxima,
                                &work.table,
                            );
                            (anchor, bound)
                        },
                    ))
                }
            })
            .collect();
        self.boxes += children.len();
        let mut children = children;
        for (task, result) in tasks.iter().zip(done) {
            match (task, result) {
                (Task::Exact(_), Done::Exact(result)) => {
                    if let Some(point) = unless_timed_out(result, &mut self.timed_out)? {
                        self.best = better(Some(self.best), point);
                    }
                }
                (Task::Dp(i), Done::Dp(Some((anchor, found)))) => {
                    self.bounding_dps += 1;
                    let c = &mut children[*i];
                    (c.anchor, c.own_anchor) = (Some(anchor), true);
                    if found.bound < c.bound {
                        (c.bound, c.promising, c.stage) =
                            (found.bound, found.best, Stage::BoundingDp);
                    }
                }
                (Task::Dp(_), Done::Dp(None)) => self.timed_out = true,
                _ => unreachable!("each task has its own kind of result"),
            }
        }
        for c in children {
            let b = OpenBox {
                lower: c.lower,
                upper: c.upper,
                bound: c.bound,
                id: self.next_id,
                anchor: c.anchor,
                own_anchor: c.own_anchor,
                promising: c.promising,
            };
            self.next_id += 1;
            self.place(b, c.stage);
        }
        Ok(())
    }

    /// A box taken from the queue that the incumbent has since overtaken.
    fn drop_stale(&mut self, b: OpenBox) {
        self.pruned_by.incumbent += 1;
        self.pruned_bound = self.pruned_bound.max(b.bound);
        self.leaves.push(LeafBox {
            lower: b.lower,
            upper: b.upper,
            upper_bound_kw_per_kg: b.bound,
            open: false,
        });
    }

    /// Splits `parent` in two at the midpoint of the side where its bound has most slack
    /// ([`CertifyProblem::split_axis`]) and bounds both halves by the step bound and the
    /// anchored bound of the parent's anchor (each no higher than the parent's bound).
    /// `work` and `face` are scratch.
    fn split(
        &self,
        parent: &OpenBox,
        cut: f64,
        work: &mut BoundWork,
        face: &mut BoundWork,
    ) -> Split {
        let problem = self.problem;
        let bounder = &problem.bounder;
        bounder.step_maxima(&parent.lower, &parent.upper, work);
        let axis = problem.split_axis(parent, self.eps, work, face);
        let mid = 0.5 * (parent.lower[axis] + parent.upper[axis]);
        let (mut left_upper, mut right_lower) = (parent.upper, parent.lower);
        left_upper[axis] = mid;
        right_lower[axis] = mid;
        let keeps_relaxation =
            matches!(axis, DesignVar::RotorDiameter | DesignVar::GeneratorRating);
        let halves = [(parent.lower, left_upper), (right_lower, parent.upper)];
        let search = self.ratio_search(cut);
        let children = halves.map(|(lower, upper)| {
            if !keeps_relaxation {
                bounder.step_maxima(&lower, &upper, work);
            }
            // The parent's bound covers the child: a child's bound is never above it.
            let mut child = Child {
                lower,
                upper,
                bound: parent.bound,
                stage: Stage::Step,
                anchor: parent.anchor,
                // The lower half of a (d, Pg) split has the parent's corner and relaxation.
                own_anchor: parent.own_anchor && keeps_relaxation && lower == parent.lower,
                promising: parent.promising,
            };
            let step =
                search.bound(&bounder.constants, &lower, &upper, None, &work.maxima, &work.table);
            if step.bound < child.bound {
                (child.bound, child.promising) = (step.bound, step.best);
            }
            if child.bound > cut
                && let Some(anchor) = &parent.anchor
            {
                let anchored = search.bound(
                    &bounder.constants,
                    &lower,
                    &upper,
                    Some(anchor),
                    &work.maxima,
                    &work.table,
                );
                if anchored.bound < child.bound {
                    (child.bound, child.promising, child.stage) =
                        (anchored.bound, anchored.best, Stage::Anchored);
                }
            }
            child
        });
        Split { children, candidate: problem.candidate(parent) }
    }

    /// Records the bound and the incumbent in the history and tells `progress`.
    pub(super) fn report(&mut self, progress: &mut dyn FnMut(&Progress)) {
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
    pub(super) fn finish(self, stopped_by: StopReason, counted_before: usize) -> Certificate {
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
            mut pruned_by,
            bounding_dps,
            history,
            ..
        } = self;
        for b in open.into_sorted_vec().into_iter().rev() {
            let still_open = b.bound > cut;
            pruned_by.incumbent += usize::from(!still_open);
            leaves.push(LeafBox {
                lower: b.lower,
                upper: b.upper,
                upper_bound_kw_per_kg: b.bound,
                open: still_open,
            });
        }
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
            pruned_by,
            bounding_dps,
            inner_evaluations: objective.counter.get() - counted_before,
            wall_s: started.elapsed().as_secs_f64(),
            history,
            leaves,
        }
    }
}

impl CertifyProblem<'_> {
    /// The free variable along which `b`'s bound has most slack, by an estimate of what each
    /// side costs the bound (the first of equals, widest in normalized coordinates on a tie):
    ///
    /// - the rotor and the generator enter the bound through (d, Pg) search and the anchored
    ///   bound's increments, exact for every step's best cell: their slack is
    ///   [`INCREMENT_SLACK`] of the increment across the box, relative to the bound's power;
    /// - the tank and the cable widen the relaxation and lighten the mass at once: their slack
    ///   is the smaller of the fall of the step bound's power from the box to its lower face
    ///   along the side, and the relative mass across the side.
    ///
    /// When no estimate reaches 1% of the tolerance `eps`, the widest side in normalized
    /// coordinates, so that every side is split in the end. `work` holds the box's step maxima;
    /// `face` is scratch.
    fn split_axis(
        &self,
        b: &OpenBox,
        eps: f64,
        work: &BoundWork,
        face: &mut BoundWork,
    ) -> DesignVar {
        let free = self.space.vars.vars();
        let widths = self.space.upper.0 - self.space.lower.0;
        let (lower, upper) = (&b.lower, &b.upper);
        let c = &self.bounder.constants;
        let steps = work.maxima.len().max(1) as f64;
        let (d_lo, d_hi) = (lower.rotor_diameter_m(), upper.rotor_diameter_m());
        let (pg_lo, pg_hi) = (lower.generator_rating_kw(), upper.generator_rating_kw());
        let table = &work.table;
        let full_kw = d_hi * d_hi * table.upper(pg_hi / (d_hi * d_hi)) / steps;
        let light_kg = c.mass(lower).total_kg;
        let mut slack = [0.0; crate::model::DESIGN_DIM];
        for &var in free {
            slack[var.index()] = match var {
                DesignVar::RotorDiameter => {
                    let g = table.upper(pg_hi / (d_hi * d_hi));
                    INCREMENT_SLACK * (d_hi * d_hi - d_lo * d_lo) * g / steps / full_kw
                }
                DesignVar::GeneratorRating => {
                    let d2 = d_lo * d_lo;
                    let added = d2 * (table.upper(pg_hi / d2) - table.upper(pg_lo / d2)).max(0.0);
                    INCREMENT_SLACK * added / steps / full_kw
                }
                _ => {
                    let mut face_upper = *upper;
                    face_upper[var] = lower[var];
                    self.bounder.step_maxima(lower, &face_upper, face);
                    let face_kw = d_hi * d_hi * face.table.upper(pg_hi / (d_hi * d_hi)) / steps;
                    let fall = ((full_kw - face_kw) / full_kw).max(0.0);
                    let heavier =
                        (c.mass(&lower.with(var, upper[var])).total_kg - light_kg) / light_kg;
                    fall.min(heavier)
                }
            };
        }
        let normalized = |var: DesignVar| (upper[var] - lower[var]) / widths[var.index()];
        let largest = free.iter().map(|v| slack[v.index()]).fold(0.0, f64::max);
        let negligible = largest.is_nan() || largest < 0.01 * eps;
        let score = |var: DesignVar| match negligible {
            true => (normalized(var), 0.0),
            false => (slack[var.index()], normalized(var)),
        };
        free.iter()
            .copied()
            .fold(None, |best: Option<DesignVar>, var| match best {
                Some(b) if score(var).partial_cmp(&score(b)) != Some(Ordering::Greater) => Some(b),
                _ => Some(var),
            })
            .unwrap_or(DesignVar::RotorDiameter)
    }

    /// The design of box `b` to evaluate exactly: the rotor and generator of its bound's best
    /// value, the other variables at the box's centre.
    pub(super) fn candidate(&self, b: &OpenBox) -> Design {
        let (d, pg) = b.promising;
        Design((b.lower.0 + b.upper.0) * 0.5)
            .with(DesignVar::RotorDiameter, d)
            .with(DesignVar::GeneratorRating, pg)
    }
}

/// The better of the incumbent and `point` by P/m_t (the incumbent on a tie).
pub(super) fn better(incumbent: Option<ExactPoint>, point: ExactPoint) -> ExactPoint {
    match incumbent {
        Some(best) if best.power_to_weight_kw_per_kg >= point.power_to_weight_kw_per_kg => best,
        _ => point,
    }
}

/// The point of an exact evaluation; `None`, and `timed_out` set, if the deadline cut it short.
pub(super) fn unless_timed_out(
    result: Result<ExactPoint, PlanError>,
    timed_out: &mut bool,
) -> Result<Option<ExactPoint>, PlanError> {
    match result {
        Ok(point) => Ok(Some(point)),
        Err(PlanError::DeadlinePassed(_)) => {
            *timed_out = true;
            Ok(None)
        }
        Err(e) => Err(e),
    }
}
