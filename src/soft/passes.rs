//! The numerics of the soft DP (module docs of [`super`], "Numerics"): the factor cache, the
//! per-step structure, the forward and backward passes with their two kernels, and the
//! log-space helpers.

use super::FACTORED_RANGE;
use super::sums::{RiseInto, dot_min_in, rise_in};
use crate::cells::Cells;
use crate::deadline::{Deadline, DeadlinePassed, DeadlineTicker};
use crate::smoothing::CellSlopes;

/// Per-step structure of one design: which kernel computes the transition into step k, and
/// whether the slew limit masks its moves.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct Transition {
    /// Use the factored kernel (else the log kernel).
    pub(super) factored: bool,
    /// Moves beyond the slew limit are forbidden at this step.
    slew_masked: bool,
}

/// What the factored kernel needs that does not depend on the design (module docs).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct FactorCache {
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
    pub(super) fn matches(&self, cells: &Cells<'_>, temperature_kw: f64) -> bool {
        self.temperature_kw == temperature_kw
            && self.hold_kw_per_m_s == cells.hold_pump_kw_per_m_s
            && self.change_pump_kw == cells.change_pump_kw
            && same_bits(&self.depths_m, &cells.grid.depths_m)
            && same_bits(&self.speeds_m_s, &cells.grid.speed_m_s)
    }

    pub(super) fn new(cells: &Cells<'_>, temperature_kw: f64) -> FactorCache {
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

/// The soft DP's arrays, sized on the first solve of a grid and reused.
#[derive(Debug, Clone, Default)]
pub(super) struct Workspace {
    /// ln of each cell's own weight: g/gamma + ln u (-inf where u = 0).
    pub(super) weight: Vec<f64>,
    /// The same scaled per step: exp(weight - weight_shift).
    pub(super) scaled_weight: Vec<f64>,
    /// Per step: the largest ln weight.
    pub(super) weight_shift: Vec<f64>,
    /// Forward values: what arrives in each cell, its own weight excluded, per step either
    /// scaled (largest 1) or as a shifted log ([`Pass::forward_scaled`]).
    pub(super) forward: Vec<f64>,
    /// Backward values: what leaves each cell, its own weight excluded, scaled or log
    /// ([`Pass::backward_scaled`]).
    pub(super) backward: Vec<f64>,
    pub(super) transitions: Vec<Transition>,
    /// Each cell's gradient coefficients, kept from the weights for the marginal pass (sized by
    /// the first solve that wants the gradient).
    pub(super) slopes: Vec<CellSlopes>,
    /// Reached cells of two consecutive steps, for the slew override.
    reached: [Vec<bool>; 2],
    pub(super) scratch: [Vec<f64>; 2],
}

impl Workspace {
    pub(super) fn resize(&mut self, steps: usize, n: usize) {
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

/// Decides each transition's kernel and slew mask for this design (docs/model.md §6 slew rule on the
/// occupiable cells) and returns the number of slew overrides.
pub(super) fn structure(cells: &Cells<'_>, w: &mut Workspace, cache: &FactorCache) -> usize {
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
pub(super) struct Pass<'p, 'g> {
    pub(super) cells: &'p Cells<'g>,
    pub(super) gamma: f64,
    pub(super) weight: &'p [f64],
    pub(super) scaled_weight: &'p [f64],
    pub(super) weight_shift: &'p [f64],
    pub(super) transitions: &'p [Transition],
    pub(super) cache: &'p FactorCache,
    /// Read between steps of each pass.
    pub(super) deadline: Deadline,
    /// Run the passes' AVX2 builds (set only where [`super::sums::wide_available`]).
    pub(super) wide: bool,
}

impl Pass<'_, '_> {
    /// Whether the forward values of step k are scaled (else a shifted log): scaled where the
    /// factored kernel made them, and at step 0 (all 1).
    #[inline]
    pub(super) fn forward_scaled(&self, k: usize) -> bool {
        k == 0 || self.transitions[k].factored
    }

    /// Whether the backward values of step k are scaled: where the transition out of it is
    /// factored, and at the last step (all 1).
    #[inline]
    pub(super) fn backward_scaled(&self, k: usize) -> bool {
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
    #[inline]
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
    #[inline]
    fn log_with_weight(&self, k: usize, values: &[f64], scaled: bool, out: &mut [f64]) {
        let n = out.len();
        for ((o, v), w) in out.iter_mut().zip(values).zip(&self.weight[k * n..(k + 1) * n]) {
            *o = if scaled { v.ln() } else { *v } + w;
        }
    }

    /// Fills `forward` step by step; returns the sum of the per-step log shifts, or `Err` once
    /// the deadline passes.
    pub(super) fn forward(
        &self,
        forward: &mut [f64],
        scratch: &mut [f64],
    ) -> Result<f64, DeadlinePassed> {
        #[cfg(target_arch = "x86_64")]
        if self.wide {
            // SAFETY: `wide` is set only where the processor reports AVX2.
            return unsafe { self.forward_avx2(forward, scratch) };
        }
        self.forward_steps::<false>(forward, scratch)
    }

    /// [`Pass::forward`] compiled for AVX2: the same operations in the same order (no FMA), so
    /// the same values, in vectors twice as wide.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn forward_avx2(
        &self,
        forward: &mut [f64],
        scratch: &mut [f64],
    ) -> Result<f64, DeadlinePassed> {
        self.forward_steps::<true>(forward, scratch)
    }

    /// The loop of [`Pass::forward`]; `WIDE` only in [`Pass::forward_avx2`].
    #[inline(always)]
    fn forward_steps<const WIDE: bool>(
        &self,
        forward: &mut [f64],
        scratch: &mut [f64],
    ) -> Result<f64, DeadlinePassed> {
        let n = self.cells.depth_count();
        forward[..n].fill(1.0);
        let mut shift = Compensated::default();
        let (x, a) = scratch.split_at_mut(n);
        let mut ticker = DeadlineTicker::new(self.deadline, n * n);
        for k in 1..self.cells.steps {
            ticker.step()?;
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
                        dot_min_in::<WIDE>(&self.cache.change[j * n..(j + 1) * n], into[j], x, a)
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
        Ok(shift.sum())
    }

    /// Fills `backward` from the last step down, or `Err` once the deadline passes.
    pub(super) fn backward(
        &self,
        backward: &mut [f64],
        scratch: &mut [f64],
    ) -> Result<(), DeadlinePassed> {
        #[cfg(target_arch = "x86_64")]
        if self.wide {
            // SAFETY: `wide` is set only where the processor reports AVX2.
            return unsafe { self.backward_avx2(backward, scratch) };
        }
        self.backward_steps::<false>(backward, scratch)
    }

    /// [`Pass::backward`] compiled for AVX2, as [`Pass::forward_avx2`].
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn backward_avx2(
        &self,
        backward: &mut [f64],
        scratch: &mut [f64],
    ) -> Result<(), DeadlinePassed> {
        self.backward_steps::<true>(backward, scratch)
    }

    /// The loop of [`Pass::backward`]; `WIDE` only in [`Pass::backward_avx2`].
    #[inline(always)]
    fn backward_steps<const WIDE: bool>(
        &self,
        backward: &mut [f64],
        scratch: &mut [f64],
    ) -> Result<(), DeadlinePassed> {
        let n = self.cells.depth_count();
        let steps = self.cells.steps;
        backward[(steps - 1) * n..].fill(1.0);
        let (x, b) = scratch.split_at_mut(n);
        let mut ticker = DeadlineTicker::new(self.deadline, n * n);
        for k in (1..steps).rev() {
            ticker.step()?;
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
                        dot_min_in::<WIDE>(&self.cache.change_t[i * n..(i + 1) * n], from[i], x, b)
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
        Ok(())
    }
}

impl Pass<'_, '_> {
    /// E[sum over moves of max(v_to - v_from, 0)] under the soft DP's path distribution, m/s:
    /// the expected speed increases that the hold pump P_HD pays for, from the pair marginals
    /// forward x own weight x move weight x own weight x backward of each transition (log
    /// space). dS/dx of the hold pump coefficient is -1/K times this (docs/model.md §7.2).
    pub(super) fn expected_rise(
        &self,
        forward: &[f64],
        backward: &[f64],
        scratch: &mut [f64],
    ) -> Result<f64, DeadlinePassed> {
        #[cfg(target_arch = "x86_64")]
        if self.wide {
            // SAFETY: `wide` is set only where the processor reports AVX2.
            return unsafe { self.expected_rise_avx2(forward, backward, scratch) };
        }
        self.expected_rise_steps::<false>(forward, backward, scratch)
    }

    /// [`Pass::expected_rise`] compiled for AVX2, as [`Pass::forward_avx2`].
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn expected_rise_avx2(
        &self,
        forward: &[f64],
        backward: &[f64],
        scratch: &mut [f64],
    ) -> Result<f64, DeadlinePassed> {
        self.expected_rise_steps::<true>(forward, backward, scratch)
    }

    /// The loop of [`Pass::expected_rise`]; `WIDE` only in [`Pass::expected_rise_avx2`].
    #[inline(always)]
    fn expected_rise_steps<const WIDE: bool>(
        &self,
        forward: &[f64],
        backward: &[f64],
        scratch: &mut [f64],
    ) -> Result<f64, DeadlinePassed> {
        let cells = self.cells;
        let n = cells.depth_count();
        let speed = &cells.grid.speed_m_s;
        let (from, into) = scratch.split_at_mut(n);
        let log = |x: f64, scaled: bool| if scaled { x.ln() } else { x };
        let mut total = 0.0;
        let mut ticker = DeadlineTicker::new(self.deadline, n * n);
        for k in 1..cells.steps {
            ticker.step()?;
            let (fs, bs) = (self.forward_scaled(k - 1), self.backward_scaled(k));
            if self.transitions[k].factored && fs && bs {
                // Scaled values and the factored move weight D_ji min(1, E_kj F_ki): no
                // exponential per move.
                let (prev, next) = ((k - 1) * n..k * n, k * n..(k + 1) * n);
                for ((f, &x), &s) in
                    from.iter_mut().zip(&forward[prev.clone()]).zip(&self.scaled_weight[prev])
                {
                    *f = x * s;
                }
                for ((t, &x), &s) in
                    into.iter_mut().zip(&backward[next.clone()]).zip(&self.scaled_weight[next])
                {
                    *t = x * s;
                }
                let (e, f) =
                    (&self.cache.into[k * n..(k + 1) * n], &self.cache.from[k * n..(k + 1) * n]);
                let (mut mass, mut rise) = (0.0, 0.0);
                let previous = &speed[(k - 1) * n..k * n];
                for (j, &b) in into.iter().enumerate() {
                    let into_j = RiseInto {
                        change: &self.cache.change[j * n..(j + 1) * n],
                        factor: e[j],
                        weight: b,
                        speed_m_s: speed[k * n + j],
                    };
                    let (m, r) = rise_in::<WIDE>(&into_j, from, f, previous);
                    mass += m;
                    rise += r;
                }
                if mass > 0.0 {
                    total += rise / mass;
                }
                continue;
            }
            for (c, f) in ((k - 1) * n..k * n).zip(from.iter_mut()) {
                *f = log(forward[c], fs) + self.weight[c];
            }
            for (c, t) in (k * n..(k + 1) * n).zip(into.iter_mut()) {
                *t = log(backward[c], bs) + self.weight[c];
            }
            let mut top = f64::NEG_INFINITY;
            for (i, &a) in from.iter().enumerate() {
                for (j, &b) in into.iter().enumerate() {
                    if a > f64::NEG_INFINITY && b > f64::NEG_INFINITY && self.permitted(k, i, j) {
                        top = top.max(a + b - self.cost(k, i, j));
                    }
                }
            }
            if top == f64::NEG_INFINITY {
                continue;
            }
            let (mut mass, mut rise) = (0.0, 0.0);
            for (i, &a) in from.iter().enumerate() {
                for (j, &b) in into.iter().enumerate() {
                    if a > f64::NEG_INFINITY && b > f64::NEG_INFINITY && self.permitted(k, i, j) {
                        let p = (a + b - self.cost(k, i, j) - top).exp();
                        mass += p;
                        rise += p * (speed[k * n + j] - speed[(k - 1) * n + i]).max(0.0);
                    }
                }
            }
            total += rise / mass;
        }
        Ok(total)
    }
}

/// The largest finite-or-not value (-inf for an empty or all -inf slice).
#[inline]
pub(super) fn max(values: &[f64]) -> f64 {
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
pub(super) fn log_sum_exp(values: impl Iterator<Item = f64> + Clone) -> f64 {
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
}
