//! The figures' data: the sweep per variable, each case's hourly P/m_t and depth path, the
//! methods' convergence, every case's power breakdown, the resource and each certificate's
//! search. The conversions from results to figure inputs are [`crate::plots`]'s, which the
//! single commands' `--figures` share.

use std::path::Path;

use crate::cells::SpeedGrid;
use crate::field::CurrentField;
use crate::figures::{self, HourlyCase, Series};
use crate::model::Constants;
use crate::plan::PlannerKind;
use crate::plots::{DesignTrace, certify_search, convergence_runs, sensitivity_series};

use super::{CASES, StudyError, StudyResults};

/// Draws every figure of the study into `dir` (PNG + SVG each).
pub(super) fn write_figures(
    dir: &Path,
    field: &CurrentField,
    grid: &SpeedGrid,
    constants: &Constants,
    planner: PlannerKind,
    results: &StudyResults,
) -> Result<(), StudyError> {
    // Case I is the base design, the point every sweep passes through at 0%.
    let base_kw_per_kg =
        results.cases.first().map_or(f64::NAN, |c| c.point.power_to_weight_kw_per_kg);
    let series = sensitivity_series(&results.sensitivity);
    figures::sensitivity(dir, "the base design", base_kw_per_kg, &series)?;

    let mut hourly = Vec::new();
    let mut depths = Vec::new();
    let mut traces = Vec::new();
    for case in &results.cases {
        let trace = DesignTrace::new(grid, constants, planner, &case.point.design)?;
        hourly.push(HourlyCase {
            label: case.name.to_string(),
            power_to_weight_kw_per_kg: trace
                .net_kw
                .iter()
                .map(|p| p / case.mass_kg.total_kg)
                .collect(),
            speed_m_s: trace.speed_m_s.clone(),
        });
        depths.push(Series::new(case.name, field.times_h.clone(), trace.depth_m.clone()));
        traces.push((case, trace));
    }
    let band_m = (constants.min_depth_m, constants.max_depth_m);
    figures::resource(dir, field, band_m)?;
    figures::power_to_weight_hourly(dir, &field.times_h, &hourly)?;
    figures::depth_path(dir, field, band_m, &depths)?;
    // The compared methods on the first compared case (Case III, the paper's comparison).
    let first = CASES.iter().find_map(|c| c.compared_vars());
    let compared = results.all_variables.iter().filter(|r| first.as_ref() == Some(&r.vars));
    figures::convergence(dir, &convergence_runs(compared))?;
    // Every case's breakdown, side by side.
    let breakdowns: Vec<figures::PowerTrace<'_>> = traces
        .iter()
        .map(|(case, t)| figures::PowerTrace {
            label: case.name,
            generator_rating_kw: case.point.design.generator_rating_kw(),
            time_h: &field.times_h,
            generated_kw: &t.generated_kw,
            hold_pump_kw: &t.hold_pump_kw,
            change_pump_kw: &t.change_pump_kw,
        })
        .collect();
    figures::power_breakdown_cases(dir, &breakdowns)?;
    // Each certificate's search: the first (Case III, the paper's three variables) as
    // `certify`, the others (Case IV, the cable free) after their case, `certify_case_iv`.
    let certified = CASES.iter().filter(|c| c.certificate.is_some());
    for (k, (spec, c)) in certified.zip(&results.certificates).enumerate() {
        let stem = match k {
            0 => "certify".to_string(),
            _ => format!("certify_{}", spec.name.to_lowercase().replace(' ', "_")),
        };
        figures::certify_as(dir, &stem, &certify_search(c))?;
    }
    Ok(())
}
