//! The command line's flags (docs/cli.md), parsed by clap in the binary and turned into the
//! validated requests of [`crate::commands`]: the first of the two stages ripgrep parses in.
//! Each flag's doc comment is its `--help` text.

use std::path::PathBuf;

use clap::parser::ValueSource;
use clap::{ArgMatches, Args, Parser, Subcommand};

use crate::codesign::VarSet;
use crate::codesign::certify::CertifySettings;
use crate::codesign::methods::{Method, OptimizeSettings};
use crate::codesign::smoothed::SurrogateKind;
use crate::commands::{self, CertifyRequest, OptimizeRequest, ReproduceRequest, Setup, Smoothing};
use crate::currents::{Columns, DepthPositive, ReadOptions, Site};
use crate::error::Error;
use crate::field::{DEFAULT_MAX_GAP_STEPS, Resample};
use crate::model::{BoundsInput, DesignInput, DesignVar};
use crate::scenario::PlannerName;
use crate::synth::{GridSize, SiteProfile, SynthSettings};

/// A usage error of the command line as one line, the bad value echoed, ending in a pointer
/// to `--help` (what the binary prints after `octcd: `, exit status 2, and the Python
/// package's `ValueError` says).
pub fn usage_line(e: clap::Error) -> String {
    use clap::CommandFactory;
    use clap::builder::{StyledStr, Styles};
    // Rendered without styles and read raw: the styled text's `to_string()` strips every ANSI
    // sequence, the user's own included, so that a value `ESC[31mdp` was shown as `dp`. Raw,
    // the user's escapes stay and are escaped below. Clap's message spans several blocks (the
    // error, tips indented by two spaces, usage, a pointer to --help) and quotes the bad value
    // whole, in single quotes: one line, each quote cut as an echo.
    let plain = e.with_cmd(&Cli::command().styles(Styles::plain())).render();
    let rendered = plain.ansi().to_string();
    let message = rendered.strip_prefix("error: ").unwrap_or(&rendered);
    // The usage block was styled when the error was made; it is dropped, as is the pointer.
    let kept: Vec<&str> = message
        .split("\n\n")
        .filter(|block| {
            let text = StyledStr::from(block.to_string()).to_string();
            !(text.starts_with("Usage:") || text.starts_with("For more information"))
        })
        .collect();
    let message = kept.join("\n\n");
    let message = message.trim_end().replace("\n\n  ", "; ").replace("\n  ", " ");
    let quoted: Vec<String> = message
        .split('\'')
        .enumerate()
        .map(|(i, part)| if i % 2 == 1 { crate::input::echo(part) } else { part.to_string() })
        .collect();
    crate::input::clean_message(&format!("{} (see octcd --help)", quoted.join("'")))
}

