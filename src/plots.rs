//! The single commands' figures (`--figures DIR`, docs/cli.md): from each command's result to
//! the plain data of [`crate::figures`]. `reproduce` draws the study's own (`src/study/`).
//!
//! | command | figures |
//! |---|---|
//! | `plan` | `depth_path`, `power_breakdown`, `resource` of the design |
//! | `optimize` | `convergence` of the runs; `depth_path` of the base and the best design; `power_breakdown` of the best |
//! | `sensitivity` | `sensitivity` around its centre |
//! | `certify` | `certify`: the search and its leaves |

use std::path::Path;

use crate::cells::{Cells, SpeedGrid};
use crate::codesign::certify::Certificate;
use crate::codesign::methods::MethodRun;
use crate::codesign::{DesignVar, SensitivityPoint};
use crate::error::Error;
use crate::figures::{
    self, BoundStep, CertifyBest, CertifySearch, ConvergenceRun, LeafRect, PowerTrace, Series,
};
use crate::model::{Constants, Design};
use crate::plan::{PlanError, PlannerKind, step_powers};
use crate::report::{OptimizeReport, PathPoint, PlanReport, SensitivityReport, design_human};
use crate::session::Session;

/// The band the depth figures draw, m: none (NaN) under `--planner hold`, whose band is the
/// water column, so that they show the data's depths.
fn band(session: &Session) -> (f64, f64) {
    let c = session.constants();
    match session.held_depth_m() {
        Some(_) => (f64::NAN, f64::NAN),
        None => (c.min_depth_m, c.max_depth_m),
    }
}

/// `plan --figures`: the design's depth path over the current, its power breakdown and the
/// resource.
pub fn plan(dir: &Path, session: &Session, report: &PlanReport<'_>) -> Result<(), Error> {
    let band = band(session);
    // The path's rows, made once (each is evaluated as it is made).
    let points: Vec<_> = report.path.points().collect();
    let column = |value: fn(&PathPoint<'_>) -> f64| points.iter().map(value).collect::<Vec<f64>>();
    let times = column(|p| p.time_h);
    let label =
        format!("{} ({} planner)", design_human(&report.summary.design), report.summary.planner);
    let paths = [Series::new(&label, times.clone(), column(|p| p.depth_m))];
    figures::depth_path(dir, &session.field, band, &paths)?;
    let name = design_human(&report.summary.design);
    let (generated, hold, change) =
        (column(|p| p.p_oct_kw), column(|p| p.p_hd_kw), column(|p| p.p_cd_kw));
    let trace = PowerTrace {
        label: &name,
        generator_rating_kw: report.summary.design.generator_rating_kw(),
        time_h: &times,
        generated_kw: &generated,
        hold_pump_kw: &hold,
        change_pump_kw: &change,
    };
    figures::power_breakdown(dir, &trace)?;
    figures::resource(dir, &session.field, band).map_err(Error::from)
}

/// `optimize --figures`: the runs' convergence, and the paths of the base and the best design,
/// with the best one's power breakdown.
pub fn optimize(
    dir: &Path,
    session: &Session,
    planner: PlannerKind,
    report: &OptimizeReport,
) -> Result<(), Error> {
    figures::convergence(dir, &convergence_runs(&report.runs))?;
    let Some(best) = report.runs.iter().max_by(|a, b| {
        a.best.power_to_weight_kw_per_kg.total_cmp(&b.best.power_to_weight_kw_per_kg)
    }) else {
        return Ok(());
    };
    let constants = session.constants();
    let field = &session.field;
    let trace = |design| {
        DesignTrace::new(&session.grid, constants, planner, design)
            .map_err(|e| Error::Failed(e.to_string()))
    };
    let (base, found) = (trace(&session.design())?, trace(&best.best.design)?);
    let paths = [
        Series::new("the given design", field.times_h.clone(), base.depth_m),
        Series::new(
            format!("best: {}", best.label()),
            field.times_h.clone(),
            found.depth_m.clone(),
        ),
    ];
    figures::depth_path(dir, field, band(session), &paths)?;
    let name = format!("the best design ({})", best.label());
    let trace = PowerTrace {
        label: &name,
        generator_rating_kw: best.best.design.generator_rating_kw(),
        time_h: &field.times_h,
        generated_kw: &found.generated_kw,
        hold_pump_kw: &found.hold_pump_kw,
        change_pump_kw: &found.change_pump_kw,
    };
    figures::power_breakdown(dir, &trace).map_err(Error::from)
}

/// `sensitivity --figures`: the change of P/m_t with each variable, around the sweep's centre.
pub fn sensitivity(dir: &Path, report: &SensitivityReport) -> Result<(), Error> {
    let at_centre = report
        .points
        .iter()
        .find(|p| p.change_percent == 0.0)
        .map_or(f64::NAN, |p| p.point.power_to_weight_kw_per_kg);
    let centre = match report.centre_is_base {
        true => "the base design".to_string(),
        false => format!("the design {}", design_human(&report.centre)),
    };
    let series = sensitivity_series(&report.points);
    figures::sensitivity(dir, &centre, at_centre, &series).map_err(Error::from)
}

/// `certify --figures`: the gap against boxes, and the leaves around the best design.
pub fn certify(dir: &Path, certificate: &Certificate) -> Result<(), Error> {
    figures::certify(dir, &certify_search(certificate)).map_err(Error::from)
}

/// P/m_t against the change of each variable, one series per variable of the table.
pub(crate) fn sensitivity_series(sweep: &[SensitivityPoint]) -> Vec<Series> {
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

/// Each run's history: best exact P/m_t against inner solves and wall time.
pub(crate) fn convergence_runs<'r>(
    runs: impl IntoIterator<Item = &'r MethodRun>,
) -> Vec<ConvergenceRun> {
    runs.into_iter()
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

/// The certificate figure's input: the variables searched, the history, the leaves, the best
/// design and the tolerance.
pub(crate) fn certify_search(c: &Certificate) -> CertifySearch {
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
            lower: l.lower,
            upper: l.upper,
            upper_bound_kw_per_kg: l.upper_bound_kw_per_kg,
            open: l.open,
        })
        .collect();
    let best = Some(CertifyBest {
        design: c.best.design,
        power_to_weight_kw_per_kg: c.best.power_to_weight_kw_per_kg,
    });
    CertifySearch { vars: c.vars.vars().to_vec(), history, leaves, best, tolerance: c.tolerance }
}

/// The exact path of one design, step by step, for the figures.
pub(crate) struct DesignTrace {
    /// Depth of each step, m.
    pub depth_m: Vec<f64>,
    /// Current speed at that depth, m/s.
    pub speed_m_s: Vec<f64>,
    /// P_OCT, kW.
    pub generated_kw: Vec<f64>,
    /// P_HD, kW.
    pub hold_pump_kw: Vec<f64>,
    /// P_CD, kW.
    pub change_pump_kw: Vec<f64>,
    /// Net power, kW.
    pub net_kw: Vec<f64>,
}

impl DesignTrace {
    /// Plans `design` with `planner` on `grid` and evaluates its path.
    pub fn new(
        grid: &SpeedGrid,
        constants: &Constants,
        planner: PlannerKind,
        design: &Design,
    ) -> Result<DesignTrace, PlanError> {
        let cells = Cells::new(grid, constants, design);
        let path = planner.planner().plan(&cells)?;
        let powers: Vec<_> = step_powers(&cells, &path).collect();
        Ok(DesignTrace {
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
