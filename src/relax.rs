//! The convex relaxation of path planning (MODEL.md §7 "Convex relaxation"), solved by Clarabel:
//! an LP whose optimum bounds every path from above ([`Relaxation::bound`]) and a smoothed QP
//! whose optimum is differentiable in the design, with its exact gradient by the envelope theorem
//! ([`Relaxation::smoothed`]).
//!
//! # The program
//!
//! Weights w_kj >= 0 with sum_j w_kj = 1 say how much of step k the turbine spends at depth z_j
//! (K steps, n depths). With vbar_k = sum_j w_kj v_kj and zbar_k = sum_j w_kj z_j, maximize
//!
//! ```text
//! (1/K) sum_k [ sum_j w_kj g_kj - h_k - c_k ]  -  (lambda/K) sum_kj w_kj²
//! ```
//!
//! subject to, for k >= 1, h_k >= zeta kappa1 (vbar_k - vbar_(k-1)) / dt, h_k >= 0,
//! c_k >= zeta kappa2 (zbar_k - zbar_(k-1)) / dt, c_k >= 0; in envelope steps
//! B_min nu/nu_b <= Bbar_k <= B_max nu/nu_b with Bbar_k = B_eq + kappa1 (vbar_k - v_eq)
//! + kappa2 (zbar_k - z_eq); and w_kj <= u_kj, where u_kj is the cell mask.
//!
//! | | [`Relaxation::bound`] (`bound_kw`) | [`Relaxation::smoothed`] (`smoothed_kw`) |
//! |---|---|---|
//! | g_kj (in envelope) | min(P_rotor, Pg), the exact P_OCT of MODEL §5 | [`smooth_min`] of the two, width mu |
//! | u_kj (in envelope) | 1 if the cell is feasible, else 0 | [`fill_ramp`] of the upper fill margin B_max nu/nu_b - B_kj, width tau, times the lower mask |
//! | out-of-envelope step | g = 0, u = 1, fill rows slack | the same, with the status decided at the current design |
//! | lambda | 0 | > 0 |
//!
//! # Why the LP is an upper bound on the exact DP
//!
//! Take any path the DP may return, j_0 .. j_(K-1), including one that used the slew override of
//! MODEL §6, and set w_kj = 1 where j = j_k and 0 elsewhere. Then sum_j w_kj = 1, every occupied
//! cell is allowed (u = 1 there), and in an envelope step the occupied cell is feasible, so
//! Bbar_k = B_(k j_k) lies within the fill bounds. With h_k = P_HD(k) = max(0, zeta kappa1
//! (v_(k j_k) - v_(k-1, j_(k-1))) / dt) and c_k = P_CD(k) the pump rows hold with equality or
//! at their zero bound, and the objective equals the path's mean P_net exactly (lambda = 0). So
//! every path is a feasible point with its own value, and the LP optimum is at least the best of
//! them. The relaxation has no slew constraint (MODEL §7 gives none); leaving a constraint out
//! only enlarges the feasible set, so the bound holds with or without slew overrides. The pump
//! rows are what loosen it: they charge the pump for the change of the *mean* speed and depth,
//! which by convexity is at most the mean of the per-move pump costs.
//!
//! # Sparse form (Clarabel: min ½ xᵀPx + qᵀx, Ax + s = b, s in a cone)
//!
//! Variables x = [w (K n), vbar (K), zbar (K), h (K-1), c (K-1)]. The means vbar, zbar are
//! variables tied to w by equality rows, so each pump row touches 3 variables instead of 2n + 1
//! and each fill row 2 instead of n: the KKT matrix stays block-banded with tiny blocks, which is
//! what keeps 720 x 17 well under the speed target. Rows, zero cone first (Clarabel orders the
//! duals `solution.z` the same way):
//!
//! 1. zero cone, 3K rows: sum_j w_kj = 1; sum_j v_kj w_kj - vbar_k = 0; sum_j z_j w_kj - zbar_k = 0;
//! 2. nonnegative cone: -w_kj <= 0 (K n rows); w_kj <= u_kj (K n rows, one for every cell, so the
//!    structure does not depend on the design: a forbidden cell has u = 0); kappa1 vbar_k +
//!    kappa2 zbar_k <= B_hi_k - B0 and its lower twin (2K rows), with B0 = B_eq - kappa1 v_eq -
//!    kappa2 z_eq; the pump rows and the slacks' signs (4 (K-1) rows).
//!
//! The fill rows are MODEL's Bbar formula verbatim. Because sum_j w_kj = 1 it equals
//! sum_j w_kj B_kj (B_kj is affine in (v_kj, z_j) with the same coefficients), so this is also
//! the "mean fill fraction of the occupied cells". In an out-of-envelope step the fill rows are
//! kept (fixed structure) but their bounds are set one full fill fraction beyond the step's
//! extreme cells, [min_j B_kj - 1, max_j B_kj + 1], which no convex combination can reach.
//!
//! A, the cones and P's pattern depend only on the speed grid and the constants, so they are
//! built once in [`Relaxation::new`]; a design changes only q (g), b (u and the fill bounds), and
//! P's values follow lambda. Per design the solver is *updated* through Clarabel's data-update
//! API (`update_q`, `update_b`), which needs presolve off and no dropped structural zeros (both
//! set here; chordal decomposition only acts on PSD cones, which this problem has none of, and
//! [`DefaultSolver::is_data_update_allowed`] is checked before a solver is kept). Measured on
//! 720 x 17 (benches/relax.rs, `relax/resolve_720x17`, two runs), a re-solve for a new design
//! takes 106–110 ms by updating q and b against 122–128 ms with a new solver built from the
//! cached matrices (Clarabel's KKT ordering, symbolic factorization and equilibration each
//! time); building A and the rest of the structure costs 0.2 ms. So the update is kept: it
//! saves 10–17 %, the interior-point iterations themselves being the rest.
//!
//! On the embedded default data the bound is within 5e-7 kW (2e-7 %) of the exact DP at the
//! paper's three designs: the relaxation is nearly tight there.
//!
//! # Smoothing (choices, MODEL §7 leaves them open)
//!
//! - **Generator cap**: [`smooth_min`], the quadratic-blend smooth minimum. It equals
//!   min(x, Pg) whenever |x - Pg| >= mu and lies below it by at most mu/4 (at x = Pg); it is
//!   C¹, with weights 1 - h/2 and h/2 on the smaller and larger argument. Chosen over the
//!   log-sum-exp form -mu ln(e^(-x/mu) + e^(-Pg/mu)) (C^∞, but off by up to mu ln 2 and with
//!   exponential tails over every cell) because cells far from the cap keep their exact power
//!   and dPg collects only the cells within mu of the cap: the generator-rating gradient is then
//!   the (smoothed) fraction of time at the cap, which is what the paper's finding "the optimal
//!   rating falls towards the largest power actually harvested" is about.
//! - **Upper fill bound**: the hard 0/1 mask of the upper condition B_kj <= B_max nu/nu_b is
//!   replaced by [`fill_ramp`] of the margin m = B_max nu/nu_b - B_kj: 1 for m >= 0 (a feasible
//!   cell keeps its full weight, as in the LP), a cubic smoothstep down to 0 over -tau < m < 0,
//!   0 beyond. C¹, so the tank volume acts continuously: a cell that just became infeasible is
//!   still usable in part, and the fill-bound row on Bbar (which binds as soon as such a cell is
//!   used) prices the rest.
//! - **Lower fill bound**: with B_min = 0 (Table I) the lower condition B_kj >= 0 does not depend
//!   on the design, so its mask stays hard (smoothing it would only loosen the relaxation for no
//!   gradient). If a scenario sets B_min != 0, the lower condition depends on nu too and gets the
//!   same ramp of its margin B_kj - B_min nu/nu_b, so nu still acts continuously.
//! - **Envelope status**: whether step k is in the envelope is a 0/1 function of nu (MODEL §5).
//!   The smoothed program decides it at the current design with the exact rule ([`Cells`]) and
//!   treats it as locally constant. smoothed_kw therefore *jumps* at the finitely many tank
//!   volumes where a step enters or leaves the envelope (its g switches between P_OCT and 0), and
//!   the gradient is the derivative with the status held fixed. On the embedded default data 33
//!   of the 720 steps are out of the envelope at each of the paper's three designs (slow water
//!   that no depth of the band can hold); shrinking the tank far enough adds steps to them, and
//!   those are the jumps.
//! - **lambda > 0** makes the objective strictly concave in w, so the optimum (and with it the
//!   gradient) is unique. Its bias is exactly lambda on any 0/1 path (sum_j w_kj² = 1 per step).
//!
//! As mu, tau and lambda go to 0, g, u and the penalty converge to the LP's, and smoothed_kw to
//! bound_kw (tests/relax.rs shows the decreasing gap). Defaults: see [`RelaxSettings`].
//!
//! # Gradient (envelope theorem)
//!
//! Clarabel solves min ½ xᵀPx + qᵀx s.t. Ax + s = b, s in K, with optimality conditions
//! Px + q + Aᵀz = 0 (z the duals, `solution.z`, z >= 0 on the nonnegative rows). The Lagrangian
//! ½ xᵀPx + qᵀx + zᵀ(Ax - b) is stationary at the optimum, so the derivative of the optimal
//! value f with respect to a parameter theta is ∂q/∂theta · x - z · ∂b/∂theta (A and P do not
//! depend on the design). smoothed_kw = -f, hence
//!
//! ```text
//! d smoothed/d theta = (1/K) sum_kj w_kj ∂g_kj/∂theta  +  sum_rows z_row ∂b_row/∂theta
//! ```
//!
//! with ∂g/∂d = s'_x · 2 P_rotor / d and ∂g/∂Pg = s'_Pg through the smooth minimum, and, for nu,
//! the rows whose right-hand side moves with the tank: the cell caps (∂u_kj/∂nu = ramp' · B_max
//! / nu_b) and the fill rows of envelope steps (B_max/nu_b on the upper, -B_min/nu_b on the lower
//! row, whose right-hand side is -B_min nu/nu_b + B0). A positive dual on a loosened row raises
//! the value, as it must. No finite differences: tests/relax.rs checks this against central
//! differences of smoothed_kw.

