//! [`Relaxation`]: the structure of one speed grid, solved per design (the LP bound or the
//! smoothed QP), and the smoothed value's design gradient from Clarabel's duals.

use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSolver, IPSolver};

use super::layout::Program;
use super::{RelaxError, RelaxMode, RelaxSettings, RelaxSolution, classify_status};
use crate::cells::{Cells, SpeedGrid};
use crate::model::{Constants, Design, DesignVector};

/// The relaxation of one speed grid: sparsity structure built once, solved per design.
///
/// ```
/// use octcd::{cells::{Cells, SpeedGrid}, field::CurrentField, plan};
/// use octcd::model::{Constants, DesignVar};
/// use octcd::plan::Planner;
/// use octcd::relax::{RelaxSettings, Relaxation};
///
/// let constants = Constants::default();
/// let grid = SpeedGrid::new(&CurrentField::embedded_default(), &constants, 9).unwrap();
/// let mut relaxation = Relaxation::new(&grid, &constants, &RelaxSettings::default()).unwrap();
/// let design = constants.base_design();
/// let bound = relaxation.bound(&design).unwrap();
/// let smoothed = relaxation.smoothed(&design).unwrap();
/// let d_kw_per_m = smoothed.gradient_kw.unwrap()[DesignVar::RotorDiameter.index()];
/// assert!(d_kw_per_m > 0.0, "a larger rotor harvests more");
///
/// let cells = Cells::new(&grid, &constants, &design);
/// let exact = plan::evaluate(&cells, &plan::DpPlanner::default().solve(&cells));
/// assert!(bound.value_kw >= exact.mean_net_power_kw - 1e-6);
/// let rounded = plan::evaluate(&cells, &bound.rounded_path(&cells));
/// assert!(rounded.mean_net_power_kw <= exact.mean_net_power_kw + 1e-9);
/// ```
pub struct Relaxation {
    program: Program,
    /// P with the w-block diagonal; its values are set when a solver is built.
    p: CscMatrix<f64>,
    /// A with the kappa1 of the last design solved ([`Program::set_kappa`]).
    a: CscMatrix<f64>,
    q: Vec<f64>,
    b: Vec<f64>,
    bound_solver: Option<DefaultSolver<f64>>,
    smoothed_solver: Option<DefaultSolver<f64>>,
}

impl std::fmt::Debug for Relaxation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Relaxation")
            .field("steps", &self.program.layout.steps)
            .field("depths", &self.program.layout.depths)
            .field("variables", &self.program.layout.variables())
            .field("rows", &self.program.layout.rows())
            .field("settings", &self.program.settings)
            .finish_non_exhaustive()
    }
}

/// The largest relaxation [`Relaxation::new`] builds, in cells (steps x depths): 500 000, for
/// example 29 411 hourly steps (3.4 years) on 17 depths, or a year of 30-minute steps.
///
/// Measured (docs/relaxation.md, Size limit): the peak memory of a relaxed plan is about 4 MiB
/// plus 2.07 KiB per cell, almost all of it inside Clarabel's solver, at 720, 2160 and 8760
/// steps x 17 depths alike. 500 000 cells keep it at about 1 GiB; longer records are for the
/// soft planner (`--planner soft`, `--surrogate soft`).
pub const MAX_CELLS: usize = 500_000;

/// Measured peak memory of a relaxed plan per cell, bytes (2.07 KiB; see [`MAX_CELLS`]).
pub const PEAK_BYTES_PER_CELL: usize = 2_120;

/// [`RelaxError::TooLarge`] unless steps x depths is at most [`MAX_CELLS`].
pub(super) fn check_size(steps: usize, depths: usize) -> Result<(), RelaxError> {
    match steps.checked_mul(depths) {
        Some(cells) if cells <= MAX_CELLS => Ok(()),
        cells => Err(RelaxError::TooLarge {
            steps,
            depths,
            cells: cells.unwrap_or(usize::MAX),
            limit: MAX_CELLS,
        }),
    }
}

