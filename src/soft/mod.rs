//! The soft DP (docs/model.md §7.2): the exact DP's cells and moves with the max over paths
//! replaced by a log-sum-exp at a temperature gamma (kW), the generator cap and the upper fill
//! mask smoothed with the relaxation's kernels ([`crate::smoothing`]). Its value
//!
//! ```text
//! S = (gamma/K) ln sum over paths of prod_k u_(k,j_k) exp( [sum_k g_(k,j_k) - sum_k c_(k,j_(k-1),j_k)] / gamma )
//! ```
//!
//! is smooth in the design, and its gradient follows from the cell marginals of one
//! forward-backward pass (envelope theorem): a differentiable inner solve that costs a few exact
//! DPs, where the Clarabel relaxation costs hundreds.
//!
//! Both passes run step by step with each step's values scaled or shifted in log space, and a
//! step's transition uses a factored kernel (no exponential per move) where every move is
//! permitted and the step's cost range is representable, a log-space kernel elsewhere: why that
//! is exact, the entropy-regularized program the value solves, the gradient and the measurements
//! behind the defaults are in docs/model.md §7.2.
//!
//! The settings, the solve (value and marginals) and the planner are here; the per-cell
//! formulas are in `cell_model.rs`, the factor cache, the per-step structure and the two
//! passes with their kernels in `passes.rs`.

mod cell_model;
mod passes;
mod sums;

use serde::{Deserialize, Serialize};

use crate::cells::Cells;
use crate::deadline::{Deadline, DeadlinePassed, DeadlineTicker};
use crate::dp::DpPlanner;
use crate::model::{Constants, DesignVector, InvalidSetting};
use crate::smoothing::CellSlopes;
use cell_model::CellModel;
use passes::{FactorCache, Pass, Workspace, log_sum_exp, max, structure};
use sums::wide_available;

/// Smoothing of the soft DP, read from the scenario's `[soft]` table and validated once.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SoftSettings {
    /// gamma, kW: temperature of the log-sum-exp over paths, in [1e-3, 1e3] kW.
    pub temperature_kw: f64,
    /// mu, kW: width of the smooth generator cap ([`smooth_min`]); 0 gives the hard cap.
    ///
    /// [`smooth_min`]: crate::smoothing::smooth_min
    pub generator_smoothing_kw: f64,
    /// tau, fill fraction: width of the smooth upper fill mask ([`fill_ramp`]); 0 gives the
    /// hard mask.
    ///
    /// [`fill_ramp`]: crate::smoothing::fill_ramp
    pub fill_smoothing: f64,
}

impl Default for SoftSettings {
    /// Chosen by measurement on the embedded default data (the project's docs, model "Soft DP",
    /// give the sweep).
    fn default() -> Self {
        SoftSettings { temperature_kw: 10.0, generator_smoothing_kw: 5.0, fill_smoothing: 0.05 }
    }
}

/// The temperatures the soft DP is validated for, kW: below, the factored kernel never applies
/// and the value is the exact DP's to within 1e-3 kW; above, the soft value is far from any path.
pub const TEMPERATURE_RANGE_KW: (f64, f64) = (1e-3, 1e3);

/// Largest step cost range c_max/gamma for which the factored kernel is used (module docs).
pub const FACTORED_RANGE: f64 = 250.0;

impl SoftSettings {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), InvalidSetting> {
        let bad =
            |field, value, reason| Err(InvalidSetting { table: "soft", field, value, reason });
        let (lo, hi) = TEMPERATURE_RANGE_KW;
        if !(self.temperature_kw.is_finite() && (lo..=hi).contains(&self.temperature_kw)) {
            return bad("temperature_kw", self.temperature_kw, "must be between 1e-3 and 1e3 kW");
        }
        if !(self.generator_smoothing_kw.is_finite()
            && (0.0..=1000.0).contains(&self.generator_smoothing_kw))
        {
            return bad(
                "generator_smoothing_kw",
                self.generator_smoothing_kw,
                "must be between 0 and 1000 kW",
            );
        }
        if !(self.fill_smoothing.is_finite() && (0.0..=1.0).contains(&self.fill_smoothing)) {
            return bad("fill_smoothing", self.fill_smoothing, "must be between 0 and 1");
        }
        Ok(())
    }
}

