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
//! DPs, where the Clarabel relaxation costs hundreds. The derivation, the entropy-regularized
//! program it solves and the numerical scheme are in the project's docs (model, "Soft DP").
//!
//! # Numerics
//!
//! Both passes run in log space, one step at a time, each step's values shifted so that their
//! maximum is 0 (the shifts are summed apart, with compensation, for the value). A step's
//! transition LSE_i(x_i - c_ij/gamma) is computed by one of two kernels:
//!
//! - the **factored kernel** needs no exponential per move. exp(-c_ij/gamma) factors as
//!   D_ij min(1, E_j F_i), with D_ij = exp(-P_CD(i, j)/gamma) (depths only), E_j =
//!   exp(-h (v_j - r)/gamma) and F_i = exp(h (v_i - r)/gamma) (h = zeta kappa1/dt, r a reference
//!   speed of the step), so the sum over i is n multiply-adds per cell after n exponentials per
//!   step. It is used where every move of the step is permitted and the step's cost range
//!   c_max/gamma is at most [`FACTORED_RANGE`]: then every factor is representable, every cell
//!   of the step receives at least exp(-c_max/gamma) of the largest predecessor, and a
//!   predecessor whose weight underflows (below e^-745 of the largest) carries at most
//!   e^(c_max/gamma - 745) < 1e-200 of the mass it would have carried, since the largest
//!   predecessor can reach every cell it reaches at most c_max dearer.
//! - the **log kernel** computes each LSE with its own maximum, one exponential per move:
//!   exact for any gamma, and the one that applies the slew limit's mask (a restricted step
//!   is exactly where the underflow argument above fails).
//!
//! The factored kernel's E, F and D depend only on the grid, the constants and gamma, so they
//! are cached across designs. The two passes are independent given the per-step structure
//! (which moves are permitted), so they run on two threads where the grid is large enough.

use serde::{Deserialize, Serialize};

use crate::cells::Cells;
use crate::model::{Constants, InvalidSetting};
use crate::plan::{DpPlanner, PlanError, Planner};
use crate::smoothing::{fill_ramp, smooth_min};

/// Smoothing of the soft DP, read from the scenario's `[soft]` table and validated once.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SoftSettings {
    /// gamma, kW: temperature of the log-sum-exp over paths, in [1e-3, 1e3] kW.
    pub temperature_kw: f64,
    /// mu, kW: width of the smooth generator cap ([`smooth_min`]); 0 gives the hard cap.
    pub generator_smoothing_kw: f64,
    /// tau, fill fraction: width of the smooth upper fill mask ([`fill_ramp`]); 0 gives the
    /// hard mask.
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

/// Grids with at least this many moves (K n_z²) run the two passes on two threads; below it the
/// thread hand-off costs more than it saves (measured: the project's docs, "Soft DP").
pub const PARALLEL_MIN_MOVES: usize = 40_000;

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
    /// dS/d(d, Pg, nu) in kW/m, kW/kW, kW/m³ (envelope theorem, from the cell marginals).
    pub gradient_kw: [f64; 3],
    /// Step transitions computed by the log kernel (slew-masked, or beyond the factored
    /// kernel's range).
    pub log_kernel_steps: usize,
    /// Steps where no move within the slew limit entered from a reached cell, so every move
    /// between occupiable cells was allowed (docs/model.md §6).
    pub slew_overrides: usize,
}

impl SoftSolution {
    /// Gradient of S / m_t(design) in kW/kg per (m, kW, m³), by the quotient rule.
    pub fn power_to_weight_gradient(
        &self,
        constants: &Constants,
        design: &crate::model::Design,
    ) -> [f64; 3] {
        constants.power_to_weight_gradient(self.value_kw, self.gradient_kw, design)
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
}

/// Per-step structure of one design: which kernel computes the transition into step k, and
/// whether the slew limit masks its moves.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Transition {
    /// Use the factored kernel (else the log kernel).
    factored: bool,
    /// Moves beyond the slew limit are forbidden at this step.
    slew_masked: bool,
}

