//! The paper's whole study, end to end (`octcd reproduce`): Case I (the baseline), the three
//! single-variable co-designs (Case II is the rotor one), Case III (all three variables), each
//! by the GA and by L-BFGS + polish on the soft DP, the method comparison on Case III (GA, PSO,
//! Nelder-Mead and L-BFGS on the soft DP, L-BFGS on the QP relaxation), and the ±10%
//! sensitivity sweep; then the tables and figures.

use std::fmt::Write as _;
use std::path::Path;
use std::sync::Mutex;
use std::time::Instant;

use serde::Serialize;

use crate::cells::{Cells, SpeedGrid};
use crate::codesign::methods::{self, Method, MethodRun, OptimizeSettings};
use crate::codesign::smoothed::{SoftSurrogate, Surrogate, SurrogateKind};
use crate::codesign::{
    DesignSpace, DesignVar, ExactObjective, ExactPoint, SensitivityPoint, VarSet, sensitivity,
};
use crate::currents::CurrentField;
use crate::figures::{self, ConvergenceRun, FigureError, HourlyCase, Series};
use crate::model::{Constants, Design, MassBreakdown};
use crate::output::write_atomically;
use crate::plan::PlanError;
use crate::plan::{PlannerKind, step_powers};
use crate::relax::{RelaxError, RelaxSettings, Relaxation};
use crate::soft::{SoftError, SoftSettings};

/// What the study runs with.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyConfig {
    /// The exact planner (paper: MPC, T = 2).
    pub planner: PlannerKind,
    /// The relaxation's smoothing and solver settings (the QP surrogate).
    pub relaxation: RelaxSettings,
    /// The soft DP's smoothing (the default surrogate).
    pub soft: SoftSettings,
    /// Budgets and seed of the optimizers.
    pub optimize: OptimizeSettings,
    /// Half-width of the sensitivity sweep (paper: 0.1).
    pub sensitivity_span: f64,
    /// Points per sweep.
    pub sensitivity_points: usize,
}

/// One column of the Table II analogue.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Case {
    /// "Case I", "Case II", "Case III".
    pub name: &'static str,
    /// What the case is.
    pub description: &'static str,
    /// The design and its exact values.
    pub point: ExactPoint,
    /// Its masses, kg.
    pub mass_kg: MassBreakdown,
}

/// Everything the study found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudyResults {
    /// Where the current data came from.
    pub currents: String,
    /// Exact planner name and horizon.
    pub planner: String,
    /// Seed of every method.
    pub seed: u64,
    /// Cases I–III (paper Table II).
    pub cases: Vec<Case>,
    /// GA and L-BFGS + polish (soft) for each single variable (d, Pg, nu).
    pub single_variable: Vec<MethodRun>,
    /// GA, PSO, Nelder-Mead (soft), L-BFGS (soft) and L-BFGS (qp) on all three variables
    /// (Case III).
    pub all_variables: Vec<MethodRun>,
    /// The ±span sweep of each variable.
    pub sensitivity: Vec<SensitivityPoint>,
    /// Wall-clock time of the runs, s.
    pub wall_s: f64,
}

