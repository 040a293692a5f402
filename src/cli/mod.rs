//! The command line's flags (docs/cli.md), parsed by clap: the first of the two stages ripgrep
//! parses in. Each subcommand's flags map to its request ([`crate::request`]) and to nothing
//! else; the request's `validate` holds every rule. Each flag's doc comment is its `--help`
//! text.
//!
//! The choices named by words (planners, methods, surrogates, ...) are the library's own enums,
//! which clap reads through their [`Named`] words ([`clap::ValueEnum`] below): no enum is
//! mirrored here.

mod args;
mod commands;

pub use args::{
    DataArgs, DesignArg, ExactPlannerArg, FiguresArg, ForceArg, MethodArgs, SearchArgs, SetupArgs,
};
pub use commands::{
    CertifyArgs, CurrentsArgs, MassArgs, MergeArgs, OptimizeArgs, PlanArgs, ReproduceArgs,
    SensitivityArgs, SiteArgs, SweepArgs, SweepCommand, SynthArgs,
};

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::{Parser, Subcommand};

use crate::codesign::methods::Method;
use crate::codesign::smoothed::SurrogateKind;
use crate::currents::{Calendar, DepthPositive};
use crate::names::Named;
use crate::request::StudyPart;
use crate::scenario::PlannerName;
use crate::synth::SiteProfile;

/// A usage error of the command line as one line, the bad value echoed, ending in a pointer
/// to `--help` (what the binary prints after `octcd: `, exit status 2).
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

/// Where `octcd --help` sends a newcomer: a first command, the user's own data, the docs.
const START_HERE: &str = "\
Start here:
  octcd plan                              the seed turbine on the embedded Florida Current
  octcd optimize --method lbfgs           co-design the rotor, generator and tanks
  octcd currents --currents FILE.nc       how your own data are read (then --currents on any command)
  octcd site --currents FILE.nc --out site.toml   a turbine sized to them (then --scenario site.toml)
  octcd reproduce                         the whole study: tables and figures in results/

Every command, flag, JSON field and exit status: docs/cli.md; the model: docs/model.md.";

/// The whole command line.
#[derive(Parser)]
#[command(name = "octcd", version, about = "Control co-design of ocean current turbines")]
#[command(after_help = START_HERE)]
pub struct Cli {
    /// No progress on stderr (only errors)
    #[arg(long, global = true)]
    pub quiet: bool,
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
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
    /// Write a scenario with the turbine sized to the data (docs/model.md §12).
    Site(SiteArgs),
    /// Co-design every water column of a gridded NetCDF region (`sweep merge` joins shards).
    Sweep(SweepArgs),
}

/// clap's view of the library's enums named by words: their words and help, from [`Named`].
macro_rules! value_enums {
    ($($t:ty),* $(,)?) => {$(
        impl clap::ValueEnum for $t {
            fn value_variants<'a>() -> &'a [Self] {
                <$t as Named>::ALL
            }

            fn to_possible_value(&self) -> Option<PossibleValue> {
                Some(PossibleValue::new(Named::name(*self)).help(Named::help(*self)))
            }
        }
    )*};
}

value_enums!(PlannerName, Method, SurrogateKind, DepthPositive, Calendar, SiteProfile, StudyPart);

/// The words of `values`, with their help, for a parser of some of an enum's values.
fn possible<T: Named>(values: &[T]) -> Vec<PossibleValue> {
    values.iter().map(|&v| PossibleValue::new(v.name()).help(v.help())).collect()
}

/// `--planner` of the commands that verify with an exact planner: dp, mpc or hold.
pub fn exact_planner() -> impl TypedValueParser<Value = PlannerName> {
    PossibleValuesParser::new(possible(PlannerName::EXACT)).try_map(|word| word.parse())
}

/// `--planner` of the commands that move the turbine in a band: dp or mpc.
pub fn band_planner() -> impl TypedValueParser<Value = PlannerName> {
    PossibleValuesParser::new(possible(PlannerName::BAND)).try_map(|word| word.parse())
}

/// `optimize --method`: one method, or `all` of them in order.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodChoice(pub Vec<Method>);

/// The parser of [`MethodChoice`].
pub fn method_choice() -> impl TypedValueParser<Value = MethodChoice> {
    let all = PossibleValue::new("all").help("Every method, one after another");
    PossibleValuesParser::new(possible(&Method::ALL).into_iter().chain([all])).try_map(|word| {
        match word.as_str() {
            "all" => Ok::<_, String>(MethodChoice(Method::ALL.to_vec())),
            one => Ok(MethodChoice(vec![one.parse()?])),
        }
    })
}

/// The help of `--vars`, from the design table.
fn vars_help() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        format!(
            "Free design variables, any subset of {}; the others stay at base",
            crate::model::DesignVar::names(",")
        )
    })
}

/// The help of `--design`, from the design table.
fn design_help() -> &'static str {
    use crate::model::DesignVar;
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
