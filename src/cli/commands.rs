//! Each subcommand's flags, and the request they make ([`crate::request`]): a mapping, no
//! rule (the request's `validate` holds them all).

use std::path::PathBuf;

use clap::{Args, Subcommand};

use super::args::{
    BandPlannerArg, DataArgs, DesignArg, ExactPlannerArg, FiguresArg, ForceArg, SearchArgs,
    SetupArgs,
};
use super::{MethodChoice, method_choice};
use crate::codesign::certify::CertifySettings;
use crate::codesign::methods::Method;
use crate::request::{
    CertifyRequest, CurrentsRequest, DEFAULT_CERTIFY_TOLERANCE, MassRequest, ModelRequest,
    OptimizeRequest, PlanRequest, ReproduceRequest, SensitivityRequest, Shard, SiteRequest,
    StudyPart, SweepRequest, SynthRequest, parse_band,
};
use crate::scenario::PlannerName;
use crate::synth::{GridSize, SiteProfile, SynthSettings};

/// `octcd plan`.
#[derive(Args)]
pub struct PlanArgs {
    /// The data, scenario and smoothing flags.
    #[command(flatten)]
    pub setup: SetupArgs,
    /// `--design`.
    #[command(flatten)]
    pub design: DesignArg,
    /// Planner: exact DP, MPC, the convex relaxation, the soft DP, or the turbine held at one
    /// depth [default: the scenario's, else mpc]
    #[arg(long, value_enum)]
    pub planner: Option<PlannerName>,
    /// The depth --planner hold holds, m [default: the scenario's, else a single-depth
    /// record's one depth]
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub hold_depth: Option<f64>,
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
    /// The request these flags make.
    pub fn request(&self) -> PlanRequest {
        PlanRequest {
            read: self.setup.data.request(),
            model: ModelRequest {
                hold_depth: self.hold_depth,
                ..self.setup.model(self.design.design, None, self.planner)
            },
        }
    }
}

