//! The ±span sweep of each design variable around a base design (paper Fig. 5), evaluated
//! exactly.

use serde::Serialize;

use super::{ExactObjective, ExactPoint};
use crate::model::{Design, DesignVar};
use crate::plan::PlanError;

/// One point of the sensitivity sweep (paper Fig. 5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SensitivityPoint {
    /// The variable changed (the others at base).
    pub var: DesignVar,
    /// Its change from base, percent.
    pub change_percent: f64,
    /// The design, evaluated exactly.
    #[serde(flatten)]
    pub point: ExactPoint,
}

/// The designs a sweep of ±`span` (a fraction, 0.1 = ±10%) around `base` evaluates: each
/// variable in `points` evenly spaced values, the others held at base, with its change from
/// base (a fraction).
pub fn sensitivity_designs(
    base: &Design,
    span: f64,
    points: usize,
) -> Vec<(DesignVar, f64, Design)> {
    let base = base.to_array();
    let steps = points.max(2) - 1;
    DesignVar::ALL
        .iter()
        .flat_map(|&var| {
            (0..=steps).map(move |i| {
                let change = -span + 2.0 * span * i as f64 / steps as f64;
                let mut x = base;
                x[var.index()] *= 1.0 + change;
                (var, change, Design::from_array(x))
            })
        })
        .collect()
}

/// Sweeps each design variable over ±`span` (a fraction, 0.1 = ±10%) of its base in `points`
/// evenly spaced values, the others held at base, each evaluated exactly (in parallel): the
/// designs of [`sensitivity_designs`].
pub fn sensitivity(
    objective: &ExactObjective<'_>,
    span: f64,
    points: usize,
) -> Result<Vec<SensitivityPoint>, PlanError> {
    use rayon::prelude::*;
    let jobs = sensitivity_designs(&objective.space.base, span, points);
    jobs.par_iter()
        .map(|&(var, change, design)| {
            Ok(SensitivityPoint {
                var,
                change_percent: 100.0 * change,
                point: objective.point(&design)?,
            })
        })
        .collect()
}