/// What one soft solve returns.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SoftSolution {
    /// The soft value S, kW.
    pub value_kw: f64,
    /// dS/d(design), kW per unit of each component (envelope theorem, from the cell marginals).
    pub gradient_kw: DesignVector,
    /// Step transitions computed by the log kernel (slew-masked, or beyond the factored
    /// kernel's range).
    pub log_kernel_steps: usize,
    /// Steps where no move within the slew limit entered from a reached cell, so every move
    /// between occupiable cells was allowed (docs/model.md §6).
    pub slew_overrides: usize,
}

impl SoftSolution {
    /// Gradient of S / m_t(design) in kW/kg per unit of each component, by the quotient rule.
    pub fn power_to_weight_gradient(
        &self,
        constants: &Constants,
        design: &crate::model::Design,
    ) -> DesignVector {
        constants.power_to_weight_gradient(self.value_kw, &self.gradient_kw, design)
    }
}

/// Why a soft solve gave no value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SoftError {
    /// A setting is out of range.
    #[error(transparent)]
    Setting(#[from] InvalidSetting),
    /// The cells have no steps.
    #[error("the soft DP needs at least 1 step, got 0")]
    NoSteps,
    /// The value or gradient came out non-finite (data beyond the model's range).
    #[error("the soft DP value is not finite ({0}): check the data and settings")]
    NotFinite(f64),
    /// The solve's [`Deadline`] passed (or the work was interrupted) before it finished.
    #[error(transparent)]
    DeadlinePassed(#[from] DeadlinePassed),
}

/// What a soft solve computes beyond its value ([`SoftDp::solve_wanting`]): the gradient's
/// marginal pass costs about as much as the two passes of the value, and its cable component
/// a pass over every move of its own (the expected speed rises of the hold pump, whose
/// coefficient moves with the cable only, docs/model.md §11).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Wanted {
    /// The gradient (else only the value: a gradient-free method's solve).
    pub gradient: bool,
    /// Its cable component (a search that holds the cable does not use it).
    pub cable: bool,
}

impl Wanted {
    /// The value and the whole gradient.
    pub const ALL: Wanted = Wanted { gradient: true, cable: true };
}

/// The soft DP with its workspace: allocates on the first solve of a grid size and reuses it.
#[derive(Debug, Clone)]
pub struct SoftDp {
    settings: SoftSettings,
    cache: Option<FactorCache>,
    work: Workspace,
    /// Run the passes' AVX2 builds: where the processor has AVX2 (the same values, bit for bit).
    wide: bool,
}

impl SoftDp {
    /// A soft DP with `settings`, which are validated here.
    pub fn new(settings: SoftSettings) -> Result<SoftDp, SoftError> {
        settings.validate()?;
        Ok(SoftDp { settings, cache: None, work: Workspace::default(), wide: wide_available() })
    }

    /// The settings.
    pub fn settings(&self) -> &SoftSettings {
        &self.settings
    }

    /// The soft value and its design gradient for the design `cells` were built from, or
    /// [`SoftError::DeadlinePassed`] once `deadline` passes: it is read between steps, about
    /// every [`crate::plan::CHECK_TRANSITIONS`] transitions as the exact planners read theirs,
    /// in each of the solve's passes over the steps (so within about a millisecond of
    /// [`crate::plan::interrupt`] on an interruptible deadline).
    pub fn solve(
        &mut self,
        cells: &Cells<'_>,
        constants: &Constants,
        deadline: Deadline,
    ) -> Result<SoftSolution, SoftError> {
        self.solve_wanting(cells, constants, deadline, Wanted::ALL)
    }

