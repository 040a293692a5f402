//! The `octcd` command line: parses flags, builds the library's objects, prints reports.
//!
//! Exit status (CONTRACT): 0 on success, 2 for bad input or usage with one line on stderr naming
//! the file, line and column or the flag, 1 for any other failure.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Args, Parser, Subcommand};

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use indicatif::{ProgressBar, ProgressStyle};
use octcd::cells::{Cells, SpeedGrid};
use octcd::codesign::methods::{Method, OptimizeSettings};
use octcd::codesign::smoothed::{SoftSurrogate, Surrogate, SurrogateKind};
use octcd::codesign::{self, Counter, DesignSpace, ExactObjective, VarSet, sensitivity};
use octcd::currents::{CurrentField, EMBEDDED_DEFAULT_NAME};
use octcd::model::Design;
use octcd::output::write_atomically;
use octcd::plan::Planner;
use octcd::plan::{self, PlannerKind};
use octcd::relax::{RelaxError, RelaxSolution, RelaxStatus, Relaxation};
use octcd::report::{
    GradientReport, OptimizeReport, PlanContext, PlanReport, RelaxedReport, SensitivityReport,
    SoftReport, SolverReport, Timing,
};
use octcd::scenario::{PlannerName, Scenario};
use octcd::soft::SoftPlanner;
use octcd::study::{StudyConfig, StudyError, run_study, write_outputs};
use octcd::synth::{self, SynthSettings};

#[derive(Parser)]
#[command(name = "octcd", version, about = "Control co-design of ocean current turbines")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate one design on one current dataset with one planner.
    Plan(PlanArgs),
    /// Co-design: search the design box for the best power-to-weight ratio.
    Optimize(OptimizeArgs),
    /// Sweep each design variable over ±span of its base, the others at base (exact planner).
    Sensitivity(SensitivityArgs),
    /// The whole study on the embedded default data (or --currents): tables and figures.
    Reproduce(ReproduceArgs),
    /// Print the mass breakdown of a design (MODEL §3).
    Mass(MassArgs),
    /// Write a synthetic Florida Current dataset as long CSV.
    Synth(SynthArgs),
}

/// Flags that pick the model and the design.
#[derive(Args)]
struct ModelArgs {
    /// Design as rotor diameter m, generator rating kW, tank volume m3 [default: 20,700,31.215]
    #[arg(long, value_name = "D,PG,NU", value_parser = parse_design)]
    design: Option<Design>,
    /// TOML scenario file overriding constants, design, planner and relaxation settings.
    #[arg(long, value_name = "FILE.toml")]
    scenario: Option<PathBuf>,
    /// Print one JSON object instead of the human summary.
    #[arg(long)]
    json: bool,
}

/// Flags that pick the data and the planner.
#[derive(Args)]
struct DataArgs {
    /// Current data, long CSV [default: the embedded synthetic Florida Current, 30 days hourly]
    #[arg(long, value_name = "FILE")]
    currents: Option<PathBuf>,
    /// Planner (for optimize and sensitivity: the exact planner, dp or mpc) [default: mpc]
    #[arg(long, value_enum)]
    planner: Option<PlannerName>,
    /// MPC window in steps, at least 1 [default: 2]
    #[arg(long, value_name = "T")]
    horizon: Option<usize>,
    /// Number of planning depths from z_min to z_max, at least 2 [default: 17]
    #[arg(long, value_name = "N")]
    depths: Option<usize>,
}

/// Smoothing of the relaxation and the soft DP (MODEL §7); defaults in `relax::RelaxSettings`
/// and `soft::SoftSettings`.
#[derive(Args)]
struct RelaxArgs {
    /// Width mu of the smooth generator cap, kW, for the relaxation and the soft DP [default: 5]
    #[arg(long, value_name = "KW", allow_negative_numbers = true)]
    generator_smoothing_kw: Option<f64>,
    /// Width tau of the smooth upper fill bound, fill fraction, for the relaxation and the soft
    /// DP [default: 0.05]
    #[arg(long, value_name = "B", allow_negative_numbers = true)]
    fill_smoothing: Option<f64>,
    /// Weight lambda of the relaxation's quadratic term that makes its optimum unique, kW
    /// [default: 0.5]
    #[arg(long, value_name = "KW", allow_negative_numbers = true)]
    weight_penalty_kw: Option<f64>,
    /// Temperature gamma of the soft DP, kW, between 1e-3 and 1e3 [default: 10]
    #[arg(long, value_name = "KW", allow_negative_numbers = true)]
    temperature_kw: Option<f64>,
}

