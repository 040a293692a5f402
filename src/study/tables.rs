//! The study's CSV tables: `cases.csv` here, `runs.csv`, `history.csv` and `sensitivity.csv`
//! in the shapes the single commands write ([`crate::report`]). Design columns come from the
//! design table ([`crate::report::CsvRow::design`]).

use crate::cells::SpeedGrid;
use crate::codesign::DesignVar;
use crate::codesign::methods::MethodRun;
use crate::model::Constants;
use crate::plan::PlannerKind;
use crate::report::{self, CsvRow, SensitivityReport};

use super::StudyResults;

impl StudyResults {
    /// Table II analogue as CSV, one row per case.
    pub fn cases_csv(&self) -> Result<String, csv::Error> {
        report::csv_table(self.cases.iter().map(|c| {
            let mut row = CsvRow::default()
                .text("case", c.name)
                .text("found_by", c.found_by.clone().unwrap_or_default())
                .design(&c.point.design);
            for var in DesignVar::ALL {
                row = row.number(var.part_mass_column(), c.mass_kg.part_kg(var));
            }
            row.number("total_mass_kg", c.mass_kg.total_kg)
                .number("power_kw", c.point.power_kw)
                .number("power_to_weight_kw_per_kg", c.point.power_to_weight_kw_per_kg)
                .metrics(&c.point.metrics())
                .number("hold_depth_power_kw", c.hold_depth_power_kw)
                .number("planning_gain_percent", c.planning_gain_percent())
        }))
    }

    /// Every optimizer run as CSV, the single-variable ones first ([`report::runs_csv`]).
    pub fn runs_csv(&self) -> Result<String, csv::Error> {
        report::runs_csv(self.runs())
    }

    /// Every run's convergence history as CSV ([`report::history_csv`]).
    pub fn history_csv(&self) -> Result<String, csv::Error> {
        report::history_csv(self.runs())
    }

    /// The sensitivity sweep as `octcd sensitivity` writes it, for `planner` on `grid`: around
    /// the base design of `constants`, as the study sweeps.
    pub fn sensitivity_report(
        &self,
        grid: &SpeedGrid,
        constants: &Constants,
        planner: PlannerKind,
    ) -> SensitivityReport {
        SensitivityReport {
            currents: self.currents.clone(),
            planner: planner.name(),
            hold_depth_m: None,
            horizon: planner.horizon(grid.steps()),
            depths: grid.depth_count(),
            span: self.sensitivity.first().map_or(0.0, |p| p.change_percent.abs() / 100.0),
            centre: constants.base_design(),
            centre_is_base: true,
            points: self.sensitivity.clone(),
        }
    }

    /// The single-variable runs, then the compared ones.
    fn runs(&self) -> impl Iterator<Item = &MethodRun> {
        self.single_variable.iter().chain(&self.all_variables)
    }
}