/// What the factored kernel needs that does not depend on the design (module docs).
#[derive(Debug, Clone, PartialEq)]
struct FactorCache {
    speeds_m_s: Vec<f64>,
    depths_m: Vec<f64>,
    temperature_kw: f64,
    hold_kw_per_m_s: f64,
    change_pump_kw: Vec<f64>,
    /// E_kj, `[k * n + j]`, for the transition into step k.
    into: Vec<f64>,
    /// F_ki, `[k * n + i]`: the factor of cell (k-1, i) in the transition into step k.
    from: Vec<f64>,
    /// D `[to * n + from]` = exp(-P_CD/gamma), and its transpose `[from * n + to]`.
    change: Vec<f64>,
    change_t: Vec<f64>,
    /// Whether transition k's cost range permits the factored kernel.
    in_range: Vec<bool>,
}

/// Bitwise equality of two slices (a plain compare, which vectorizes; f64's == does not).
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

impl FactorCache {
    fn matches(&self, cells: &Cells<'_>, temperature_kw: f64) -> bool {
        self.temperature_kw == temperature_kw
            && self.hold_kw_per_m_s == cells.hold_pump_kw_per_m_s
            && self.change_pump_kw == cells.change_pump_kw
            && same_bits(&self.depths_m, &cells.grid.depths_m)
            && same_bits(&self.speeds_m_s, &cells.grid.speed_m_s)
    }

    fn new(cells: &Cells<'_>, temperature_kw: f64) -> FactorCache {
        let (steps, n) = (cells.steps, cells.depth_count());
        let speed = &cells.grid.speed_m_s;
        let h = cells.hold_pump_kw_per_m_s / temperature_kw;
        let change_max = cells.change_pump_kw.iter().copied().fold(0.0, f64::max);
        let change: Vec<f64> =
            cells.change_pump_kw.iter().map(|c| (-c / temperature_kw).exp()).collect();
        let mut change_t = vec![0.0; n * n];
        for to in 0..n {
            for from in 0..n {
                change_t[from * n + to] = change[to * n + from];
            }
        }
        let mut into = vec![0.0; steps * n];
        let mut from = vec![0.0; steps * n];
        let mut in_range = vec![false; steps];
        for k in 1..steps {
            let rows = &speed[(k - 1) * n..(k + 1) * n];
            let (lo, hi) = rows
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
            let range = h * (hi - lo) + change_max / temperature_kw;
            in_range[k] = range <= FACTORED_RANGE;
            if in_range[k] {
                let reference = 0.5 * (lo + hi);
                for j in 0..n {
                    into[k * n + j] = (-h * (speed[k * n + j] - reference)).exp();
                    from[k * n + j] = (h * (speed[(k - 1) * n + j] - reference)).exp();
                }
            }
        }
        FactorCache {
            speeds_m_s: speed.clone(),
            depths_m: cells.grid.depths_m.clone(),
            temperature_kw,
            hold_kw_per_m_s: cells.hold_pump_kw_per_m_s,
            change_pump_kw: cells.change_pump_kw.clone(),
            into,
            from,
            change,
            change_t,
            in_range,
        }
    }
}

/// The soft DP with its workspace: allocates on the first solve of a grid size and reuses it.
#[derive(Debug, Clone)]
pub struct SoftDp {
    settings: SoftSettings,
    cache: Option<FactorCache>,
    work: Workspace,
}

impl SoftDp {
    /// A soft DP with `settings`, which are validated here.
    pub fn new(settings: SoftSettings) -> Result<SoftDp, SoftError> {
        settings.validate()?;
        Ok(SoftDp { settings, cache: None, work: Workspace::default() })
    }

    /// The settings.
    pub fn settings(&self) -> &SoftSettings {
        &self.settings
    }

