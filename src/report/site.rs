//! The report of `octcd site` (docs/cli.md "site"): every value the sizing derived, with its
//! rule and the numbers it used, and the scenario written.

use std::fmt::Write as _;

use serde::Serialize;

use super::Report;
use crate::field::CurrentField;
use crate::input::approx;
use crate::sizing::Sizing;

/// What `octcd site` reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SiteReport {
    /// The data sized to, as reports name them.
    pub currents: String,
    /// The scenario file written (`--out`), as messages name it.
    pub out: Option<String>,
    /// The data's valid depth levels, m.
    pub levels_m: Vec<f64>,
    /// Steps of the record.
    pub steps: usize,
    /// The planning step, h.
    pub dt_h: f64,
    /// The seabed's source, the boxes and every derived value with its rule.
    #[serde(flatten)]
    pub sizing: Sizing,
    /// The scenario's TOML text.
    #[serde(skip)]
    pub scenario_toml: String,
}

impl SiteReport {
    /// The report of `sizing` of `field`, read from `currents`, written to `out`.
    pub fn new(
        currents: String,
        out: Option<String>,
        field: &CurrentField,
        sizing: Sizing,
        scenario_toml: String,
    ) -> SiteReport {
        SiteReport {
            currents,
            out,
            levels_m: field.bin_depths_m.clone(),
            steps: field.steps(),
            dt_h: field.dt_h,
            sizing,
            scenario_toml,
        }
    }
}

impl Report for SiteReport {
    const JSON_NAME: &'static str = "site.json";

    /// One line a value: its name, value and unit, and its rule.
    fn human(&self) -> String {
        let mut s = String::new();
        let (first, last) = (
            self.levels_m.first().copied().unwrap_or(f64::NAN),
            self.levels_m.last().copied().unwrap_or(f64::NAN),
        );
        let levels = match self.levels_m.len() {
            1 => format!("1 valid level, {} m", approx(first)),
            n => format!("{n} valid levels {}–{} m", approx(first), approx(last)),
        };
        let _ = writeln!(
            s,
            "sized to {}: {levels}, {} steps of {} (docs/model.md §12)",
            self.currents,
            self.steps,
            crate::field::step_words(self.dt_h)
        );
        let width = self.sizing.values.iter().map(|v| v.name.chars().count()).max().unwrap_or(0);
        for v in &self.sizing.values {
            let value = format!("{} {}", approx(v.value), v.unit);
            let _ = writeln!(s, "{:<width$}  {value:>14}  {}", v.name, v.rule);
        }
        if let Some(out) = &self.out {
            // Data read from stdin are given again the same way (docs/cli.md, "Pipes").
            let currents = match self.currents.as_str() {
                "stdin" => "- (the same data on stdin)",
                name => name,
            };
            let _ =
                writeln!(s, "wrote {out}; plan on it with --currents {currents} --scenario {out}");
        }
        s
    }
}