/// The whole command line.
#[derive(Parser)]
#[command(name = "octcd", version, about = "Control co-design of ocean current turbines")]
pub struct Cli {
    /// No progress on stderr (only errors)
    #[arg(long, global = true)]
    pub quiet: bool,
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

impl Cli {
    /// Refuses a flag given on the command line that the command would ignore (docs/cli.md,
    /// "Validation rules"): `--surrogate` when no method that runs uses one (lbfgs and
    /// nelder-mead do), `--population` and `--generations` when the GA does not run. `matches`
    /// are the ones this command line was read from: they tell a given value from a default.
    pub fn refuse_ignored(&self, matches: &ArgMatches) -> Result<(), Error> {
        let (methods, chosen_by) = match &self.command {
            Command::Optimize(a) => (a.method.methods(), "--method"),
            Command::Sweep(a) if a.merge.is_none() => {
                let Some((_, sweep)) = matches.subcommand() else { return Ok(()) };
                for id in ["certify_tolerance", "certify_max_boxes"] {
                    if !a.certify && sweep.value_source(id) == Some(ValueSource::CommandLine) {
                        return Err(Error::input(
                            format_args!("--{}", id.replace('_', "-")),
                            "only --certify uses it",
                        ));
                    }
                }
                (vec![a.method.method()], "--method")
            }
            Command::Certify(a) => (a.seed_methods(), "--seed-from"),
            _ => return Ok(()),
        };
        let Some((_, matches)) = matches.subcommand() else { return Ok(()) };
        let given = |id: &str| matches.value_source(id) == Some(ValueSource::CommandLine);
        let chosen = match methods.is_empty() {
            true => format!("certify without {chosen_by}"),
            false => {
                let names: Vec<&str> = methods.iter().map(|m| m.name()).collect();
                format!("{chosen_by} {}", names.join(","))
            }
        };
        let unused = |flag: &str, users: &str| {
            Error::input(flag, format_args!("{chosen} runs no method that uses it ({users})"))
        };
        if given("surrogate") && !methods.iter().any(|m| m.is_smoothed()) {
            return Err(unused("--surrogate", "only lbfgs, bfgs and nelder-mead do"));
        }
        for (id, flag) in [("population", "--population"), ("generations", "--generations")] {
            if given(id) && !methods.contains(&Method::Ga) {
                return Err(unused(flag, "only ga does"));
            }
        }
        Ok(())
    }
}

/// The subcommands (docs/cli.md).
#[derive(Subcommand)]
pub enum Command {
    /// Evaluate one design on one current dataset with one planner.
    Plan(PlanArgs),
    /// Co-design: search the design box for the best power-to-weight ratio.
    Optimize(OptimizeArgs),
    /// Sweep each design variable over ±span around --design (default: base), the others held
    /// there (exact planner).
    Sensitivity(SensitivityArgs),
    /// Branch and bound: a certified upper bound on the best P/m_t in the design box.
    Certify(CertifyArgs),
    /// The whole study on the embedded default data (or --currents): tables and figures.
    Reproduce(ReproduceArgs),
    /// Print the mass breakdown of a design (docs/model.md §3).
    Mass(MassArgs),
    /// Write a synthetic Florida Current dataset as long CSV, or NetCDF for FILE.nc.
    Synth(SynthArgs),
    /// Read current data (NetCDF or CSV) as every command reads it, and report what was read.
    Currents(CurrentsArgs),
    /// Co-design every water column of a gridded NetCDF region (`sweep merge` joins shards).
    Sweep(SweepArgs),
}

/// The current data and how they are read: the water column, the planning step, gaps, flags
/// and columns (docs/cli.md "Current data").
#[derive(Args, Clone)]
pub struct DataArgs {
    /// Current data: NetCDF (CF: HYCOM, CMEMS, moorings, dolfyn ADCP files) or long CSV
    /// [default: the embedded synthetic Florida Current, 30 days hourly]
    #[arg(long, value_name = "FILE")]
    pub currents: Option<PathBuf>,
    /// The water column of a gridded NetCDF file: the grid point nearest LAT,LON (degrees
    /// north and east; longitudes -180 to 360)
    #[arg(long, value_name = "LAT,LON", value_parser = parse_site, allow_hyphen_values = true)]
    pub site: Option<Site>,
    /// Planning step, minutes, 1/60 to 1440 [default: the data's median step]
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub step_minutes: Option<f64>,
    /// Longest gap filled by interpolation, in planning steps, 0 to 168
    #[arg(long, value_name = "STEPS", default_value_t = DEFAULT_MAX_GAP_STEPS, allow_hyphen_values = true)]
    pub max_gap: usize,
    /// NetCDF quality flags kept: default (good, probably good, pass), all (flags ignored), or
    /// a list of flag meanings or values such as good,not_evaluated
    #[arg(long, value_name = "FLAGS")]
    pub qc: Option<String>,
    /// CSV column names, e.g. time=Date,depth=Depth,speed=Speed (or u=...,v=...)
    #[arg(long, value_name = "MAP", value_parser = parse_columns)]
    pub columns: Option<Columns>,
    /// Direction of a CSV's depths: down (below the surface) or up (heights, negative below)
    #[arg(long, value_enum, default_value = "down")]
    pub depth_positive: DepthPositiveArg,
}

/// `--depth-positive`.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum DepthPositiveArg {
    /// Depths below the surface, positive down.
    Down,
    /// Heights, positive up: negated.
    Up,
}

impl DataArgs {
    /// The reading options these flags ask for (the band is the scenario's, set by
    /// [`Setup::load`]).
    pub fn options(&self) -> ReadOptions {
        ReadOptions {
            site: self.site,
            qc: self.qc.clone(),
            columns: self.columns.clone(),
            depth_positive: match self.depth_positive {
                DepthPositiveArg::Down => DepthPositive::Down,
                DepthPositiveArg::Up => DepthPositive::Up,
            },
            resample: Resample {
                step_minutes: self.step_minutes,
                max_gap_steps: self.max_gap,
                band: None,
            },
        }
    }
}