    /// The soft value and its design gradient for the design `cells` were built from.
    pub fn solve(
        &mut self,
        cells: &Cells<'_>,
        constants: &Constants,
    ) -> Result<SoftSolution, SoftError> {
        let (steps, n) = (cells.steps, cells.depth_count());
        if steps == 0 {
            return Err(SoftError::NoSteps);
        }
        let gamma = self.settings.temperature_kw;
        if !self.cache.as_ref().is_some_and(|c| c.matches(cells, gamma)) {
            self.cache = Some(FactorCache::new(cells, gamma));
        }
        let w = &mut self.work;
        w.resize(steps, n);
        let model = CellModel::new(cells, constants, &self.settings);
        for k in 0..steps {
            let row = k * n..(k + 1) * n;
            let inside = cells.in_envelope[k];
            for (cell, lw) in row.clone().zip(&mut w.weight[row.clone()]) {
                *lw = model.terms(inside, cell).log_weight;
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
        };
        let [scratch_f, scratch_b] = &mut w.scratch;
        let (forward, backward) = (&mut w.forward, &mut w.backward);
        let log_shift = if steps * n * n >= PARALLEL_MIN_MOVES {
            rayon::join(|| pass.forward(forward, scratch_f), || pass.backward(backward, scratch_b))
                .0
        } else {
            pass.backward(backward, scratch_b);
            pass.forward(forward, scratch_f)
        };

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

        // Marginals, step by step, and the envelope-theorem gradient.
        let mut gradient_kw = [0.0; 3];
        let p = &mut w.scratch[0][..n];
        for k in 0..steps {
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
            let mut step = [0.0; 4];
            for (j, &pj) in p.iter().enumerate() {
                if pj > 0.0 {
                    let t = model.terms(true, row + j);
                    step[0] += pj;
                    step[1] += pj * t.dg_dd;
                    step[2] += pj * t.dg_dpg;
                    step[3] += pj * t.dlnu_dnu;
                }
            }
            gradient_kw[0] += step[1] / step[0];
            gradient_kw[1] += step[2] / step[0];
            gradient_kw[2] += gamma * step[3] / step[0];
        }
        let gradient_kw = gradient_kw.map(|g| g / steps as f64);
        for x in gradient_kw.iter().chain([&value_kw]) {
            if !x.is_finite() {
                return Err(SoftError::NotFinite(*x));
            }
        }
        let log_kernel_steps = w.transitions[1..].iter().filter(|t| !t.factored).count();
        Ok(SoftSolution { value_kw, gradient_kw, log_kernel_steps, slew_overrides })
    }
}

/// The soft DP's arrays, sized on the first solve of a grid and reused.
#[derive(Debug, Clone, Default)]
struct Workspace {
    /// ln of each cell's own weight: g/gamma + ln u (-inf where u = 0).
    weight: Vec<f64>,
    /// The same scaled per step: exp(weight - weight_shift).
    scaled_weight: Vec<f64>,
    /// Per step: the largest ln weight.
    weight_shift: Vec<f64>,
    /// Forward values: what arrives in each cell, its own weight excluded, per step either
    /// scaled (largest 1) or as a shifted log ([`Pass::forward_scaled`]).
    forward: Vec<f64>,
    /// Backward values: what leaves each cell, its own weight excluded, scaled or log
    /// ([`Pass::backward_scaled`]).
    backward: Vec<f64>,
    transitions: Vec<Transition>,
    /// Reached cells of two consecutive steps, for the slew override.
    reached: [Vec<bool>; 2],
    scratch: [Vec<f64>; 2],
}

impl Workspace {
    fn resize(&mut self, steps: usize, n: usize) {
        for v in [&mut self.weight, &mut self.scaled_weight, &mut self.forward, &mut self.backward]
        {
            v.resize(steps * n, 0.0);
        }
        self.weight_shift.resize(steps, 0.0);
        self.transitions.resize(steps, Transition::default());
        for r in &mut self.reached {
            r.resize(n, false);
        }
        for s in &mut self.scratch {
            s.resize(2 * n, 0.0);
        }
    }
}

/// One cell's soft data (docs/model.md §7): ln of its weight and the design derivatives.
#[derive(Debug, Clone, Copy)]
struct CellTerms {
    /// g/gamma + ln u, -inf where the cell may not be occupied.
    log_weight: f64,
    /// dg/dd, kW/m.
    dg_dd: f64,
    /// dg/dPg.
    dg_dpg: f64,
    /// d ln u / d nu, 1/m³.
    dlnu_dnu: f64,
}

/// The per-cell formulas of one design.
struct CellModel<'c, 'g> {
    cells: &'c Cells<'g>,
    inverse_gamma: f64,
    two_over_d: f64,
    settings: &'c SoftSettings,
    rotor_kw_per_v3: f64,
    fill_lo: f64,
    fill_hi: f64,
    /// d(B_max nu/nu_b)/d nu.
    dfill_hi_dnu: f64,
}

impl<'c, 'g> CellModel<'c, 'g> {
    fn new(cells: &'c Cells<'g>, constants: &Constants, settings: &'c SoftSettings) -> Self {
        let design = &cells.design;
        let (fill_lo, fill_hi) = constants.fill_bounds(design.tank_volume_m3);
        CellModel {
            cells,
            inverse_gamma: 1.0 / settings.temperature_kw,
            two_over_d: 2.0 / design.rotor_diameter_m,
            settings,
            rotor_kw_per_v3: constants.rotor_power_per_speed_cubed_kw(design.rotor_diameter_m),
            fill_lo,
            fill_hi,
            dfill_hi_dnu: constants.max_fill_fraction / constants.base_tank_volume_m3,
        }
    }