#[derive(Args)]
struct PlanArgs {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    data: DataArgs,
    #[command(flatten)]
    relax: RelaxArgs,
    /// Also write the path (path.csv) and the JSON report (plan.json) into this folder.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

#[derive(Args)]
struct OptimizeArgs {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    data: DataArgs,
    #[command(flatten)]
    relax: RelaxArgs,
    /// Outer optimizer, or all of them
    #[arg(long, value_enum, default_value = "all")]
    method: MethodChoice,
    /// Smoothed surrogate of lbfgs and nelder-mead: the soft DP or the QP relaxation
    #[arg(long, value_enum, default_value = "soft")]
    surrogate: SurrogateKind,
    /// Free design variables, any subset of d,pg,nu; the others stay at base
    #[arg(long, value_name = "VARS", default_value = "d,pg,nu", value_parser = parse_vars)]
    vars: VarSet,
    /// Seed of every random choice
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads for population evaluations [default: all cores]
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// GA population size
    #[arg(long, default_value_t = OptimizeSettings::default().ga_population)]
    population: usize,
    /// GA generations
    #[arg(long, default_value_t = OptimizeSettings::default().ga_generations)]
    generations: u64,
    /// Also write runs.csv, history.csv and optimize.json into this folder.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum MethodChoice {
    Ga,
    NelderMead,
    Lbfgs,
    Pso,
    All,
}

#[derive(Args)]
struct SensitivityArgs {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    data: DataArgs,
    /// Half-width of each sweep as a fraction of the base value (0.1 = ±10%)
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    span: f64,
    /// Points per sweep, at least 2
    #[arg(long, default_value_t = 21)]
    points: usize,
    /// Also write sensitivity.csv and sensitivity.json into this folder.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

#[derive(Args)]
struct ReproduceArgs {
    /// Folder for the tables and figures
    #[arg(long, value_name = "DIR", default_value = "results")]
    out: PathBuf,
    /// Current data, long CSV [default: the embedded synthetic Florida Current, 30 days hourly]
    #[arg(long, value_name = "FILE")]
    currents: Option<PathBuf>,
    /// Seed of every random choice
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// TOML scenario file overriding constants, planner and relaxation settings.
    #[arg(long, value_name = "FILE.toml")]
    scenario: Option<PathBuf>,
}

#[derive(Args)]
struct MassArgs {
    #[command(flatten)]
    model: ModelArgs,
}

#[derive(Args)]
struct SynthArgs {
    /// Length of the record in days.
    #[arg(long, default_value_t = SynthSettings::default().days, allow_negative_numbers = true)]
    days: f64,
    /// Time step in minutes.
    #[arg(long, default_value_t = SynthSettings::default().step_minutes, allow_negative_numbers = true)]
    step_minutes: f64,
    /// Random seed; the same seed gives the same file.
    #[arg(long, default_value_t = SynthSettings::default().seed)]
    seed: u64,
    /// Output CSV file.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
}

/// Why a command failed, and so its exit status.
enum Failure {
    /// Bad input or usage: exit 2.
    Input(String),
    /// Anything else: exit 1.
    Other(String),
}

fn input(e: impl std::fmt::Display) -> Failure {
    Failure::Input(e.to_string())
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) if e.kind() == clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = e.print();
            return ExitCode::from(2);
        }
        Err(e) => {
            // Clap's message spans several lines; the contract wants one.
            let rendered = e.render().to_string();
            let mut lines = rendered.lines().map(str::trim);
            let first = lines.next().unwrap_or("invalid usage");
            let first = first.strip_prefix("error: ").unwrap_or(first);
            let values = lines.find(|l| l.starts_with("[possible values")).map(|l| format!(" {l}"));
            eprintln!("octcd: {first}{} (see octcd --help)", values.unwrap_or_default());
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Command::Plan(args) => run_plan(args),
        Command::Optimize(args) => run_optimize(args),
        Command::Sensitivity(args) => run_sensitivity(args),
        Command::Reproduce(args) => run_reproduce(args),
        Command::Mass(args) => run_mass(args),
        Command::Synth(args) => run_synth(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(message)) => {
            eprintln!("octcd: {message}");
            ExitCode::from(2)
        }
        Err(Failure::Other(message)) => {
            eprintln!("octcd: {message}");
            ExitCode::from(1)
        }
    }
}