/// The flags every data command shares.
#[derive(Args)]
pub struct SetupArgs {
    /// The current data and how they are read.
    #[command(flatten)]
    pub data: DataArgs,
    /// TOML scenario file overriding constants, design, planner and smoothing settings
    #[arg(long, value_name = "FILE.toml")]
    pub scenario: Option<PathBuf>,
    /// MPC window in steps, 1 to 8760 [default: 2]
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    pub horizon: Option<usize>,
    /// Number of planning depths from z_min to z_max, 2 to 1000 [default: 17]
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub depths: Option<usize>,
    /// Width mu of the smooth generator cap, kW, for the relaxation and the soft DP [default: 5]
    #[arg(long, value_name = "KW", allow_hyphen_values = true)]
    pub generator_smoothing_kw: Option<f64>,
    /// Width tau of the smooth upper fill bound, for the relaxation and the soft DP [default: 0.05]
    #[arg(long, value_name = "B", allow_hyphen_values = true)]
    pub fill_smoothing: Option<f64>,
    /// Weight lambda of the relaxation's quadratic term, kW [default: 0.5]
    #[arg(long, value_name = "KW", allow_hyphen_values = true)]
    pub weight_penalty_kw: Option<f64>,
    /// Temperature gamma of the soft DP, kW, 1e-3 to 1e3 [default: 10]
    #[arg(long, value_name = "KW", allow_hyphen_values = true)]
    pub temperature_kw: Option<f64>,
    /// Print one JSON object instead of the human summary
    #[arg(long)]
    pub json: bool,
}

/// `--design`, for the commands that evaluate a design or search around it.
#[derive(Args)]
pub struct DesignArg {
    /// The design (help from the design table).
    #[arg(
        long,
        value_name = DesignVar::value_name(),
        help = design_help(),
        value_parser = parse_design,
        allow_hyphen_values = true
    )]
    pub design: Option<DesignInput>,
}

/// `--force`, for the commands that write a folder with `--out`.
#[derive(Args)]
pub struct ForceArg {
    /// Replace an --out folder octcd did not write: it is moved aside whole to DIR.old, nothing
    /// in it deleted
    #[arg(long)]
    pub force: bool,
}

/// `--figures DIR`, for the commands that draw their own figures.
#[derive(Args)]
pub struct FiguresArg {
    /// Also draw this command's figures (PNG and SVG) into this folder, written whole like
    /// --out; it may be the --out folder
    #[arg(long, value_name = "DIR")]
    pub figures: Option<PathBuf>,
}

/// `--planner` of the commands that verify with an exact planner.
#[derive(Args)]
pub struct ExactPlannerArg {
    /// Exact planner that evaluates every design [default: the scenario's, else mpc]
    #[arg(long, value_enum)]
    pub planner: Option<ExactPlanner>,
}

/// The exact planners, as `--planner` names them.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum ExactPlanner {
    /// Full-horizon DP.
    Dp,
    /// Receding-horizon MPC.
    Mpc,
}

impl ExactPlannerArg {
    /// The planner named, if any.
    pub fn name(&self) -> Option<PlannerName> {
        self.planner.map(|p| match p {
            ExactPlanner::Dp => PlannerName::Dp,
            ExactPlanner::Mpc => PlannerName::Mpc,
        })
    }
}