impl Relaxation {
    /// Builds the sparsity structure for `grid` (A, P's pattern, cones) once.
    ///
    /// A grid of more than [`MAX_CELLS`] cells (steps x depths) is refused with
    /// [`RelaxError::TooLarge`] before anything is allocated.
    pub fn new(
        grid: &SpeedGrid,
        constants: &Constants,
        settings: &RelaxSettings,
    ) -> Result<Relaxation, RelaxError> {
        settings.validate()?;
        // No division by zero in steps() for a grid without depths.
        let depths = grid.depth_count();
        let steps = if depths == 0 { 0 } else { grid.steps() };
        if steps == 0 || depths < 2 {
            return Err(RelaxError::EmptyGrid { steps, depths });
        }
        check_size(steps, depths)?;
        let program = Program::new(grid, constants, settings);
        Ok(Relaxation {
            p: program.penalty_pattern(),
            a: program.a.clone(),
            q: vec![0.0; program.layout.variables()],
            b: program.initial_b(),
            program,
            bound_solver: None,
            smoothed_solver: None,
        })
    }

    /// The speed grid this relaxation was built on.
    pub fn grid(&self) -> &SpeedGrid {
        &self.program.grid
    }

    /// The settings this relaxation was built with.
    pub fn settings(&self) -> &RelaxSettings {
        &self.program.settings
    }

    /// Number of variables and of constraint rows of the program.
    pub fn size(&self) -> (usize, usize) {
        (self.program.layout.variables(), self.program.layout.rows())
    }

    /// The LP bound (`bound_kw`) at `design`: lambda = 0, hard generator cap, hard masks; at
    /// least the exact DP value, up to the solver's tolerance.
    pub fn bound(&mut self, design: &Design) -> Result<RelaxSolution, RelaxError> {
        self.solve(design, RelaxMode::Bound)
    }

    /// The smoothed relaxation (`smoothed_kw`) at `design`, with its gradient.
    pub fn smoothed(&mut self, design: &Design) -> Result<RelaxSolution, RelaxError> {
        self.solve(design, RelaxMode::Smoothed)
    }

    /// Drops the solver kept for `mode` ([`RelaxSettings::reuse_solver`]), which holds most of
    /// a solve's memory (docs/relaxation.md, Size limit); the next solve in that mode builds a
    /// new one from the cached matrices.
    pub fn release_solver(&mut self, mode: RelaxMode) {
        match mode {
            RelaxMode::Bound => self.bound_solver = None,
            RelaxMode::Smoothed => self.smoothed_solver = None,
        }
    }

    /// Whether a solver is kept for `mode`.
    #[cfg(test)]
    pub(super) fn keeps_solver(&self, mode: RelaxMode) -> bool {
        match mode {
            RelaxMode::Bound => self.bound_solver.is_some(),
            RelaxMode::Smoothed => self.smoothed_solver.is_some(),
        }
    }

    /// [`Relaxation::bound`] or [`Relaxation::smoothed`].
    pub fn solve(&mut self, design: &Design, mode: RelaxMode) -> Result<RelaxSolution, RelaxError> {
        let start = Instant::now();
        let program = &self.program;
        let cells = Cells::new(&program.grid, &program.constants, design);
        program.set_values(design, &cells, mode, &mut self.q, &mut self.b);
        let a_changed = program.set_kappa(&mut self.a, cells.fill_per_speed_s_per_m);
        let l = program.layout;
        let settings = &program.settings;
        let penalty = match mode {
            RelaxMode::Bound => 0.0,
            // ½ xᵀPx = (lambda/K) sum w²
            RelaxMode::Smoothed => 2.0 * settings.weight_penalty_kw / l.steps as f64,
        };
        let slot = match mode {
            RelaxMode::Bound => &mut self.bound_solver,
            RelaxMode::Smoothed => &mut self.smoothed_solver,
        };
        let solver_error = |e: &dyn std::fmt::Display| RelaxError::Solver(e.to_string());
        let solver = match slot {
            Some(solver) if settings.reuse_solver => {
                solver.update_q(&self.q).map_err(|e| solver_error(&e))?;
                solver.update_b(&self.b).map_err(|e| solver_error(&e))?;
                if a_changed {
                    solver.update_A(&self.a).map_err(|e| solver_error(&e))?;
                }
                solver
            }
            _ => {
                self.p.nzval.fill(penalty);
                let solver = DefaultSolver::new(
                    &self.p,
                    &self.q,
                    &self.a,
                    &self.b,
                    &program.cones,
                    settings.solver_settings(),
                )
                .map_err(|e| solver_error(&e))?;
                slot.insert(solver)
            }
        };
        let solve_start = Instant::now();
        solver.solve();
        // Clarabel's `solve_time` also counts the setup of a solver that is being reused.
        let solve_s = solve_start.elapsed().as_secs_f64();
        let solution = &solver.solution;
        let status = classify_status(solution.status)
            .map_err(|status| RelaxError::NotSolved { status, iterations: solution.iterations })?;
        let (x, z) = (&solution.x, &solution.z);
        let weights = x[..l.cells()].to_vec();
        let k_inv = 1.0 / l.steps as f64;
        // q_w = -g/K, so the gains are -q·w.
        let gains_kw: f64 = -weights.iter().zip(&self.q).map(|(w, q)| w * q).sum::<f64>();
        let pumps_kw = x[l.slacks()..].iter().sum::<f64>() * k_inv;
        let penalty_kw = 0.5 * penalty * weights.iter().map(|w| w * w).sum::<f64>();
        let primal_kw = gains_kw - pumps_kw - penalty_kw;
        let (value_kw, gradient_kw) = match mode {
            RelaxMode::Bound => (primal_kw.max(-solution.obj_val_dual), None),
            RelaxMode::Smoothed => (primal_kw, Some(gradient(program, design, &cells, x, z))),
        };
        let result = RelaxSolution {
            value_kw,
            weights,
            depth_count: l.depths,
            status,
            iterations: solution.iterations,
            solve_s,
            wall_s: 0.0,
            gradient_kw,
            linear_solver: solver.info.linsolver.name.clone(),
            factor_nonzeros: solver.info.linsolver.nnzL,
        };
        if !settings.reuse_solver || !solver.is_data_update_allowed() {
            *slot = None;
        }
        Ok(RelaxSolution { wall_s: start.elapsed().as_secs_f64(), ..result })
    }
}