/// `--design D,PG,NU`: three positive finite numbers.
fn parse_design(text: &str) -> Result<Design, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [d, pg, nu] = parts[..] else {
        return Err(format!("expected three numbers D,PG,NU, got {} field(s)", parts.len()));
    };
    let number = |name: &str, s: &str| match s.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(format!("{name} `{s}` must be a positive finite number")),
    };
    Ok(Design {
        rotor_diameter_m: number("rotor diameter", d)?,
        generator_rating_kw: number("generator rating", pg)?,
        tank_volume_m3: number("tank volume", nu)?,
    })
}

/// `--vars d,pg,nu`.
fn parse_vars(text: &str) -> Result<VarSet, String> {
    text.parse()
}

/// Everything a command needs: the validated scenario with the flags applied, and the data.
struct Study {
    scenario: Scenario,
    design: Design,
    field: CurrentField,
    source: String,
    grid: SpeedGrid,
    load_s: f64,
}

impl Study {
    /// The exact planner, or an error naming `--planner` when the relaxation was asked for.
    fn exact_planner(&self) -> Result<PlannerKind, Failure> {
        self.scenario.planner.exact_kind().ok_or_else(|| {
            input(format!(
                "--planner {}: not an exact planner here; use dp or mpc",
                self.scenario.planner.kind
            ))
        })
    }
}

/// Reads the scenario (or the paper's defaults), applies the flags, loads the data.
fn load_study(
    model: &ModelArgs,
    data: &DataArgs,
    relax: Option<&RelaxArgs>,
) -> Result<Study, Failure> {
    let mut scenario = match &model.scenario {
        Some(path) => Scenario::from_path(path).map_err(input)?,
        None => Scenario::default(),
    };
    let design = model.design.unwrap_or_else(|| scenario.design());
    let settings = &mut scenario.planner;
    if let Some(kind) = data.planner {
        settings.kind = kind;
    }
    if let Some(horizon) = data.horizon {
        if horizon < 1 {
            return Err(input("--horizon: must be at least 1 step"));
        }
        settings.horizon_steps = horizon;
    }
    if let Some(depths) = data.depths {
        if depths < 2 {
            return Err(input("--depths: must be at least 2"));
        }
        settings.depth_count = depths;
    }
    if let Some(relax) = relax {
        let (r, soft) = (&mut scenario.relaxation, &mut scenario.soft);
        let flags = [
            ("--generator-smoothing-kw", relax.generator_smoothing_kw),
            ("--fill-smoothing", relax.fill_smoothing),
            ("--weight-penalty-kw", relax.weight_penalty_kw),
            ("--temperature-kw", relax.temperature_kw),
        ];
        for (flag, value) in flags {
            if let Some(value) = value {
                if !(value.is_finite() && value > 0.0) {
                    return Err(input(format!("{flag}: {value} must be a positive finite number")));
                }
            }
        }
        if let Some(mu) = relax.generator_smoothing_kw {
            (r.generator_smoothing_kw, soft.generator_smoothing_kw) = (mu, mu);
        }
        if let Some(tau) = relax.fill_smoothing {
            (r.fill_smoothing, soft.fill_smoothing) = (tau, tau);
        }
        if let Some(lambda) = relax.weight_penalty_kw {
            r.weight_penalty_kw = lambda;
        }
        if let Some(gamma) = relax.temperature_kw {
            soft.temperature_kw = gamma;
        }
        let flag_of = |field: &str| match field {
            "generator_smoothing_kw" => "--generator-smoothing-kw",
            "fill_smoothing" => "--fill-smoothing",
            "weight_penalty_kw" => "--weight-penalty-kw",
            _ => "--temperature-kw",
        };
        for check in [r.validate(), soft.validate()] {
            if let Err(e) = check {
                return Err(input(format!("{}: {} {}", flag_of(e.field), e.value, e.reason)));
            }
        }
    }
    let started = Instant::now();
    let (field, source) = match &data.currents {
        Some(path) => (CurrentField::from_path(path).map_err(input)?, path.display().to_string()),
        None => (CurrentField::embedded_default(), EMBEDDED_DEFAULT_NAME.to_string()),
    };
    let grid = SpeedGrid::new(&field, &scenario.constants, scenario.planner.depth_count)
        .map_err(|e| Failure::Input(format!("{source}, column depth_m: {e}")))?;
    let load_s = started.elapsed().as_secs_f64();
    Ok(Study { scenario, design, field, source, grid, load_s })
}

