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
use crate::codesign::certify::{Certificate, CertifyError, CertifySettings, certify};
use crate::codesign::methods::{self, Method, MethodRun, OptimizeSettings};
use crate::codesign::smoothed::{SoftSurrogate, Surrogate, SurrogateKind};
use crate::codesign::{
    DesignSpace, DesignVar, ExactObjective, ExactPoint, SensitivityPoint, VarSet, sensitivity,
};
use crate::currents::CurrentField;
use crate::figures::{self, BoundStep, ConvergenceRun, FigureError, HourlyCase, LeafRect, Series};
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
    /// Branch and bound on Case III after the methods (docs/model.md §8), seeded with their designs;
    /// `None` skips it.
    pub certify: Option<CertifySettings>,
}

/// One column of the Table II analogue.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Case {
    /// "Case I", "Case II", "Case III".
    pub name: &'static str,
    /// What the case is.
    pub description: &'static str,
    /// The method whose design the case reports (none for the baseline).
    pub found_by: Option<String>,
    /// The design and its exact values.
    pub point: ExactPoint,
    /// Its masses, kg.
    pub mass_kg: MassBreakdown,
    /// Mean net power of the same design holding 50 m (z_min) all along, kW
    /// ([`crate::plan::hold_depth`]): the baseline of the planning gain.
    pub hold_depth_power_kw: f64,
}

impl Case {
    /// What depth planning gains over holding 50 m, percent.
    pub fn planning_gain_percent(&self) -> f64 {
        100.0 * (self.point.power_kw / self.hold_depth_power_kw - 1.0)
    }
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
    /// The certified upper bound on Case III's P/m_t over the whole box, when run.
    pub certificate: Option<Certificate>,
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
    /// The branch and bound refused its input or failed.
    #[error(transparent)]
    Certify(#[from] CertifyError),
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
        all_variables.push(optimize(&VarSet::paper(), method, surrogate)?);
    }

    let space = DesignSpace::new(constants, VarSet::paper());
    let objective = ExactObjective::new(grid, constants, &space, config.planner);
    fn best_of(runs: &[MethodRun]) -> Option<&MethodRun> {
        runs.iter().fold(None::<&MethodRun>, |best, r| match best {
            Some(b) if b.best.power_to_weight_kw_per_kg >= r.best.power_to_weight_kw_per_kg => {
                Some(b)
            }
            _ => Some(r),
        })
    }
    let rotor_only = VarSet::single(DesignVar::RotorDiameter);
    let rotor: Vec<MethodRun> =
        single_variable.iter().filter(|r| r.vars == rotor_only).cloned().collect();
    let case = |name, description, found_by: Option<&MethodRun>, point: ExactPoint| Case {
        name,
        description,
        found_by: found_by.map(MethodRun::label),
        mass_kg: constants.mass(&point.design),
        hold_depth_power_kw: crate::plan::hold_depth(
            &Cells::new(grid, constants, &point.design),
            0,
        )
        .mean_net_power_kw,
        point,
    };
    let base = objective.point(&constants.base_design())?;
    let (case_2, case_3) = (best_of(&rotor), best_of(&all_variables));
    let cases = vec![
        case("Case I", "the baseline design", None, base),
        case(
            "Case II",
            "co-design of the rotor diameter, Pg and nu at base",
            case_2,
            case_2.map_or(base, |r| r.best),
        ),
        case(
            "Case III",
            "co-design of all three variables",
            case_3,
            case_3.map_or(base, |r| r.best),
        ),
    ];
    let certificate = match &config.certify {
        Some(settings) => {
            let t = Instant::now();
            let seeds: Vec<Design> = all_variables.iter().map(|r| r.best.design).collect();
            let certificate =
                certify(grid, constants, &space, config.planner, &seeds, settings, &mut |_| {})?;
            progress(&format!(
                "certify      Case III: no design in the box beats {:.6e} kW/kg (gap {:.4}%, {}), \
                 {} boxes, {:.2} s",
                certificate.upper_bound_kw_per_kg,
                100.0 * certificate.gap,
                if certificate.converged { "converged" } else { "stopped by a limit" },
                certificate.boxes,
                t.elapsed().as_secs_f64()
            ));
            Some(certificate)
        }
        None => None,
    };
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
        certificate,
        wall_s: started.elapsed().as_secs_f64(),
    })
}

