//! [`RelaxedPlanner`]: the relaxation behind the crate's one inner-loop interface
//! ([`Planner`](crate::plan::Planner)), rounded to the grid.

use super::{RelaxError, RelaxMode, RelaxSettings, RelaxSolution, RelaxStatus, Relaxation};
use crate::cells::Cells;
use crate::dp::{DpPlanner, evaluate};
use crate::model::{Constants, Design, DesignVector};

/// The relaxation as a [`Planner`](crate::plan::Planner): solves the LP or the smoothed program
/// at its design and returns the rounded path ([`RelaxSolution::rounded_path`]).
///
/// When the solver stops without a solution (or the cells were not built from this planner's
/// design) `plan` returns the error; [`RelaxedPlanner::last`] keeps the last outcome and
/// [`RelaxedPlanner::try_plan`] also returns the solution (bound, gradient, status).
/// [`RelaxedPlanner::plan_with_summary`] is what `octcd plan --planner relaxed` reports: both
/// programs, the exact DP value and the two solves, in one call.
///
/// ```
/// use octcd::{cells::{Cells, SpeedGrid}, field::CurrentField, model::Constants};
/// use octcd::relax::{RelaxMode, RelaxSettings, RelaxStatus, RelaxedPlanner};
///
/// let constants = Constants::default();
/// let grid = SpeedGrid::new(&CurrentField::embedded_default(), &constants, 9).unwrap();
/// let design = constants.base_design();
/// let cells = Cells::new(&grid, &constants, &design);
/// let mut planner =
///     RelaxedPlanner::new(constants, design, RelaxSettings::default(), RelaxMode::Smoothed);
/// let (path, summary) = planner.plan_with_summary(&cells).unwrap();
/// assert_eq!(path.len(), grid.steps());
/// assert!(summary.bound_kw >= summary.exact_dp_kw - 1e-4, "the LP bounds the DP");
/// let d_kw_per_m = summary.gradient_kw[octcd::model::DesignVar::RotorDiameter.index()];
/// assert!(d_kw_per_m > 0.0);
/// assert_eq!(summary.iterations(), summary.bound_solve.iterations + summary.smoothed_solve.iterations);
/// assert!(matches!(summary.status(), RelaxStatus::Solved | RelaxStatus::AlmostSolved));
/// ```
#[derive(Debug)]
pub struct RelaxedPlanner {
    constants: Constants,
    design: Design,
    settings: RelaxSettings,
    mode: RelaxMode,
    relaxation: Option<Relaxation>,
    last: Option<Result<RelaxSolution, RelaxError>>,
}

impl RelaxedPlanner {
    /// A planner for `design`; the relaxation is built on the first grid it sees and reused
    /// while the grid stays the same.
    pub fn new(
        constants: Constants,
        design: Design,
        settings: RelaxSettings,
        mode: RelaxMode,
    ) -> RelaxedPlanner {
        RelaxedPlanner { constants, design, settings, mode, relaxation: None, last: None }
    }

    /// Sets the design for the next plans (the structure is kept).
    pub fn set_design(&mut self, design: Design) {
        self.design = design;
    }

    /// The outcome of the last solve.
    pub fn last(&self) -> Option<&Result<RelaxSolution, RelaxError>> {
        self.last.as_ref()
    }

    /// Solves the relaxation for `cells` (which must be built from this planner's design) and
    /// returns the rounded path with the solution.
    pub fn try_plan(
        &mut self,
        cells: &Cells<'_>,
    ) -> Result<(Vec<usize>, RelaxSolution), RelaxError> {
        let (design, mode) = (self.design, self.mode);
        let solution = self.relaxation_for(cells)?.solve(&design, mode)?;
        Ok((solution.rounded_path(cells), solution))
    }