impl SetupArgs {
    /// The setup these flags, `design` and `planner` ask for.
    pub fn setup(&self, design: Option<DesignInput>, planner: Option<PlannerName>) -> Setup {
        Setup {
            currents: self.data.currents.clone(),
            read: self.data.options(),
            scenario: self.scenario.clone(),
            design,
            bounds: None,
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
pub struct MethodArgs {
    /// The free variables (help from the design table).
    #[arg(
        long,
        value_name = "VARS",
        help = vars_help(),
        default_value = VarSet::paper_label(),
        value_parser = parse_vars
    )]
    pub vars: VarSet,
    /// Smoothed surrogate of lbfgs, bfgs and nelder-mead: the soft DP or the QP relaxation
    #[arg(long, value_enum, default_value = "soft")]
    pub surrogate: SurrogateArg,
    /// Seed of every random choice
    #[arg(long, default_value_t = 1, allow_hyphen_values = true)]
    pub seed: u64,
    /// Worker threads, at most 4 per core [default: every core]
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// GA population, 4 to 10000
    #[arg(long, default_value_t = OptimizeSettings::default().ga_population, allow_hyphen_values = true)]
    pub population: usize,
    /// GA generations, 1 to 100000
    #[arg(long, default_value_t = OptimizeSettings::default().ga_generations, allow_hyphen_values = true)]
    pub generations: u64,
}

/// The smoothed surrogates, as `--surrogate` names them ([`SurrogateKind`]).
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum SurrogateArg {
    /// The soft DP (docs/model.md §7.2).
    Soft,
    /// The smoothed convex relaxation solved by Clarabel (a QP).
    Qp,
}

impl SurrogateArg {
    /// The surrogate named.
    pub fn kind(self) -> SurrogateKind {
        match self {
            SurrogateArg::Soft => SurrogateKind::Soft,
            SurrogateArg::Qp => SurrogateKind::Qp,
        }
    }
}

impl MethodArgs {
    /// The optimizers' budgets and seed.
    pub fn settings(&self) -> OptimizeSettings {
        OptimizeSettings {
            seed: self.seed,
            ga_population: self.population,
            ga_generations: self.generations,
            ..OptimizeSettings::default()
        }
    }
}

/// `octcd plan`.
#[derive(Args)]
pub struct PlanArgs {
    /// The data, scenario and smoothing flags.
    #[command(flatten)]
    pub setup: SetupArgs,
    /// `--design`.
    #[command(flatten)]
    pub design: DesignArg,
    /// Planner: exact DP, MPC, the convex relaxation, or the soft DP [default: the scenario's,
    /// else mpc]
    #[arg(long, value_enum)]
    pub planner: Option<PlannerArg>,
    /// Also write the path (path.csv) and the JSON report (plan.json) into this folder
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// `--figures`.
    #[command(flatten)]
    pub figures: FiguresArg,
    /// `--force`.
    #[command(flatten)]
    pub force: ForceArg,
}

impl PlanArgs {
    /// The planner `--planner` names, if any.
    pub fn planner_name(&self) -> Option<PlannerName> {
        self.planner.map(|p| match p {
            PlannerArg::Dp => PlannerName::Dp,
            PlannerArg::Mpc => PlannerName::Mpc,
            PlannerArg::Relaxed => PlannerName::Relaxed,
            PlannerArg::Soft => PlannerName::Soft,
        })
    }
}

/// The planners, as `plan --planner` names them ([`PlannerName`]).
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum PlannerArg {
    /// Full-horizon DP.
    Dp,
    /// Receding-horizon MPC.
    Mpc,
    /// The convex relaxation (Clarabel), rounded to the grid; `plan` only.
    Relaxed,
    /// The soft DP: the exact DP's path with the soft value and its gradient; `plan` only.
    Soft,
}

/// The flags of the commands that search the design box.
#[derive(Args)]
pub struct SearchArgs {
    /// The data, scenario and smoothing flags.
    #[command(flatten)]
    pub setup: SetupArgs,
    /// `--design`.
    #[command(flatten)]
    pub design: DesignArg,
    /// `--planner`, an exact one.
    #[command(flatten)]
    pub planner: ExactPlannerArg,
    /// The optimizers' flags.
    #[command(flatten)]
    pub methods: MethodArgs,
    /// Box of the search per design variable, NAME=LO:HI in its unit, e.g. d=18:26,nu=10:40;
    /// the others keep the scenario's `[bounds]`, else 0.1-1.1 x base
    #[arg(long, value_name = "BOUNDS", value_parser = parse_bounds, allow_hyphen_values = true)]
    pub bounds: Option<BoundsInput>,
}

impl SearchArgs {
    /// The setup the flags name.
    pub fn setup(&self) -> Setup {
        Setup {
            bounds: self.bounds.clone(),
            ..self.setup.setup(self.design.design, self.planner.name())
        }
    }

    /// Reads what the flags name.
    pub fn load(&self) -> Result<commands::Inputs, Error> {
        self.setup().load()
    }
}

/// `octcd optimize`.
#[derive(Args)]
pub struct OptimizeArgs {
    /// The flags of a search of the box.
    #[command(flatten)]
    pub search: SearchArgs,
    /// Outer optimizer, or all of them
    #[arg(long, value_enum, default_value = "all")]
    pub method: MethodChoice,
    /// Also write runs.csv, history.csv and optimize.json into this folder
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// `--figures`.
    #[command(flatten)]
    pub figures: FiguresArg,
    /// `--force`.
    #[command(flatten)]
    pub force: ForceArg,
}

impl OptimizeArgs {
    /// The request these flags ask for.
    pub fn request(&self) -> OptimizeRequest {
        let m = &self.search.methods;
        OptimizeRequest {
            methods: self.method.methods(),
            vars: m.vars.clone(),
            surrogate: m.surrogate.kind(),
            settings: m.settings(),
            threads: m.threads,
        }
    }
}

/// `--method`: one of [`Method`] or all of them.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodChoice {
    /// The paper's GA.
    Ga,
    /// Nelder-Mead on the surrogate, then an exact polish.
    NelderMead,
    /// L-BFGS on the surrogate and its gradient, then an exact polish.
    Lbfgs,
    /// BFGS on the surrogate and its gradient, then an exact polish.
    Bfgs,
    /// Particle swarm.
    Pso,
    /// Every method, one after another.
    All,
}