    /// [`SoftDp::solve`] computing only what `wanted` asks beyond the value: a gradient not
    /// wanted, or its cable component, is NaN. The value, and every component computed, equal
    /// [`SoftDp::solve`]'s bit for bit.
    pub fn solve_wanting(
        &mut self,
        cells: &Cells<'_>,
        constants: &Constants,
        deadline: Deadline,
        wanted: Wanted,
    ) -> Result<SoftSolution, SoftError> {
        let (steps, n) = (cells.steps, cells.depth_count());
        if steps == 0 {
            return Err(SoftError::NoSteps);
        }
        // The per-cell terms cost an exponential and a logarithm or two a cell: about as much
        // as a dozen transitions.
        let mut ticker = DeadlineTicker::new(deadline, 12 * n);
        let gamma = self.settings.temperature_kw;
        if !self.cache.as_ref().is_some_and(|c| c.matches(cells, gamma)) {
            self.cache = Some(FactorCache::new(cells, gamma));
        }
        let w = &mut self.work;
        w.resize(steps, n);
        if wanted.gradient {
            w.slopes.resize(steps * n, CellSlopes::ZERO);
        }
        let model = CellModel::new(cells, constants, &self.settings);
        for k in 0..steps {
            ticker.step()?;
            let row = k * n..(k + 1) * n;
            let inside = cells.in_envelope[k];
            // The gradient's coefficients are kept for the marginal pass: computing them again
            // there cost more than storing them.
            if wanted.gradient {
                for ((cell, lw), sl) in
                    row.clone().zip(&mut w.weight[row.clone()]).zip(&mut w.slopes[row.clone()])
                {
                    let t = model.terms(inside, cell);
                    *lw = t.log_weight;
                    *sl = t.slopes;
                }
            } else {
                for (cell, lw) in row.clone().zip(&mut w.weight[row.clone()]) {
                    *lw = model.terms(inside, cell).log_weight;
                }
            }
            let top = max(&w.weight[row.clone()]);
            w.weight_shift[k] = top;
            for (s, &lw) in w.scaled_weight[row.clone()].iter_mut().zip(&w.weight[row]) {
                *s = (lw - top).exp();
            }
        }
        let cache = self.cache.as_ref().expect("set above");
        let slew_overrides = structure(cells, w, cache);
        let pass = Pass {
            cells,
            gamma,
            weight: &w.weight,
            scaled_weight: &w.scaled_weight,
            weight_shift: &w.weight_shift,
            transitions: &w.transitions,
            cache,
            deadline,
            wide: self.wide,
        };
        let [scratch_f, scratch_b] = &mut w.scratch;
        let (forward, backward) = (&mut w.forward, &mut w.backward);
        // The two passes are independent, but run one after the other: on two threads they were
        // slower here (docs/model.md §7.2, "Numerics").
        pass.backward(backward, scratch_b)?;
        let log_shift = pass.forward(forward, scratch_f)?;

        // The value: the forward shifts plus the log of what the last step holds.
        let last = (steps - 1) * n..steps * n;
        let tail = if pass.forward_scaled(steps - 1) {
            let held: f64 = w.forward[last.clone()]
                .iter()
                .zip(&w.scaled_weight[last])
                .map(|(t, o)| t * o)
                .sum();
            held.ln() + w.weight_shift[steps - 1]
        } else {
            log_sum_exp(last.map(|c| w.forward[c] + w.weight[c]))
        };
        let value_kw = gamma * (log_shift + tail) / steps as f64;
        let log_kernel_steps = w.transitions[1..].iter().filter(|t| !t.factored).count();
        if !wanted.gradient {
            if !value_kw.is_finite() {
                return Err(SoftError::NotFinite(value_kw));
            }
            let gradient_kw = DesignVector::repeat(f64::NAN);
            return Ok(SoftSolution { value_kw, gradient_kw, log_kernel_steps, slew_overrides });
        }

        // Marginals, step by step, and the envelope-theorem gradient, summed as the coefficients
        // of the design's few fixed directions (`CellSlopes`) and formed into a vector once.
        let mut total = CellSlopes::ZERO;
        let p = &mut w.scratch[0][..n];
        let mut ticker = DeadlineTicker::new(deadline, 12 * n);
        for k in 0..steps {
            ticker.step()?;
            if !cells.in_envelope[k] {
                continue; // g = 0 and u = 1 there: nothing moves with the design
            }
            let row = k * n;
            let (f_scaled, b_scaled) = (pass.forward_scaled(k), pass.backward_scaled(k));
            if f_scaled && b_scaled {
                for (j, pj) in p.iter_mut().enumerate() {
                    let c = row + j;
                    *pj = w.forward[c] * w.scaled_weight[c] * w.backward[c];
                }
            } else {
                let log = |x: f64, scaled: bool| if scaled { x.ln() } else { x };
                for (j, pj) in p.iter_mut().enumerate() {
                    let c = row + j;
                    *pj = log(w.forward[c], f_scaled) + w.weight[c] + log(w.backward[c], b_scaled);
                }
                let top = max(p);
                p.iter_mut().for_each(|pj| *pj = (*pj - top).exp());
            }
            // The step's marginal mass, and its weighted sum of the cells' dg + gamma d ln u.
            let (mut mass, mut step) = (0.0, CellSlopes::ZERO);
            for (j, &pj) in p.iter().enumerate() {
                if pj > 0.0 {
                    mass += pj;
                    step.add_scaled(&w.slopes[row + j], pj);
                }
            }
            total.add_scaled(&step, 1.0 / mass);
        }
        let (dg_kw, gamma_dlnu) = model.model.gradients(&total);
        let mut gradient_kw = dg_kw + gamma_dlnu;
        // The moves' costs depend on the design through the hold pump coefficient zeta kappa1/dt
        // when a component moves kappa1 (docs/model.md §5): their term is
        // -(d coefficient/d design) E[sum of speed rises].
        let cable = crate::model::DesignVar::CableLength.index();
        // The coefficient moves with the cable only (`Constants::fill_per_speed`): without the
        // cable's component the rises are not needed.
        let pump = &cells.hold_pump_gradient;
        let beyond_cable = (0..pump.len()).any(|i| i != cable && pump[i] != 0.0);
        if *pump != DesignVector::zeros() && (wanted.cable || beyond_cable) {
            let rise = pass.expected_rise(&w.forward, &w.backward, &mut w.scratch[0])?;
            gradient_kw -= cells.hold_pump_gradient * rise;
        }
        let mut gradient_kw = gradient_kw / steps as f64;
        for x in gradient_kw.iter().chain([&value_kw]) {
            if !x.is_finite() {
                return Err(SoftError::NotFinite(*x));
            }
        }
        if !wanted.cable {
            gradient_kw[cable] = f64::NAN;
        }
        Ok(SoftSolution { value_kw, gradient_kw, log_kernel_steps, slew_overrides })
    }
}

