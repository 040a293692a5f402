//! The results folder: its README, the summary, the CSV tables, the JSON and the figures.

use std::path::Path;

use crate::cells::SpeedGrid;
use crate::field::CurrentField;
use crate::model::Constants;
use crate::output::write_atomically;
use crate::plan::PlannerKind;

use super::readme::FOLDER_README;
use super::{StudyError, StudyResults, figures};

/// Writes the tables (Markdown, CSV, JSON) and the figures (PNG + SVG) into `dir`.
pub fn write_outputs(
    dir: &Path,
    field: &CurrentField,
    grid: &SpeedGrid,
    constants: &Constants,
    planner: PlannerKind,
    results: &StudyResults,
) -> Result<(), StudyError> {
    let write = |name: &str, contents: &str| {
        let path = dir.join(name);
        write_atomically(&path, contents.as_bytes()).map_err(|e| StudyError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    };
    let table = |name: &str, contents: Result<String, csv::Error>| {
        let contents = contents.map_err(|e| StudyError::Io {
            path: dir.join(name).display().to_string(),
            message: e.to_string(),
        })?;
        write(name, &contents)
    };
    write("README.md", FOLDER_README)?;
    write("summary.md", &results.summary_markdown(constants))?;
    table("cases.csv", results.cases_csv())?;
    table("runs.csv", results.runs_csv())?;
    let json = serde_json::to_string_pretty(results)
        .map_err(|e| StudyError::Io { path: "summary.json".into(), message: e.to_string() })?;
    write("summary.json", &format!("{json}\n"))?;
    table("sensitivity.csv", results.sensitivity_report(grid, constants, planner).csv())?;
    table("history.csv", results.history_csv())?;
    figures::write_figures(dir, field, grid, constants, planner, results)
}
