//! The `octcd` command line, in two stages as ripgrep parses: clap reads the raw flags, then each
//! subcommand's flags become a validated request for one function of [`octcd::commands`]; the
//! report is printed, and the one error type decides the exit status (docs/cli.md): 0 on
//! success, 2 for bad input or usage, 1 for any other failure, quiet on a closed pipe.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use octcd::codesign::VarSet;
use octcd::codesign::certify::CertifySettings;
use octcd::codesign::methods::{Method, OptimizeSettings};
use octcd::codesign::smoothed::SurrogateKind;
use octcd::commands::{
    self, CertifyRequest, OptimizeRequest, Progress, ReproduceRequest, Setup, Smoothing,
};
use octcd::error::Error;
use octcd::model::{Design, DesignVar};
use octcd::output::write_file;
use octcd::scenario::PlannerName;
use octcd::synth::{SiteProfile, SynthSettings};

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
    /// Branch and bound: a certified upper bound on the best P/m_t in the design box.
    Certify(CertifyArgs),
    /// The whole study on the embedded default data (or --currents): tables and figures.
    Reproduce(ReproduceArgs),
    /// Print the mass breakdown of a design (docs/model.md §3).
    Mass(MassArgs),
    /// Write a synthetic Florida Current dataset as long CSV.
    Synth(SynthArgs),
}

/// The flags every data command shares.
#[derive(Args)]
struct SetupArgs {
    /// Current data, long CSV [default: the embedded synthetic Florida Current, 30 days hourly]
    #[arg(long, value_name = "FILE")]
    currents: Option<PathBuf>,
    /// TOML scenario file overriding constants, design, planner and smoothing settings
    #[arg(long, value_name = "FILE.toml")]
    scenario: Option<PathBuf>,
    /// MPC window in steps, 1 to 8760 [default: 2]
    #[arg(long, value_name = "T")]
    horizon: Option<usize>,
    /// Number of planning depths from z_min to z_max, 2 to 1000 [default: 17]
    #[arg(long, value_name = "N")]
    depths: Option<usize>,
    /// Width mu of the smooth generator cap, kW, for the relaxation and the soft DP [default: 5]
    #[arg(long, value_name = "KW", allow_negative_numbers = true)]
    generator_smoothing_kw: Option<f64>,
    /// Width tau of the smooth upper fill bound, for the relaxation and the soft DP [default: 0.05]
    #[arg(long, value_name = "B", allow_negative_numbers = true)]
    fill_smoothing: Option<f64>,
    /// Weight lambda of the relaxation's quadratic term, kW [default: 0.5]
    #[arg(long, value_name = "KW", allow_negative_numbers = true)]
    weight_penalty_kw: Option<f64>,
    /// Temperature gamma of the soft DP, kW, 1e-3 to 1e3 [default: 10]
    #[arg(long, value_name = "KW", allow_negative_numbers = true)]
    temperature_kw: Option<f64>,
    /// Print one JSON object instead of the human summary
    #[arg(long)]
    json: bool,
}

/// `--design`, for the commands that evaluate a design or search around it.
#[derive(Args)]
struct DesignArg {
    /// Design as rotor diameter m, generator rating kW, tank volume m3, each within 0.01-10 x
    /// base [default: the scenario's, else 20,700,31.215]
    #[arg(long, value_name = "D,PG,NU", value_parser = parse_design)]
    design: Option<Design>,
}

/// `--planner` of the commands that verify with an exact planner.
#[derive(Args)]
struct ExactPlannerArg {
    /// Exact planner that evaluates every design [default: the scenario's, else mpc]
    #[arg(long, value_enum)]
    planner: Option<ExactPlanner>,
}

/// The exact planners, as `--planner` names them.
#[derive(Clone, Copy, clap::ValueEnum)]
enum ExactPlanner {
    Dp,
    Mpc,
}

