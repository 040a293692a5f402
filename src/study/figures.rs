//! The figures' data: the sweep per variable, the current resource, each case's P/m_t per step
//! and depth path, the methods' convergence, the last case's power breakdown and the
//! certificate's search.

use std::path::Path;

use crate::cells::{Cells, SpeedGrid};
use crate::codesign::certify::Certificate;
use crate::codesign::{DesignVar, SensitivityPoint};
use crate::currents::CurrentField;
use crate::figures::{self, BoundStep, ConvergenceRun, HourlyCase, LeafRect, Series};
use crate::model::{Constants, Design};
use crate::plan::{PlanError, PlannerKind, step_powers};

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
    figures::sensitivity(dir, base_kw_per_kg, &sensitivity_series(&results.sensitivity))?;

    let mut hourly = Vec::new();
    let mut depths = Vec::new();
    let mut breakdown = None;
    for case in &results.cases {
        let trace = CaseTrace::new(grid, constants, planner, &case.point.design)?;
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
        breakdown = Some((case, trace));
    }
    let band_m = (constants.min_depth_m, constants.max_depth_m);
    figures::resource(dir, field, band_m)?;
    figures::power_to_weight_hourly(dir, &field.times_h, &hourly)?;
    figures::depth_path(dir, field, band_m, &depths)?;
    figures::convergence(dir, &convergence_runs(results))?;
    // The last case: the study's fullest co-design.
    if let Some((case, t)) = breakdown {
        figures::power_breakdown(
            dir,
            &figures::PowerTrace {
                label: case.name,
                generator_rating_kw: case.point.design.generator_rating_kw(),
                time_h: &field.times_h,
                generated_kw: &t.generated_kw,
                hold_pump_kw: &t.hold_pump_kw,
                change_pump_kw: &t.change_pump_kw,
            },
        )?;
    }
    // The search of the first certificate (Case III, the paper's three variables).
    if let Some(c) = results.certificates.first() {
        let (history, leaves) = certificate_search(c);
        figures::certify(dir, &history, &leaves)?;
    }
    Ok(())
}

/// P/m_t against the change of each variable, one series per variable of the table.
fn sensitivity_series(sweep: &[SensitivityPoint]) -> Vec<Series> {
    DesignVar::ALL
        .iter()
        .map(|&var| {
            let points: Vec<&SensitivityPoint> = sweep.iter().filter(|p| p.var == var).collect();
            Series::new(
                var.label(),
                points.iter().map(|p| p.change_percent).collect(),
                points.iter().map(|p| p.point.power_to_weight_kw_per_kg).collect(),
            )
        })
        .collect()
}

/// The compared methods' histories on the first compared case (Case III, the paper's
/// comparison): best exact P/m_t against inner solves and wall time.
fn convergence_runs(results: &StudyResults) -> Vec<ConvergenceRun> {
    let first = CASES.iter().find_map(|c| c.compared_vars());
    results
        .all_variables
        .iter()
        .filter(|r| first.as_ref() == Some(&r.vars))
        .map(|r| ConvergenceRun {
            label: r.label(),
            inner_solves: r.history.iter().map(|h| h.evaluations).collect(),
            wall_s: r.history.iter().map(|h| h.wall_s).collect(),
            best_power_to_weight_kw_per_kg: r
                .history
                .iter()
                .map(|h| h.best_power_to_weight_kw_per_kg)
                .collect(),
        })
        .collect()
}

/// The branch and bound's bound and incumbent by boxes, and its leaves in the (d, nu) plane
/// the figure draws.
fn certificate_search(c: &Certificate) -> (Vec<BoundStep>, Vec<LeafRect>) {
    let history = c
        .history
        .iter()
        .map(|h| BoundStep {
            boxes: h.boxes,
            upper_bound_kw_per_kg: h.upper_bound_kw_per_kg,
            best_power_to_weight_kw_per_kg: h.best_power_to_weight_kw_per_kg,
        })
        .collect();
    let leaves = c
        .leaves
        .iter()
        .map(|l| LeafRect {
            rotor_diameter_m: (l.lower.rotor_diameter_m(), l.upper.rotor_diameter_m()),
            tank_volume_m3: (l.lower.tank_volume_m3(), l.upper.tank_volume_m3()),
            open: l.open,
        })
        .collect();
    (history, leaves)
}

/// The exact path of one design, step by step, for the figures.
struct CaseTrace {
    depth_m: Vec<f64>,
    speed_m_s: Vec<f64>,
    generated_kw: Vec<f64>,
    hold_pump_kw: Vec<f64>,
    change_pump_kw: Vec<f64>,
    net_kw: Vec<f64>,
}

impl CaseTrace {
    fn new(
        grid: &SpeedGrid,
        constants: &Constants,
        planner: PlannerKind,
        design: &Design,
    ) -> Result<CaseTrace, PlanError> {
        let cells = Cells::new(grid, constants, design);
        let path = planner.planner().plan(&cells)?;
        let powers: Vec<_> = step_powers(&cells, &path).collect();
        Ok(CaseTrace {
            depth_m: path.iter().map(|&j| grid.depths_m[j]).collect(),
            speed_m_s: path
                .iter()
                .enumerate()
                .map(|(k, &j)| grid.speed_m_s[cells.at(k, j)])
                .collect(),
            generated_kw: powers.iter().map(|p| p.p_oct_kw).collect(),
            hold_pump_kw: powers.iter().map(|p| p.p_hd_kw).collect(),
            change_pump_kw: powers.iter().map(|p| p.p_cd_kw).collect(),
            net_kw: powers.iter().map(|p| p.net_kw()).collect(),
        })
    }
}
