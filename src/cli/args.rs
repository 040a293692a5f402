//! The groups of flags several subcommands share, each mapped to the part of a request it
//! gives ([`crate::request`]): the data, the scenario and its overrides, the outer methods.

use std::path::PathBuf;

use clap::Args;

use super::{band_planner, design_help, exact_planner, vars_help};
use crate::codesign::VarSet;
use crate::codesign::methods::OptimizeSettings;
use crate::codesign::smoothed::SurrogateKind;
use crate::currents::cf::NumericTimeUnits;
use crate::currents::{Calendar, Columns, DepthPositive, Site};
use crate::field::DEFAULT_MAX_GAP_STEPS;
use crate::model::{BoundsInput, DesignInput, DesignVar};
use crate::request::{
    ModelRequest, ReadRequest, SearchRequest, parse_band, parse_columns, parse_site,
};
use crate::scenario::PlannerName;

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
    /// Farthest the grid point may be from --site, km [default: 3 grid spacings at the point,
    /// at least 10 km; a site outside the grid is refused]; given, it alone decides
    #[arg(long, value_name = "KM", allow_hyphen_values = true)]
    pub max_site_distance_km: Option<f64>,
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
    pub depth_positive: DepthPositive,
    /// What a CSV's numeric times count, in CF's words, e.g. "seconds since 1970-01-01"
    /// (nanoseconds to days) [default: plain numbers are hours]
    #[arg(long, value_name = "UNITS")]
    pub time_units: Option<NumericTimeUnits>,
    /// Calendar of a NetCDF time axis whose own is missing or `none` (GOCD current meters)
    #[arg(long, value_enum)]
    pub calendar: Option<Calendar>,
    /// Read a moving platform's record (a CF trajectory, a ship's transit) at its mean position
    /// instead of refusing it
    #[arg(long)]
    pub allow_moving: bool,
    /// Depth of a dolfyn ADCP file without `depth` from its `pressure`: p / (rho g), as dolfyn
    /// does
    #[arg(long)]
    pub depth_from_pressure: bool,
    /// Water density for --depth-from-pressure, kg/m³, 950 to 1250 [default: 1025]
    #[arg(long, value_name = "KG_M3", allow_hyphen_values = true)]
    pub water_density: Option<f64>,
}

