//! The figures' data: the sweep per variable, each case's hourly P/m_t and depth path, the
//! methods' convergence, the last case's power breakdown and the certificate's search.

use std::path::Path;

use crate::cells::{Cells, SpeedGrid};
use crate::codesign::certify::Certificate;
use crate::codesign::{DesignVar, SensitivityPoint};
use crate::currents::CurrentField;
use crate::figures::{
    self, BoundStep, CertifyBest, CertifySearch, ConvergenceRun, HourlyCase, LeafRect, Series,
};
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
    let series = sensitivity_series(&results.sensitivity);
    figures::sensitivity(dir, "the base design", base_kw_per_kg, &series)?;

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
        breakdown = Some(trace);
    }
    figures::power_to_weight_hourly(dir, &field.times_h, &hourly)?;
    figures::depth_path(dir, field, (constants.min_depth_m, constants.max_depth_m), &depths)?;
    figures::convergence(dir, &convergence_runs(results))?;
    if let Some(t) = breakdown {
        figures::power_breakdown(
            dir,
            &field.times_h,
            &t.generated_kw,
            &t.hold_pump_kw,
            &t.change_pump_kw,
        )?;
    }
    // The search of the first certificate (Case III, the paper's three variables).
    if let Some(c) = results.certificates.first() {
        certify_figure(dir, c)?;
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

/// Draws a certificate's search (`certify.png` and `.svg` in `dir`): its gap by boxes down to
/// its tolerance, its leaves in (d, nu) and, near its best design, in (d, nu) and (d, Pg).
/// `reproduce` draws the first case's; `certify --figures DIR` draws its own.
pub fn certify_figure(dir: &Path, certificate: &Certificate) -> Result<(), figures::FigureError> {
    figures::certify(dir, &certify_search(certificate))
}

/// The figure's input from a certificate: history, leaves (d, Pg and nu bounds), best design,
/// tolerance.
fn certify_search(c: &Certificate) -> CertifySearch {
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
            generator_rating_kw: (l.lower.generator_rating_kw(), l.upper.generator_rating_kw()),
            tank_volume_m3: (l.lower.tank_volume_m3(), l.upper.tank_volume_m3()),
            open: l.open,
        })
        .collect();
    let d = &c.best.design;
    let best = Some(CertifyBest {
        rotor_diameter_m: d.rotor_diameter_m(),
        generator_rating_kw: d.generator_rating_kw(),
        tank_volume_m3: d.tank_volume_m3(),
        power_to_weight_kw_per_kg: c.best.power_to_weight_kw_per_kg,
    });
    CertifySearch { history, leaves, best, tolerance: c.tolerance }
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