impl MethodChoice {
    /// The methods chosen.
    pub fn methods(self) -> Vec<Method> {
        match self {
            MethodChoice::All => Method::ALL.to_vec(),
            MethodChoice::Ga => vec![Method::Ga],
            MethodChoice::NelderMead => vec![Method::NelderMead],
            MethodChoice::Lbfgs => vec![Method::Lbfgs],
            MethodChoice::Bfgs => vec![Method::Bfgs],
            MethodChoice::Pso => vec![Method::Pso],
        }
    }
}

/// One outer optimizer, as `--seed-from` names it ([`Method`]).
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// The paper's real-coded GA on the exact objective.
    Ga,
    /// argmin's Nelder-Mead on the smoothed objective, then an exact polish.
    NelderMead,
    /// argmin's L-BFGS (More-Thuente) on the smoothed objective and its gradient, then an
    /// exact polish.
    Lbfgs,
    /// argmin's BFGS (More-Thuente, a dense inverse Hessian starting at the identity) on the
    /// smoothed objective and its gradient, then an exact polish.
    Bfgs,
    /// argmin's particle swarm on the exact objective.
    Pso,
}

impl MethodArg {
    /// The method named.
    pub fn method(self) -> Method {
        match self {
            MethodArg::Ga => Method::Ga,
            MethodArg::NelderMead => Method::NelderMead,
            MethodArg::Lbfgs => Method::Lbfgs,
            MethodArg::Bfgs => Method::Bfgs,
            MethodArg::Pso => Method::Pso,
        }
    }
}

/// `octcd sensitivity`.
#[derive(Args)]
pub struct SensitivityArgs {
    /// The data, scenario and smoothing flags.
    #[command(flatten)]
    pub setup: SetupArgs,
    /// `--design`.
    #[command(flatten)]
    pub design: DesignArg,
    /// `--planner`, an exact one.
    #[command(flatten)]
    pub planner: ExactPlannerArg,
    /// Half-width of each sweep as a fraction of the centre's value (0.1 = ±10%)
    #[arg(long, default_value_t = 0.1, allow_hyphen_values = true)]
    pub span: f64,
    /// Points per sweep, 2 to 10001
    #[arg(long, default_value_t = 21, allow_hyphen_values = true)]
    pub points: usize,
    /// Also write sensitivity.csv and sensitivity.json into this folder
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// `--figures`.
    #[command(flatten)]
    pub figures: FiguresArg,
    /// `--force`.
    #[command(flatten)]
    pub force: ForceArg,
}

/// `octcd certify`.
#[derive(Args)]
pub struct CertifyArgs {
    /// The flags of a search of the box.
    #[command(flatten)]
    pub search: SearchArgs,
    /// Relative tolerance of the certified gap, between 0 and 1
    #[arg(long, default_value_t = CertifySettings::default().tolerance, allow_hyphen_values = true)]
    pub tolerance: f64,
    /// Most boxes to bound, 1 to 5000000: the root, then two per split, so an even limit
    /// stops one below it
    #[arg(long, default_value_t = CertifySettings::default().max_boxes, allow_hyphen_values = true)]
    pub max_boxes: usize,
    /// Wall-time limit, s, at most a day
    #[arg(long, default_value_t = CertifySettings::default().time_limit_s, allow_hyphen_values = true)]
    pub time_limit_s: f64,
    /// Methods whose best designs seed the incumbent, e.g. ga,lbfgs [default: none]
    #[arg(long, value_name = "METHODS", value_delimiter = ',')]
    pub seed_from: Vec<MethodArg>,
    /// Also write certify.json into this folder
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// `--figures`.
    #[command(flatten)]
    pub figures: FiguresArg,
    /// `--force`.
    #[command(flatten)]
    pub force: ForceArg,
}

