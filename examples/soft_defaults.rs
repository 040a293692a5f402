//! How the soft surrogate's defaults were chosen (docs/model.md, "Soft DP: the defaults"):
//! L-BFGS + polish on the soft DP for Case III (d, Pg, nu; MPC T = 2, 17 depths) at several
//! smoothings, on the embedded record and other seeds of the synthetic site, each against the
//! best of the GA and every run on the same data.
//!
//!     cargo run --release --example soft_defaults [-- year]
//!
//! Prints one line per data set and smoothing: the gap of L-BFGS + polish's exact P/m_t to the
//! best found, its gap before the polish, and the inner solves it spent.

use std::sync::Mutex;

use octcd::cells::SpeedGrid;
use octcd::codesign::methods::{Method, OptimizeSettings, run_ga, run_smoothed};
use octcd::codesign::smoothed::{SoftSurrogate, Surrogate};
use octcd::codesign::{DesignSpace, ExactObjective, VarSet};
use octcd::field::CurrentField;
use octcd::model::Constants;
use octcd::plan::PlannerKind;
use octcd::soft::SoftSettings;
use octcd::synth::{SynthSettings, generate};

fn main() {
    let c = Constants::default();
    let year = std::env::args().any(|a| a == "year");
    let mut data = vec![("embedded".to_string(), CurrentField::embedded_default())];
    for seed in [7, 11, 13, 17, 19, 23] {
        let settings = SynthSettings { seed, ..Default::default() };
        data.push((format!("seed {seed}"), generate(&settings).expect("valid settings")));
    }
    if year {
        let settings = SynthSettings { days: 365.0, ..Default::default() };
        data.push(("a year".into(), generate(&settings).expect("valid settings")));
    }
    // (gamma kW, mu kW, tau): the relaxation's widths at three temperatures, then narrower and
    // wider fill ramps and caps at the chosen temperature.
    let smoothings = [
        (1.0, 5.0, 0.05),
        (3.0, 5.0, 0.05),
        (10.0, 5.0, 0.05),
        (20.0, 5.0, 0.05),
        (10.0, 2.0, 0.03),
        (10.0, 5.0, 0.1),
        (10.0, 10.0, 0.05),
    ];
    let space = DesignSpace::new(&c, VarSet::paper());
    let mpc = PlannerKind::Mpc { horizon_steps: 2 };
    let optimize = OptimizeSettings::default();
    println!("data       gamma   mu    tau   gap (%)  before polish (%)  inner solves (soft)");
    for (name, field) in &data {
        let grid = SpeedGrid::new(field, &c, 17).expect("the band is covered");
        let ga = run_ga(&ExactObjective::new(&grid, &c, &space, mpc), &optimize).expect("GA");
        let runs: Vec<_> = smoothings
            .iter()
            .map(|&(gamma, mu, tau)| {
                let settings = SoftSettings {
                    temperature_kw: gamma,
                    generator_smoothing_kw: mu,
                    fill_smoothing: tau,
                };
                let soft = Mutex::new(SoftSurrogate::new(&grid, &c, settings).expect("valid"));
                let exact = ExactObjective::new(&grid, &c, &space, mpc);
                let surrogate: &Mutex<dyn Surrogate + '_> = &soft;
                run_smoothed(Method::Lbfgs, &exact, surrogate, &optimize).expect("L-BFGS")
            })
            .collect();
        let best = runs
            .iter()
            .map(|r| r.best.power_to_weight_kw_per_kg)
            .fold(ga.best.power_to_weight_kw_per_kg, f64::max);
        let gap = |p: f64| 100.0 * (best - p) / best;
        for ((gamma, mu, tau), r) in smoothings.iter().zip(&runs) {
            let before = r.before_polish.map_or(f64::NAN, |p| gap(p.power_to_weight_kw_per_kg));
            println!(
                "{name:10} {gamma:5} {mu:5} {tau:5}  {:7.4}  {before:17.4}  {:5} ({})",
                gap(r.best.power_to_weight_kw_per_kg),
                r.inner_evaluations,
                r.soft_solves
            );
        }
    }
}
