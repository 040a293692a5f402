//! `octcd optimize`'s report (docs/cli.md "optimize --json"): every method's run, and its
//! tables `runs.csv` and `history.csv`.

use std::fmt::Write as _;

use serde::Serialize;

use super::{CsvRow, Report, Writes, csv_table, energy_basis, write_table};
use crate::codesign::methods::{Method, MethodRun};
use crate::codesign::smoothed::SurrogateKind;
use crate::codesign::{DesignVar, VarSet};

/// The result of `octcd optimize` (docs/cli.md `optimize --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OptimizeReport {
    /// Where the current data came from.
    pub currents: String,
    /// The exact planner that verified every design (`dp`, `mpc` or `hold`).
    pub planner: &'static str,
    /// With `--planner hold`: the depth held, m (docs/model.md §7).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hold_depth_m: Option<f64>,
    /// Its horizon in steps (for the DP, K).
    pub horizon: usize,
    /// Planning depths.
    pub depths: usize,
    /// Length of the record, h (steps × step): what the AEP is scaled from.
    pub record_h: f64,
    /// Seed of every method.
    pub seed: u64,
    /// Worker threads for population evaluations.
    pub threads: usize,
    /// One entry per method.
    pub runs: Vec<MethodRun>,
}

impl OptimizeReport {
    /// The comparison table: every number exact-planner verified; gap to the best in percent.
    pub fn human(&self) -> String {
        let best = self
            .runs
            .iter()
            .map(|r| r.best.power_to_weight_kw_per_kg)
            .fold(f64::NEG_INFINITY, f64::max);
        let mut s = String::new();
        let planner = match self.hold_depth_m {
            Some(z) => format!("held at {} m, without depth control", crate::input::approx(z)),
            None => {
                format!(
                    "{} planner, horizon {}, {} depths",
                    self.planner, self.horizon, self.depths
                )
            }
        };
        let _ = writeln!(
            s,
            "co-design of P/m_t on {} ({planner}; seed {}, {} threads)",
            self.currents, self.seed, self.threads
        );
        let vars_width = self.runs.iter().map(|r| r.vars.label().len()).fold(4, usize::max);
        let mut header = format!(
            "{:<12} {:<vars_width$} {:<9} {:>12} {:>8}",
            "method", "vars", "objective", "inner solves", "wall s"
        );
        for var in DesignVar::ALL {
            let _ = write!(header, " {:>8}", format!("{} {}", var.symbol(), var.unit_ascii()));
        }
        let _ = writeln!(
            s,
            "{header} {:>9} {:>8} {:>13} {:>7} {:>10} {:>5} {:>8}",
            "P kW", "m_t kg", "P/m_t kW/kg", "W/kg", "AEP MWh/yr", "CF %", "gap %"
        );
        for r in &self.runs {
            let d = &r.best.design;
            let gap = 100.0 * (best - r.best.power_to_weight_kw_per_kg) / best;
            let mut row = format!(
                "{:<12} {:<vars_width$} {:<9} {:>12} {:>8.3}",
                r.method.name(),
                r.vars.label(),
                r.objective.to_string(),
                r.inner_evaluations,
                r.wall_s
            );
            for var in DesignVar::ALL {
                let _ = write!(row, " {:>8}", var.format(d[var]));
            }
            let m = r.best.metrics();
            let _ = writeln!(
                s,
                "{row} {:>9.3} {:>8.0} {:>13.6e} {:>7.4} {:>10.0} {:>5.1} {:>8.4}",
                r.best.power_kw,
                r.best.total_mass_kg,
                r.best.power_to_weight_kw_per_kg,
                m.power_to_weight_w_per_kg,
                m.annual_energy_mwh,
                100.0 * m.capacity_factor,
                gap
            );
        }
        let _ = writeln!(s, "AEP and CF: {}", energy_basis(self.record_h));
        s
    }

    /// Convergence histories, long format: method, inner solves, best exact P/m_t.
    pub fn history_csv(&self) -> Result<String, csv::Error> {
        history_csv(&self.runs)
    }

    /// One row per method with the verified best design.
    pub fn runs_csv(&self) -> Result<String, csv::Error> {
        runs_csv(&self.runs)
    }
}

/// One row of `history.csv`.
#[derive(Debug, Serialize)]
struct HistoryRow<'a> {
    vars: &'a VarSet,
    method: Method,
    surrogate: Option<SurrogateKind>,
    evaluations: usize,
    wall_s: f64,
    best_power_to_weight_kw_per_kg: f64,
}

/// Convergence histories of `runs`, long format: one row per history point.
pub fn history_csv<'a>(
    runs: impl IntoIterator<Item = &'a MethodRun>,
) -> Result<String, csv::Error> {
    csv_table(runs.into_iter().flat_map(|r| {
        r.history.iter().map(move |h| HistoryRow {
            vars: &r.vars,
            method: r.method,
            surrogate: r.surrogate,
            evaluations: h.evaluations,
            wall_s: h.wall_s,
            best_power_to_weight_kw_per_kg: h.best_power_to_weight_kw_per_kg,
        })
    }))
}

/// One row per run with its verified best design and what it spent.
pub fn runs_csv<'a>(runs: impl IntoIterator<Item = &'a MethodRun>) -> Result<String, csv::Error> {
    csv_table(runs.into_iter().map(|r| {
        let mut row = CsvRow::default()
            .text("vars", r.vars.label())
            .text("method", r.method.name())
            .text("surrogate", r.surrogate.map(|k| k.to_string()).unwrap_or_default())
            .text("objective", r.objective.to_string())
            .design(&r.best.design);
        row = row
            .number("power_kw", r.best.power_kw)
            .number("total_mass_kg", r.best.total_mass_kg)
            .number("power_to_weight_kw_per_kg", r.best.power_to_weight_kw_per_kg)
            .metrics(&r.best.metrics())
            .count("inner_evaluations", r.inner_evaluations)
            .count("qp_solves", r.qp_solves)
            .count("soft_solves", r.soft_solves)
            .number("wall_s", r.wall_s);
        row
    }))
}

impl Report for OptimizeReport {
    const JSON_NAME: &'static str = "optimize.json";

    fn human(&self) -> String {
        OptimizeReport::human(self)
    }

    fn files(&self) -> Vec<(&'static str, Writes<'_>)> {
        vec![
            ("runs.csv", Box::new(|out| write_table(out, self.runs_csv()))),
            ("history.csv", Box::new(|out| write_table(out, self.history_csv()))),
        ]
    }
}