impl CertifyArgs {
    /// The methods `--seed-from` names, in its order.
    pub fn seed_methods(&self) -> Vec<Method> {
        self.seed_from.iter().map(|m| m.method()).collect()
    }

    /// The request these flags ask for.
    pub fn request(&self) -> CertifyRequest {
        let m = &self.search.methods;
        CertifyRequest {
            vars: m.vars.clone(),
            settings: CertifySettings {
                tolerance: self.tolerance,
                max_boxes: self.max_boxes,
                time_limit_s: self.time_limit_s,
                ..CertifySettings::default()
            },
            seed_from: self.seed_methods(),
            surrogate: m.surrogate.kind(),
            optimize: m.settings(),
            threads: m.threads,
        }
    }
}

/// `octcd sweep`.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    /// `octcd sweep merge`.
    #[command(subcommand)]
    pub merge: Option<SweepCommand>,
    /// The flags of a search of the box, at every site.
    #[command(flatten)]
    pub search: SearchArgs,
    /// Outer optimizer at every site
    #[arg(long, value_enum, default_value = "lbfgs")]
    pub method: MethodArg,
    /// Also certify every site's optimum by branch and bound
    #[arg(long)]
    pub certify: bool,
    /// Relative tolerance of each site's certificate, between 0 and 1
    #[arg(long, default_value_t = SWEEP_CERTIFY_TOLERANCE, allow_hyphen_values = true)]
    pub certify_tolerance: f64,
    /// Most boxes each site's certificate bounds, 1 to 5000000 (no time limit: a sweep's
    /// results do not depend on the machine's speed)
    #[arg(long, default_value_t = SWEEP_CERTIFY_MAX_BOXES, allow_hyphen_values = true)]
    pub certify_max_boxes: usize,
    /// This run's share of the sites, I of N (a Slurm array's task), e.g. 3/8
    #[arg(long, value_name = "I/N", default_value = "1/1", value_parser = crate::sweep::Shard::parse)]
    pub shard: crate::sweep::Shard,
    /// The output folder; DIR.sweep-journal.jsonl beside it keeps the finished sites until
    /// the set is written, and a rerun resumes from it
    #[arg(long, value_name = "DIR", default_value = "sweep")]
    pub out: PathBuf,
    /// `--force`.
    #[command(flatten)]
    pub force: ForceArg,
}

/// Default tolerance of a sweep's certificates: 1%, coarser than `certify`'s 0.1%, since a
/// sweep certifies thousands of sites.
pub const SWEEP_CERTIFY_TOLERANCE: f64 = 0.01;
/// Default box limit of a sweep's certificates.
pub const SWEEP_CERTIFY_MAX_BOXES: usize = 20_000;

/// The subcommands of `octcd sweep`.
#[derive(Subcommand)]
pub enum SweepCommand {
    /// Join the output sets of one sweep's shards into one set
    Merge(MergeArgs),
}

/// `octcd sweep merge`.
#[derive(Args)]
pub struct MergeArgs {
    /// The shards' output folders
    #[arg(value_name = "DIR", required = true)]
    pub dirs: Vec<PathBuf>,
    /// The merged set's folder
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// `--force`.
    #[command(flatten)]
    pub force: ForceArg,
}

impl SweepArgs {
    /// The request these flags ask for; `--currents` is required.
    pub fn request(&self) -> Result<crate::sweep::SweepRequest, Error> {
        let currents = self.search.setup.data.currents.clone();
        let m = &self.search.methods;
        let request = crate::sweep::SweepRequest {
            source: currents
                .as_ref()
                .map_or_else(String::new, |c| crate::input::escape(&c.display().to_string())),
            setup: commands::Setup {
                bounds: self.search.bounds.clone(),
                ..self.search.setup.setup(self.search.design.design, self.search.planner.name())
            },
            currents: currents.unwrap_or_default(),
            vars: m.vars.clone(),
            method: self.method.method(),
            surrogate: m.surrogate.kind(),
            settings: m.settings(),
            certify: self.certify.then(|| CertifySettings {
                tolerance: self.certify_tolerance,
                max_boxes: self.certify_max_boxes,
                time_limit_s: f64::INFINITY,
                ..CertifySettings::default()
            }),
            shard: self.shard,
            threads: m.threads,
        };
        // Every other flag first, so that an error names the bad flag, whatever else is
        // missing.
        commands::check_sweep(&request)?;
        if request.currents.as_os_str().is_empty() {
            return Err(Error::input(
                "--currents",
                "sweep needs a gridded NetCDF region (time, depth, lat, lon); octcd synth \
                 --region writes one",
            ));
        }
        Ok(request)
    }
}