/// Why the study stopped.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The relaxation could not be built or solved.
    #[error(transparent)]
    Relax(#[from] RelaxError),
    /// The soft DP could not be set up.
    #[error(transparent)]
    Soft(#[from] SoftError),
    /// An exact evaluation failed.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// An optimizer failed.
    #[error("{method} on {vars}: {message}")]
    Optimizer {
        /// The method.
        method: &'static str,
        /// Its free variables.
        vars: String,
        /// argmin's error.
        message: String,
    },
    /// A figure could not be drawn or written.
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// A table could not be written.
    #[error("{path}: cannot write: {message}")]
    Io {
        /// The file.
        path: String,
        /// The system's message.
        message: String,
    },
}

/// The methods compared on Case III, each with the surrogate its smoothed runs use.
pub const COMPARED: [(Method, SurrogateKind); 5] = [
    (Method::Ga, SurrogateKind::Soft),
    (Method::Pso, SurrogateKind::Soft),
    (Method::NelderMead, SurrogateKind::Soft),
    (Method::Lbfgs, SurrogateKind::Soft),
    (Method::Lbfgs, SurrogateKind::Qp),
];

/// Runs the study on `grid`; `progress` hears one line per stage.
pub fn run_study(
    currents: &str,
    grid: &SpeedGrid,
    constants: &Constants,
    config: &StudyConfig,
    mut progress: impl FnMut(&str),
) -> Result<StudyResults, StudyError> {
    let started = Instant::now();
    let qp: Mutex<Relaxation> = Mutex::new(Relaxation::new(grid, constants, &config.relaxation)?);
    let soft: Mutex<SoftSurrogate<'_>> =
        Mutex::new(SoftSurrogate::new(grid, constants, config.soft.clone())?);
    let mut optimize = |vars: &VarSet,
                        method: Method,
                        surrogate: SurrogateKind|
     -> Result<MethodRun, StudyError> {
        let t = Instant::now();
        let space = DesignSpace::new(constants, vars.clone());
        let objective = ExactObjective::new(grid, constants, &space, config.planner);
        let surrogate: &Mutex<dyn Surrogate + '_> = match surrogate {
            SurrogateKind::Soft => &soft,
            SurrogateKind::Qp => &qp,
        };
        let run =
            methods::run(method, &objective, Some(surrogate), &config.optimize).map_err(|e| {
                StudyError::Optimizer {
                    method: method.name(),
                    vars: vars.label(),
                    message: e.to_string(),
                }
            })?;
        let name = match run.surrogate {
            Some(kind) => format!("{method} ({kind})"),
            None => method.to_string(),
        };
        progress(&format!(
            "{name:<18} on {:<8} P/m_t {:.6e} kW/kg, {:>5} inner solves, {:.2} s",
            vars.label(),
            run.best.power_to_weight_kw_per_kg,
            run.inner_evaluations,
            t.elapsed().as_secs_f64()
        ));
        Ok(run)
    };

    let mut single_variable = Vec::new();
    for var in DesignVar::ALL {
        let vars = VarSet::single(var);
        for method in [Method::Ga, Method::Lbfgs] {
            single_variable.push(optimize(&vars, method, SurrogateKind::Soft)?);
        }
    }
    let mut all_variables = Vec::new();
    for (method, surrogate) in COMPARED {
        all_variables.push(optimize(&VarSet::all(), method, surrogate)?);
    }

    let space = DesignSpace::new(constants, VarSet::all());
    let objective = ExactObjective::new(grid, constants, &space, config.planner);
    let best_of = |runs: &[&MethodRun]| {
        runs.iter().map(|r| r.best).fold(None::<ExactPoint>, |best, p| match best {
            Some(b) if b.power_to_weight_kw_per_kg >= p.power_to_weight_kw_per_kg => Some(b),
            _ => Some(p),
        })
    };
    let rotor_only = VarSet::single(DesignVar::RotorDiameter);
    let rotor: Vec<&MethodRun> = single_variable.iter().filter(|r| r.vars == rotor_only).collect();
    let all: Vec<&MethodRun> = all_variables.iter().collect();
    let case = |name, description, point: ExactPoint| Case {
        name,
        description,
        mass_kg: constants.mass(&point.design),
        point,
    };
    let cases = vec![
        case("Case I", "baseline design", objective.point(&constants.base_design())?),
        case(
            "Case II",
            "co-design of the rotor diameter",
            best_of(&rotor).expect("two rotor runs"),
        ),
        case("Case III", "co-design of all three variables", best_of(&all).expect("four runs")),
    ];
    let t = Instant::now();
    let sweep = sensitivity(&objective, config.sensitivity_span, config.sensitivity_points)?;
    progress(&format!(
        "sensitivity  ±{:.0}%, {} exact solves, {:.2} s",
        100.0 * config.sensitivity_span,
        sweep.len(),
        t.elapsed().as_secs_f64()
    ));
    Ok(StudyResults {
        currents: currents.to_string(),
        planner: config.planner.to_string(),
        seed: config.optimize.seed,
        cases,
        single_variable,
        all_variables,
        sensitivity: sweep,
        wall_s: started.elapsed().as_secs_f64(),
    })
}