use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use serde::{Deserialize, Serialize};

use crate::cells::{Cells, SpeedGrid};
use crate::model::{Constants, Design, InvalidSetting};
use crate::plan::{PlanError, Planner};
use crate::smoothing::{fill_ramp, smooth_min};

/// Settings of the relaxation: the three smoothing parameters and the solver's limits.
///
/// Read from the scenario file's `[relaxation]` table (every field optional, unknown keys
/// rejected) and validated once by [`RelaxSettings::validate`].
///
/// Defaults from measurement on the embedded default data (720 hourly steps, 17 depths) and the
/// synthetic month; the numbers are in the documentation of `RelaxSettings::default`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RelaxSettings {
    /// mu, kW: width of the smooth minimum that replaces min(P_rotor, Pg) ([`smooth_min`]).
    pub generator_smoothing_kw: f64,
    /// tau, fill fraction: width of the ramp that replaces the hard upper fill mask
    /// ([`fill_ramp`]).
    pub fill_smoothing: f64,
    /// lambda, kW: weight of the quadratic term (lambda/K) sum w², which makes the smoothed
    /// optimum unique. The smoothed value of a 0/1 path is its mean P_net minus lambda.
    pub weight_penalty_kw: f64,
    /// Clarabel's iteration limit (`max_iter`).
    pub max_iterations: u32,
    /// Clarabel's absolute and relative duality-gap tolerances (`tol_gap_abs`, `tol_gap_rel`).
    pub gap_tolerance: f64,
    /// Clarabel's primal and dual feasibility tolerance (`tol_feas`).
    pub feasibility_tolerance: f64,
    /// Keep one solver per program and update its data per design (Clarabel's `update_q`,
    /// `update_b`) instead of building a new solver from the cached matrices each time. Same
    /// answers (tests/relax.rs); on 720 x 17, 106–110 ms against 122–128 ms per new design
    /// (benches/relax.rs `relax/resolve_720x17`).
    pub reuse_solver: bool,
}