    /// What [`Planner::plan`](crate::plan::Planner::plan) does: [`RelaxedPlanner::try_plan`],
    /// its outcome kept for [`RelaxedPlanner::last`].
    pub(crate) fn plan_keeping_last(
        &mut self,
        cells: &Cells<'_>,
    ) -> Result<Vec<usize>, RelaxError> {
        let outcome = self.try_plan(cells);
        let path = outcome.as_ref().map(|(path, _)| path.clone()).map_err(Clone::clone);
        self.last = Some(outcome.map(|(_, solution)| solution));
        path
    }

    /// The relaxation of `cells`' grid (built on a new grid), once `cells` is checked to be of
    /// this planner's design and within [`MAX_CELLS`](super::MAX_CELLS).
    fn relaxation_for(&mut self, cells: &Cells<'_>) -> Result<&mut Relaxation, RelaxError> {
        // Before the planner's own copy of the cells, as Relaxation::new checks before its
        // structure.
        super::solve::check_size(cells.steps, cells.depth_count())?;
        let own = Cells::new(cells.grid, &self.constants, &self.design);
        if own.allowed != cells.allowed || own.p_oct_kw != cells.p_oct_kw {
            return Err(RelaxError::CellsMismatch);
        }
        if !self.relaxation.as_ref().is_some_and(|r| *r.grid() == *cells.grid) {
            self.relaxation = Some(Relaxation::new(cells.grid, &self.constants, &self.settings)?);
        }
        Ok(self.relaxation.as_mut().expect("built above for this grid"))
    }

    /// Everything `plan --planner relaxed` reports, in one call: the LP bound and the smoothed
    /// relaxation at this planner's design (both solved on the same structure), the smoothed
    /// value's gradient, the exact DP value on `cells`, and both solves' status, iterations and
    /// times. The path is the planner's mode rounded to the grid, the same path
    /// [`Planner::plan`](crate::plan::Planner::plan) gives (`RelaxMode::Smoothed` for the CLI's
    /// relaxed planner).
    ///
    /// `cells` must be built from this planner's design ([`RelaxError::CellsMismatch`]
    /// otherwise); a solve that stops without an answer is [`RelaxError::NotSolved`]. The
    /// outcome of the mode's solve is kept for [`RelaxedPlanner::last`].
    pub fn plan_with_summary(
        &mut self,
        cells: &Cells<'_>,
    ) -> Result<(Vec<usize>, RelaxedSummary), RelaxError> {
        let outcome = self.solve_both(cells);
        self.last =
            Some(outcome.as_ref().map(|(solution, _)| solution.clone()).map_err(Clone::clone));
        let (solution, summary) = outcome?;
        Ok((solution.rounded_path(cells), summary))
    }

    /// Both programs on `cells`: the mode's solution and the summary. The other mode's solver
    /// is released before the mode's is built, so the peak memory is that of one solver
    /// (docs/relaxation.md, Size limit); the mode's is kept for the next plan.
    fn solve_both(
        &mut self,
        cells: &Cells<'_>,
    ) -> Result<(RelaxSolution, RelaxedSummary), RelaxError> {
        let (design, mode) = (self.design, self.mode);
        let other_mode = match mode {
            RelaxMode::Bound => RelaxMode::Smoothed,
            RelaxMode::Smoothed => RelaxMode::Bound,
        };
        let relaxation = self.relaxation_for(cells)?;
        let other = relaxation.solve(&design, other_mode);
        relaxation.release_solver(other_mode);
        let other = other?;
        let first = relaxation.solve(&design, mode)?;
        let (bound, smoothed) = match mode {
            RelaxMode::Bound => (&first, &other),
            RelaxMode::Smoothed => (&other, &first),
        };
        let gradient_kw = smoothed.gradient_kw.expect("the smoothed program has a gradient");
        let exact = evaluate(cells, &DpPlanner::default().solve(cells));
        let summary = RelaxedSummary {
            bound_kw: bound.value_kw,
            smoothed_kw: smoothed.value_kw,
            gradient_kw,
            exact_dp_kw: exact.mean_net_power_kw,
            bound_solve: SolveSummary::of(bound),
            smoothed_solve: SolveSummary::of(smoothed),
        };
        Ok((first, summary))
    }
}