/// The soft DP as a [`Planner`](crate::plan::Planner): returns the exact DP's path (ties to the
/// shallower depth) and keeps the soft value and gradient at the same design in
/// [`SoftPlanner::last`].
#[derive(Debug, Clone)]
pub struct SoftPlanner {
    constants: Constants,
    soft: SoftDp,
    dp: DpPlanner,
    last: Option<SoftSolution>,
    deadline: Deadline,
}

impl SoftPlanner {
    /// A planner with `settings` (validated here) under `constants`.
    pub fn new(constants: Constants, settings: SoftSettings) -> Result<SoftPlanner, SoftError> {
        Ok(SoftPlanner {
            constants,
            soft: SoftDp::new(settings)?,
            dp: DpPlanner::default(),
            last: None,
            deadline: Deadline::INTERRUPTIBLE,
        })
    }

    /// This planner, giving up in [`Planner::plan`](crate::plan::Planner::plan) once `deadline`
    /// passes (default [`Deadline::INTERRUPTIBLE`]: no time limit, but
    /// [`crate::plan::interrupt`] stops it).
    pub fn with_deadline(self, deadline: Deadline) -> SoftPlanner {
        SoftPlanner { deadline, dp: self.dp.with_deadline(deadline), ..self }
    }

    /// The soft solution of the last plan.
    pub fn last(&self) -> Option<&SoftSolution> {
        self.last.as_ref()
    }