/// d smoothed_kw / d(design) from the optimal weights and duals (docs/relaxation.md,
/// Gradient): the value is -(q·x) at the optimum, so by the envelope theorem its gradient is
/// -(dq·x) - z·(dA x) + z·db over the design-dependent entries: q_w = -g/K, the cells' upper
/// rows b = u, the steps' fill rows b_hi = B_hi - B0, b_lo = B0 - B_lo, and the entries of A
/// that carry kappa1 (when the design moves it).
fn gradient(
    program: &Program,
    design: &Design,
    cells: &Cells<'_>,
    x: &[f64],
    z: &[f64],
) -> DesignVector {
    let l = program.layout;
    let k_inv = 1.0 / l.steps as f64;
    let model = program.smooth_model(design);
    let (_, (dfill_lo, dfill_hi)) = model.fill_bounds();
    let moves_kappa = cells.fill_per_speed_gradient != DesignVector::zeros();
    let dfill_offset = program.fill_offset_gradient(cells);
    let mut grad = DesignVector::zeros();
    for k in 0..l.steps {
        let inside = cells.in_envelope[k];
        if !inside {
            continue; // g = 0, u = 1 and slack fill rows: nothing moves with the design
        }
        for j in 0..l.depths {
            let cell = k * l.depths + j;
            let s = Program::smooth_cell(&model, cells, inside, cell);
            grad += s.dg_kw * (x[cell] * k_inv) + s.du * z[l.row_upper(cell)];
        }
        grad += dfill_hi * z[l.row_fill_hi(k)] - dfill_lo * z[l.row_fill_lo(k)];
        if moves_kappa {
            grad += dfill_offset * (z[l.row_fill_lo(k)] - z[l.row_fill_hi(k)]);
        }
    }
    if moves_kappa {
        let hold_per_kappa = program.constants.pump_energy_full_change_kwh / program.grid.dt_h;
        let za_x: f64 = program
            .kappa_entries
            .iter()
            .map(|e| z[e.row] * x[e.col] * e.role.per_kappa(hold_per_kappa))
            .sum();
        grad -= cells.fill_per_speed_gradient * za_x;
    }
    grad
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_size_limit_is_inclusive() {
        assert_eq!(check_size(MAX_CELLS / 17, 17), Ok(()));
        assert_eq!(check_size(1, MAX_CELLS), Ok(()));
        let error = check_size(1, MAX_CELLS + 1).unwrap_err();
        assert_eq!(
            error,
            RelaxError::TooLarge {
                steps: 1,
                depths: MAX_CELLS + 1,
                cells: MAX_CELLS + 1,
                limit: MAX_CELLS
            }
        );
        assert!(matches!(check_size(usize::MAX, 2), Err(RelaxError::TooLarge { .. })));
    }
}
