//! The inner loop's one interface (docs/model.md §7): the [`Planner`] trait that every planner
//! answers through, with its error and the choice of exact planner ([`PlannerKind`]).
//!
//! The planners themselves live below it: the exact DP and MPC with the exact evaluation of a
//! path (module `dp`, named here), the soft DP in [`crate::soft`] and the relaxation in
//! [`crate::relax`], which use the exact DP; the [`Deadline`] that stops any of them comes from
//! below all of them. This module implements the trait for each, so that none of them needs
//! this module and the error can name theirs.

use crate::cells::Cells;
use crate::relax::{RelaxError, RelaxedPlanner};
use crate::soft::{SoftError, SoftPlanner};

pub use crate::deadline::{CHECK_TRANSITIONS, Deadline, DeadlinePassed, interrupt, interrupted};
pub use crate::dp::{
    DpPlanner, MpcPlanner, PathSummary, StepPower, evaluate, hold_depth, step_powers,
};

/// Which exact planner to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlannerKind {
    /// Full-horizon dynamic programming: the global optimum on the grid.
    Dp,
    /// Receding-horizon MPC with a window of `horizon_steps` steps (paper: 2).
    Mpc {
        /// Window length T >= 1, in steps.
        horizon_steps: usize,
    },
    /// The fixed-depth evaluation ([`HoldPlanner`]) on a grid of one depth
    /// ([`crate::cells::SpeedGrid::held`]): the only path there is, so on that grid it is as
    /// exact as the DP, and the searches co-design a turbine held at one depth with it
    /// (docs/model.md §7, "The fixed-depth evaluation").
    Hold,
}

impl PlannerKind {
    /// The planner itself, with its workspace, behind the common trait: what production code
    /// plans with.
    pub fn planner(self) -> Box<dyn Planner + Send> {
        self.planner_until(Deadline::NONE)
    }

    /// [`PlannerKind::planner`] that gives up once `deadline` passes ([`Deadline`]).
    pub fn planner_until(self, deadline: Deadline) -> Box<dyn Planner + Send> {
        match self {
            PlannerKind::Dp => Box::new(DpPlanner::default().with_deadline(deadline)),
            PlannerKind::Mpc { horizon_steps } => {
                Box::new(MpcPlanner::new(horizon_steps).with_deadline(deadline))
            }
            // One pass over the steps, no recursion to stop: the deadline is checked between
            // evaluations, as every planner's is.
            PlannerKind::Hold => Box::new(HoldPlanner),
        }
    }

    /// The window in steps on a record of `steps` steps: the whole record for the DP (and for
    /// hold, whose one path is the record's).
    pub fn horizon(self, steps: usize) -> usize {
        match self {
            PlannerKind::Dp | PlannerKind::Hold => steps,
            PlannerKind::Mpc { horizon_steps } => horizon_steps,
        }
    }

    /// Short name: `dp`, `mpc` or `hold`.
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Dp => "dp",
            PlannerKind::Mpc { .. } => "mpc",
            PlannerKind::Hold => "hold",
        }
    }
}

impl serde::Serialize for PlannerKind {
    /// As its short name, `dp`, `mpc` or `hold`.
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl std::fmt::Display for PlannerKind {
    /// `dp (full horizon)`, `mpc (T = 2)` or `hold (fixed depth)`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlannerKind::Dp => f.write_str("dp (full horizon)"),
            PlannerKind::Mpc { horizon_steps } => write!(f, "mpc (T = {horizon_steps})"),
            PlannerKind::Hold => f.write_str("hold (fixed depth)"),
        }
    }
}

/// The inner loop's one question: given a design's cells, which depth at each step?
///
/// Every planner answers with a path of depth indices (into the grid's depths), one per step,
/// that keeps to the envelope rule; [`evaluate`] then gives its exact value. Implement this
/// trait to add a planner. The exact planners fail only when their [`Deadline`] passes; the
/// relaxation's also when its solver stops without a solution.
///
/// Cancellation is one mechanism for every planner: a planner is built with a [`Deadline`]
/// (`with_deadline`, [`PlannerKind::planner_until`]), checks it between steps of its
/// recursion, and once it has passed returns [`PlanError::DeadlinePassed`]; the searches treat
/// that as their time limit.
pub trait Planner {
    /// Chooses one depth index for each of the `cells.steps` steps.
    fn plan(&mut self, cells: &Cells<'_>) -> Result<Vec<usize>, PlanError>;
}

/// Why a planner gave no path: one case per planner that can fail, and the deadline that
/// stops any of them.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The planner's [`Deadline`] passed, or the work was interrupted: not a failure of the
    /// planner but the caller's time limit.
    #[error(transparent)]
    DeadlinePassed(#[from] DeadlinePassed),
    /// The soft DP gave no value ([`SoftPlanner`]); never its deadline, which is
    /// [`PlanError::DeadlinePassed`].
    #[error(transparent)]
    Soft(SoftError),
    /// The relaxation gave no answer ([`RelaxedPlanner`]).
    #[error(transparent)]
    Relax(#[from] RelaxError),
}

impl PlanError {
    /// Whether the planner stopped because its [`Deadline`] passed (not a failure of the
    /// planner: the caller's time limit).
    pub fn is_deadline_passed(&self) -> bool {
        matches!(self, PlanError::DeadlinePassed(_))
    }
}

impl From<SoftError> for PlanError {
    /// The soft DP's error, its deadline as every planner's.
    fn from(e: SoftError) -> Self {
        match e {
            SoftError::DeadlinePassed(passed) => PlanError::DeadlinePassed(passed),
            other => PlanError::Soft(other),
        }
    }
}

impl Planner for DpPlanner {
    fn plan(&mut self, cells: &Cells<'_>) -> Result<Vec<usize>, PlanError> {
        Ok(self.solve_until(cells, self.deadline)?)
    }
}

impl Planner for MpcPlanner {
    fn plan(&mut self, cells: &Cells<'_>) -> Result<Vec<usize>, PlanError> {
        Ok(self.solve_until(cells, self.deadline)?)
    }
}

/// The fixed-depth evaluation of `--planner hold` (docs/model.md §7, "The fixed-depth
/// evaluation"): on a grid of one depth ([`crate::cells::SpeedGrid::held`]) the path that
/// stays there. Every cell of such a grid may be occupied (a step whose one cell is not
/// feasible is out of the envelope, where it generates nothing), so [`evaluate`] of the path
/// is [`hold_depth`]'s value.
#[derive(Debug, Clone, Copy, Default)]
pub struct HoldPlanner;

impl Planner for HoldPlanner {
    fn plan(&mut self, cells: &Cells<'_>) -> Result<Vec<usize>, PlanError> {
        Ok(vec![0; cells.steps])
    }
}

impl Planner for SoftPlanner {
    fn plan(&mut self, cells: &Cells<'_>) -> Result<Vec<usize>, PlanError> {
        Ok(self.plan_keeping_last(cells)?)
    }
}

impl Planner for RelaxedPlanner {
    fn plan(&mut self, cells: &Cells<'_>) -> Result<Vec<usize>, PlanError> {
        Ok(self.plan_keeping_last(cells)?)
    }
}