/// What [`RelaxedPlanner::plan_with_summary`] reports besides the path: the fields of
/// `plan --planner relaxed` (README, "octcd plan").
#[derive(Debug, Clone, PartialEq)]
pub struct RelaxedSummary {
    /// The LP optimum (lambda = 0, no smoothing), kW: at least the exact DP value, up to the
    /// solver's tolerance.
    pub bound_kw: f64,
    /// The smoothed relaxation's value, kW.
    pub smoothed_kw: f64,
    /// d smoothed_kw / d(design), kW per unit of each component (envelope theorem).
    pub gradient_kw: DesignVector,
    /// The exact full-horizon DP value on the same cells (same design), kW.
    pub exact_dp_kw: f64,
    /// The LP bound's solve.
    pub bound_solve: SolveSummary,
    /// The smoothed program's solve.
    pub smoothed_solve: SolveSummary,
}

impl RelaxedSummary {
    /// The worse of the two statuses: `AlmostSolved` if either solve was only almost solved.
    pub fn status(&self) -> RelaxStatus {
        match (self.bound_solve.status, self.smoothed_solve.status) {
            (RelaxStatus::Solved, RelaxStatus::Solved) => RelaxStatus::Solved,
            _ => RelaxStatus::AlmostSolved,
        }
    }

    /// Interior-point iterations of the two solves together.
    pub fn iterations(&self) -> u32 {
        self.bound_solve.iterations + self.smoothed_solve.iterations
    }

    /// Time in Clarabel's `solve()` of the two solves together, s.
    pub fn solve_s(&self) -> f64 {
        self.bound_solve.solve_s + self.smoothed_solve.solve_s
    }
}

/// How one solve went: [`RelaxSolution`]'s status, iterations and times, without the weights.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveSummary {
    /// Solved or AlmostSolved.
    pub status: RelaxStatus,
    /// Clarabel's interior-point iterations.
    pub iterations: u32,
    /// Time in Clarabel's `solve()`, s ([`RelaxSolution::solve_s`]).
    pub solve_s: f64,
    /// Time of the whole solve call, s ([`RelaxSolution::wall_s`]).
    pub wall_s: f64,
}

impl SolveSummary {
    /// The summary of `solution`.
    pub fn of(solution: &RelaxSolution) -> SolveSummary {
        SolveSummary {
            status: solution.status,
            iterations: solution.iterations,
            solve_s: solution.solve_s,
            wall_s: solution.wall_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cells::SpeedGrid;
    use crate::field::CurrentField;

    /// The summary's other solve gives its solver back before the mode's is built, so that a
    /// relaxed plan peaks at one solver's memory (docs/relaxation.md, Size limit); the mode's
    /// is kept for the next plan, and a later `plan` still reuses it.
    #[test]
    fn the_summary_keeps_only_the_modes_solver() {
        let c = Constants::default();
        let mut g = SpeedGrid::new(&CurrentField::embedded_default(), &c, 5).unwrap();
        g.speed_m_s.truncate(24 * 5);
        let design = c.base_design();
        let cells = Cells::new(&g, &c, &design);
        for mode in [RelaxMode::Smoothed, RelaxMode::Bound] {
            let mut planner =
                RelaxedPlanner::new(c.clone(), design, RelaxSettings::default(), mode);
            planner.plan_with_summary(&cells).unwrap();
            let other =
                if mode == RelaxMode::Bound { RelaxMode::Smoothed } else { RelaxMode::Bound };
            let relaxation = planner.relaxation.as_ref().unwrap();
            assert!(relaxation.keeps_solver(mode) && !relaxation.keeps_solver(other), "{mode:?}");
        }
    }
}