/// `octcd reproduce`.
#[derive(Args)]
pub struct ReproduceArgs {
    /// The data, scenario and smoothing flags.
    #[command(flatten)]
    pub setup: SetupArgs,
    /// `--planner`, an exact one.
    #[command(flatten)]
    pub planner: ExactPlannerArg,
    /// Folder for the tables and figures (replaced whole when the study succeeds)
    #[arg(long, value_name = "DIR", default_value = "results")]
    pub out: PathBuf,
    /// Seed of every random choice
    #[arg(long, default_value_t = 1, allow_hyphen_values = true)]
    pub seed: u64,
    /// Worker threads, at most 4 per core [default: every core]
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// Parts of the study to leave out: qp (the L-BFGS run on the QP relaxation, the slowest
    /// of the compared methods), certificate (every branch and bound)
    #[arg(long, value_name = "PARTS", value_enum, value_delimiter = ',')]
    pub skip: Vec<SkipArg>,
    /// Relative tolerance of every certificate, between 0 and 1 [default: 1e-4 for Case III,
    /// 1e-3 for Case IV]
    #[arg(long, value_name = "F", allow_hyphen_values = true)]
    pub certify_tolerance: Option<f64>,
    /// Wall-time limit of each certificate, s, at most a day [default: 600 for Case III, 60
    /// for Case IV]
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub certify_time_limit_s: Option<f64>,
    /// `--force`.
    #[command(flatten)]
    pub force: ForceArg,
}

/// `reproduce --skip`: the parts of the study that can be left out.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SkipArg {
    /// L-BFGS + polish on the QP relaxation, in every method comparison.
    Qp,
    /// The branch and bound of every certified case.
    Certificate,
}

impl ReproduceArgs {
    /// The study's request these flags ask for.
    pub fn request(&self) -> ReproduceRequest {
        ReproduceRequest {
            seed: self.seed,
            threads: self.threads,
            skip_qp: self.skip.contains(&SkipArg::Qp),
            skip_certificate: self.skip.contains(&SkipArg::Certificate),
            certify_tolerance: self.certify_tolerance,
            certify_time_limit_s: self.certify_time_limit_s,
        }
    }
}

/// `octcd mass`.
#[derive(Args)]
pub struct MassArgs {
    /// `--design`.
    #[command(flatten)]
    pub design: DesignArg,
    /// TOML scenario file overriding constants and design
    #[arg(long, value_name = "FILE.toml")]
    pub scenario: Option<PathBuf>,
    /// Print one JSON object {rotor, generator, tanks, total} in kg
    #[arg(long)]
    pub json: bool,
}

/// `octcd currents`.
#[derive(Args)]
pub struct CurrentsArgs {
    /// The current data and how they are read.
    #[command(flatten)]
    pub data: DataArgs,
    /// TOML scenario file: its band z_min to z_max is checked for cover
    #[arg(long, value_name = "FILE.toml")]
    pub scenario: Option<PathBuf>,
    /// Print one JSON object instead of the human summary
    #[arg(long)]
    pub json: bool,
    /// Also write the field as the planners see it: FILE.csv (long CSV, RFC 3339 UTC) or
    /// FILE.nc (CF-1.8 NetCDF)
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

impl CurrentsArgs {
    /// The setup these flags ask for.
    pub fn setup(&self) -> Setup {
        Setup {
            currents: self.data.currents.clone(),
            read: self.data.options(),
            scenario: self.scenario.clone(),
            ..Setup::default()
        }
    }
}

/// `octcd synth`.
#[derive(Args)]
pub struct SynthArgs {
    /// Length of the record in days
    #[arg(long, default_value_t = SynthSettings::default().days, allow_hyphen_values = true)]
    pub days: f64,
    /// Time step in minutes
    #[arg(long, default_value_t = SynthSettings::default().step_minutes, allow_hyphen_values = true)]
    pub step_minutes: f64,
    /// Random seed; the same seed gives the same file
    #[arg(long, default_value_t = SynthSettings::default().seed, allow_hyphen_values = true)]
    pub seed: u64,
    /// The site: the calibrated default, or the original surface jet of the records made
    /// before the recalibration
    #[arg(long, value_enum, default_value = "subsurface-core")]
    pub profile: Profile,
    /// Output file: CF-1.8 NetCDF if it ends in .nc, else long CSV (a link is followed, a
    /// device written directly)
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Write a region instead of the site's column: a (time, depth, lat, lon) grid around the
    /// site, shaped like the Florida Strait (NetCDF only: --out must end in .nc)
    #[arg(long)]
    pub region: bool,
    /// Size of the region, ROWSxCOLS (latitudes × longitudes 0.04° apart), each 1 to 201; the
    /// site is the middle node [default: 11x11] (only with --region)
    #[arg(long, value_name = "ROWSxCOLS", value_parser = parse_grid)]
    pub grid: Option<GridSize>,
}

/// `synth --grid ROWSxCOLS`.
pub fn parse_grid(text: &str) -> Result<GridSize, String> {
    text.parse()
}

/// `synth --profile`: the synthetic sites.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum Profile {
    /// The calibrated site: a meandering subsurface core (the default).
    SubsurfaceCore,
    /// The original surface-intensified jet.
    SurfaceJet,
}

