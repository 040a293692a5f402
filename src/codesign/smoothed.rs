//! The smoothed objective: the relaxation of MODEL §7 at each design, with the exact gradient of
//! its power-to-weight ratio (envelope theorem, see [`crate::relax`]), as an argmin problem.

use std::sync::Mutex;

use argmin::core::{CostFunction, Error, Gradient};

use super::{Counter, DesignSpace, cost_of};
use crate::model::Constants;
use crate::relax::{Relaxation, power_to_weight_gradient};

/// How the optimizer's parameters map to normalized coordinates u in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoxMap {
    /// u = clamp(p, 0, 1): the projection, for Nelder-Mead.
    Project,
    /// u = (1 + sin p) / 2: smooth and onto, for L-BFGS; a bound is a stationary point.
    Sine,
}

impl BoxMap {
    /// Normalized coordinates of the optimizer's parameters.
    pub fn coords(self, p: &[f64]) -> Vec<f64> {
        match self {
            BoxMap::Project => p.iter().map(|x| x.clamp(0.0, 1.0)).collect(),
            BoxMap::Sine => p.iter().map(|x| 0.5 * (1.0 + x.sin())).collect(),
        }
    }

    /// The optimizer's parameters of normalized coordinates `u`.
    pub fn params(self, u: &[f64]) -> Vec<f64> {
        match self {
            BoxMap::Project => u.to_vec(),
            BoxMap::Sine => u.iter().map(|x| (2.0 * x.clamp(0.0, 1.0) - 1.0).asin()).collect(),
        }
    }

    /// du/dp per component (the projection's derivative is taken as 1 inside and on the box).
    fn derivative(self, p: &[f64]) -> Vec<f64> {
        match self {
            BoxMap::Project => {
                p.iter().map(|x| if (0.0..=1.0).contains(x) { 1.0 } else { 0.0 }).collect()
            }
            BoxMap::Sine => p.iter().map(|x| 0.5 * x.cos()).collect(),
        }
    }
}

/// What one smoothed solve gave, kept so that argmin's separate `cost` and `gradient` calls at
/// the same point cost one QP solve.
#[derive(Debug, Clone)]
struct Solved {
    params: Vec<f64>,
    cost: f64,
    gradient: Vec<f64>,
}

/// -smoothed_kw / m_t in W/kg over the optimizer's parameters, with its gradient.
pub struct SmoothedObjective<'a> {
    relaxation: &'a Mutex<Relaxation>,
    constants: &'a Constants,
    space: &'a DesignSpace,
    map: BoxMap,
    counter: Counter,
    qp_solves: Counter,
    last: Mutex<Option<Solved>>,
}

impl<'a> SmoothedObjective<'a> {
    /// The objective on `relaxation` (built once for the grid) over `space`; each QP solve
    /// ticks both `counter` (all inner solves of the run) and `qp_solves`.
    pub fn new(
        relaxation: &'a Mutex<Relaxation>,
        constants: &'a Constants,
        space: &'a DesignSpace,
        map: BoxMap,
        counter: Counter,
        qp_solves: Counter,
    ) -> Self {
        SmoothedObjective {
            relaxation,
            constants,
            space,
            map,
            counter,
            qp_solves,
            last: Mutex::new(None),
        }
    }

    fn solve(&self, params: &[f64]) -> Result<Solved, Error> {
        if let Some(last) = self.last.lock().ok().and_then(|l| l.clone()) {
            if last.params == params {
                return Ok(last);
            }
        }
        let u = self.map.coords(params);
        let design = self.space.design(&u);
        let solution = {
            let mut relaxation =
                self.relaxation.lock().map_err(|_| Error::msg("relaxation lock poisoned"))?;
            self.counter.tick();
            self.qp_solves.tick();
            relaxation.smoothed(&design)?
        };
        let power_kw = solution.value_kw;
        let mass_kg = self.constants.mass(&design).total_kg;
        let design_gradient = solution
            .gradient_kw
            .map(|g| power_to_weight_gradient(power_kw, g, self.constants, &design))
            .ok_or_else(|| Error::msg("the smoothed relaxation returned no gradient"))?;
        let widths = self.space.widths();
        let du_dp = self.map.derivative(params);
        let gradient = self
            .space
            .vars
            .vars()
            .iter()
            .enumerate()
            .map(|(i, var)| cost_of(design_gradient[var.index()]) * widths[i] * du_dp[i])
            .collect();
        let solved =
            Solved { params: params.to_vec(), cost: cost_of(power_kw / mass_kg), gradient };
        if let Ok(mut last) = self.last.lock() {
            *last = Some(solved.clone());
        }
        Ok(solved)
    }
}

impl CostFunction for SmoothedObjective<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, params: &Vec<f64>) -> Result<f64, Error> {
        Ok(self.solve(params)?.cost)
    }
}

impl Gradient for SmoothedObjective<'_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;

    fn gradient(&self, params: &Vec<f64>) -> Result<Vec<f64>, Error> {
        Ok(self.solve(params)?.gradient)
    }
}
