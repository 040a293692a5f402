//! Helpers shared by the tests: small speed grids and random instances for the planner and
//! relaxation tests, the cell model written out again for the brute forces ([`cell_model`]),
//! and running the binary ([`binary`]).
#![allow(dead_code)] // each test crate uses its own subset

pub mod binary;
pub mod cell_model;

use octcd::cells::{Cells, SpeedGrid};
use octcd::model::{Constants, Design, DesignVar};
use octcd::plan::{DpPlanner, evaluate};
use proptest::prelude::*;

/// A speed grid with `speeds[k][j]` at evenly spaced depths over the operating band.
pub fn grid(constants: &Constants, speeds: &[Vec<f64>], dt_h: f64) -> SpeedGrid {
    let n = speeds[0].len();
    let (lo, hi) = (constants.min_depth_m, constants.max_depth_m);
    SpeedGrid {
        depths_m: (0..n).map(|j| lo + (hi - lo) * j as f64 / (n - 1) as f64).collect(),
        dt_h,
        speed_m_s: speeds.concat(),
    }
}

/// A random small instance: design in the box, speeds over the Florida Current's range (low
/// ones push steps out of the envelope), hourly or 15-minute steps.
pub fn instance(max_steps: usize, max_depths: usize) -> impl Strategy<Value = (Design, SpeedGrid)> {
    (2..=max_depths, 1..=max_steps, prop_oneof![Just(1.0), Just(0.25)], factors(0.1..1.1))
        .prop_flat_map(|(n, steps, dt_h, factors)| {
            (
                proptest::collection::vec(proptest::collection::vec(0.2..2.4f64, n), steps),
                Just(dt_h),
                Just(factors),
            )
        })
        .prop_map(|(speeds, dt_h, factors)| {
            let c = Constants::default();
            let base = c.base_design();
            let design = Design::from_fn(|v| base[v] * factors[v.index()]);
            (design, grid(&c, &speeds, dt_h))
        })
}

pub fn dp_value(cells: &Cells<'_>) -> f64 {
    evaluate(cells, &DpPlanner::default().solve(cells)).mean_net_power_kw
}

/// One factor per design variable drawn from `range`: strategies follow the design table.
pub fn factors(range: std::ops::Range<f64>) -> impl Strategy<Value = Vec<f64>> {
    proptest::collection::vec(range, DesignVar::COUNT)
}

/// The base design with the paper's three variables set to `d` m, `pg` kW and `nu` m³; any
/// other variable stays at base.
pub fn paper_design(c: &Constants, d: f64, pg: f64, nu: f64) -> Design {
    c.base_design()
        .with(DesignVar::RotorDiameter, d)
        .with(DesignVar::GeneratorRating, pg)
        .with(DesignVar::TankVolume, nu)
}

/// Designs for the gradient tests: `paper` designs of (d, Pg, nu), then the base with every
/// variable scaled by each of `scales` together, so that each variable of the table (and its
/// kinks: the generator cap, the fill and reach ramps) is exercised.
pub fn gradient_designs(c: &Constants, paper: &[[f64; 3]], scales: &[f64]) -> Vec<Design> {
    let base = c.base_design();
    paper
        .iter()
        .map(|&[d, pg, nu]| paper_design(c, d, pg, nu))
        .chain(scales.iter().map(|&f| base.scaled(f)))
        .collect()
}

/// [`paper_design`] from an array (d, Pg, nu).
pub fn paper(c: &Constants, [d, pg, nu]: [f64; 3]) -> Design {
    paper_design(c, d, pg, nu)
}
