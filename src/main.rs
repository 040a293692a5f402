//! The `octcd` command line: parses flags, builds the library's objects, prints reports.
//!
//! Exit status (CONTRACT): 0 on success, 2 for bad input or usage with one line on stderr naming
//! the file, line and column or the flag, 1 for any other failure.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Args, Parser, Subcommand};

use octcd::cells::{Cells, SpeedGrid};
use octcd::currents::{CurrentField, EMBEDDED_DEFAULT_NAME};
use octcd::model::Design;
use octcd::output::write_atomically;
use octcd::plan;
use octcd::report::{PlanContext, PlanReport, Timing};
use octcd::scenario::{PlannerName, Scenario};
use octcd::synth::{self, SynthSettings};

#[derive(Parser)]
#[command(name = "octcd", version, about = "Control co-design of ocean current turbines")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate one design on one current dataset with one exact planner.
    Plan(PlanArgs),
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
    /// TOML scenario file overriding constants, design and planner settings.
    #[arg(long, value_name = "FILE.toml")]
    scenario: Option<PathBuf>,
    /// Print one JSON object instead of the human summary.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct PlanArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Current data, long CSV [default: the embedded synthetic Florida Current, 30 days hourly]
    #[arg(long, value_name = "FILE")]
    currents: Option<PathBuf>,
    /// Planner [default: mpc]
    #[arg(long, value_enum)]
    planner: Option<PlannerName>,
    /// MPC window in steps, at least 1 [default: 2]
    #[arg(long, value_name = "T")]
    horizon: Option<usize>,
    /// Number of planning depths from z_min to z_max, at least 2 [default: 17]
    #[arg(long, value_name = "N")]
    depths: Option<usize>,
    /// Also write the path (path.csv) and the JSON report (plan.json) into this folder.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

#[derive(Args)]
struct MassArgs {
    #[command(flatten)]
    model: ModelArgs,
}

#[derive(Args)]
struct SynthArgs {
    /// Length of the record in days.
    #[arg(long, default_value_t = SynthSettings::default().days)]
    days: f64,
    /// Time step in minutes.
    #[arg(long, default_value_t = SynthSettings::default().step_minutes)]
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

/// The scenario file (or the paper's defaults) with the design flag applied.
fn load_scenario(args: &ModelArgs) -> Result<(Scenario, Design), Failure> {
    let scenario = match &args.scenario {
        Some(path) => Scenario::from_path(path).map_err(input)?,
        None => Scenario::default(),
    };
    let design = args.design.unwrap_or_else(|| scenario.design());
    Ok((scenario, design))
}

fn run_plan(args: PlanArgs) -> Result<(), Failure> {
    let (scenario, design) = load_scenario(&args.model)?;
    let mut settings = scenario.planner;
    if let Some(kind) = args.planner {
        settings.kind = kind;
    }
    if let Some(horizon) = args.horizon {
        if horizon < 1 {
            return Err(input("--horizon: must be at least 1 step"));
        }
        settings.horizon_steps = horizon;
    }
    if let Some(depths) = args.depths {
        if depths < 2 {
            return Err(input("--depths: must be at least 2"));
        }
        settings.depth_count = depths;
    }
    let constants = &scenario.constants;

    let started = Instant::now();
    let (field, source) = match &args.currents {
        Some(path) => (CurrentField::from_path(path).map_err(input)?, path.display().to_string()),
        None => (CurrentField::embedded_default(), EMBEDDED_DEFAULT_NAME.to_string()),
    };
    let grid = SpeedGrid::new(&field, constants, settings.depth_count)
        .map_err(|e| Failure::Input(format!("{source}, column depth_m: {e}")))?;
    let load_s = started.elapsed().as_secs_f64();

    let kind = settings.kind();
    let started = Instant::now();
    let cells = Cells::new(&grid, constants, &design);
    let path = kind.planner().plan(&cells);
    let summary = plan::evaluate(&cells, &path);
    let plan_s = started.elapsed().as_secs_f64();

    let context = PlanContext {
        currents: &source,
        field: &field,
        design,
        mass: constants.mass(&design),
        planner: kind,
        timing: Timing { load: load_s, plan: plan_s },
    };
    let report = PlanReport::new(context, &cells, &path, &summary);
    let json = serde_json::to_string_pretty(&report).map_err(|e| Failure::Other(e.to_string()))?;
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir).map_err(|e| {
            Failure::Other(format!("--out {}: cannot create the folder: {e}", dir.display()))
        })?;
        write_file(&dir.join("path.csv"), report.path_csv().as_bytes())?;
        write_file(&dir.join("plan.json"), format!("{json}\n").as_bytes())?;
    }
    if args.model.json {
        println!("{json}");
    } else {
        print!("{}", report.human());
    }
    Ok(())
}

fn run_mass(args: MassArgs) -> Result<(), Failure> {
    let (scenario, design) = load_scenario(&args.model)?;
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