    /// The terms of `cell`, in a step that is `in_envelope` or not.
    #[inline]
    fn terms(&self, in_envelope: bool, cell: usize) -> CellTerms {
        if !in_envelope {
            return CellTerms { log_weight: 0.0, dg_dd: 0.0, dg_dpg: 0.0, dlnu_dnu: 0.0 };
        }
        let design = &self.cells.design;
        let v = self.cells.grid.speed_m_s[cell];
        let rotor_kw = self.rotor_kw_per_v3 * v * v * v;
        let (g_kw, dg_dx) =
            smooth_min(rotor_kw, design.generator_rating_kw, self.settings.generator_smoothing_kw);
        let b = self.cells.fill_fraction[cell];
        let (u, du_dmargin) = if b >= self.fill_lo {
            fill_ramp(self.fill_hi - b, self.settings.fill_smoothing)
        } else {
            (0.0, 0.0)
        };
        if u <= 0.0 {
            return CellTerms {
                log_weight: f64::NEG_INFINITY,
                dg_dd: 0.0,
                dg_dpg: 0.0,
                dlnu_dnu: 0.0,
            };
        }
        CellTerms {
            log_weight: g_kw * self.inverse_gamma + if u < 1.0 { u.ln() } else { 0.0 },
            dg_dd: dg_dx * rotor_kw * self.two_over_d,
            dg_dpg: 1.0 - dg_dx,
            dlnu_dnu: du_dmargin * self.dfill_hi_dnu / u,
        }
    }
}

/// Decides each transition's kernel and slew mask for this design (docs/model.md §6 slew rule on the
/// occupiable cells) and returns the number of slew overrides.
fn structure(cells: &Cells<'_>, w: &mut Workspace, cache: &FactorCache) -> usize {
    let n = cells.depth_count();
    let limit = cells.fill_slew_limit;
    let weight = &w.weight;
    let occupiable = |cell: usize| weight[cell] > f64::NEG_INFINITY;
    let range = |k: usize| {
        (k * n..(k + 1) * n)
            .filter(|&c| occupiable(c))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), c| {
                (lo.min(cells.fill_fraction[c]), hi.max(cells.fill_fraction[c]))
            })
    };
    let [reached, next] = &mut w.reached;
    for (j, r) in reached.iter_mut().enumerate() {
        *r = occupiable(j);
    }
    let mut overrides = 0;
    let mut previous_range = range(0);
    w.transitions[0] = Transition::default();
    for k in 1..cells.steps {
        let current_range = range(k);
        let ((lo0, hi0), (lo1, hi1)) = (previous_range, current_range);
        // Only where some occupiable pair is farther apart than the limit can it bind.
        let restricted = (hi1 - lo0).max(hi0 - lo1) > limit;
        let mut slew_masked = false;
        if restricted {
            for (j, r) in next.iter_mut().enumerate() {
                *r = occupiable(k * n + j)
                    && (0..n).any(|i| reached[i] && cells.within_slew(k, i, j));
            }
            slew_masked = next.iter().any(|&r| r);
            overrides += usize::from(!slew_masked);
        }
        if !slew_masked {
            for (j, r) in next.iter_mut().enumerate() {
                *r = occupiable(k * n + j);
            }
        }
        std::mem::swap(reached, next);
        w.transitions[k] = Transition { factored: cache.in_range[k] && !slew_masked, slew_masked };
        previous_range = current_range;
    }
    overrides
}