impl ExactPlannerArg {
    fn name(&self) -> Option<PlannerName> {
        self.planner.map(|p| match p {
            ExactPlanner::Dp => PlannerName::Dp,
            ExactPlanner::Mpc => PlannerName::Mpc,
        })
    }
}

impl SetupArgs {
    fn setup(&self, design: Option<Design>, planner: Option<PlannerName>) -> Setup {
        Setup {
            currents: self.currents.clone(),
            scenario: self.scenario.clone(),
            design,
            planner,
            horizon: self.horizon,
            depths: self.depths,
            smoothing: Smoothing {
                generator_smoothing_kw: self.generator_smoothing_kw,
                fill_smoothing: self.fill_smoothing,
                weight_penalty_kw: self.weight_penalty_kw,
                temperature_kw: self.temperature_kw,
            },
        }
    }
}

/// The outer optimizers' flags.
#[derive(Args)]
struct MethodArgs {
    /// Free design variables, any subset of d,pg,nu; the others stay at base
    #[arg(long, value_name = "VARS", default_value = "d,pg,nu", value_parser = parse_vars)]
    vars: VarSet,
    /// Smoothed surrogate of lbfgs and nelder-mead: the soft DP or the QP relaxation
    #[arg(long, value_enum, default_value = "soft")]
    surrogate: SurrogateKind,
    /// Seed of every random choice
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads, at most 4 per core [default: every core]
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// GA population, 4 to 10000
    #[arg(long, default_value_t = OptimizeSettings::default().ga_population)]
    population: usize,
    /// GA generations, 1 to 100000
    #[arg(long, default_value_t = OptimizeSettings::default().ga_generations)]
    generations: u64,
}

impl MethodArgs {
    fn settings(&self) -> OptimizeSettings {
        OptimizeSettings {
            seed: self.seed,
            ga_population: self.population,
            ga_generations: self.generations,
            ..OptimizeSettings::default()
        }
    }
}