/// `octcd optimize`.
#[derive(Args)]
pub struct OptimizeArgs {
    /// The flags of a search of the box.
    #[command(flatten)]
    pub search: SearchArgs,
    /// `--planner`, an exact one, and `--hold-depth`.
    #[command(flatten)]
    pub planner: ExactPlannerArg,
    /// Outer optimizer, or all of them
    #[arg(long, value_parser = method_choice(), default_value = "all")]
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
    /// The request these flags make.
    pub fn request(&self) -> OptimizeRequest {
        OptimizeRequest {
            read: self.search.setup.data.request(),
            model: self.planner.apply(self.search.model(None)),
            search: self.search.methods.request(),
            method: self.method.0.clone(),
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
    #[arg(long, default_value_t = SensitivityRequest::default().span, allow_hyphen_values = true)]
    pub span: f64,
    /// Points per sweep, 2 to 10001
    #[arg(long, default_value_t = SensitivityRequest::default().points, allow_hyphen_values = true)]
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

impl SensitivityArgs {
    /// The request these flags make.
    pub fn request(&self) -> SensitivityRequest {
        SensitivityRequest {
            read: self.setup.data.request(),
            model: self.planner.apply(self.setup.model(self.design.design, None, None)),
            span: self.span,
            points: self.points,
        }
    }
}

/// `octcd certify`.
#[derive(Args)]
pub struct CertifyArgs {
    /// The flags of a search of the box.
    #[command(flatten)]
    pub search: SearchArgs,
    /// `--planner`, an exact one, and `--hold-depth`.
    #[command(flatten)]
    pub planner: ExactPlannerArg,
    /// Relative tolerance of the certified gap, between 0 and 1
    #[arg(long, default_value_t = DEFAULT_CERTIFY_TOLERANCE, allow_hyphen_values = true)]
    pub tolerance: f64,
    /// Most boxes to bound, 1 to 5000000: the root, then two per split, so an even limit
    /// stops one below it
    #[arg(long, default_value_t = CertifySettings::default().max_boxes, allow_hyphen_values = true)]
    pub max_boxes: usize,
    /// Wall-time limit, s, at most a day
    #[arg(long, default_value_t = CertifySettings::default().time_limit_s, allow_hyphen_values = true)]
    pub time_limit_s: f64,
    /// Methods whose best designs seed the incumbent, e.g. ga,lbfgs [default: none]
    #[arg(long, value_name = "METHODS", value_enum, value_delimiter = ',')]
    pub seed_from: Vec<Method>,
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
    /// The request these flags make.
    pub fn request(&self) -> CertifyRequest {
        CertifyRequest {
            read: self.search.setup.data.request(),
            model: self.planner.apply(self.search.model(None)),
            search: self.search.methods.request(),
            tolerance: self.tolerance,
            max_boxes: self.max_boxes,
            time_limit_s: self.time_limit_s,
            seed_from: self.seed_from.clone(),
        }
    }
}

/// `octcd sweep`. The reading flags that name one column or one CSV's layout (`--site`,
/// `--columns`, `--depth-positive`) are refused by the request (a sweep reads every column of
/// a gridded NetCDF file), and left out of its `--help`.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
#[command(mut_arg("site", |a| a.hide(true)), mut_arg("columns", |a| a.hide(true)))]
#[command(mut_arg("max_site_distance_km", |a| a.hide(true)))]
#[command(mut_arg("depth_positive", |a| a.hide(true)), mut_arg("time_units", |a| a.hide(true)))]
pub struct SweepArgs {
    /// `octcd sweep merge`.
    #[command(subcommand)]
    pub merge: Option<SweepCommand>,
    /// The flags of a search of the box, at every site.
    #[command(flatten)]
    pub search: SearchArgs,
    /// `--planner`, one that moves in the band.
    #[command(flatten)]
    pub planner: BandPlannerArg,
    /// Outer optimizer at every site
    #[arg(long, value_enum, default_value = "lbfgs")]
    pub method: Method,
    /// Also certify every site's optimum by branch and bound
    #[arg(long)]
    pub certify: bool,
    /// Relative tolerance of each site's certificate, between 0 and 1 [default: 0.01]
    #[arg(long, allow_hyphen_values = true)]
    pub certify_tolerance: Option<f64>,
    /// Most boxes each site's certificate bounds, 1 to 5000000 (no time limit: a sweep's
    /// results do not depend on the machine's speed) [default: 20000]
    #[arg(long, allow_hyphen_values = true)]
    pub certify_max_boxes: Option<usize>,
    /// This run's share of the sites, I of N, I counting from 1 (a Slurm array's
    /// --array=1-N task): shard I takes the sites whose index (the `site` column of
    /// sites.csv, counting from 0) is I - 1 modulo N, e.g. 1/2 takes sites 0, 2, 4, ...
    #[arg(long, value_name = "I/N", default_value = "1/1", value_parser = Shard::parse)]
    pub shard: Shard,
    /// The output folder; DIR.sweep-journal.jsonl beside it keeps the finished sites until
    /// the set is written, and a rerun resumes from it
    #[arg(long, value_name = "DIR", default_value = "sweep")]
    pub out: PathBuf,
    /// `--force`.
    #[command(flatten)]
    pub force: ForceArg,
}

impl SweepArgs {
    /// The request these flags make.
    pub fn request(&self) -> SweepRequest {
        SweepRequest {
            read: self.search.setup.data.request(),
            model: self.search.model(self.planner.planner),
            search: self.search.methods.request(),
            method: self.method,
            certify: self.certify,
            certify_tolerance: self.certify_tolerance,
            certify_max_boxes: self.certify_max_boxes,
            shard: self.shard,
        }
    }
}

/// The defaults of a sweep's certificate, as its flags' help says them.
#[cfg(test)]
#[test]
fn the_sweep_certificate_help_says_its_defaults() {
    use crate::request::{SWEEP_CERTIFY_MAX_BOXES, SWEEP_CERTIFY_TOLERANCE};
    use clap::CommandFactory;
    let command = super::Cli::command();
    let sweep = command.find_subcommand("sweep").cloned().unwrap_or_default();
    let help = |id: &str| {
        sweep
            .get_arguments()
            .find(|a| a.get_id() == id)
            .and_then(|a| a.get_help().map(|h| h.to_string()))
            .unwrap_or_default()
    };
    assert!(help("certify_tolerance").contains(&format!("[default: {SWEEP_CERTIFY_TOLERANCE}]")));
    assert!(help("certify_max_boxes").contains(&format!("[default: {SWEEP_CERTIFY_MAX_BOXES}]")));
}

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

/// `octcd reproduce`.
#[derive(Args)]
pub struct ReproduceArgs {
    /// The data, scenario and smoothing flags.
    #[command(flatten)]
    pub setup: SetupArgs,
    /// `--planner`, one that moves in the band.
    #[command(flatten)]
    pub planner: BandPlannerArg,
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
    pub skip: Vec<StudyPart>,
    /// Relative tolerance of every certificate, between 0 and 1 [default: 1e-4 for Case III,
    /// 1e-3 for Case IV]
    #[arg(long, value_name = "F", allow_hyphen_values = true)]
    pub certify_tolerance: Option<f64>,
    /// Wall-time limit of each certificate, s, at most a day [default: none: each ends on its
    /// tolerance or its box budget, so that the results do not depend on the machine]
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub certify_time_limit_s: Option<f64>,
    /// `--force`.
    #[command(flatten)]
    pub force: ForceArg,
}

impl ReproduceArgs {
    /// The request these flags make.
    pub fn request(&self) -> ReproduceRequest {
        ReproduceRequest {
            read: self.setup.data.request(),
            model: self.setup.model(None, None, self.planner.planner),
            seed: self.seed,
            threads: self.threads,
            skip: self.skip.clone(),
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

impl MassArgs {
    /// The request these flags make.
    pub fn request(&self) -> MassRequest {
        MassRequest { scenario: self.scenario.clone(), design: self.design.design }
    }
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
    /// The request these flags make.
    pub fn request(&self) -> CurrentsRequest {
        CurrentsRequest { read: self.data.request(), scenario: self.scenario.clone() }
    }
}

/// `octcd site`.
#[derive(Args)]
pub struct SiteArgs {
    /// The current data and how they are read.
    #[command(flatten)]
    pub data: DataArgs,
    /// Operating depth band z_min:z_max, m, instead of the data's valid levels within the
    /// rotor's fit [default: sized to the data]
    #[arg(long, value_name = "MIN:MAX", value_parser = parse_band, allow_hyphen_values = true)]
    pub band: Option<(f64, f64)>,
    /// Seabed depth at the anchor, m [default: the data's deepest valid level]
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub seabed: Option<f64>,
    /// The scenario file to write (TOML), replaced whole or left as it was
    #[arg(long, value_name = "SCENARIO.toml")]
    pub out: PathBuf,
    /// Print one JSON object instead of the human summary
    #[arg(long)]
    pub json: bool,
}

impl SiteArgs {
    /// The request these flags make.
    pub fn request(&self) -> SiteRequest {
        SiteRequest {
            read: self.data.request(),
            band: self.band,
            seabed: self.seabed,
            out: Some(self.out.clone()),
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
    pub profile: SiteProfile,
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
    #[arg(long, value_name = "ROWSxCOLS")]
    pub grid: Option<GridSize>,
}

impl SynthArgs {
    /// The request these flags make.
    pub fn request(&self) -> SynthRequest {
        SynthRequest {
            days: self.days,
            step_minutes: self.step_minutes,
            seed: self.seed,
            profile: self.profile,
            region: self.region,
            grid: self.grid,
        }
    }
}