/// The read-only data of one forward-backward pass.
struct Pass<'p, 'g> {
    cells: &'p Cells<'g>,
    gamma: f64,
    weight: &'p [f64],
    scaled_weight: &'p [f64],
    weight_shift: &'p [f64],
    transitions: &'p [Transition],
    cache: &'p FactorCache,
}

impl Pass<'_, '_> {
    /// Whether the forward values of step k are scaled (else a shifted log): scaled where the
    /// factored kernel made them, and at step 0 (all 1).
    #[inline]
    fn forward_scaled(&self, k: usize) -> bool {
        k == 0 || self.transitions[k].factored
    }

    /// Whether the backward values of step k are scaled: where the transition out of it is
    /// factored, and at the last step (all 1).
    #[inline]
    fn backward_scaled(&self, k: usize) -> bool {
        k + 1 == self.transitions.len() || self.transitions[k + 1].factored
    }

    /// Cost c_kij/gamma of the move (k-1, i) -> (k, j).
    #[inline]
    fn cost(&self, k: usize, i: usize, j: usize) -> f64 {
        let cells = self.cells;
        let n = cells.depth_count();
        let dv = cells.grid.speed_m_s[k * n + j] - cells.grid.speed_m_s[(k - 1) * n + i];
        (cells.hold_pump_kw_per_m_s * dv.max(0.0) + cells.change_pump_kw[j * n + i]) / self.gamma
    }

    #[inline]
    fn permitted(&self, k: usize, i: usize, j: usize) -> bool {
        !self.transitions[k].slew_masked || self.cells.within_slew(k, i, j)
    }

    /// What cells of step `k` hold, own weight included, scaled so the largest is 1: `out`,
    /// and ln of the scale. `values` are the step's forward or backward values.
    fn scaled_with_weight(&self, k: usize, values: &[f64], scaled: bool, out: &mut [f64]) -> f64 {
        let n = out.len();
        let (weight, scaled_weight) =
            (&self.weight[k * n..(k + 1) * n], &self.scaled_weight[k * n..(k + 1) * n]);
        if scaled {
            for ((o, v), s) in out.iter_mut().zip(values).zip(scaled_weight) {
                *o = v * s;
            }
            self.weight_shift[k]
        } else {
            for ((o, v), w) in out.iter_mut().zip(values).zip(weight) {
                *o = v + w;
            }
            let top = max(out);
            out.iter_mut().for_each(|o| *o = (*o - top).exp());
            top
        }
    }

    /// ln of what cells of step `k` hold, own weight included (not shifted).
    fn log_with_weight(&self, k: usize, values: &[f64], scaled: bool, out: &mut [f64]) {
        let n = out.len();
        for ((o, v), w) in out.iter_mut().zip(values).zip(&self.weight[k * n..(k + 1) * n]) {
            *o = if scaled { v.ln() } else { *v } + w;
        }
    }