impl Default for RelaxSettings {
    /// Measured on the embedded default data (720 hourly steps, 17 depths), sweeping one
    /// design variable at a time with the other two parameters at their defaults, and comparing
    /// with the exact DP (Clarabel at 1e-8):
    ///
    /// - tau: over nu = 10–24 m³ at (22 m, 495 kW), 70 points, the smoothed gradient
    ///   d smoothed/d nu is monotone (total variation / range = 1.00) for tau >= 0.05, but
    ///   oscillates for tau = 0.02 (1.87) and 0.03 (1.46); the same at (20 m, 700 kW) over
    ///   5–20 m³ (1.03 at 0.05, 3.17 at 0.02). The price: the maximizer of smoothed/m_t in nu is
    ///   18.7 m³ against the exact 19.4 m³ (the exact ratio there is 0.09 % below the exact
    ///   best; 0.02 % for tau = 0.02). tau = 0.05 (0.05 x 31.215 = 1.6 m³ of tank) is the
    ///   smallest width with a monotone gradient.
    /// - mu: over Pg = 300–770 kW at (22 m, 18.824 m³), 94 points, the gradient is monotone
    ///   (total variation / range 1.00–1.01) for every mu in 1–20 kW, and the maximizer of smoothed/m_t is 645 kW for mu = 1–10 (exact 640 kW,
    ///   0.002 % below the exact best); mu = 5 kW sits in the middle and costs at most mu/4 =
    ///   1.25 kW on a cell at the cap.
    /// - lambda: from 0.05 to 2 kW it changes none of the sweeps' smoothness, and mean
    ///   iterations at 12 designs fall from 16.8 (0.05) and 17.0 (0.1) to 15.2 (0.5) and 14.2
    ///   (2). lambda = 0.5 kW: about 10 % fewer iterations than 0.1, for a bias of 0.5 kW (0.2 %
    ///   of the base design's 208.6 kW).
    /// - Tolerances: Clarabel's defaults (1e-8); 1e-7 saved only 0.3 iterations.
    fn default() -> Self {
        RelaxSettings {
            generator_smoothing_kw: 5.0,
            fill_smoothing: 0.05,
            weight_penalty_kw: 0.5,
            max_iterations: 200,
            gap_tolerance: 1e-8,
            feasibility_tolerance: 1e-8,
            reuse_solver: true,
        }
    }
}