    /// The settings.
    pub fn settings(&self) -> &SoftSettings {
        self.soft.settings()
    }

    /// What [`Planner::plan`](crate::plan::Planner::plan) does: the soft solve, kept for
    /// [`SoftPlanner::last`], then the exact DP's path.
    pub(crate) fn plan_keeping_last(&mut self, cells: &Cells<'_>) -> Result<Vec<usize>, SoftError> {
        self.last = None;
        let solution = self.soft.solve(cells, &self.constants, self.deadline)?;
        self.last = Some(solution);
        Ok(self.dp.solve_until(cells, self.deadline)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The passes' AVX2 builds give the portable build's value and gradient bit for bit, on
    /// designs where the fill ramps, the generator cap and the cable's reach all move.
    #[test]
    fn wide_passes_equal_the_portable_ones() {
        use crate::cells::SpeedGrid;
        use crate::model::Design;
        use crate::synth::{SynthSettings, generate};
        if !wide_available() {
            return; // nothing to compare on this processor
        }
        let c = Constants::default();
        let field = generate(&SynthSettings { days: 20.0, ..Default::default() }).unwrap();
        for depths in [5, 17] {
            let grid = SpeedGrid::new(&field, &c, depths).unwrap();
            for design in [
                c.base_design(),
                Design::from_array([22.0, 507.0, 18.0, 607.0]),
                Design::from_array([18.0, 300.0, 12.0, 275.0]),
            ] {
                let cells = Cells::new(&grid, &c, &design);
                let mut wide = SoftDp::new(SoftSettings::default()).unwrap();
                let mut narrow = SoftDp { wide: false, ..wide.clone() };
                let a = wide.solve(&cells, &c, Deadline::NONE).unwrap();
                let b = narrow.solve(&cells, &c, Deadline::NONE).unwrap();
                assert_eq!(a.value_kw.to_bits(), b.value_kw.to_bits());
                for (x, y) in a.gradient_kw.iter().zip(b.gradient_kw.iter()) {
                    assert_eq!(x.to_bits(), y.to_bits(), "{design:?} on {depths} depths");
                }
            }
        }
    }

    #[test]
    fn settings_validation_names_the_field() {
        let bad = |s: SoftSettings| s.validate().unwrap_err().field;
        let d = SoftSettings::default();
        assert_eq!(bad(SoftSettings { temperature_kw: 0.0, ..d.clone() }), "temperature_kw");
        assert_eq!(bad(SoftSettings { temperature_kw: 2e3, ..d.clone() }), "temperature_kw");
        assert_eq!(bad(SoftSettings { temperature_kw: f64::NAN, ..d.clone() }), "temperature_kw");
        assert_eq!(
            bad(SoftSettings { generator_smoothing_kw: -1.0, ..d.clone() }),
            "generator_smoothing_kw"
        );
        assert_eq!(bad(SoftSettings { fill_smoothing: 1.5, ..d.clone() }), "fill_smoothing");
        assert!(d.validate().is_ok());
        assert!(
            SoftSettings { generator_smoothing_kw: 0.0, fill_smoothing: 0.0, ..d }
                .validate()
                .is_ok()
        );
        assert!(toml::from_str::<SoftSettings>("gamma = 2.0").is_err());
    }
}