#[derive(Args)]
struct PlanArgs {
    #[command(flatten)]
    setup: SetupArgs,
    #[command(flatten)]
    design: DesignArg,
    /// Planner: exact DP, MPC, the convex relaxation, or the soft DP [default: the scenario's,
    /// else mpc]
    #[arg(long, value_enum)]
    planner: Option<PlannerName>,
    /// Also write the path (path.csv) and the JSON report (plan.json) into this folder
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

#[derive(Args)]
struct OptimizeArgs {
    #[command(flatten)]
    setup: SetupArgs,
    #[command(flatten)]
    design: DesignArg,
    #[command(flatten)]
    planner: ExactPlannerArg,
    #[command(flatten)]
    methods: MethodArgs,
    /// Outer optimizer, or all of them
    #[arg(long, value_enum, default_value = "all")]
    method: MethodChoice,
    /// Also write runs.csv, history.csv and optimize.json into this folder
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// `--method`: one of [`Method`] or all of them.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum MethodChoice {
    Ga,
    NelderMead,
    Lbfgs,
    Pso,
    All,
}

impl MethodChoice {
    fn methods(self) -> Vec<Method> {
        match self {
            MethodChoice::All => Method::ALL.to_vec(),
            MethodChoice::Ga => vec![Method::Ga],
            MethodChoice::NelderMead => vec![Method::NelderMead],
            MethodChoice::Lbfgs => vec![Method::Lbfgs],
            MethodChoice::Pso => vec![Method::Pso],
        }
    }
}

#[derive(Args)]
struct SensitivityArgs {
    #[command(flatten)]
    setup: SetupArgs,
    #[command(flatten)]
    design: DesignArg,
    #[command(flatten)]
    planner: ExactPlannerArg,
    /// Half-width of each sweep as a fraction of the base value (0.1 = ±10%)
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    span: f64,
    /// Points per sweep, 2 to 10001
    #[arg(long, default_value_t = 21)]
    points: usize,
    /// Also write sensitivity.csv and sensitivity.json into this folder
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

#[derive(Args)]
struct CertifyArgs {
    #[command(flatten)]
    setup: SetupArgs,
    #[command(flatten)]
    design: DesignArg,
    #[command(flatten)]
    planner: ExactPlannerArg,
    #[command(flatten)]
    methods: MethodArgs,
    /// Relative tolerance of the certified gap, between 0 and 1
    #[arg(long, default_value_t = CertifySettings::default().tolerance, allow_negative_numbers = true)]
    tolerance: f64,
    /// Most boxes to bound, 1 to 5000000
    #[arg(long, default_value_t = CertifySettings::default().max_boxes)]
    max_boxes: usize,
    /// Wall-time limit, s, at most a day
    #[arg(long, default_value_t = CertifySettings::default().time_limit_s, allow_negative_numbers = true)]
    time_limit_s: f64,
    /// Methods whose best designs seed the incumbent, e.g. ga,lbfgs [default: none]
    #[arg(long, value_name = "METHODS", value_delimiter = ',')]
    seed_from: Vec<Method>,
    /// Also write certify.json into this folder
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

#[derive(Args)]
struct ReproduceArgs {
    #[command(flatten)]
    setup: SetupArgs,
    #[command(flatten)]
    planner: ExactPlannerArg,
    /// Folder for the tables and figures (replaced whole when the study succeeds)
    #[arg(long, value_name = "DIR", default_value = "results")]
    out: PathBuf,
    /// Seed of every random choice
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads, at most 4 per core [default: every core]
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
}

#[derive(Args)]
struct MassArgs {
    #[command(flatten)]
    design: DesignArg,
    /// TOML scenario file overriding constants and design
    #[arg(long, value_name = "FILE.toml")]
    scenario: Option<PathBuf>,
    /// Print one JSON object {rotor, generator, tanks, total} in kg
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct SynthArgs {
    /// Length of the record in days
    #[arg(long, default_value_t = SynthSettings::default().days, allow_negative_numbers = true)]
    days: f64,
    /// Time step in minutes
    #[arg(long, default_value_t = SynthSettings::default().step_minutes, allow_negative_numbers = true)]
    step_minutes: f64,
    /// Random seed; the same seed gives the same file
    #[arg(long, default_value_t = SynthSettings::default().seed)]
    seed: u64,
    /// The site: the calibrated default, or the original surface jet of the records made
    /// before the recalibration
    #[arg(long, value_enum, default_value = "subsurface-core")]
    profile: Profile,
    /// Output CSV file (a link is followed, a device written directly)
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
}

/// `synth --profile`: the synthetic sites.
#[derive(Clone, Copy, clap::ValueEnum)]
enum Profile {
    SubsurfaceCore,
    SurfaceJet,
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage(e),
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is_broken_pipe() => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("octcd: {}", e.one_line());
            ExitCode::from(e.exit_code())
        }
    }
}

/// Help and version go to stdout (exit 0); a usage error is one line on stderr (exit 2).
fn usage(e: clap::Error) -> ExitCode {
    if !e.use_stderr() {
        let _ = e.print();
        return ExitCode::SUCCESS;
    }
    if e.kind() == clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
        let _ = e.print();
        return ExitCode::from(2);
    }
    // Clap's message spans several lines (a list indented by two spaces, then usage) and
    // quotes the bad value whole, in single quotes: one line, each quote cut as an echo.
    let rendered = e.render().to_string();
    let message = rendered.strip_prefix("error: ").unwrap_or(&rendered);
    let message = message.split("\n\nUsage").next().unwrap_or(message);
    let message = message.split("\n\nFor more").next().unwrap_or(message);
    let message = message.trim_end().replace("\n\n  ", "; ").replace("\n  ", " ");
    let quoted: Vec<String> = message
        .split('\'')
        .enumerate()
        .map(|(i, part)| if i % 2 == 1 { octcd::input::echo(part) } else { part.to_string() })
        .collect();
    let line = format!("{} (see octcd --help)", quoted.join("'"));
    eprintln!("octcd: {}", octcd::input::clean_message(&line));
    ExitCode::from(2)
}

fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Plan(a) => {
            let report = commands::plan(&a.setup.setup(a.design.design, a.planner).load()?)?;
            let files = [("path.csv", report.path_csv())];
            emit(&report, report.human(), a.setup.json, a.out, "plan.json", files)
        }
        Command::Optimize(a) => {
            let inputs = a.setup.setup(a.design.design, a.planner.name()).load()?;
            let request = OptimizeRequest {
                methods: a.method.methods(),
                vars: a.methods.vars.clone(),
                surrogate: a.methods.surrogate,
                settings: a.methods.settings(),
                threads: a.methods.threads,
            };
            request.validate()?;
            let report = with_progress(|p| commands::optimize(&inputs, &request, p))?;
            let files = [("runs.csv", report.runs_csv()), ("history.csv", report.history_csv())];
            emit(&report, report.human(), a.setup.json, a.out, "optimize.json", files)
        }
        Command::Sensitivity(a) => {
            let report = commands::sensitivity_sweep(
                &a.setup.setup(a.design.design, a.planner.name()).load()?,
                a.span,
                a.points,
            )?;
            let files = [("sensitivity.csv", report.csv())];
            emit(&report, report.human(), a.setup.json, a.out, "sensitivity.json", files)
        }
        Command::Certify(a) => {
            let inputs = a.setup.setup(a.design.design, a.planner.name()).load()?;
            let request = CertifyRequest {
                vars: a.methods.vars.clone(),
                settings: CertifySettings {
                    tolerance: a.tolerance,
                    max_boxes: a.max_boxes,
                    time_limit_s: a.time_limit_s,
                    ..CertifySettings::default()
                },
                seed_from: a.seed_from.clone(),
                surrogate: a.methods.surrogate,
                optimize: a.methods.settings(),
                threads: a.methods.threads,
            };
            let report = with_progress(|p| commands::certify(&inputs, &request, p))?;
            let human = report.human();
            emit(&report, human, a.setup.json, a.out, "certify.json", [])
        }
        Command::Reproduce(a) => {
            let inputs = a.setup.setup(None, a.planner.name()).load()?;
            let request = ReproduceRequest { out: a.out, seed: a.seed, threads: a.threads };
            eprintln!(
                "octcd reproduce: {} ({} steps), exact planner {}",
                inputs.source,
                inputs.grid.steps(),
                inputs.exact_planner()?
            );
            let results = commands::reproduce(&inputs, &request, &mut |p| {
                if let Progress::Line(line) = p {
                    eprintln!("  {line}");
                }
            })?;
            match a.setup.json {
                true => print_stdout(&json(&results)?)?,
                false => print_stdout(&results.summary_markdown(&inputs.scenario.constants))?,
            }
            eprintln!(
                "octcd reproduce: wrote tables and figures to {} in {:.1} s",
                request.out.display(),
                results.wall_s
            );
            Ok(())
        }
        Command::Mass(a) => {
            let setup = Setup { scenario: a.scenario, design: a.design.design, ..Setup::default() };
            let (design, mass) = commands::mass(&setup)?;
            let text =
                if a.json { json(&mass)? } else { octcd::report::mass_human(&design, &mass) };
            print_stdout(&text)
        }
        Command::Synth(a) => {
            let settings = SynthSettings {
                days: a.days,
                step_minutes: a.step_minutes,
                seed: a.seed,
                profile: match a.profile {
                    Profile::SubsurfaceCore => SiteProfile::SubsurfaceCore,
                    Profile::SurfaceJet => SiteProfile::SurfaceJet,
                },
                ..Default::default()
            };
            let field = commands::synth(&settings, &a.out)?;
            eprintln!(
                "octcd: wrote {} ({} steps of {} min, {} depth bins, seed {})",
                a.out.display(),
                field.steps(),
                a.step_minutes,
                field.bin_depths_m.len(),
                a.seed
            );
            Ok(())
        }
    }
}