impl RelaxSettings {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), InvalidSetting> {
        let bad = |field, value, reason| {
            Err(InvalidSetting { table: "relaxation", field, value, reason })
        };
        let positive = [
            ("generator_smoothing_kw", self.generator_smoothing_kw),
            ("fill_smoothing", self.fill_smoothing),
            ("weight_penalty_kw", self.weight_penalty_kw),
            ("gap_tolerance", self.gap_tolerance),
            ("feasibility_tolerance", self.feasibility_tolerance),
        ];
        for (field, value) in positive {
            if !value.is_finite() || value <= 0.0 {
                return bad(field, value, "must be a positive finite number");
            }
        }
        for (field, value) in [
            ("gap_tolerance", self.gap_tolerance),
            ("feasibility_tolerance", self.feasibility_tolerance),
        ] {
            if value >= 1.0 {
                return bad(field, value, "must be below 1");
            }
        }
        if self.max_iterations == 0 {
            return bad("max_iterations", 0.0, "must be at least 1");
        }
        Ok(())
    }

    fn solver_settings(&self) -> DefaultSettings<f64> {
        DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(self.max_iterations)
            .tol_gap_abs(self.gap_tolerance)
            .tol_gap_rel(self.gap_tolerance)
            .tol_feas(self.feasibility_tolerance)
            // Data updates are refused once presolve or zero-dropping changed the structure.
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .build()
            .expect("every field set here is valid for Clarabel")
    }
}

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

/// How a relaxation solve ended without a usable answer: Clarabel's status, by its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum SolverFailure {
    /// The solver did not run.
    Unsolved,
    /// Certificate of primal infeasibility (cannot happen for a valid grid: a path is feasible).
    PrimalInfeasible,
    /// Certificate of dual infeasibility (cannot happen: the objective is bounded).
    DualInfeasible,
    /// Primal infeasibility at reduced accuracy.
    AlmostPrimalInfeasible,
    /// Dual infeasibility at reduced accuracy.
    AlmostDualInfeasible,
    /// The iteration limit ([`RelaxSettings::max_iterations`]) was reached.
    MaxIterations,
    /// The time limit was reached.
    MaxTime,
    /// A numerical error in the solver.
    NumericalError,
    /// The solver stopped for lack of progress.
    InsufficientProgress,
    /// A user callback stopped the solver.
    CallbackTerminated,
}

impl std::fmt::Display for SolverFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(self, f)
    }
}