    /// Fills `forward` step by step; returns the sum of the per-step log shifts.
    fn forward(&self, forward: &mut [f64], scratch: &mut [f64]) -> f64 {
        let n = self.cells.depth_count();
        forward[..n].fill(1.0);
        let mut shift = Compensated::default();
        let (x, a) = scratch.split_at_mut(n);
        for k in 1..self.cells.steps {
            let (done, rest) = forward.split_at_mut(k * n);
            let previous = &done[(k - 1) * n..];
            let out = &mut rest[..n];
            let own = &self.weight[k * n..(k + 1) * n];
            let previous_scaled = self.forward_scaled(k - 1);
            if self.transitions[k].factored {
                let base = self.scaled_with_weight(k - 1, previous, previous_scaled, a);
                let from = &self.cache.from[k * n..(k + 1) * n];
                for i in 0..n {
                    x[i] = a[i] * from[i];
                }
                let into = &self.cache.into[k * n..(k + 1) * n];
                for j in 0..n {
                    out[j] = if own[j] == f64::NEG_INFINITY {
                        0.0
                    } else {
                        dot_min(&self.cache.change[j * n..(j + 1) * n], into[j], x, a)
                    };
                }
                let top = max(out);
                out.iter_mut().for_each(|o| *o /= top);
                shift.add(base + top.ln());
            } else {
                self.log_with_weight(k - 1, previous, previous_scaled, x);
                for j in 0..n {
                    out[j] = if own[j] == f64::NEG_INFINITY {
                        f64::NEG_INFINITY
                    } else {
                        for (i, ai) in a.iter_mut().enumerate() {
                            *ai = if self.permitted(k, i, j) {
                                x[i] - self.cost(k, i, j)
                            } else {
                                f64::NEG_INFINITY
                            };
                        }
                        log_sum_exp(a.iter().copied())
                    };
                }
                shift.add(normalize(out));
            }
        }
        shift.sum()
    }

    /// Fills `backward` from the last step down.
    fn backward(&self, backward: &mut [f64], scratch: &mut [f64]) {
        let n = self.cells.depth_count();
        let steps = self.cells.steps;
        backward[(steps - 1) * n..].fill(1.0);
        let (x, b) = scratch.split_at_mut(n);
        for k in (1..steps).rev() {
            let (head, done) = backward.split_at_mut(k * n);
            let later = &done[..n];
            let out = &mut head[(k - 1) * n..];
            let own = &self.weight[(k - 1) * n..k * n];
            let later_scaled = self.backward_scaled(k);
            if self.transitions[k].factored {
                self.scaled_with_weight(k, later, later_scaled, b);
                let into = &self.cache.into[k * n..(k + 1) * n];
                for j in 0..n {
                    x[j] = b[j] * into[j];
                }
                let from = &self.cache.from[k * n..(k + 1) * n];
                for i in 0..n {
                    out[i] = if own[i] == f64::NEG_INFINITY {
                        0.0
                    } else {
                        dot_min(&self.cache.change_t[i * n..(i + 1) * n], from[i], x, b)
                    };
                }
                let top = max(out);
                out.iter_mut().for_each(|o| *o /= top);
            } else {
                self.log_with_weight(k, later, later_scaled, x);
                for i in 0..n {
                    out[i] = if own[i] == f64::NEG_INFINITY {
                        f64::NEG_INFINITY
                    } else {
                        for (j, bj) in b.iter_mut().enumerate() {
                            *bj = if self.permitted(k, i, j) {
                                x[j] - self.cost(k, i, j)
                            } else {
                                f64::NEG_INFINITY
                            };
                        }
                        log_sum_exp(b.iter().copied())
                    };
                }
                normalize(out);
            }
        }
    }
}

/// sum_i weights_i min(factor scaled_i, plain_i): the factored kernel's sum over one cell's
/// moves (module docs), with scaled_i = plain_i F_i, so min(factor scaled_i, plain_i) =
/// plain_i min(1, E F_i). Four partial sums, so the loop vectorizes.
#[inline]
fn dot_min(weights: &[f64], factor: f64, scaled: &[f64], plain: &[f64]) -> f64 {
    let term = |w: f64, s: f64, p: f64| {
        let hd = factor * s;
        w * if hd < p { hd } else { p }
    };
    let mut sums = [0.0; 4];
    let chunks = weights.chunks_exact(4).zip(scaled.chunks_exact(4)).zip(plain.chunks_exact(4));
    for ((w, s), p) in chunks {
        for l in 0..4 {
            sums[l] += term(w[l], s[l], p[l]);
        }
    }
    let tail = weights.len() / 4 * 4;
    let mut total = (sums[0] + sums[1]) + (sums[2] + sums[3]);
    for ((&w, &s), &p) in weights[tail..].iter().zip(&scaled[tail..]).zip(&plain[tail..]) {
        total += term(w, s, p);
    }
    total
}