impl StudyResults {
    /// The tables as Markdown: Table II analogue, single-variable results, method comparison.
    pub fn summary_markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# octcd reproduce: summary\n");
        let _ = writeln!(
            s,
            "Data: `{}`; exact planner: {}; seed {}; every P below is the exact planner's value. Run time {:.1} s.\n",
            self.currents, self.planner, self.seed, self.wall_s
        );
        let _ = writeln!(s, "## Designs and masses (the paper's Table II layout)\n");
        let _ = writeln!(
            s,
            "| quantity | {} |",
            self.cases.iter().map(|c| c.name).collect::<Vec<_>>().join(" | ")
        );
        let _ = writeln!(s, "|---|{}", "---:|".repeat(self.cases.len()));
        let rows: [TableRow; 9] = [
            ("rotor diameter d (m)", |c| format!("{:.3}", c.point.design.rotor_diameter_m)),
            ("generator rating Pg (kW)", |c| format!("{:.1}", c.point.design.generator_rating_kw)),
            ("tank volume nu (m³)", |c| format!("{:.3}", c.point.design.tank_volume_m3)),
            ("rotor mass m_r (kg)", |c| format!("{:.0}", c.mass_kg.rotor_kg)),
            ("generator mass m_g (kg)", |c| format!("{:.0}", c.mass_kg.generator_kg)),
            ("tank mass m_B (kg)", |c| format!("{:.0}", c.mass_kg.tanks_kg)),
            ("total mass m_t (kg)", |c| format!("{:.0}", c.mass_kg.total_kg)),
            ("mean net power P (kW)", |c| format!("{:.2}", c.point.power_kw)),
            ("P/m_t (kW/kg)", |c| format!("{:.4e}", c.point.power_to_weight_kw_per_kg)),
        ];
        for (name, value) in rows {
            let _ = writeln!(
                s,
                "| {name} | {} |",
                self.cases.iter().map(value).collect::<Vec<_>>().join(" | ")
            );
        }
        let _ = writeln!(s, "\n## Single-variable co-design (the others at base)\n");
        let _ = writeln!(
            s,
            "| variable | method | d (m) | Pg (kW) | nu (m³) | P (kW) | m_t (kg) | P/m_t (kW/kg) | inner solves | wall (s) |"
        );
        let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|");
        for r in &self.single_variable {
            let _ = writeln!(s, "| {} | {} | {} |", r.vars, r.label(), run_cells(r));
        }
        let _ = writeln!(s, "\n## Methods compared on Case III (d, Pg, nu together)\n");
        let best = self
            .all_variables
            .iter()
            .map(|r| r.best.power_to_weight_kw_per_kg)
            .fold(f64::MIN, f64::max);
        let _ = writeln!(
            s,
            "| method | objective | d (m) | Pg (kW) | nu (m³) | P (kW) | m_t (kg) | P/m_t (kW/kg) | inner solves | wall (s) | gap to best (%) |"
        );
        let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
        for r in &self.all_variables {
            let gap = 100.0 * (best - r.best.power_to_weight_kw_per_kg) / best;
            let _ =
                writeln!(s, "| {} | {} | {} | {gap:.4} |", r.label(), r.objective, run_cells(r));
        }
        s
    }

    /// Table II analogue as CSV, one row per case.
    pub fn cases_csv(&self) -> String {
        let mut s = String::from(
            "case,rotor_diameter_m,generator_rating_kw,tank_volume_m3,rotor_mass_kg,generator_mass_kg,tank_mass_kg,total_mass_kg,power_kw,power_to_weight_kw_per_kg\n",
        );
        for c in &self.cases {
            let (d, m) = (&c.point.design, &c.mass_kg);
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{:.9e}",
                c.name,
                d.rotor_diameter_m,
                d.generator_rating_kw,
                d.tank_volume_m3,
                m.rotor_kg,
                m.generator_kg,
                m.tanks_kg,
                m.total_kg,
                c.point.power_kw,
                c.point.power_to_weight_kw_per_kg
            );
        }
        s
    }
}

/// A row of the Table II analogue: its name and how to format one case's value.
type TableRow = (&'static str, fn(&Case) -> String);

fn run_cells(r: &MethodRun) -> String {
    let d = &r.best.design;
    format!(
        "{:.3} | {:.1} | {:.3} | {:.2} | {:.0} | {:.6e} | {} | {:.2}",
        d.rotor_diameter_m,
        d.generator_rating_kw,
        d.tank_volume_m3,
        r.best.power_kw,
        r.best.total_mass_kg,
        r.best.power_to_weight_kw_per_kg,
        r.inner_evaluations,
        r.wall_s
    )
}

/// Writes the tables (Markdown, CSV, JSON) and the five figures (PNG + SVG) into `dir`.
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
    write("summary.md", &results.summary_markdown())?;
    write("cases.csv", &results.cases_csv())?;
    let runs = || results.single_variable.iter().chain(&results.all_variables);
    write("runs.csv", &crate::report::runs_csv(runs()))?;
    let json = serde_json::to_string_pretty(results)
        .map_err(|e| StudyError::Io { path: "summary.json".into(), message: e.to_string() })?;
    write("summary.json", &format!("{json}\n"))?;
    let sweep = crate::report::SensitivityReport {
        currents: results.currents.clone(),
        planner: planner.name(),
        horizon: planner.horizon(grid.steps()),
        depths: grid.depth_count(),
        span: results.sensitivity.first().map_or(0.0, |p| p.change_percent.abs() / 100.0),
        points: results.sensitivity.clone(),
    };
    write("sensitivity.csv", &sweep.csv())?;
    write("history.csv", &crate::report::history_csv(runs()))?;

    // Figures.
    let sensitivity_series: Vec<Series> = DesignVar::ALL
        .iter()
        .map(|&var| {
            let points: Vec<&SensitivityPoint> =
                results.sensitivity.iter().filter(|p| p.var == var).collect();
            let label = match var {
                DesignVar::RotorDiameter => "rotor diameter d",
                DesignVar::GeneratorRating => "generator rating Pg",
                DesignVar::TankVolume => "tank volume nu",
            };
            Series::new(
                label,
                points.iter().map(|p| p.change_percent).collect(),
                points.iter().map(|p| p.point.power_to_weight_kw_per_kg).collect(),
            )
        })
        .collect();
    // Case I is the base design, the point every sweep passes through at 0%.
    let base_kw_per_kg =
        results.cases.first().map_or(f64::NAN, |c| c.point.power_to_weight_kw_per_kg);
    figures::sensitivity(dir, base_kw_per_kg, &sensitivity_series)?;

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
    let convergence: Vec<ConvergenceRun> = results
        .all_variables
        .iter()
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
        .collect();
    figures::convergence(dir, &convergence)?;
    if let Some(t) = breakdown {
        figures::power_breakdown(
            dir,
            &field.times_h,
            &t.generated_kw,
            &t.hold_pump_kw,
            &t.change_pump_kw,
        )?;
    }
    Ok(())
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
