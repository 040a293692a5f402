//! `octcd sensitivity`'s report (docs/cli.md "sensitivity --json") and its table.

use std::fmt::Write as _;

use serde::Serialize;

use super::{CsvRow, Report, Writes, csv_table, design_human, write_table};
use crate::codesign::DesignVar;
use crate::model::Design;

/// The result of `octcd sensitivity` (the paper's Fig. 5 data).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensitivityReport {
    /// Where the current data came from.
    pub currents: String,
    /// The exact planner.
    pub planner: &'static str,
    /// With `--planner hold`: the depth held, m (docs/model.md §7).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hold_depth_m: Option<f64>,
    /// Its horizon in steps.
    pub horizon: usize,
    /// Planning depths.
    pub depths: usize,
    /// Half-width of the sweep, as a fraction of each variable's value at the centre.
    pub span: f64,
    /// The design the sweep is centred on: the others are held at its values.
    pub centre: Design,
    /// Whether `centre` is the base design (the scenario's `[design]`, else Table I's).
    pub centre_is_base: bool,
    /// Every point of the sweeps.
    pub points: Vec<crate::codesign::SensitivityPoint>,
}

impl SensitivityReport {
    /// A table: change in percent against P/m_t of each variable.
    pub fn human(&self) -> String {
        let mut s = String::new();
        let others = match self.centre_is_base {
            true => "others at base".to_string(),
            false => format!("others at {}", design_human(&self.centre)),
        };
        let _ = writeln!(
            s,
            "sensitivity of P/m_t (kW/kg) to each design variable, {others} ({}, {})",
            match self.hold_depth_m {
                Some(z) => format!("held at {} m", crate::input::approx(z)),
                None => format!("{} planner", self.planner),
            },
            self.currents
        );
        let mut header = format!("{:>10}", "change %");
        for var in DesignVar::ALL {
            let _ = write!(header, " {:>13}", var.symbol());
        }
        let _ = writeln!(s, "{header}");
        let column = |var: DesignVar| self.points.iter().filter(move |p| p.var == var);
        let first = DesignVar::ALL[0];
        for (i, point) in column(first).enumerate() {
            let mut row = format!("{:>10.2}", point.change_percent);
            for var in DesignVar::ALL {
                match column(var).nth(i) {
                    Some(p) => write!(row, " {:>13.6e}", p.point.power_to_weight_kw_per_kg),
                    None => write!(row, " {:>13}", ""),
                }
                .ok();
            }
            let _ = writeln!(s, "{row}");
        }
        s
    }

    /// Long CSV: one row per point, with the change of P/m_t against the base design.
    pub fn csv(&self) -> Result<String, csv::Error> {
        let base = self
            .points
            .iter()
            .find(|p| p.change_percent == 0.0)
            .map(|p| p.point.power_to_weight_kw_per_kg);
        csv_table(self.points.iter().map(|p| {
            CsvRow::default()
                .text("var", p.var.name())
                .number("change_percent", p.change_percent)
                .design(&p.point.design)
                .number("power_kw", p.point.power_kw)
                .number("total_mass_kg", p.point.total_mass_kg)
                .number("power_to_weight_kw_per_kg", p.point.power_to_weight_kw_per_kg)
                .optional(
                    "power_to_weight_change_percent",
                    base.map(|b| 100.0 * (p.point.power_to_weight_kw_per_kg / b - 1.0)),
                )
        }))
    }
}

impl Report for SensitivityReport {
    const JSON_NAME: &'static str = "sensitivity.json";

    fn human(&self) -> String {
        SensitivityReport::human(self)
    }

    fn files(&self) -> Vec<(&'static str, Writes<'_>)> {
        vec![("sensitivity.csv", Box::new(|out| write_table(out, self.csv())))]
    }
}