/// The largest finite-or-not value (-inf for an empty or all -inf slice).
#[inline]
fn max(values: &[f64]) -> f64 {
    values.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// Shifts `values` so their maximum is 0 and returns the shift (0 if all are -inf).
fn normalize(values: &mut [f64]) -> f64 {
    let top = max(values);
    if top == f64::NEG_INFINITY {
        return 0.0;
    }
    values.iter_mut().for_each(|v| *v -= top);
    top
}

/// ln sum exp, shifted by the maximum; -inf when every term is -inf.
fn log_sum_exp(values: impl Iterator<Item = f64> + Clone) -> f64 {
    let top = values.clone().fold(f64::NEG_INFINITY, f64::max);
    if top == f64::NEG_INFINITY {
        return f64::NEG_INFINITY;
    }
    top + values.map(|v| (v - top).exp()).sum::<f64>().ln()
}

/// Neumaier's compensated sum: the per-step shifts of ten years at gamma = 1e-3 kW add up to
/// about 1e11 with summands of 1e6.
#[derive(Debug, Default, Clone, Copy)]
struct Compensated {
    sum: f64,
    correction: f64,
}

impl Compensated {
    fn add(&mut self, x: f64) {
        let t = self.sum + x;
        self.correction +=
            if self.sum.abs() >= x.abs() { (self.sum - t) + x } else { (x - t) + self.sum };
        self.sum = t;
    }

    fn sum(self) -> f64 {
        self.sum + self.correction
    }
}

/// The soft DP as a [`Planner`]: returns the exact DP's path (ties to the shallower depth) and
/// keeps the soft value and gradient at the same design in [`SoftPlanner::last`].
#[derive(Debug, Clone)]
pub struct SoftPlanner {
    constants: Constants,
    soft: SoftDp,
    dp: DpPlanner,
    last: Option<SoftSolution>,
}

impl SoftPlanner {
    /// A planner with `settings` (validated here) under `constants`.
    pub fn new(constants: Constants, settings: SoftSettings) -> Result<SoftPlanner, SoftError> {
        Ok(SoftPlanner {
            constants,
            soft: SoftDp::new(settings)?,
            dp: DpPlanner::default(),
            last: None,
        })
    }

    /// The soft solution of the last plan.
    pub fn last(&self) -> Option<&SoftSolution> {
        self.last.as_ref()
    }

    /// The settings.
    pub fn settings(&self) -> &SoftSettings {
        self.soft.settings()
    }
}

impl Planner for SoftPlanner {
    fn plan(&mut self, cells: &Cells<'_>) -> Result<Vec<usize>, PlanError> {
        self.last = None;
        let solution =
            self.soft.solve(cells, &self.constants).map_err(|e| PlanError(Box::new(e)))?;
        self.last = Some(solution);
        Ok(self.dp.solve(cells))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compensated_sum_keeps_small_terms() {
        let mut s = Compensated::default();
        s.add(1e16);
        for _ in 0..1000 {
            s.add(1.0);
        }
        s.add(-1e16);
        assert_eq!(s.sum(), 1000.0);
    }

    #[test]
    fn log_sum_exp_is_shifted() {
        assert_eq!(log_sum_exp([f64::NEG_INFINITY; 3].into_iter()), f64::NEG_INFINITY);
        let v = log_sum_exp([1000.0, 1000.0].into_iter());
        assert!((v - (1000.0 + 2f64.ln())).abs() < 1e-12);
        let v = log_sum_exp([-1e6, 0.0, f64::NEG_INFINITY].into_iter());
        assert_eq!(v, 0.0);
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