impl StudyResults {
    /// The tables as Markdown, readable alone: what the cases are, the Table II analogue with
    /// the gains, the sensitivity, the single-variable co-designs and the method comparison.
    /// Values on a bound of the design box are marked †.
    pub fn summary_markdown(&self, constants: &Constants) -> String {
        let bounds = constants.design_box();
        // A design value, marked when it sits on a bound of the box (docs/model.md §2).
        let value = |d: &Design, var: DesignVar| {
            let (x, lo, hi) = (d[var], bounds.lower[var], bounds.upper[var]);
            let tol = 1e-9 * (hi - lo);
            let on_bound = (x - lo).abs() <= tol || (x - hi).abs() <= tol;
            format!("{}{}", var.format(x), if on_bound { " †" } else { "" })
        };
        let baseline = self.cases.first().map(|c| c.point.power_to_weight_kw_per_kg);
        let gain = |p: &ExactPoint| {
            baseline.map_or(String::new(), |b| {
                format!("{:+.2}", 100.0 * (p.power_to_weight_kw_per_kg / b - 1.0))
            })
        };

        let mut s = String::new();
        let _ = writeln!(s, "# octcd reproduce: summary\n");
        let _ = writeln!(
            s,
            "Data: `{}`; exact planner: {}; seed {}. Every P and P/m_t below is the exact \
             planner's value (docs/model.md §8); P/m_t is in kW/kg. Run time {:.1} s.\n",
            self.currents, self.planner, self.seed, self.wall_s
        );
        let _ = writeln!(s, "## The cases\n");
        for c in &self.cases {
            let by =
                c.found_by.as_deref().map_or(String::new(), |m| format!(" Design found by {m}."));
            let _ = writeln!(s, "- **{}**: {}.{by}", c.name, c.description);
        }
        let _ = writeln!(
            s,
            "\nCase II reports the better of its two runs (GA, L-BFGS + polish (soft)) and Case \
             III the best of the five methods compared below. The design box is 0.1–1.1 × base; \
             † marks a value on its bound.\n"
        );
        let _ = writeln!(s, "## Designs and masses (the paper's Table II layout)\n");
        let _ = writeln!(
            s,
            "| quantity | {} |",
            self.cases.iter().map(|c| c.name).collect::<Vec<_>>().join(" | ")
        );
        let _ = writeln!(s, "|---|{}", "---:|".repeat(self.cases.len()));
        let design_rows = DesignVar::ALL.map(|var| {
            let cell: Box<dyn Fn(&Case) -> String + '_> =
                Box::new(move |c: &Case| value(&c.point.design, var));
            (format!("{} ({})", var.label(), var.unit()), cell)
        });
        let mass_rows = DesignVar::ALL.map(|var| {
            let cell: Box<dyn Fn(&Case) -> String + '_> =
                Box::new(move |c: &Case| format!("{:.0}", c.mass_kg.part_kg(var)));
            (format!("{} (kg)", var.part_label()), cell)
        });
        let fixed: [TableRow<'_>; 7] = [
            ("total mass m_t (kg)", &|c| format!("{:.0}", c.mass_kg.total_kg)),
            ("mean net power P (kW)", &|c| format!("{:.2}", c.point.power_kw)),
            ("P/m_t (kW/kg)", &|c| format!("{:.4e}", c.point.power_to_weight_kw_per_kg)),
            ("P/m_t over Case I (%)", &|c| gain(&c.point)),
            ("P holding 50 m (kW)", &|c| format!("{:.2}", c.hold_depth_power_kw)),
            ("planning gain over holding 50 m (%)", &|c| {
                format!("{:+.1}", c.planning_gain_percent())
            }),
            ("found by", &|c| c.found_by.clone().unwrap_or_else(|| "–".into())),
        ];
        let rows = design_rows.into_iter().chain(mass_rows).chain(fixed.into_iter().map(
            |(name, cell)| {
                let cell: Box<dyn Fn(&Case) -> String + '_> = Box::new(cell);
                (name.to_string(), cell)
            },
        ));
        for (name, cell) in rows {
            let _ = writeln!(
                s,
                "| {name} | {} |",
                self.cases.iter().map(cell).collect::<Vec<_>>().join(" | ")
            );
        }

        let _ = writeln!(s, "\n## Sensitivity (each variable alone, the others at base)\n");
        let base = self
            .sensitivity
            .iter()
            .find(|p| p.change_percent == 0.0)
            .map(|p| p.point.power_to_weight_kw_per_kg);
        let ends: Vec<f64> = {
            let mut c: Vec<f64> = self.sensitivity.iter().map(|p| p.change_percent).collect();
            c.sort_by(f64::total_cmp);
            c.dedup();
            match (c.first(), c.last()) {
                (Some(&lo), Some(&hi)) if lo < hi => vec![lo, hi],
                _ => Vec::new(),
            }
        };
        if let (Some(base), [lo, hi]) = (base, ends.as_slice()) {
            let _ = writeln!(
                s,
                "Change of P/m_t, percent, for the variable at {lo:+.0}% and {hi:+.0}% of its base:\n"
            );
            let _ = writeln!(s, "| variable | {lo:+.0}% | {hi:+.0}% |");
            let _ = writeln!(s, "|---|---:|---:|");
            for var in DesignVar::ALL {
                let at = |change: f64| {
                    self.sensitivity
                        .iter()
                        .find(|p| p.var == var && p.change_percent == change)
                        .map_or(String::from("–"), |p| {
                            format!(
                                "{:+.2}",
                                100.0 * (p.point.power_to_weight_kw_per_kg / base - 1.0)
                            )
                        })
                };
                let _ = writeln!(s, "| {} | {} | {} |", var.label(), at(*lo), at(*hi));
            }
        }

        let design_header: String =
            DesignVar::ALL.map(|var| format!("| {} ({}) ", var.symbol(), var.unit())).concat();
        let header = format!(
            "{design_header}| P (kW) | m_t (kg) | P/m_t (kW/kg) | over Case I (%) | inner solves \
             | QP solves | soft solves | wall (s) |"
        );
        let rule = "---:|".repeat(DesignVar::COUNT + 8);
        let run = |r: &MethodRun| {
            let (d, b) = (&r.best.design, &r.best);
            format!(
                "{} | {:.2} | {:.0} | {:.6e} | {} | {} | {} | {} | {:.2}",
                DesignVar::ALL.map(|var| value(d, var)).join(" | "),
                b.power_kw,
                b.total_mass_kg,
                b.power_to_weight_kw_per_kg,
                gain(b),
                r.inner_evaluations,
                r.qp_solves,
                r.soft_solves,
                r.wall_s
            )
        };
        let _ = writeln!(s, "\n## Single-variable co-design (the others at base)\n");
        let _ = writeln!(s, "| variable | method {header}");
        let _ = writeln!(s, "|---|---|{rule}");
        for r in &self.single_variable {
            let _ = writeln!(s, "| {} | {} | {} |", r.vars, r.label(), run(r));
        }
        let _ = writeln!(s, "\n## Methods compared on Case III (d, Pg, nu together)\n");
        let _ = writeln!(
            s,
            "Inner solves count every planner run and surrogate solve, polish and verification \
             included; QP and soft solves are the surrogate's part.\n"
        );
        let best = self
            .all_variables
            .iter()
            .map(|r| r.best.power_to_weight_kw_per_kg)
            .fold(f64::MIN, f64::max);
        let bound = self.certificate.as_ref().map(|c| c.upper_bound_kw_per_kg);
        let _ = writeln!(s, "| method | objective {header} gap to best (%) | certified gap (%) |");
        let _ = writeln!(s, "|---|---|{rule}---:|---:|");
        for r in &self.all_variables {
            let p = r.best.power_to_weight_kw_per_kg;
            let gap = 100.0 * (best - p) / best;
            let certified = bound.map_or("–".into(), |u| format!("{:.4}", 100.0 * (u - p) / p));
            let _ = writeln!(
                s,
                "| {} | {} | {} | {gap:.4} | {certified} |",
                r.label(),
                r.objective,
                run(r)
            );
        }
        if let Some(c) = &self.certificate {
            let _ =
                writeln!(s, "\n## Certified global optimum (branch and bound, docs/model.md §8)\n");
            let _ = writeln!(
                s,
                "Over the whole box (0.1–1.1 × base in d, Pg and nu), with the {} objective: no \
                 design has P/m_t above **{:.6e} kW/kg**. The best design evaluated, ({:.3} m, \
                 {:.1} kW, {:.3} m³), has {:.6e} kW/kg, so it is within **{:.4}%** of the global \
                 optimum{}. {} boxes bounded, {} exact evaluations, {:.2} s, tolerance {}. The \
                 certified gap above is (bound − method) / method.",
                c.objective,
                c.upper_bound_kw_per_kg,
                c.best.design.rotor_diameter_m(),
                c.best.design.generator_rating_kw(),
                c.best.design.tank_volume_m3(),
                c.best.power_to_weight_kw_per_kg,
                100.0 * c.gap,
                if c.converged {
                    ""
                } else {
                    " (the search stopped at a limit before the tolerance)"
                },
                c.boxes,
                c.inner_evaluations,
                c.wall_s,
                c.tolerance
            );
            if c.objective != PlannerKind::Dp && c.slew_limit_may_bind {
                let _ = writeln!(
                    s,
                    "\nThe bound covers the MPC objective wherever the MPC path uses no slew \
                     override; the best design's path uses {}.",
                    c.best_slew_overrides
                );
            }
        }
        s
    }