fn run_plan(args: PlanArgs) -> Result<(), Failure> {
    let study = load_study(&args.model, &args.data, Some(&args.relax))?;
    let (constants, design) = (&study.scenario.constants, study.design);
    let settings = &study.scenario.planner;

    let started = Instant::now();
    let cells = Cells::new(&study.grid, constants, &design);
    let steps = study.grid.steps();
    let (path, horizon, relaxed, soft) = match (settings.kind, settings.exact_kind()) {
        (_, Some(kind)) => {
            let path = kind.planner().plan(&cells).map_err(|e| Failure::Other(e.to_string()))?;
            (path, kind.horizon(steps), None, None)
        }
        (PlannerName::Soft, None) => {
            let (path, report) = plan_soft(&study, &cells)?;
            (path, steps, None, Some(report))
        }
        (_, None) => {
            let (path, relaxed) = plan_relaxed(&study, &cells)?;
            (path, steps, Some(relaxed), None)
        }
    };
    let summary = plan::evaluate(&cells, &path);
    let plan_s = started.elapsed().as_secs_f64();

    let context = PlanContext {
        currents: &study.source,
        field: &study.field,
        design,
        mass: constants.mass(&design),
        planner: settings.kind,
        horizon,
        timing: Timing { load: study.load_s, plan: plan_s },
    };
    let mut report = PlanReport::new(context, &cells, &path, &summary);
    report.relaxed = relaxed;
    report.soft = soft;
    let files = || vec![("path.csv", report.path_csv())];
    emit(&report, || report.human(), args.model.json, args.out.as_deref(), "plan.json", files)
}

/// The soft DP's value and gradient, with the exact DP's path and value.
fn plan_soft(study: &Study, cells: &Cells<'_>) -> Result<(Vec<usize>, SoftReport), Failure> {
    let settings = &study.scenario.soft;
    let mut planner = SoftPlanner::new(study.scenario.constants.clone(), settings.clone())
        .map_err(|e| input(format!("--scenario [soft]: {e}")))?;
    let path = planner.plan(cells).map_err(|e| Failure::Other(e.to_string()))?;
    let solution = planner.last().ok_or_else(|| Failure::Other("no soft solution".into()))?;
    let [d, pg, nu] = solution.gradient_kw;
    let report = SoftReport {
        soft_kw: solution.value_kw,
        gradient: GradientReport { d_kw_per_m: d, pg_kw_per_kw: pg, nu_kw_per_m3: nu },
        exact_dp_kw: plan::evaluate(cells, &path).mean_net_power_kw,
        smoothing: settings.into(),
        log_kernel_steps: solution.log_kernel_steps,
    };
    Ok((path, report))
}

