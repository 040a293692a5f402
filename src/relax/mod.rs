//! The convex relaxation of path planning (docs/model.md §7.1), solved by Clarabel:
//! an LP whose optimum bounds every path from above ([`Relaxation::bound`]) and a smoothed QP
//! whose optimum is differentiable in the design, with its exact gradient by the envelope theorem
//! ([`Relaxation::smoothed`]).
//!
//! Weights w_kj >= 0, sum_j w_kj = 1, say how much of step k the turbine spends at depth z_j;
//! the objective is the mean generation minus the pumping of the mean speed and depth changes,
//! with the fill bounds on the mean fill fraction. The two programs differ in the cell data:
//!
//! | | [`Relaxation::bound`] (`bound_kw`) | [`Relaxation::smoothed`] (`smoothed_kw`) |
//! |---|---|---|
//! | generation g_kj (in envelope) | min(P_rotor, Pg) | [`smooth_min`] of the two, width mu |
//! | cell cap u_kj (in envelope) | 1 if the cell is feasible, else 0 | [`fill_ramp`] of the upper fill margin, width tau |
//! | weight penalty lambda | 0 | > 0 |
//!
//! The derivation of the program, why the LP bounds the exact DP, its sparse form, the
//! smoothing choices, the gradient and the measurements behind the defaults are in
//! docs/relaxation.md, cited below by section.
//!
//! Grids of more than [`MAX_CELLS`] cells (steps x depths) are refused before anything is
//! allocated, with an error that points to the soft planner (docs/relaxation.md, Size limit).
//!
//! One role per file: `settings` ([`RelaxSettings`] and their validation), `layout` (index
//! arithmetic and the assembly of A, q and b), `solve` ([`Relaxation`], its solves and the
//! gradient), `solution` ([`RelaxSolution`], [`RelaxStatus`]) and `planner`
//! ([`RelaxedPlanner`], the relaxation behind the [`Planner`](crate::plan::Planner) trait).
//!
//! [`smooth_min`]: crate::smoothing::smooth_min
//! [`fill_ramp`]: crate::smoothing::fill_ramp

mod layout;
mod planner;
mod settings;
mod solution;
mod solve;

use serde::{Deserialize, Serialize};

use crate::model::InvalidSetting;

/// Clarabel's status, re-exported so that callers can match on [`RelaxError::NotSolved`]
/// without depending on Clarabel themselves.
pub use clarabel::solver::SolverStatus;
pub use planner::{RelaxedPlanner, RelaxedSummary, SolveSummary};
pub use settings::{DirectSolveMethod, RelaxSettings};
pub use solution::{RelaxSolution, RelaxStatus, classify_status};
pub use solve::{MAX_CELLS, PEAK_BYTES_PER_CELL, Relaxation};

/// Largest weight a forbidden cell may hold: the upper bound of its weight is this instead of 0.
///
/// With w <= 0 and w >= 0 a forbidden cell's weight is pinned, the program has no strict
/// interior, and Clarabel's interior-point iterations crawl: a 2-step, 5-depth instance with one
/// allowed cell in a step took 270 iterations (found by the `bound_is_at_least_the_exact_dp`
/// property test); with this margin it takes 14-35. Letting a forbidden cell hold 1e-6 of a
/// step only enlarges the feasible set, so the LP stays an upper bound on the exact DP; it moves
/// the values by at most about 1e-6 times the largest per-step power or pump term (below
/// 1e-3 kW).
pub const INTERIOR_MARGIN: f64 = 1e-6;

/// Which of the two programs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RelaxMode {
    /// The LP bound: lambda = 0, hard generator cap, hard cell masks.
    Bound,
    /// The smoothed QP, with its design gradient.
    Smoothed,
}

/// Why the relaxation gave no answer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RelaxError {
    /// A setting is out of range.
    #[error(transparent)]
    Setting(#[from] InvalidSetting),
    /// The speed grid has no steps, or fewer than two depths.
    #[error("the relaxation needs at least 1 step and 2 depths, got {steps} x {depths}")]
    EmptyGrid {
        /// Number of steps K.
        steps: usize,
        /// Number of depths n_z.
        depths: usize,
    },
    /// The grid has more cells (steps x depths) than the relaxation accepts ([`MAX_CELLS`]):
    /// its solver would need about [`PEAK_BYTES_PER_CELL`] bytes of memory per cell.
    #[error(
        "the relaxation is limited to {limit} cells (steps x depths, about {} MB of memory at \
         {PEAK_BYTES_PER_CELL} bytes per cell), and this grid has {steps} x {depths} = {cells} \
         cells; for long records use the soft planner (`--planner soft`, or `--surrogate soft` \
         for optimize)",
        limit * PEAK_BYTES_PER_CELL / 1_000_000
    )]
    TooLarge {
        /// Number of steps K.
        steps: usize,
        /// Number of depths n_z.
        depths: usize,
        /// K x n_z.
        cells: usize,
        /// [`MAX_CELLS`].
        limit: usize,
    },
    /// Clarabel stopped without a usable solution.
    #[error("the relaxation solver stopped with status {status} after {iterations} iterations")]
    NotSolved {
        /// Clarabel's status, as Clarabel gives it (never `Solved` or `AlmostSolved`).
        status: SolverStatus,
        /// Iterations done.
        iterations: u32,
    },
    /// Clarabel refused the problem data (a bug here, or non-finite data).
    #[error("the relaxation solver rejected the problem: {0}")]
    Solver(String),
    /// [`RelaxedPlanner`] got cells that were not built from its design.
    #[error("the cells were not built from the relaxed planner's design")]
    CellsMismatch,
}