    /// Table II analogue as CSV, one row per case.
    pub fn cases_csv(&self) -> Result<String, csv::Error> {
        use crate::report::CsvRow;
        crate::report::csv_table(self.cases.iter().map(|c| {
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
                .number("hold_depth_power_kw", c.hold_depth_power_kw)
                .number("planning_gain_percent", c.planning_gain_percent())
        }))
    }
}

/// What the results folder holds (its README.md, written with the rest).
const FOLDER_README: &str = "# results

Written whole by `octcd reproduce --out DIR` (docs/cli.md, `reproduce`); a new run swaps in
its own set, removing only the files `.octcd-manifest.json` lists (docs/cli.md, \"Output
files\"). The numbers are the exact planner's (docs/model.md §8); P/m_t is in kW/kg.

| file | what it holds |
|---|---|
| `summary.md` | the cases, the Table II layout, the sensitivity, the single-variable co-designs, the methods compared on Case III, the certificate |
| `summary.json` | everything above, and every run's convergence history and the certificate's |
| `cases.csv` | one row per case: design, masses, power, P/m_t, the planning gain over holding 50 m |
| `runs.csv` | one row per optimizer run: method, surrogate, design, exact values, inner solves, wall time |
| `history.csv` | one row per history point of every run: inner solves, wall time, best exact P/m_t |
| `sensitivity.csv` | the ±10% sweep of each variable, with the change of P/m_t against the base |
| `sensitivity.png`, `.svg` | that sweep, one panel per variable |
| `power_to_weight_hourly.png`, `.svg` | hourly P/m_t of Case I and what each later case changes |
| `depth_path.png`, `.svg` | the three cases' depth paths over the current speed |
| `convergence.png`, `.svg` | each method's gap to the best exact P/m_t against inner solves and wall time |
| `power_breakdown.png`, `.svg` | generated power and pumping, hour by hour, for Case III |
| `certify.png`, `.svg` | the branch and bound: bound and incumbent against boxes, the leaf boxes in (d, nu) |
";

/// A row of the Table II analogue: its name and how to format one case's value.
type TableRow<'a> = (&'static str, &'a dyn Fn(&Case) -> String);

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
    let runs = || results.single_variable.iter().chain(&results.all_variables);
    table("runs.csv", crate::report::runs_csv(runs()))?;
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
    table("sensitivity.csv", sweep.csv())?;
    table("history.csv", crate::report::history_csv(runs()))?;

    // Figures.
    let sensitivity_series: Vec<Series> = DesignVar::ALL
        .iter()
        .map(|&var| {
            let points: Vec<&SensitivityPoint> =
                results.sensitivity.iter().filter(|p| p.var == var).collect();
            Series::new(
                var.label(),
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
    if let Some(c) = &results.certificate {
        let history: Vec<BoundStep> = c
            .history
            .iter()
            .map(|h| BoundStep {
                boxes: h.boxes,
                upper_bound_kw_per_kg: h.upper_bound_kw_per_kg,
                best_power_to_weight_kw_per_kg: h.best_power_to_weight_kw_per_kg,
            })
            .collect();
        let leaves: Vec<LeafRect> = c
            .leaves
            .iter()
            .map(|l| LeafRect {
                rotor_diameter_m: (l.lower.rotor_diameter_m(), l.upper.rotor_diameter_m()),
                tank_volume_m3: (l.lower.tank_volume_m3(), l.upper.tank_volume_m3()),
                open: l.open,
            })
            .collect();
        figures::certify(dir, &history, &leaves)?;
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