/// The LP bound, the smoothed relaxation with its gradient, the exact DP value, and the
/// smoothed optimum rounded to the grid.
fn plan_relaxed(study: &Study, cells: &Cells<'_>) -> Result<(Vec<usize>, RelaxedReport), Failure> {
    let (constants, design) = (&study.scenario.constants, &study.design);
    let mut relaxation = Relaxation::new(&study.grid, constants, &study.scenario.relaxation)
        .map_err(|e| Failure::Other(e.to_string()))?;
    let solver_failed = |e: RelaxError| Failure::Other(e.to_string());
    let bound = relaxation.bound(design).map_err(solver_failed)?;
    let smoothed = relaxation.smoothed(design).map_err(solver_failed)?;
    let dp_path = plan::DpPlanner::default().solve(cells);
    let exact_dp_kw = plan::evaluate(cells, &dp_path).mean_net_power_kw;
    let [d, pg, nu] = smoothed
        .gradient_kw
        .ok_or_else(|| Failure::Other("the smoothed relaxation gave no gradient".into()))?;
    let solve = |s: &RelaxSolution| SolverReport {
        status: s.status.to_string(),
        iterations: s.iterations,
        solve_s: s.solve_s,
        bound: None,
        smoothed: None,
    };
    let status = if bound.status == RelaxStatus::Solved && smoothed.status == RelaxStatus::Solved {
        RelaxStatus::Solved
    } else {
        RelaxStatus::AlmostSolved
    };
    let report = RelaxedReport {
        bound_kw: bound.value_kw,
        smoothed_kw: smoothed.value_kw,
        gradient: GradientReport { d_kw_per_m: d, pg_kw_per_kw: pg, nu_kw_per_m3: nu },
        exact_dp_kw,
        solver: SolverReport {
            status: status.to_string(),
            iterations: bound.iterations + smoothed.iterations,
            solve_s: bound.solve_s + smoothed.solve_s,
            bound: Some(Box::new(solve(&bound))),
            smoothed: Some(Box::new(solve(&smoothed))),
        },
    };
    if status == RelaxStatus::AlmostSolved {
        eprintln!(
            "octcd: note: Clarabel reported AlmostSolved (reduced tolerances) for the relaxation"
        );
    }
    Ok((smoothed.rounded_path(cells), report))
}

fn run_optimize(args: OptimizeArgs) -> Result<(), Failure> {
    let study = load_study(&args.model, &args.data, Some(&args.relax))?;
    let planner = study.exact_planner()?;
    if args.population < 4 {
        return Err(input("--population: must be at least 4"));
    }
    let threads = match args.threads {
        Some(0) => return Err(input("--threads: must be at least 1")),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Failure::Other(format!("cannot start {threads} threads: {e}")))?;
    let methods: Vec<Method> = match args.method {
        MethodChoice::All => Method::ALL.to_vec(),
        MethodChoice::Ga => vec![Method::Ga],
        MethodChoice::NelderMead => vec![Method::NelderMead],
        MethodChoice::Lbfgs => vec![Method::Lbfgs],
        MethodChoice::Pso => vec![Method::Pso],
    };
    let settings = OptimizeSettings {
        seed: args.seed,
        ga_population: args.population,
        ga_generations: args.generations,
        ..OptimizeSettings::default()
    };
    let constants = &study.scenario.constants;
    let space =
        DesignSpace { base: study.design, ..DesignSpace::new(constants, args.vars.clone()) };
    let surrogate: Option<Mutex<Box<dyn Surrogate + '_>>> =
        if methods.iter().any(|m| m.is_smoothed()) {
            let boxed: Box<dyn Surrogate + '_> = match args.surrogate {
                SurrogateKind::Soft => Box::new(
                    SoftSurrogate::new(&study.grid, constants, study.scenario.soft.clone())
                        .map_err(input)?,
                ),
                SurrogateKind::Qp => Box::new(
                    Relaxation::new(&study.grid, constants, &study.scenario.relaxation)
                        .map_err(|e| Failure::Other(e.to_string()))?,
                ),
            };
            Some(Mutex::new(boxed))
        } else {
            None
        };
    let progress = Progress::start(methods.len());
    let mut runs = Vec::new();
    for method in methods {
        let objective = ExactObjective::new(&study.grid, constants, &space, planner);
        progress.begin(method.name(), objective.counter.clone());
        let surrogate = surrogate.as_ref().map(|s| s as &Mutex<dyn Surrogate + '_>);
        let run = pool.install(|| codesign::methods::run(method, &objective, surrogate, &settings));
        runs.push(run.map_err(|e| Failure::Other(format!("{}: {e}", method.name())))?);
    }
    progress.finish();
    let report = OptimizeReport {
        currents: study.source.clone(),
        planner: planner.name(),
        horizon: planner.horizon(study.grid.steps()),
        depths: study.grid.depth_count(),
        seed: args.seed,
        threads,
        runs,
    };
    let files = || vec![("runs.csv", report.runs_csv()), ("history.csv", report.history_csv())];
    emit(&report, || report.human(), args.model.json, args.out.as_deref(), "optimize.json", files)
}