impl DataArgs {
    /// The reading part of a request.
    pub fn request(&self) -> ReadRequest {
        ReadRequest {
            currents: self.currents.clone(),
            site: self.site,
            max_site_distance_km: self.max_site_distance_km,
            step_minutes: self.step_minutes,
            max_gap: self.max_gap,
            qc: self.qc.clone(),
            columns: self.columns.clone(),
            depth_positive: self.depth_positive,
            time_units: self.time_units.clone(),
            calendar: self.calendar,
            allow_moving: self.allow_moving,
            depth_from_pressure: self.depth_from_pressure,
            water_density: self.water_density,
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
    /// Operating depth band z_min:z_max, m, e.g. 5:20 [default: the scenario's, else 50:150]
    #[arg(long, value_name = "MIN:MAX", value_parser = parse_band, allow_hyphen_values = true)]
    pub band: Option<(f64, f64)>,
    /// Seabed depth at the anchor, m [default: the scenario's, else 325]
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub seabed: Option<f64>,
    /// Print one JSON object instead of the human summary
    #[arg(long)]
    pub json: bool,
}

impl SetupArgs {
    /// The model part of a request with `design`, `bounds` and `planner` (the flags of the
    /// commands that have them).
    pub fn model(
        &self,
        design: Option<DesignInput>,
        bounds: Option<BoundsInput>,
        planner: Option<PlannerName>,
    ) -> ModelRequest {
        ModelRequest {
            scenario: self.scenario.clone(),
            design,
            bounds,
            planner,
            horizon: self.horizon,
            depths: self.depths,
            hold_depth: None,
            generator_smoothing_kw: self.generator_smoothing_kw,
            fill_smoothing: self.fill_smoothing,
            weight_penalty_kw: self.weight_penalty_kw,
            temperature_kw: self.temperature_kw,
            band: self.band,
            seabed: self.seabed,
        }
    }
}

/// `--design`, for the commands that evaluate a design or search around it.
#[derive(Args)]
pub struct DesignArg {
    /// The design (help from the design table).
    #[arg(
        long,
        value_name = DesignVar::value_name(),
        help = design_help(),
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

/// `--planner` of the commands that verify with an exact planner, and `--hold-depth`.
#[derive(Args)]
pub struct ExactPlannerArg {
    /// Exact planner that evaluates every design [default: the scenario's, else mpc]
    #[arg(long, value_parser = exact_planner())]
    pub planner: Option<PlannerName>,
    /// The depth --planner hold holds, m [default: the scenario's, else a single-depth
    /// record's one depth]
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub hold_depth: Option<f64>,
}

impl ExactPlannerArg {
    /// `model` with these flags' planner and depth held.
    pub fn apply(&self, model: ModelRequest) -> ModelRequest {
        ModelRequest { planner: self.planner, hold_depth: self.hold_depth, ..model }
    }
}

/// `--planner` of the commands that move the turbine in a band (sweep, reproduce).
#[derive(Args)]
pub struct BandPlannerArg {
    /// Exact planner that evaluates every design [default: the scenario's, else mpc]
    #[arg(long, value_parser = band_planner())]
    pub planner: Option<PlannerName>,
}

/// The outer optimizers' flags.
#[derive(Args)]
pub struct MethodArgs {
    /// The free variables (help from the design table).
    #[arg(long, value_name = "VARS", help = vars_help(), default_value = VarSet::paper_label())]
    pub vars: VarSet,
    /// Smoothed surrogate of lbfgs, bfgs and nelder-mead: the soft DP or the QP relaxation
    /// [default: soft]
    #[arg(long, value_enum)]
    pub surrogate: Option<SurrogateKind>,
    /// Seed of every random choice
    #[arg(long, default_value_t = 1, allow_hyphen_values = true)]
    pub seed: u64,
    /// Worker threads, at most 4 per core [default: every core]
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// GA population (help with its default).
    #[arg(long, help = population_help(), allow_hyphen_values = true)]
    pub population: Option<usize>,
    /// GA generations (help with its default).
    #[arg(long, help = generations_help(), allow_hyphen_values = true)]
    pub generations: Option<u64>,
}

impl MethodArgs {
    /// The methods' part of a request.
    pub fn request(&self) -> SearchRequest {
        SearchRequest {
            vars: self.vars.clone(),
            surrogate: self.surrogate,
            seed: self.seed,
            threads: self.threads,
            population: self.population,
            generations: self.generations,
        }
    }
}

/// The help of `--population`, with its default.
fn population_help() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        format!(
            "GA population, 4 to 10000 [default: {}]",
            OptimizeSettings::default().ga_population
        )
    })
}

/// The help of `--generations`, with its default.
fn generations_help() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        let defaults = OptimizeSettings::default();
        format!("GA generations, 1 to 100000 [default: {}]", defaults.ga_generations)
    })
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
    /// The optimizers' flags.
    #[command(flatten)]
    pub methods: MethodArgs,
    /// Box of the search per design variable, NAME=LO:HI in its unit, e.g. d=18:26,nu=10:40;
    /// the others keep the scenario's `[bounds]`, else 0.1-1.1 x base
    #[arg(long, value_name = "BOUNDS", allow_hyphen_values = true)]
    pub bounds: Option<BoundsInput>,
}

impl SearchArgs {
    /// The model part of the request, with the command's `planner`.
    pub fn model(&self, planner: Option<PlannerName>) -> ModelRequest {
        self.setup.model(self.design.design, self.bounds.clone(), planner)
    }
}