/// Maps Clarabel's status to the project's: `Solved` and `AlmostSolved` are answers, everything
/// else a failure named as Clarabel names it.
pub fn classify_status(status: SolverStatus) -> Result<RelaxStatus, SolverFailure> {
    match status {
        SolverStatus::Solved => Ok(RelaxStatus::Solved),
        SolverStatus::AlmostSolved => Ok(RelaxStatus::AlmostSolved),
        SolverStatus::Unsolved => Err(SolverFailure::Unsolved),
        SolverStatus::PrimalInfeasible => Err(SolverFailure::PrimalInfeasible),
        SolverStatus::DualInfeasible => Err(SolverFailure::DualInfeasible),
        SolverStatus::AlmostPrimalInfeasible => Err(SolverFailure::AlmostPrimalInfeasible),
        SolverStatus::AlmostDualInfeasible => Err(SolverFailure::AlmostDualInfeasible),
        SolverStatus::MaxIterations => Err(SolverFailure::MaxIterations),
        SolverStatus::MaxTime => Err(SolverFailure::MaxTime),
        SolverStatus::NumericalError => Err(SolverFailure::NumericalError),
        SolverStatus::InsufficientProgress => Err(SolverFailure::InsufficientProgress),
        SolverStatus::CallbackTerminated => Err(SolverFailure::CallbackTerminated),
    }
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
    /// Clarabel stopped without a usable solution.
    #[error("the relaxation solver stopped with status {status} after {iterations} iterations")]
    NotSolved {
        /// Clarabel's status.
        status: SolverFailure,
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
    /// For the smoothed program: d smoothed_kw / d(d, Pg, nu) in kW/m, kW/kW, kW/m³ (envelope
    /// theorem). `None` for the LP bound, which is only piecewise differentiable.
    pub gradient_kw: Option<[f64; 3]>,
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

    /// Gradient of value_kw / m_t(design) in kW/kg per (m, kW, m³), by the quotient rule with
    /// the mass model of MODEL §3. `None` for the LP bound.
    pub fn power_to_weight_gradient(
        &self,
        constants: &Constants,
        design: &Design,
    ) -> Option<[f64; 3]> {
        self.gradient_kw.map(|g| constants.power_to_weight_gradient(self.value_kw, g, design))
    }
}

/// Index arithmetic of the sparse program (module docs, "Sparse form").
#[derive(Debug, Clone, Copy)]
struct Layout {
    steps: usize,
    depths: usize,
}

impl Layout {
    fn cells(&self) -> usize {
        self.steps * self.depths
    }
    fn moves(&self) -> usize {
        self.steps - 1
    }
    /// First column of the pump slacks h, c (after w, vbar, zbar).
    fn slacks(&self) -> usize {
        self.cells() + 2 * self.steps
    }
    fn variables(&self) -> usize {
        self.slacks() + 2 * self.moves()
    }
    // Rows: the zero cone first.
    fn row_sum(&self, k: usize) -> usize {
        k
    }
    fn row_vbar(&self, k: usize) -> usize {
        self.steps + k
    }
    fn row_zbar(&self, k: usize) -> usize {
        2 * self.steps + k
    }
    fn equalities(&self) -> usize {
        3 * self.steps
    }
    fn row_lower(&self, cell: usize) -> usize {
        self.equalities() + cell
    }
    fn row_upper(&self, cell: usize) -> usize {
        self.equalities() + self.cells() + cell
    }
    fn row_fill_hi(&self, k: usize) -> usize {
        self.equalities() + 2 * self.cells() + k
    }
    fn row_fill_lo(&self, k: usize) -> usize {
        self.equalities() + 2 * self.cells() + self.steps + k
    }
    fn pump_base(&self) -> usize {
        self.equalities() + 2 * self.cells() + 2 * self.steps
    }
    fn row_hold(&self, k: usize) -> usize {
        self.pump_base() + (k - 1)
    }
    fn row_hold_sign(&self, k: usize) -> usize {
        self.pump_base() + self.moves() + (k - 1)
    }
    fn row_change(&self, k: usize) -> usize {
        self.pump_base() + 2 * self.moves() + (k - 1)
    }
    fn row_change_sign(&self, k: usize) -> usize {
        self.pump_base() + 3 * self.moves() + (k - 1)
    }
    fn rows(&self) -> usize {
        self.pump_base() + 4 * self.moves()
    }
}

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

/// The relaxation of one speed grid: sparsity structure built once, solved per design.
///
/// ```
/// use octcd::{cells::{Cells, SpeedGrid}, currents::CurrentField, model::Constants, plan};
/// use octcd::plan::Planner;
/// use octcd::relax::{RelaxSettings, Relaxation};
///
/// let constants = Constants::default();
/// let grid = SpeedGrid::new(&CurrentField::embedded_default(), &constants, 9).unwrap();
/// let mut relaxation = Relaxation::new(&grid, &constants, &RelaxSettings::default()).unwrap();
/// let design = constants.base_design();
/// let bound = relaxation.bound(&design).unwrap();
/// let smoothed = relaxation.smoothed(&design).unwrap();
/// let [d_kw_per_m, _pg, _nu] = smoothed.gradient_kw.unwrap();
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
    q: Vec<f64>,
    b: Vec<f64>,
    bound_solver: Option<DefaultSolver<f64>>,
    smoothed_solver: Option<DefaultSolver<f64>>,
}

/// What does not change with the design: the grid, the constants, the settings, A, the cones and
/// per-cell precomputations.
struct Program {
    grid: SpeedGrid,
    constants: Constants,
    settings: RelaxSettings,
    layout: Layout,
    /// P_rotor / d², kW/m²: ½ rho pi cp v³ / 4 / 1000 per cell.
    power_per_d2_kw: Vec<f64>,
    /// B_kj, design-independent.
    fill_fraction: Vec<f64>,
    /// Per step: (min_j B_kj - 1, max_j B_kj + 1), the slack fill bounds of out-of-envelope steps.
    slack_fill_bounds: Vec<(f64, f64)>,
    /// B0 = B_eq - kappa1 v_eq - kappa2 z_eq, so that Bbar = B0 + kappa1 vbar + kappa2 zbar.
    fill_offset: f64,
    a: CscMatrix<f64>,
    cones: Vec<SupportedConeT<f64>>,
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

impl Relaxation {
    /// Builds the sparsity structure for `grid` (A, P's pattern, cones) once.
    pub fn new(
        grid: &SpeedGrid,
        constants: &Constants,
        settings: &RelaxSettings,
    ) -> Result<Relaxation, RelaxError> {
        settings.validate()?;
        let (steps, depths) = (grid.steps(), grid.depth_count());
        if steps == 0 || depths < 2 {
            return Err(RelaxError::EmptyGrid { steps, depths });
        }
        let layout = Layout { steps, depths };
        let c = constants;
        let fill_fraction: Vec<f64> = grid
            .speed_m_s
            .iter()
            .enumerate()
            .map(|(cell, &v)| c.fill_fraction(v, grid.depths_m[cell % depths]))
            .collect();
        let slack_fill_bounds = fill_fraction
            .chunks(depths)
            .map(|row| {
                let (lo, hi) =
                    row.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &b| {
                        (lo.min(b), hi.max(b))
                    });
                (lo - 1.0, hi + 1.0)
            })
            .collect();
        // P_rotor / d² per cell: the rotor law at d = 1 m.
        let per_d2 = c.rotor_power_per_speed_cubed_kw(1.0);
        let power_per_d2_kw = grid.speed_m_s.iter().map(|&v| per_d2 * v * v * v).collect();
        // B0 = B(v = 0, z = 0), so that Bbar = B0 + kappa1 vbar + kappa2 zbar.
        let fill_offset = c.fill_fraction(0.0, 0.0);

