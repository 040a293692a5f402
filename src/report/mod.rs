//! What the commands report, one typed report per command (docs/cli.md gives each `--json`):
//! serialized as the JSON a surface prints or returns, written as the command's tables, and
//! said as a short human summary. The binary shows a report ([`Report`]); the Python package
//! returns it as objects.
//!
//! Shared here: the tables' writer ([`csv_table`], [`CsvRow`], whose design columns come from
//! the design table) and the one-line forms of a design, a box and a record's length.

mod certify;
mod optimize;
mod plan;
mod sensitivity;
mod site;
mod sweep;

pub use certify::CertifyReport;
pub use optimize::{OptimizeReport, history_csv, runs_csv};
pub use plan::{
    GradientReport, PathPoint, PathRows, PlanContext, PlanReport, PlanSummary, RelaxedReport,
    SmoothingReport, SoftReport, SolverReport, Timing,
};
pub use sensitivity::SensitivityReport;
pub use site::SiteReport;
pub use sweep::SweepReport;

use std::fmt::Write as _;
use std::io::Write;

use serde::Serialize;

use crate::codesign::{DesignVar, VarSet};
use crate::model::{Design, MassBreakdown, Metrics};
pub use crate::model::{design_human, design_numbers};

/// What writes one of a report's files into its writer.
pub type Writes<'a> = Box<dyn Fn(&mut dyn Write) -> std::io::Result<()> + 'a>;

/// A command's report as the binary shows it: its JSON (on stdout with `--json`, and into the
/// `--out` set under [`Report::JSON_NAME`]), its human summary, and the tables it writes into
/// the set.
pub trait Report: Serialize {
    /// The JSON file's name in the `--out` set, e.g. `plan.json`.
    const JSON_NAME: &'static str;

    /// The short human summary printed without `--json`.
    fn human(&self) -> String;

    /// The report's tables, by file name, each written when the set is.
    fn files(&self) -> Vec<(&'static str, Writes<'_>)> {
        Vec::new()
    }
}

/// A CSV writer's error as an I/O error.
pub fn csv_io(e: csv::Error) -> std::io::Error {
    let message = e.to_string();
    match e.into_kind() {
        csv::ErrorKind::Io(e) => e,
        _ => std::io::Error::other(message),
    }
}

/// Writes a table made whole (a few rows) to `out`.
pub fn write_table(out: &mut dyn Write, text: Result<String, csv::Error>) -> std::io::Result<()> {
    out.write_all(text.map_err(csv_io)?.as_bytes())
}

/// `rows` as CSV text through `csv::Writer`, with a header from the row type's field names, so
/// every field that needs quoting (a `d,pg,nu` variable set) is quoted.
pub fn csv_table<T: Serialize>(rows: impl IntoIterator<Item = T>) -> Result<String, csv::Error> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    for row in rows {
        writer.serialize(row)?;
    }
    let bytes = writer.into_inner().map_err(|e| csv::Error::from(e.into_error()))?;
    Ok(String::from_utf8(bytes).expect("serde_csv writes the UTF-8 it is given"))
}

/// How the AEP and the capacity factor were made, for the human outputs: "net power × 8766 h,
/// scaled from a 30-day record; P / Pg".
pub fn energy_basis(record_h: f64) -> String {
    format!(
        "mean net power × {} h, scaled from a {}-day record; P / Pg",
        crate::model::HOURS_PER_YEAR,
        record_days(record_h)
    )
}

/// A record's length in days to 0.1 day, as the AEP's basis names it: "30", "2.5".
pub fn record_days(record_h: f64) -> String {
    crate::input::number((record_h / 24.0 * 10.0).round() / 10.0)
}

/// A CSV row built column by column, so that the design's columns come from the design table
/// ([`CsvRow::design`]): serialized as a struct, so [`csv_table`] writes its header.
#[derive(Debug, Clone, Default)]
pub struct CsvRow(Vec<(&'static str, CsvCell)>);

/// One cell of a [`CsvRow`].
#[derive(Debug, Clone)]
enum CsvCell {
    Number(f64),
    Count(usize),
    Text(String),
    Empty,
}

impl CsvRow {
    /// Adds a number column.
    pub fn number(mut self, name: &'static str, value: f64) -> CsvRow {
        self.0.push((name, CsvCell::Number(value)));
        self
    }

    /// Adds a number column that may be empty.
    pub fn optional(mut self, name: &'static str, value: Option<f64>) -> CsvRow {
        self.0.push((name, value.map_or(CsvCell::Empty, CsvCell::Number)));
        self
    }

    /// Adds a count column.
    pub fn count(mut self, name: &'static str, value: usize) -> CsvRow {
        self.0.push((name, CsvCell::Count(value)));
        self
    }

    /// Adds a text column (an empty text is an empty field).
    pub fn text(mut self, name: &'static str, value: impl Into<String>) -> CsvRow {
        let value = value.into();
        self.0.push((name, if value.is_empty() { CsvCell::Empty } else { CsvCell::Text(value) }));
        self
    }

    /// Adds the metrics' columns (docs/model.md §8.2), under their JSON names.
    pub fn metrics(self, m: &Metrics) -> CsvRow {
        self.number("power_to_weight_w_per_kg", m.power_to_weight_w_per_kg)
            .number("annual_energy_mwh", m.annual_energy_mwh)
            .number("capacity_factor", m.capacity_factor)
    }

    /// Adds one column per design component, under its field name, in the table's order.
    pub fn design(mut self, design: &Design) -> CsvRow {
        for var in DesignVar::ALL {
            self.0.push((var.field(), CsvCell::Number(design[var])));
        }
        self
    }
}

impl Serialize for CsvRow {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut row = serializer.serialize_struct("row", self.0.len())?;
        for (name, cell) in &self.0 {
            match cell {
                CsvCell::Number(x) => row.serialize_field(name, x)?,
                CsvCell::Count(n) => row.serialize_field(name, n)?,
                CsvCell::Text(t) => row.serialize_field(name, t)?,
                CsvCell::Empty => row.serialize_field(name, &None::<f64>)?,
            }
        }
        row.end()
    }
}

/// The box of the free variables `vars` in one line, e.g. `d 2-22 m, pg 70-770 kW`.
pub fn box_human(bounds: &crate::model::DesignBox, vars: &VarSet) -> String {
    let parts: Vec<String> = vars
        .vars()
        .iter()
        .map(|&var| {
            format!(
                "{} {}-{} {}",
                var.name(),
                // Computed bounds (1.1 x 700 is 770.0000000000001) shown to 12 digits.
                crate::input::rounded(bounds.lower[var]),
                crate::input::rounded(bounds.upper[var]),
                var.unit_ascii()
            )
        })
        .collect();
    format!("the box {}", parts.join(", "))
}

/// `octcd mass`'s summary of `design`'s masses: one line per part, the rest of the structure
/// and the total.
pub fn mass_human(design: &Design, mass: &MassBreakdown) -> String {
    let mut s = format!("design {}\n", design_human(design));
    for var in DesignVar::ALL {
        let _ = writeln!(s, "{:<10} {:>9.0} kg", var.part(), mass.part_kg(var));
    }
    let _ = writeln!(s, "{:<10} {:>9.0} kg", "rest", mass.rest_kg());
    let _ = writeln!(s, "{:<10} {:>9.0} kg", "total", mass.total_kg);
    s
}