/// Runs a long command with a progress line on stderr (hidden when stderr is not a terminal):
/// the stage and its inner solves, or the branch and bound's boxes and gap.
fn with_progress<T>(
    command: impl FnOnce(&mut (dyn FnMut(Progress<'_>) + Send)) -> Result<T, Error>,
) -> Result<T, Error> {
    let bar = ProgressBar::new_spinner();
    let mut stage = String::new();
    let result = command(&mut |p| match p {
        Progress::Stage { label, counter } => {
            stage = label;
            let stage = stage.clone();
            let style = ProgressStyle::with_template("{spinner} {msg} {solves} [{elapsed}]")
                .unwrap_or_else(|_| ProgressStyle::default_spinner())
                .with_key(
                    "solves",
                    move |_: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                        let _ = write!(w, "{} inner solves", counter.get());
                    },
                );
            bar.set_style(style);
            bar.set_message(stage);
            bar.enable_steady_tick(Duration::from_millis(100));
        }
        Progress::Line(line) => bar.println(line),
        Progress::Certify(c) => bar.set_message(format!(
            "{stage}: {} boxes, best {:.6e}, bound {:.6e} kW/kg",
            c.boxes, c.best_power_to_weight_kw_per_kg, c.upper_bound_kw_per_kg
        )),
    });
    bar.finish_and_clear();
    result
}

/// Writes the report's `files` and its JSON into `--out DIR` (when given), then prints the JSON
/// or the human text on stdout.
fn emit<R: serde::Serialize, const N: usize>(
    report: &R,
    human: String,
    as_json: bool,
    out: Option<PathBuf>,
    json_name: &str,
    files: [(&str, Result<String, csv::Error>); N],
) -> Result<(), Error> {
    let text = json(report)?;
    if let Some(dir) = out {
        let at = |name: &str| dir.join(name);
        std::fs::create_dir_all(&dir)
            .map_err(|e| Error::io(format_args!("--out {}", dir.display()), e))?;
        for (name, contents) in files {
            let contents = contents.map_err(|e| Error::Failed(format!("{name}: {e}")))?;
            write_file(&at(name), contents.as_bytes())
                .map_err(|e| Error::io(format_args!("--out {}", at(name).display()), e))?;
        }
        write_file(&at(json_name), text.as_bytes())
            .map_err(|e| Error::io(format_args!("--out {}", at(json_name).display()), e))?;
    }
    print_stdout(if as_json { &text } else { &human })
}

/// `value` as pretty JSON with a final newline.
fn json<T: serde::Serialize>(value: &T) -> Result<String, Error> {
    serde_json::to_string_pretty(value)
        .map(|t| t + "\n")
        .map_err(|e| Error::Failed(format!("cannot write JSON: {e}")))
}

/// Prints to stdout, reporting a closed pipe as an error the caller ends quietly on.
fn print_stdout(text: &str) -> Result<(), Error> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes()).and_then(|()| out.flush()).map_err(|e| Error::io("stdout", e))
}

/// `--design D,PG,NU`: one positive number per design variable, in their order (the ranges
/// are checked against the scenario's base).
fn parse_design(text: &str) -> Result<Design, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != DesignVar::COUNT {
        return Err(format!("expected {} numbers D,PG,NU, got {}", DesignVar::COUNT, parts.len()));
    }
    let mut bad = None;
    let design = Design::from_fn(|var| match parts[var.index()].parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => x,
        _ => {
            let text = octcd::input::echo(parts[var.index()]);
            bad.get_or_insert(format!("{} `{text}` must be a positive finite number", var.label()));
            f64::NAN
        }
    });
    bad.map_or(Ok(design), Err)
}

/// `--vars d,pg,nu`.
fn parse_vars(text: &str) -> Result<VarSet, String> {
    text.parse()
}