impl Profile {
    /// The synthetic site.
    pub fn site(self) -> SiteProfile {
        match self {
            Profile::SubsurfaceCore => SiteProfile::SubsurfaceCore,
            Profile::SurfaceJet => SiteProfile::SurfaceJet,
        }
    }
}

/// The help of `--vars`, from the design table.
fn vars_help() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        format!(
            "Free design variables, any subset of {}; the others stay at base",
            DesignVar::names(",")
        )
    })
}

/// The help of `--design`, from the design table.
fn design_help() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        let base = crate::model::Constants::default().base_design();
        let values = DesignVar::ALL.map(|v| crate::input::number(base[v])).join(",");
        format!(
            "Design as {}, each within 0.01-10 x base [default: the scenario's, else {values}]",
            DesignVar::with_units()
        )
    })
}

/// `--design D,PG,NU`: one positive number per design variable, in the table's order (the
/// ranges are checked against the scenario's base).
pub fn parse_design(text: &str) -> Result<DesignInput, String> {
    text.parse()
}

/// `--bounds NAME=LO:HI,...`: the box of some design variables (checked against the scenario's
/// base when the run starts).
pub fn parse_bounds(text: &str) -> Result<BoundsInput, String> {
    text.parse()
}

/// `--site LAT,LON`: degrees north in −90..90, degrees east in −180..360.
pub fn parse_site(text: &str) -> Result<Site, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [lat, lon] = parts.as_slice() else {
        return Err(format!("expected LAT,LON, two numbers, got {}", parts.len()));
    };
    let number =
        |part: &str, what: &str, range: std::ops::RangeInclusive<f64>| match part.parse::<f64>() {
            Ok(x) if range.contains(&x) => Ok(x),
            _ => Err(format!(
                "{what} `{}` must be a number from {} to {}",
                crate::input::echo(part),
                range.start(),
                range.end()
            )),
        };
    Ok(Site {
        lat_deg: number(lat, "latitude", -90.0..=90.0)?,
        lon_deg: number(lon, "longitude", -180.0..=360.0)?,
    })
}

/// `--columns time=NAME,depth=NAME,speed=NAME` (or `u=NAME,v=NAME`).
pub fn parse_columns(text: &str) -> Result<Columns, String> {
    let mut columns = Columns::default();
    for item in text.split(',') {
        let Some((role, name)) = item.split_once('=') else {
            return Err(format!(
                "`{}` is not ROLE=NAME (roles: time, depth, speed, u, v)",
                crate::input::echo(item)
            ));
        };
        let name = name.trim();
        if name.is_empty() {
            return Err(format!("`{}` names no column", crate::input::echo(item)));
        }
        let slot = match role.trim() {
            "time" => &mut columns.time,
            "depth" => &mut columns.depth,
            "speed" => &mut columns.speed,
            "u" => &mut columns.u,
            "v" => &mut columns.v,
            other => {
                return Err(format!(
                    "unknown role `{}` (roles: time, depth, speed, u, v)",
                    crate::input::echo(other)
                ));
            }
        };
        if slot.replace(name.to_string()).is_some() {
            return Err(format!("role `{}` is given twice", role.trim()));
        }
    }
    if columns.speed.is_some() && (columns.u.is_some() || columns.v.is_some()) {
        return Err("give speed= or u= and v=, not both".into());
    }
    Ok(columns)
}

/// `--vars d,pg,nu`.
pub fn parse_vars(text: &str) -> Result<VarSet, String> {
    text.parse()
}