fn run_sensitivity(args: SensitivityArgs) -> Result<(), Failure> {
    let study = load_study(&args.model, &args.data, None)?;
    let planner = study.exact_planner()?;
    if !(args.span.is_finite() && args.span > 0.0 && args.span < 1.0) {
        return Err(input(format!(
            "--span: {} must be between 0 and 1 (a fraction of base)",
            args.span
        )));
    }
    if args.points < 2 {
        return Err(input("--points: must be at least 2"));
    }
    let constants = &study.scenario.constants;
    let space = DesignSpace { base: study.design, ..DesignSpace::new(constants, VarSet::all()) };
    let objective = ExactObjective {
        grid: &study.grid,
        constants,
        space: &space,
        planner,
        counter: Counter::default(),
    };
    let report = SensitivityReport {
        currents: study.source.clone(),
        planner: planner.name(),
        horizon: planner.horizon(study.grid.steps()),
        depths: study.grid.depth_count(),
        span: args.span,
        points: sensitivity(&objective, args.span, args.points)
            .map_err(|e| Failure::Other(e.to_string()))?,
    };
    let files = || vec![("sensitivity.csv", report.csv())];
    emit(
        &report,
        || report.human(),
        args.model.json,
        args.out.as_deref(),
        "sensitivity.json",
        files,
    )
}

fn run_reproduce(args: ReproduceArgs) -> Result<(), Failure> {
    let model = ModelArgs { design: None, scenario: args.scenario.clone(), json: false };
    let data =
        DataArgs { currents: args.currents.clone(), planner: None, horizon: None, depths: None };
    let study = load_study(&model, &data, None)?;
    let planner = study.exact_planner()?;
    create_dir(&args.out)?;
    let config = StudyConfig {
        planner,
        relaxation: study.scenario.relaxation.clone(),
        soft: study.scenario.soft.clone(),
        optimize: OptimizeSettings { seed: args.seed, ..OptimizeSettings::default() },
        sensitivity_span: 0.1,
        sensitivity_points: 21,
        certify: Some(octcd::codesign::certify::CertifySettings::default()),
    };
    let constants = &study.scenario.constants;
    eprintln!(
        "octcd reproduce: {} ({} steps), exact planner {}",
        study.source,
        study.grid.steps(),
        planner.name()
    );
    let results =
        run_study(&study.source, &study.grid, constants, &config, |line| eprintln!("  {line}"))
            .map_err(|e| Failure::Other(e.to_string()))?;
    write_outputs(&args.out, &study.field, &study.grid, constants, planner, &results).map_err(
        |e| match e {
            StudyError::Io { .. } => input(format!("--out {}: {e}", args.out.display())),
            other => Failure::Other(other.to_string()),
        },
    )?;
    print!("{}", results.summary_markdown(constants));
    eprintln!(
        "octcd reproduce: wrote tables and figures to {} in {:.1} s",
        args.out.display(),
        results.wall_s
    );
    Ok(())
}

/// A progress line on stderr while the methods run (hidden when stderr is not a terminal).
struct Progress {
    bar: ProgressBar,
    ticker: Mutex<Option<(Arc<AtomicBool>, std::thread::JoinHandle<()>)>>,
}

impl Progress {
    fn start(methods: usize) -> Progress {
        let bar = ProgressBar::new(methods as u64);
        bar.set_style(
            ProgressStyle::with_template("{spinner} method {pos}/{len} {msg} [{elapsed}]")
                .unwrap_or_else(|_| ProgressStyle::default_spinner()),
        );
        Progress { bar, ticker: Mutex::new(None) }
    }