        let nvar = layout.variables();
        // P: the diagonal of the w block; its values are set per program (0 for the LP).
        let p = CscMatrix::new(
            nvar,
            nvar,
            (0..=nvar).map(|col| col.min(layout.cells())).collect(),
            (0..layout.cells()).collect(),
            vec![0.0; layout.cells()],
        );
        let a = constraint_matrix(&layout, grid, constants);
        let cones = vec![
            SupportedConeT::ZeroConeT(layout.equalities()),
            SupportedConeT::NonnegativeConeT(layout.rows() - layout.equalities()),
        ];
        let mut b = vec![0.0; layout.rows()];
        b[..steps].fill(1.0);
        let program = Program {
            grid: grid.clone(),
            constants: constants.clone(),
            settings: settings.clone(),
            layout,
            power_per_d2_kw,
            fill_fraction,
            slack_fill_bounds,
            fill_offset,
            a,
            cones,
        };
        Ok(Relaxation {
            program,
            p,
            q: vec![0.0; nvar],
            b,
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

    /// [`Relaxation::bound`] or [`Relaxation::smoothed`].
    pub fn solve(&mut self, design: &Design, mode: RelaxMode) -> Result<RelaxSolution, RelaxError> {
        let start = Instant::now();
        let program = &self.program;
        let cells = Cells::new(&program.grid, &program.constants, design);
        program.set_values(design, &cells, mode, &mut self.q, &mut self.b);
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
                solver
            }
            _ => {
                self.p.nzval.fill(penalty);
                let solver = DefaultSolver::new(
                    &self.p,
                    &self.q,
                    &program.a,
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
            RelaxMode::Smoothed => (primal_kw, Some(program.gradient(design, &cells, x, z))),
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
        };
        if !settings.reuse_solver || !solver.is_data_update_allowed() {
            *slot = None;
        }
        Ok(RelaxSolution { wall_s: start.elapsed().as_secs_f64(), ..result })
    }
}

impl Program {
    /// The data of cell `cell` (in step `k`) for the smoothed program: g, u and their design
    /// derivatives.
    fn smooth_cell(&self, design: &Design, in_envelope: bool, cell: usize) -> SmoothCell {
        if !in_envelope {
            return SmoothCell { g_kw: 0.0, u: 1.0, ..SmoothCell::default() };
        }
        let c = &self.constants;
        let s = &self.settings;
        let d = design.rotor_diameter_m;
        let rotor_kw = self.power_per_d2_kw[cell] * d * d;
        let (g_kw, dg_dx) =
            smooth_min(rotor_kw, design.generator_rating_kw, s.generator_smoothing_kw);
        let ratio = design.tank_volume_m3 / c.base_tank_volume_m3;
        let b = self.fill_fraction[cell];
        let (upper, dupper) = fill_ramp(c.max_fill_fraction * ratio - b, s.fill_smoothing);
        let dupper_dnu = dupper * c.max_fill_fraction / c.base_tank_volume_m3;
        // B_min = 0 (Table I): the lower condition B >= 0 does not move with the design, so it
        // stays hard. Otherwise it gets the same ramp as the upper one.
        let (lower, dlower_dnu) = if c.min_fill_fraction == 0.0 {
            (if b >= 0.0 { 1.0 } else { 0.0 }, 0.0)
        } else {
            let (f, df) = fill_ramp(b - c.min_fill_fraction * ratio, s.fill_smoothing);
            (f, -df * c.min_fill_fraction / c.base_tank_volume_m3)
        };
        let (u, du_dnu) = match upper * lower {
            u if u < INTERIOR_MARGIN => (INTERIOR_MARGIN, 0.0),
            u => (u, dupper_dnu * lower + upper * dlower_dnu),
        };
        SmoothCell {
            g_kw,
            dg_dd: dg_dx * 2.0 * self.power_per_d2_kw[cell] * d,
            dg_dpg: 1.0 - dg_dx,
            u,
            du_dnu,
        }
    }

    /// Sets q and b for `design` (A and the cones never change).
    fn set_values(
        &self,
        design: &Design,
        cells: &Cells<'_>,
        mode: RelaxMode,
        q: &mut [f64],
        b: &mut [f64],
    ) {
        let l = self.layout;
        let k_inv = 1.0 / l.steps as f64;
        let c = &self.constants;
        let ratio = design.tank_volume_m3 / c.base_tank_volume_m3;
        for k in 0..l.steps {
            let inside = cells.in_envelope[k];
            for j in 0..l.depths {
                let cell = k * l.depths + j;
                let (g_kw, u) = match mode {
                    // A forbidden cell may hold INTERIOR_MARGIN of the step and earns nothing
                    // there: a superset of the masked LP, so still an upper bound.
                    RelaxMode::Bound => match cells.allowed[cell] {
                        true => (cells.p_oct_kw[cell], 1.0),
                        false => (0.0, INTERIOR_MARGIN),
                    },
                    RelaxMode::Smoothed => {
                        let s = self.smooth_cell(design, inside, cell);
                        (s.g_kw, s.u)
                    }
                };
                q[cell] = -g_kw * k_inv;
                b[l.row_upper(cell)] = u;
            }
            let (lo, hi) = if inside {
                (c.min_fill_fraction * ratio, c.max_fill_fraction * ratio)
            } else {
                self.slack_fill_bounds[k]
            };
            b[l.row_fill_hi(k)] = hi - self.fill_offset;
            b[l.row_fill_lo(k)] = self.fill_offset - lo;
        }
        q[l.cells()..l.slacks()].fill(0.0);
        q[l.slacks()..].fill(k_inv);
    }

    /// d smoothed_kw / d(d, Pg, nu) from the optimal weights and duals (module docs, "Gradient").
    fn gradient(&self, design: &Design, cells: &Cells<'_>, x: &[f64], z: &[f64]) -> [f64; 3] {
        let l = self.layout;
        let c = &self.constants;
        let k_inv = 1.0 / l.steps as f64;
        let mut grad = [0.0; 3];
        for k in 0..l.steps {
            let inside = cells.in_envelope[k];
            if !inside {
                continue; // g = 0, u = 1 and slack fill rows: nothing moves with the design
            }
            for j in 0..l.depths {
                let cell = k * l.depths + j;
                let s = self.smooth_cell(design, inside, cell);
                grad[0] += x[cell] * s.dg_dd * k_inv;
                grad[1] += x[cell] * s.dg_dpg * k_inv;
                grad[2] += z[l.row_upper(cell)] * s.du_dnu;
            }
            // b_hi = B_max nu/nu_b - B0, b_lo = B0 - B_min nu/nu_b.
            grad[2] += z[l.row_fill_hi(k)] * c.max_fill_fraction / c.base_tank_volume_m3;
            grad[2] -= z[l.row_fill_lo(k)] * c.min_fill_fraction / c.base_tank_volume_m3;
        }
        grad
    }
}

/// One cell's data in the smoothed program.
#[derive(Debug, Clone, Copy, Default)]
struct SmoothCell {
    g_kw: f64,
    dg_dd: f64,
    dg_dpg: f64,
    u: f64,
    du_dnu: f64,
}

/// A, column by column (module docs, "Sparse form"); rows within a column are increasing.
fn constraint_matrix(l: &Layout, grid: &SpeedGrid, c: &Constants) -> CscMatrix<f64> {
    let nvar = l.variables();
    let nnz = 5 * l.cells() + 2 * (3 * l.steps + 2 * l.moves()) + 4 * l.moves();
    let mut colptr = Vec::with_capacity(nvar + 1);
    let mut rowval = Vec::with_capacity(nnz);
    let mut nzval = Vec::with_capacity(nnz);
    colptr.push(0);
    let mut column = |entries: &[(usize, f64)]| {
        for &(row, value) in entries {
            rowval.push(row);
            nzval.push(value);
        }
        colptr.push(rowval.len());
    };
    for k in 0..l.steps {
        for (j, &z) in grid.depths_m.iter().enumerate() {
            let cell = k * l.depths + j;
            column(&[
                (l.row_sum(k), 1.0),
                (l.row_vbar(k), grid.speed_m_s[cell]),
                (l.row_zbar(k), z),
                (l.row_lower(cell), -1.0),
                (l.row_upper(cell), 1.0),
            ]);
        }
    }
    let zeta = c.pump_energy_full_change_kwh;
    let hold_kw_per_m_s = zeta * c.fill_per_speed_s_per_m / grid.dt_h;
    let change_kw_per_m = zeta * c.fill_per_depth_per_m / grid.dt_h;
    // vbar_k then zbar_k: the definition row, the two fill rows, and the pump rows of the moves
    // into k (coefficient +) and out of k (coefficient -).
    type RowOf = fn(&Layout, usize) -> usize;
    let means: [(RowOf, RowOf, f64, f64); 2] = [
        (Layout::row_vbar, Layout::row_hold, c.fill_per_speed_s_per_m, hold_kw_per_m_s),
        (Layout::row_zbar, Layout::row_change, c.fill_per_depth_per_m, change_kw_per_m),
    ];
    for (definition_row, pump_row, fill_coeff, pump_coeff) in means {
        for k in 0..l.steps {
            let mut entries = vec![
                (definition_row(l, k), -1.0),
                (l.row_fill_hi(k), fill_coeff),
                (l.row_fill_lo(k), -fill_coeff),
            ];
            if k >= 1 {
                entries.push((pump_row(l, k), pump_coeff));
            }
            if k + 1 < l.steps {
                entries.push((pump_row(l, k + 1), -pump_coeff));
            }
            column(&entries);
        }
    }
    for k in 1..l.steps {
        column(&[(l.row_hold(k), -1.0), (l.row_hold_sign(k), -1.0)]);
    }
    for k in 1..l.steps {
        column(&[(l.row_change(k), -1.0), (l.row_change_sign(k), -1.0)]);
    }
    CscMatrix::new(l.rows(), nvar, colptr, rowval, nzval)
}

/// The relaxation as a [`Planner`]: solves the LP or the smoothed program at its design and
/// returns the rounded path ([`RelaxSolution::rounded_path`]).
///
/// When the solver stops without a solution (or the cells were not built from this planner's
/// design) `plan` returns the error; [`RelaxedPlanner::last`] keeps the last outcome and
/// [`RelaxedPlanner::try_plan`] also returns the solution (bound, gradient, status).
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
        let own = Cells::new(cells.grid, &self.constants, &self.design);
        if own.allowed != cells.allowed || own.p_oct_kw != cells.p_oct_kw {
            return Err(RelaxError::CellsMismatch);
        }
        let relaxation = match &mut self.relaxation {
            Some(r) if *r.grid() == *cells.grid => r,
            slot => slot.insert(Relaxation::new(cells.grid, &self.constants, &self.settings)?),
        };
        let solution = relaxation.solve(&self.design, self.mode)?;
        Ok((solution.rounded_path(cells), solution))
    }
}

impl Planner for RelaxedPlanner {
    fn plan(&mut self, cells: &Cells<'_>) -> Result<Vec<usize>, PlanError> {
        let outcome = self.try_plan(cells);
        let path = outcome
            .as_ref()
            .map(|(path, _)| path.clone())
            .map_err(|e| PlanError(Box::new(e.clone())));
        self.last = Some(outcome.map(|(_, solution)| solution));
        path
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
        for (status, failure) in [
            (Unsolved, SolverFailure::Unsolved),
            (PrimalInfeasible, SolverFailure::PrimalInfeasible),
            (DualInfeasible, SolverFailure::DualInfeasible),
            (AlmostPrimalInfeasible, SolverFailure::AlmostPrimalInfeasible),
            (AlmostDualInfeasible, SolverFailure::AlmostDualInfeasible),
            (MaxIterations, SolverFailure::MaxIterations),
            (MaxTime, SolverFailure::MaxTime),
            (NumericalError, SolverFailure::NumericalError),
            (InsufficientProgress, SolverFailure::InsufficientProgress),
            (CallbackTerminated, SolverFailure::CallbackTerminated),
        ] {
            assert_eq!(classify_status(status), Err(failure));
            assert_eq!(failure.to_string(), format!("{status:?}"));
        }
    }

    #[test]
    fn settings_validation_names_the_field() {
        let s = RelaxSettings { fill_smoothing: 0.0, ..RelaxSettings::default() };
        assert_eq!(s.validate().unwrap_err().field, "fill_smoothing");
        let s = RelaxSettings { gap_tolerance: f64::NAN, ..RelaxSettings::default() };
        assert_eq!(s.validate().unwrap_err().field, "gap_tolerance");
        let s = RelaxSettings { max_iterations: 0, ..RelaxSettings::default() };
        assert_eq!(s.validate().unwrap_err().field, "max_iterations");
        assert!(RelaxSettings::default().validate().is_ok());
        let parsed: RelaxSettings = toml::from_str("weight_penalty_kw = 2.0").unwrap();
        assert_eq!(parsed.weight_penalty_kw, 2.0);
        assert!(toml::from_str::<RelaxSettings>("lambda = 2.0").is_err());
    }
}
