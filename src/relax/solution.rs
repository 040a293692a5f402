//! What a solve returns: the weights, the value and its gradient ([`RelaxSolution`]), and how the
//! solve ended ([`RelaxStatus`] for an answer; Clarabel's own status otherwise).

use clarabel::solver::SolverStatus;
use serde::Serialize;

use crate::cells::Cells;
use crate::model::{Constants, Design, DesignVector};

/// How a relaxation solve ended, when it gave a usable answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RelaxStatus {
    /// Clarabel's `Solved`: within the requested tolerances.
    Solved,
    /// Clarabel's `AlmostSolved`: within its reduced tolerances (`reduced_tol_*`, about 1e-4
    /// to 5e-5). Accepted; the caller should report it.
    AlmostSolved,
}

impl std::fmt::Display for RelaxStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            RelaxStatus::Solved => "Solved",
            RelaxStatus::AlmostSolved => "AlmostSolved",
        })
    }
}

/// Splits Clarabel's status into an answer and a failure: `Solved` and `AlmostSolved` are
/// answers ([`RelaxStatus`]); any other status is returned as it is, and
/// [`RelaxError::NotSolved`](super::RelaxError::NotSolved) carries it (its `Display` is
/// Clarabel's name for it, `MaxIterations` and so on).
pub fn classify_status(status: SolverStatus) -> Result<RelaxStatus, SolverStatus> {
    match status {
        SolverStatus::Solved => Ok(RelaxStatus::Solved),
        SolverStatus::AlmostSolved => Ok(RelaxStatus::AlmostSolved),
        failure => Err(failure),
    }
}

/// What one relaxation solve returns.
#[derive(Debug, Clone, PartialEq)]
pub struct RelaxSolution {
    /// The optimal value, kW: `bound_kw` or `smoothed_kw`. For the bound it is the larger of
    /// Clarabel's primal and dual objective values, so it errs upward by at most the duality
    /// gap; for the smoothed program it is the primal value at the returned weights.
    pub value_kw: f64,
    /// Weights w_kj, row-major `[step * depth_count + j]`, each in [0, 1] up to the solver's
    /// tolerance, summing to 1 per step.
    pub weights: Vec<f64>,
    /// Number of depths n_z (row length of `weights`).
    pub depth_count: usize,
    /// Solved or AlmostSolved.
    pub status: RelaxStatus,
    /// Clarabel's interior-point iterations.
    pub iterations: u32,
    /// Time in Clarabel's `solve()` (the interior-point iterations), s. Measured here: Clarabel's
    /// own `solve_time` also counts the one-off setup of a solver that is being reused.
    pub solve_s: f64,
    /// Time of the whole call (data for the design, solver setup or update, solve), s.
    pub wall_s: f64,
    /// For the smoothed program: d smoothed_kw / d(design), kW per unit of each component
    /// (envelope theorem). `None` for the LP bound, which is only piecewise differentiable.
    pub gradient_kw: Option<DesignVector>,
    /// The LDL solver that factored the KKT system, as Clarabel names it (`"qdldl"`, `"faer"`):
    /// [`RelaxSettings::direct_solve_method`](super::RelaxSettings::direct_solve_method) at work.
    pub linear_solver: String,
    /// Nonzeros of the KKT factor L (Clarabel's `info.linsolver.nnzL`), the part of the solver's
    /// memory that depends on the ordering.
    pub factor_nonzeros: usize,
}

impl RelaxSolution {
    /// The weights of step k.
    pub fn step_weights(&self, step: usize) -> &[f64] {
        &self.weights[step * self.depth_count..(step + 1) * self.depth_count]
    }

    /// The relaxation rounded to the grid: at each step the allowed depth of largest weight
    /// (ties to the shallower), so the path keeps to the envelope rule of `cells`. Evaluate it
    /// exactly with [`crate::plan::evaluate`]; the rounding ignores the slew limit, as the
    /// relaxation does, and `evaluate` counts any move that breaks it.
    ///
    /// # Panics
    /// If `cells` has another shape than the relaxation.
    pub fn rounded_path(&self, cells: &Cells<'_>) -> Vec<usize> {
        assert_eq!(cells.steps * cells.depth_count(), self.weights.len(), "cells of another grid");
        (0..cells.steps)
            .map(|k| {
                let mut best: Option<usize> = None;
                for (j, &w) in self.step_weights(k).iter().enumerate() {
                    if cells.allowed[cells.at(k, j)] && best.is_none_or(|b| w > self.weights[b]) {
                        best = Some(k * self.depth_count + j);
                    }
                }
                // An envelope step has a feasible cell, and every cell of the others is allowed.
                best.map_or(0, |cell| cell - k * self.depth_count)
            })
            .collect()
    }

    /// Gradient of value_kw / m_t(design) in kW/kg per unit of each component, by the quotient
    /// rule with the mass model of docs/model.md §3. `None` for the LP bound.
    pub fn power_to_weight_gradient(
        &self,
        constants: &Constants,
        design: &Design,
    ) -> Option<DesignVector> {
        self.gradient_kw.map(|g| constants.power_to_weight_gradient(self.value_kw, &g, design))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_clarabel_status_is_classified() {
        use SolverStatus::*;
        assert_eq!(classify_status(Solved), Ok(RelaxStatus::Solved));
        assert_eq!(classify_status(AlmostSolved), Ok(RelaxStatus::AlmostSolved));
        for status in [
            Unsolved,
            PrimalInfeasible,
            DualInfeasible,
            AlmostPrimalInfeasible,
            AlmostDualInfeasible,
            MaxIterations,
            MaxTime,
            NumericalError,
            InsufficientProgress,
            CallbackTerminated,
        ] {
            assert_eq!(classify_status(status), Err(status));
            let error = crate::relax::RelaxError::NotSolved { status, iterations: 3 };
            assert_eq!(
                error.to_string(),
                format!("the relaxation solver stopped with status {status:?} after 3 iterations")
            );
        }
    }
}