    /// Shows `name` and its inner-solve count until the next method begins.
    fn begin(&self, name: &'static str, counter: Counter) {
        self.stop_ticker();
        if self.bar.is_hidden() {
            return;
        }
        let (bar, done) = (self.bar.clone(), Arc::new(AtomicBool::new(false)));
        let stop = done.clone();
        let handle = std::thread::spawn(move || {
            while !stop.load(Ordering::Relaxed) {
                bar.set_message(format!("{name}: {} inner solves", counter.get()));
                bar.tick();
                std::thread::sleep(std::time::Duration::from_millis(100));
            }
        });
        if let Ok(mut t) = self.ticker.lock() {
            *t = Some((done, handle));
        }
    }

    fn stop_ticker(&self) {
        if let Some((done, handle)) = self.ticker.lock().ok().and_then(|mut t| t.take()) {
            done.store(true, Ordering::Relaxed);
            let _ = handle.join();
            self.bar.inc(1);
        }
    }

    fn finish(&self) {
        self.stop_ticker();
        self.bar.finish_and_clear();
    }
}

/// Writes the report's `files` and its JSON into `--out DIR` (when given), then prints the JSON
/// or the human text on stdout.
fn emit<R: serde::Serialize>(
    report: &R,
    human: impl FnOnce() -> String,
    json: bool,
    out: Option<&Path>,
    json_name: &str,
    files: impl FnOnce() -> Vec<(&'static str, Result<String, csv::Error>)>,
) -> Result<(), Failure> {
    let text = serde_json::to_string_pretty(report).map_err(|e| Failure::Other(e.to_string()))?;
    if let Some(dir) = out {
        create_dir(dir)?;
        for (name, contents) in files() {
            let contents = contents.map_err(|e| Failure::Other(format!("{name}: {e}")))?;
            write_file(&dir.join(name), contents.as_bytes())?;
        }
        write_file(&dir.join(json_name), format!("{text}\n").as_bytes())?;
    }
    if json {
        println!("{text}");
    } else {
        print!("{}", human());
    }
    Ok(())
}

fn create_dir(dir: &Path) -> Result<(), Failure> {
    std::fs::create_dir_all(dir)
        .map_err(|e| input(format!("--out {}: cannot create the folder: {e}", dir.display())))
}

fn run_mass(args: MassArgs) -> Result<(), Failure> {
    let scenario = match &args.model.scenario {
        Some(path) => Scenario::from_path(path).map_err(input)?,
        None => Scenario::default(),
    };
    let design = args.model.design.unwrap_or_else(|| scenario.design());
    let mass = scenario.constants.mass(&design);
    if args.model.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&mass).map_err(|e| Failure::Other(e.to_string()))?
        );
    } else {
        println!(
            "design {:.3} m, {:.1} kW, 2 x {:.3} m3\nrotor      {:>9.0} kg\ngenerator  {:>9.0} kg\ntanks      {:>9.0} kg\ntotal      {:>9.0} kg",
            design.rotor_diameter_m,
            design.generator_rating_kw,
            design.tank_volume_m3,
            mass.rotor_kg,
            mass.generator_kg,
            mass.tanks_kg,
            mass.total_kg
        );
    }
    Ok(())
}

fn run_synth(args: SynthArgs) -> Result<(), Failure> {
    let settings = SynthSettings {
        days: args.days,
        step_minutes: args.step_minutes,
        seed: args.seed,
        ..Default::default()
    };
    let field = synth::generate(&settings).map_err(input)?;
    let mut csv = Vec::new();
    field.write_csv(&mut csv).map_err(|e| Failure::Other(e.to_string()))?;
    write_file(&args.out, &csv)?;
    eprintln!(
        "octcd: wrote {} ({} steps of {} min, {} depth bins, seed {})",
        args.out.display(),
        field.steps(),
        args.step_minutes,
        field.bin_depths_m.len(),
        args.seed
    );
    Ok(())
}

fn write_file(path: &Path, contents: &[u8]) -> Result<(), Failure> {
    write_atomically(path, contents)
        .map_err(|e| Failure::Input(format!("--out {}: cannot write: {e}", path.display())))
}
