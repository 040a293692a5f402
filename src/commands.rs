//! One function per subcommand of the `octcd` binary, taking validated requests and returning
//! reports: the binary only parses flags, calls one of these and prints (docs/cli.md).
//!
//! ```no_run
//! use octcd::commands::{self, Setup};
//! let inputs = Setup::default().load().unwrap(); // the embedded data, the paper's constants
//! let report = commands::plan(&inputs).unwrap(); // MPC, T = 2, 17 depths
//! println!("{}", report.human());
//! ```

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use crate::cells::{Cells, SpeedGrid};
use crate::codesign::certify::{self, Certificate, CertifySettings};
use crate::codesign::methods::{self, Method, MethodRun, OptimizeSettings};
use crate::codesign::smoothed::{SoftSurrogate, Surrogate, SurrogateKind};
use crate::codesign::{
    Counter, DesignSpace, ExactObjective, ExactPoint, VarSet, sensitivity, sensitivity_designs,
};
use crate::currents::summary::CurrentsSummary;
use crate::currents::{
    self, EMBEDDED_DEFAULT_NAME, Loaded, NetcdfAbout, Provenance, RawRecord, ReadOptions,
};
use crate::error::Error;
use crate::field::CurrentField;
use crate::field::{Band, MAX_GAP_STEPS_LIMIT, Resample, Resampling};
use crate::limits;
use crate::model::{BoundsInput, Constants, Design, DesignBox, DesignInput, MassBreakdown};
use crate::output::{OutputFile, OutputSet};
use crate::plan::{self, Deadline, Planner, PlannerKind};
use crate::relax::{RelaxMode, Relaxation, RelaxedPlanner};
use crate::report::{
    GradientReport, OptimizeReport, PlanContext, PlanReport, RelaxedReport, SensitivityReport,
    SoftReport, SolverReport, Timing,
};
use crate::scenario::{PlannerField, PlannerName, Scenario};
use crate::soft::{SoftPlanner, SoftSettings};
use crate::study::{self, StudyConfig, StudyResults};
use crate::synth::{self, SynthSettings};

/// What every command reads: the data, the scenario, and the flags that override it.
#[derive(Debug, Clone, Default)]
pub struct Setup {
    /// `--currents FILE`; the embedded default record if `None`.
    pub currents: Option<PathBuf>,
    /// How the data are read (`--site`, `--step-minutes`, `--max-gap`, `--qc`, `--columns`,
    /// `--depth-positive`); the band is set from the scenario.
    pub read: ReadOptions,
    /// `--scenario FILE.toml`.
    pub scenario: Option<PathBuf>,
    /// `--design D,PG,NU`.
    pub design: Option<DesignInput>,
    /// `--bounds NAME=LO:HI,...`.
    pub bounds: Option<BoundsInput>,
    /// `--planner`.
    pub planner: Option<PlannerName>,
    /// `--horizon T`.
    pub horizon: Option<usize>,
    /// `--depths N`.
    pub depths: Option<usize>,
    /// The smoothing flags.
    pub smoothing: Smoothing,
}

/// The smoothing flags (each `None` keeps the scenario's value).
#[derive(Debug, Clone, Copy, Default)]
pub struct Smoothing {
    /// `--generator-smoothing-kw`: mu of the relaxation and the soft DP.
    pub generator_smoothing_kw: Option<f64>,
    /// `--fill-smoothing`: tau of the relaxation and the soft DP.
    pub fill_smoothing: Option<f64>,
    /// `--weight-penalty-kw`: lambda of the relaxation.
    pub weight_penalty_kw: Option<f64>,
    /// `--temperature-kw`: gamma of the soft DP.
    pub temperature_kw: Option<f64>,
}

/// What [`Setup::load`] made: the validated scenario with the flags applied, the data and its
/// planning grid.
#[derive(Debug)]
pub struct Inputs {
    /// The scenario, flags applied, validated.
    pub scenario: Scenario,
    /// Where the planner kind came from (a flag, or the scenario's line), for errors.
    planner_source: String,
    /// Where the design came from (`--design`, the scenario or the defaults), for errors.
    design_source: String,
    /// The design to evaluate.
    pub design: Design,
    /// The optimization box: `--bounds` over the scenario's `[bounds]` over the default box.
    pub bounds: DesignBox,
    /// Where the box came from, for errors.
    bounds_source: String,
    /// The current field.
    pub field: CurrentField,
    /// Where it came from, as reports name it.
    pub source: String,
    /// What the reader found (format, variables, conventions, site).
    pub provenance: Provenance,
    /// What resampling onto the planning step did.
    pub resampling: Resampling,
    /// Where it came from, as messages name it (a long path cut, [`crate::input::path`]).
    named: String,
    /// The field on the planning depths.
    pub grid: SpeedGrid,
    /// Seconds spent reading and validating.
    pub load_s: f64,
    /// When [`Setup::load`] started: the start of the command, from which `certify
    /// --time-limit-s` counts.
    pub started: Instant,
}

impl Inputs {
    /// What was done to the data to put them on the planning step, in one line, when anything
    /// was (a record taken as read has nothing to say): the planning commands print it on
    /// stderr, so that filled gaps are never silent.
    pub fn data_note(&self) -> Option<String> {
        let r = &self.resampling;
        if r.as_read && r.trimmed_profiles == 0 {
            return None;
        }
        let dropped = match r.dropped_bins.len() {
            0 => String::new(),
            n => format!(", {n} bins dropped"),
        };
        Some(format!(
            "{}: resampled onto {}-minute steps: {} cells interpolated, {} filled in {} gaps{dropped} \
             (octcd currents shows each bin)",
            self.named,
            crate::input::number(r.planning_step_minutes),
            r.resampled_cells,
            r.filled_cells,
            r.filled_gaps
        ))
    }
}

/// The `--design` flag's design checked against the scenario's base, or the scenario's design.
fn design_of(scenario: &Scenario, flag: Option<DesignInput>) -> Result<Design, Error> {
    match flag {
        Some(input) => {
            let design = input.resolve(&scenario.design());
            check_design(&scenario.constants, &design, "--design")?;
            Ok(design)
        }
        None => Ok(scenario.design()),
    }
}

/// `design` checked against the physical ranges of `constants`, an error naming `source`.
fn check_design(constants: &Constants, design: &Design, source: &str) -> Result<(), Error> {
    constants
        .validate_design(design)
        .map_err(|e| Error::input(source, format_args!("{} {}", e.field, e.reason)))
}

impl Setup {
    /// Reads the scenario (or the paper's defaults), applies and checks the flags, reads the
    /// data and puts it on the planning grid.
    pub fn load(&self) -> Result<Inputs, Error> {
        self.load_with(|band| self.read_currents(Some(band)))
    }

    /// Checks the scenario and every flag but the data's, as [`Setup::load`] does before it
    /// reads: `octcd sweep` checks them once, before it opens its region.
    pub fn check(&self) -> Result<(), Error> {
        self.prepare().map(|_| ())
    }

    /// [`Setup::load`] with the data read by `read`, which is given the scenario's band: the
    /// columns of `octcd sweep`, each read from the region by its grid point.
    pub fn load_with(
        &self,
        read: impl FnOnce(Band) -> Result<(Loaded, String), Error>,
    ) -> Result<Inputs, Error> {
        let command_started = Instant::now();
        let Prepared {
            scenario,
            text,
            design,
            bounds,
            design_source,
            bounds_source,
            planner_source,
        } = self.prepare()?;
        let located = |table: &str, key: &str| located(&text, table, key);
        let started = Instant::now();
        let band = Band {
            min_depth_m: scenario.constants.min_depth_m,
            max_depth_m: scenario.constants.max_depth_m,
        };
        let (loaded, source) = read(band)?;
        let Loaded { field, provenance, resampling } = loaded;
        let depths = scenario.planner.depth_count;
        let cells = field.steps().saturating_mul(depths);
        if cells > limits::MAX_GRID_CELLS {
            return Err(Error::input(
                "--depths",
                format_args!(
                    "{} steps × {depths} depths = {cells} cells, more than the limit of {}",
                    field.steps(),
                    limits::MAX_GRID_CELLS
                ),
            ));
        }
        // `source` is already escaped; messages cut it in the middle as well.
        let named = crate::input::path(&source);
        let window = match scenario.planner.kind {
            PlannerName::Mpc => Some(scenario.planner.horizon_steps),
            _ => None,
        };
        let transitions = limits::planner_transitions(field.steps(), depths, window);
        if transitions > limits::MAX_PLANNER_TRANSITIONS {
            let given = |flag: &str, value: Option<usize>, key: &str, of_scenario: usize| match (
                value, &text,
            ) {
                (Some(v), _) => format!("{flag} {v}"),
                (None, Some(_)) => {
                    format!("{} (planner.{key} = {of_scenario})", located("planner", key))
                }
                (None, None) => format!("{flag} {of_scenario} (the default)"),
            };
            let settings = &scenario.planner;
            return Err(Error::Input(format!(
                "{}, {}: the MPC would make {transitions:.2e} transitions ({} steps × horizon \
                 {} × {depths}² depths), more than the limit of {:.0e} (about 100 s); use a \
                 shorter --horizon, fewer --depths or a shorter record",
                given("--horizon", self.horizon, "horizon_steps", settings.horizon_steps),
                given("--depths", self.depths, "depth_count", depths),
                field.steps(),
                settings.horizon_steps.min(field.steps()),
                limits::MAX_PLANNER_TRANSITIONS as f64,
            )));
        }
        fits_memory(&field, depths, scenario.planner.kind)?;
        let grid = SpeedGrid::new(&field, &scenario.constants, depths)
            .map_err(|e| Error::input(format_args!("{named}, column depth_m"), e))?;
        let load_s = started.elapsed().as_secs_f64();
        Ok(Inputs {
            scenario,
            planner_source,
            design_source,
            design,
            bounds,
            bounds_source,
            field,
            source,
            provenance,
            resampling,
            named,
            grid,
            load_s,
            started: command_started,
        })
    }
}

impl Setup {
    /// Reads the current data as every command does, the band (if any) required of the bins
    /// (docs/model.md §4); returns them with their name as reports show it.
    pub fn read_currents(&self, band: Option<Band>) -> Result<(Loaded, String), Error> {
        let raw = self.read_raw()?;
        let how = Resample { band, ..self.read.resample };
        let loaded = raw.regularize(&how)?;
        Ok((loaded, raw.name))
    }

    /// Reads the current data's profiles as found, not yet on the planning step
    /// ([`Setup::read_currents`] puts them there): the reading flags checked, the file bounded.
    pub fn read_raw(&self) -> Result<RawRecord, Error> {
        let read = &self.read;
        if read.resample.max_gap_steps > MAX_GAP_STEPS_LIMIT {
            return Err(Error::input(
                "--max-gap",
                format_args!(
                    "{} steps, more than the limit of {MAX_GAP_STEPS_LIMIT}: a longer gap is a \
                     different record",
                    read.resample.max_gap_steps
                ),
            ));
        }
        match &self.currents {
            Some(path) => {
                let name = crate::input::escape(&path.display().to_string());
                if limits::address_space_limit().is_some() && !is_netcdf_path(path) {
                    read_fits(path, &crate::input::path(&name))?;
                }
                Ok(RawRecord::read(path, read)?)
            }
            None => {
                let bytes = currents::EMBEDDED_DEFAULT_CSV.as_bytes();
                Ok(RawRecord::from_csv_bytes(EMBEDDED_DEFAULT_NAME, bytes, read)?)
            }
        }
    }
}

/// What [`Setup::prepare`] made of the scenario and the flags.
struct Prepared {
    scenario: Scenario,
    /// The scenario file's name and text, for the locations of its keys.
    text: Option<(String, String)>,
    design: Design,
    bounds: DesignBox,
    design_source: String,
    bounds_source: String,
    planner_source: String,
}

/// Where the scenario sets `table.key`: its file, line and column, or the defaults.
fn located(text: &Option<(String, String)>, table: &str, key: &str) -> String {
    match text {
        Some((file, text)) => match crate::scenario::find_key(text, table, key) {
            Some((line, column)) => format!("{file}, line {line}, column {column}"),
            None => file.clone(),
        },
        None => "the defaults".to_string(),
    }
}

impl Setup {
    /// The scenario with the flags applied and checked, before any data are read.
    fn prepare(&self) -> Result<Prepared, Error> {
        let (mut scenario, text) = match &self.scenario {
            Some(path) => {
                let (scenario, text) = Scenario::from_path_with_text(path)?;
                (scenario, Some((crate::input::path(&path.display().to_string()), text)))
            }
            None => (Scenario::default(), None),
        };
        let located = |table: &str, key: &str| located(&text, table, key);
        let design = design_of(&scenario, self.design)?;
        let mut bounds = scenario.design_box();
        if let Some(flag) = &self.bounds {
            for &(var, lower, upper) in &flag.0 {
                bounds = bounds.with_bounds(var, lower, upper);
            }
            scenario.constants.validate_box(&bounds).map_err(|e| {
                Error::input(
                    "--bounds",
                    format_args!("{} {} {}", e.field, crate::input::number(e.value), e.reason),
                )
            })?;
        }
        let design_source = match (&self.design, &text) {
            (Some(_), _) => "--design".to_string(),
            (None, Some((file, _))) => format!("{file}: [design]"),
            (None, None) => "the base design".to_string(),
        };
        let bounds_source = match (&self.bounds, &text) {
            (Some(_), _) => "--bounds".to_string(),
            (None, Some((file, _))) => format!("{file}: [bounds]"),
            (None, None) => "the default box".to_string(),
        };
        let planner_source = match self.planner {
            Some(kind) => {
                scenario.planner.kind = kind;
                format!("--planner {kind}")
            }
            None => {
                format!("{}: planner.kind = {}", located("planner", "kind"), scenario.planner.kind)
            }
        };
        // The flags go through the scenario's own check of these values
        // (`PlannerSettings::validate`): one rule for both, the error naming where the value
        // came from.
        let settings = &mut scenario.planner;
        settings.horizon_steps = self.horizon.unwrap_or(settings.horizon_steps);
        settings.depth_count = self.depths.unwrap_or(settings.depth_count);
        settings.validate().map_err(|e| {
            let flag = match e.field {
                PlannerField::HorizonSteps => self.horizon.map(|_| "--horizon"),
                PlannerField::DepthCount => self.depths.map(|_| "--depths"),
            };
            match flag {
                Some(flag) => Error::input(flag, e.message),
                None => Error::input(located("planner", e.field.key()), e),
            }
        })?;
        self.smoothing.apply(&mut scenario)?;

        Ok(Prepared {
            scenario,
            text,
            design,
            bounds,
            design_source,
            bounds_source,
            planner_source,
        })
    }
}

fn is_netcdf_path(path: &Path) -> bool {
    use std::io::Read;
    let mut head = [0u8; 8];
    let n = std::fs::File::open(path).and_then(|mut f| f.read(&mut head)).unwrap_or(0);
    currents::is_netcdf_magic(&head[..n])
}

/// `octcd currents`: reads the data as every command does, but without requiring the band of
/// any bin, and reports what was read; returns the field with its steps labelled in RFC 3339
/// UTC (or hours), as `--out` writes it.
pub fn currents(setup: &Setup) -> Result<(CurrentsSummary, CurrentField), Error> {
    let scenario = match &setup.scenario {
        Some(path) => Scenario::from_path_with_text(path)?.0,
        None => Scenario::default(),
    };
    let band = Band {
        min_depth_m: scenario.constants.min_depth_m,
        max_depth_m: scenario.constants.max_depth_m,
    };
    let (loaded, source) = setup.read_currents(None)?;
    let mut field = loaded.field.clone();
    field.time_labels = loaded.resampling.labels(&field);
    Ok((CurrentsSummary::new(source, loaded, band), field))
}

/// Checks that reading the current file at `path` fits the process's address-space limit:
/// its size and its lines, counted through a small buffer, give the estimate
/// ([`limits::read_memory_bytes`]). A file that cannot be read is left to the reader to report.
fn read_fits(path: &Path, name: &str) -> Result<(), Error> {
    use std::io::Read;
    // Only a regular file: a pipe's data would be consumed, a device has no end.
    match std::fs::metadata(path) {
        Ok(meta) if meta.is_file() => {}
        _ => return Ok(()),
    }
    let Ok(mut file) = std::fs::File::open(path) else { return Ok(()) };
    let (mut bytes, mut lines) = (0u64, 0u64);
    let mut buffer = vec![0u8; 1 << 16];
    loop {
        match file.read(&mut buffer) {
            Ok(0) => break,
            Ok(n) => {
                bytes += n as u64;
                lines += buffer[..n].iter().filter(|&&b| b == b'\n').count() as u64;
                // Past the reader's own limit it refuses the file by itself.
                if bytes > crate::currents::MAX_INPUT_BYTES {
                    return Ok(());
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(_) => return Ok(()),
        }
    }
    limits::fits_address_space(limits::read_memory_bytes(bytes, lines + 1))
        .map_err(|m| Error::Failed(format!("{name}: reading {bytes} bytes of {lines} lines {m}")))
}

/// One smoothing flag: its name and the settings it sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SmoothingFlag {
    /// `--generator-smoothing-kw`: mu of the relaxation and the soft DP.
    GeneratorSmoothing,
    /// `--fill-smoothing`: tau of the relaxation and the soft DP.
    FillSmoothing,
    /// `--weight-penalty-kw`: lambda of the relaxation.
    WeightPenalty,
    /// `--temperature-kw`: gamma of the soft DP.
    Temperature,
}

impl SmoothingFlag {
    /// Every flag, in the order they are applied and checked.
    const ALL: [SmoothingFlag; 4] = [
        SmoothingFlag::GeneratorSmoothing,
        SmoothingFlag::FillSmoothing,
        SmoothingFlag::WeightPenalty,
        SmoothingFlag::Temperature,
    ];

    /// The flag as written on the command line.
    fn flag(self) -> &'static str {
        match self {
            SmoothingFlag::GeneratorSmoothing => "--generator-smoothing-kw",
            SmoothingFlag::FillSmoothing => "--fill-smoothing",
            SmoothingFlag::WeightPenalty => "--weight-penalty-kw",
            SmoothingFlag::Temperature => "--temperature-kw",
        }
    }

    /// The value `smoothing` gives this flag, if it was given.
    fn value(self, smoothing: &Smoothing) -> Option<f64> {
        let Smoothing { generator_smoothing_kw, fill_smoothing, weight_penalty_kw, temperature_kw } =
            *smoothing;
        match self {
            SmoothingFlag::GeneratorSmoothing => generator_smoothing_kw,
            SmoothingFlag::FillSmoothing => fill_smoothing,
            SmoothingFlag::WeightPenalty => weight_penalty_kw,
            SmoothingFlag::Temperature => temperature_kw,
        }
    }

    /// Sets the settings this flag stands for to `value`.
    fn set(self, relax: &mut crate::relax::RelaxSettings, soft: &mut SoftSettings, value: f64) {
        match self {
            SmoothingFlag::GeneratorSmoothing => {
                (relax.generator_smoothing_kw, soft.generator_smoothing_kw) = (value, value)
            }
            SmoothingFlag::FillSmoothing => {
                (relax.fill_smoothing, soft.fill_smoothing) = (value, value)
            }
            SmoothingFlag::WeightPenalty => relax.weight_penalty_kw = value,
            SmoothingFlag::Temperature => soft.temperature_kw = value,
        }
    }
}

impl Smoothing {
    /// Sets the scenario's relaxation and soft DP smoothing from the flags, one flag at a
    /// time, each checked once set: the scenario reader validated the scenario's own values,
    /// so a setting that fails after a flag is set was broken by that flag, and the error
    /// names it.
    fn apply(&self, scenario: &mut Scenario) -> Result<(), Error> {
        let (relax, soft) = (&mut scenario.relaxation, &mut scenario.soft);
        for flag in SmoothingFlag::ALL {
            let Some(value) = flag.value(self) else { continue };
            flag.set(relax, soft, value);
            relax.validate().and_then(|()| soft.validate()).map_err(|e| {
                Error::input(
                    flag.flag(),
                    format_args!("{} {}", crate::input::number(e.value), e.reason),
                )
            })?;
        }
        Ok(())
    }
}

impl Inputs {
    /// The exact planner the settings name, or an error naming where `relaxed` or `soft` came
    /// from, for the commands that need an exact one.
    pub fn exact_planner(&self) -> Result<PlannerKind, Error> {
        self.scenario.planner.exact_kind().ok_or_else(|| {
            Error::input(&self.planner_source, "not an exact planner; this command takes dp or mpc")
        })
    }

    /// `design` checked as `--design` is (docs/cli.md, "Validation rules"), an error naming
    /// `source` and the variable if it is refused: the Python package's planner takes a new
    /// design at each call on the same inputs.
    pub fn check_design(&self, design: &Design, source: &str) -> Result<(), Error> {
        check_design(&self.scenario.constants, design, source)
    }

    /// `Ok` if planning these inputs with `planner` (not necessarily the scenario's) fits the
    /// process's address-space limit, as [`Setup::load`] checked for the scenario's planner.
    pub fn fits_memory(&self, planner: PlannerName) -> Result<(), Error> {
        fits_memory(&self.field, self.grid.depth_count(), planner)
    }

    /// The design space of `vars` around this design.
    fn space(&self, vars: VarSet) -> DesignSpace {
        DesignSpace::with_box(self.design, self.bounds, vars)
    }

    /// The design space of a search of the box over `vars`: the design's free variables are
    /// the search's start, and one outside the box is refused rather than dropped (docs/cli.md,
    /// "Validation rules").
    pub fn search_space(&self, vars: &VarSet) -> Result<DesignSpace, Error> {
        let space = self.space(vars.clone());
        for &var in vars.vars() {
            let (x, lo, hi) = (self.design[var], space.lower[var], space.upper[var]);
            if !(lo..=hi).contains(&x) {
                use crate::input::{number, rounded};
                return Err(Error::input(
                    &self.design_source,
                    format_args!(
                        "{} {} is outside the box {}-{} that --vars {} searches and would be \
                         dropped; move it inside, or hold {} by leaving it out of --vars",
                        var.field(),
                        number(x),
                        rounded(lo),
                        rounded(hi),
                        vars,
                        var.name()
                    ),
                ));
            }
        }
        Ok(space)
    }

    /// Refuses data on which `design` (named `label`) generates no power: a sweep's changes in
    /// percent are against its P/m_t, which would be 0 (docs/cli.md, "Validation rules").
    fn powered(
        &self,
        objective: &ExactObjective<'_>,
        design: &Design,
        label: &str,
    ) -> Result<ExactPoint, Error> {
        let point = objective.point(design)?;
        if point.power_to_weight_kw_per_kg > 0.0 {
            return Ok(point);
        }
        Err(Error::input(
            &self.named,
            format_args!(
                "{} ({}) generates {} kW on this data, so a sweep's change in percent has no \
                 base",
                label,
                crate::report::design_numbers(design),
                crate::input::number(point.power_kw)
            ),
        ))
    }
}

/// `octcd plan`: one design, one dataset, one planner.
pub fn plan(inputs: &Inputs) -> Result<PlanReport<'_>, Error> {
    plan_design(inputs, inputs.design)
}

/// [`plan`] of `design` instead of the inputs' own, which the caller has checked
/// ([`Inputs::check_design`]).
pub fn plan_design(inputs: &Inputs, design: Design) -> Result<PlanReport<'_>, Error> {
    let constants = &inputs.scenario.constants;
    let settings = &inputs.scenario.planner;
    let started = Instant::now();
    let cells = Cells::new(&inputs.grid, constants, &design);
    let steps = inputs.grid.steps();
    let (path, horizon, relaxed, soft) = match (settings.kind, settings.exact_kind()) {
        (_, Some(kind)) => {
            let path = kind.planner_until(Deadline::INTERRUPTIBLE).plan(&cells)?;
            (path, kind.horizon(steps), None, None)
        }
        (PlannerName::Soft, None) => {
            let mut planner = SoftPlanner::new(constants.clone(), inputs.scenario.soft.clone())
                .map_err(|e| Error::Input(e.to_string()))?;
            let path = planner.plan(&cells)?;
            let solution =
                planner.last().ok_or_else(|| Error::Failed("no soft solution".into()))?;
            let report = SoftReport {
                soft_kw: solution.value_kw,
                gradient: GradientReport::from(solution.gradient_kw),
                exact_dp_kw: plan::evaluate(&cells, &path).mean_net_power_kw,
                smoothing: planner.settings().into(),
                log_kernel_steps: solution.log_kernel_steps,
            };
            (path, steps, None, Some(report))
        }
        (_, None) => {
            let relax = &inputs.scenario.relaxation;
            let mut planner =
                RelaxedPlanner::new(constants.clone(), design, relax.clone(), RelaxMode::Smoothed);
            let (path, summary) = planner
                .plan_with_summary(&cells)
                .map_err(|e| relax_error(&inputs.planner_source, e))?;
            let solve = |s: &crate::relax::SolveSummary| SolverReport {
                status: s.status.to_string(),
                iterations: s.iterations,
                solve_s: s.solve_s,
                bound: None,
                smoothed: None,
            };
            let report = RelaxedReport {
                bound_kw: summary.bound_kw,
                smoothed_kw: summary.smoothed_kw,
                gradient: GradientReport::from(summary.gradient_kw),
                exact_dp_kw: summary.exact_dp_kw,
                solver: SolverReport {
                    status: summary.status().to_string(),
                    iterations: summary.iterations(),
                    solve_s: summary.solve_s(),
                    bound: Some(Box::new(solve(&summary.bound_solve))),
                    smoothed: Some(Box::new(solve(&summary.smoothed_solve))),
                },
            };
            (path, steps, Some(report), None)
        }
    };
    let summary = plan::evaluate(&cells, &path);
    let context = PlanContext {
        currents: &inputs.source,
        field: &inputs.field,
        design,
        mass: constants.mass(&design),
        planner: settings.kind,
        horizon,
        timing: Timing { load: inputs.load_s, plan: started.elapsed().as_secs_f64() },
    };
    let mut report = PlanReport::new(context, cells, path, &summary);
    report.summary.relaxed = relaxed;
    report.summary.soft = soft;
    Ok(report)
}

/// A relaxation error: bad input when the problem is too large or a setting is out of range,
/// a failure when Clarabel stopped without an answer.
fn relax_error(source: &str, e: crate::relax::RelaxError) -> Error {
    use crate::relax::RelaxError;
    match e {
        RelaxError::Setting(_) | RelaxError::TooLarge { .. } => Error::input(source, e),
        other => Error::Failed(other.to_string()),
    }
}

/// What a long command tells its caller while it runs.
pub enum Progress<'a> {
    /// A method (or another stage) starts; `counter` counts its inner solves.
    Stage {
        /// What runs, e.g. `L-BFGS + polish (soft)`.
        label: String,
        /// Its inner solves so far.
        counter: Counter,
    },
    /// A line of news, e.g. one stage's result.
    Line(String),
    /// The branch and bound's state after a batch.
    Certify(&'a certify::Progress),
    /// A sweep's state after a batch of sites.
    Sweep(&'a crate::sweep::SweepProgress),
}

/// `octcd optimize`'s request.
#[derive(Debug, Clone)]
pub struct OptimizeRequest {
    /// The methods, in order.
    pub methods: Vec<Method>,
    /// The free variables.
    pub vars: VarSet,
    /// The gradient methods' surrogate.
    pub surrogate: SurrogateKind,
    /// Budgets and seed.
    pub settings: OptimizeSettings,
    /// Worker threads (`None`: every core).
    pub threads: Option<usize>,
}

impl OptimizeRequest {
    /// Checks the request against the documented limits.
    pub fn validate(&self) -> Result<(), Error> {
        let s = &self.settings;
        limits::within(s.ga_population, 4, limits::MAX_POPULATION)
            .map_err(|m| Error::input("--population", m))?;
        limits::within(s.ga_generations, 1, limits::MAX_GENERATIONS)
            .map_err(|m| Error::input("--generations", m))?;
        limits::threads(self.threads).map_err(|m| Error::input("--threads", m))?;
        Ok(())
    }
}

/// The bytes a current field holds: its speeds and its time stamps' labels.
/// `Ok` if planning `field` on `depths` depths with `planner` fits the process's address-space
/// limit (docs/cli.md, "Limits"), else the failure (exit 1) saying what it needs.
fn fits_memory(field: &CurrentField, depths: usize, planner: PlannerName) -> Result<(), Error> {
    let cells = field.steps().saturating_mul(depths);
    limits::fits_address_space(limits::plan_memory_bytes(field_bytes(field), cells, planner))
        .map_err(|m| {
            Error::Failed(format!("{} steps × {depths} depths = {cells} cells: {m}", field.steps()))
        })
}

fn field_bytes(field: &CurrentField) -> u64 {
    (field.speed_m_s.len() * 8 + field.steps() * 64) as u64
}

/// Checks that `threads` exact evaluations at once, each with its own cells and DP tables, and
/// a surrogate of `surrogate_bytes_per_cell` fit the process's address-space limit (docs/cli.md,
/// "Limits"): [`Setup::load`] checked one plan.
fn fits_workers(
    inputs: &Inputs,
    threads: usize,
    surrogate_bytes_per_cell: u64,
) -> Result<(), Error> {
    let cells = inputs.grid.steps() * inputs.grid.depth_count();
    let per_cell = limits::PLAN_BYTES_PER_CELL * threads as u64 + surrogate_bytes_per_cell;
    let bytes = field_bytes(&inputs.field).saturating_add(per_cell.saturating_mul(cells as u64));
    limits::fits_address_space(bytes).map_err(|m| {
        Error::Failed(format!("{threads} threads (--threads) on {cells} cells each: {m}"))
    })
}

/// The surrogate's memory per cell, bytes ([`limits`]).
fn surrogate_bytes_per_cell(kind: SurrogateKind) -> u64 {
    match kind {
        SurrogateKind::Soft => limits::SOFT_BYTES_PER_CELL,
        SurrogateKind::Qp => limits::RELAXED_BYTES_PER_CELL,
    }
}

/// A thread pool of `threads` workers (or every core).
fn pool(threads: Option<usize>) -> Result<(rayon::ThreadPool, usize), Error> {
    let threads = limits::threads(threads).map_err(|m| Error::input("--threads", m))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Failed(format!("cannot start {threads} threads: {e}")))?;
    Ok((pool, threads))
}

/// The surrogate of `kind` on the inputs' grid.
pub(crate) fn surrogate<'a>(
    inputs: &'a Inputs,
    kind: SurrogateKind,
) -> Result<Mutex<Box<dyn Surrogate + 'a>>, Error> {
    let (grid, constants) = (&inputs.grid, &inputs.scenario.constants);
    let boxed: Box<dyn Surrogate + 'a> = match kind {
        SurrogateKind::Soft => Box::new(
            SoftSurrogate::new(grid, constants, inputs.scenario.soft.clone())
                .map_err(|e| Error::Input(e.to_string()))?,
        ),
        SurrogateKind::Qp => Box::new(
            Relaxation::new(grid, constants, &inputs.scenario.relaxation)
                .map_err(|e| relax_error("--surrogate qp", e))?,
        ),
    };
    Ok(Mutex::new(boxed))
}

/// `octcd optimize`: the methods one after another on the same box.
pub fn optimize(
    inputs: &Inputs,
    request: &OptimizeRequest,
    progress: &mut (dyn FnMut(Progress<'_>) + Send),
) -> Result<OptimizeReport, Error> {
    optimize_until(inputs, request, Deadline::INTERRUPTIBLE, progress)
}

/// [`optimize`] that stops at `deadline` (the seeding of `certify`): the method running then is
/// cut short and keeps the best design it evaluated exactly ([`methods::run`]); one that had
/// evaluated none, and the methods after it, are left out, each said in a progress line.
fn optimize_until(
    inputs: &Inputs,
    request: &OptimizeRequest,
    deadline: Deadline,
    progress: &mut (dyn FnMut(Progress<'_>) + Send),
) -> Result<OptimizeReport, Error> {
    request.validate()?;
    let planner = inputs.exact_planner()?;
    let (pool, threads) = pool(request.threads)?;
    let smoothed = request.methods.iter().any(|m| m.is_smoothed());
    let surrogate_bytes = if smoothed { surrogate_bytes_per_cell(request.surrogate) } else { 0 };
    fits_workers(inputs, threads, surrogate_bytes)?;
    let space = inputs.search_space(&request.vars)?;
    let surrogate = match smoothed {
        true => Some(surrogate(inputs, request.surrogate)?),
        false => None,
    };
    let mut runs = Vec::new();
    for &method in &request.methods {
        let objective =
            ExactObjective::new(&inputs.grid, &inputs.scenario.constants, &space, planner)
                .with_deadline(deadline);
        let kind = method.is_smoothed().then_some(request.surrogate);
        let label = methods::label(method, kind);
        if deadline.passed() {
            progress(Progress::Line(format!("{label}: not run, the time limit has passed")));
            continue;
        }
        progress(Progress::Stage { label: label.clone(), counter: objective.counter.clone() });
        let surrogate = surrogate.as_ref().map(|s| s as &Mutex<dyn Surrogate + '_>);
        match pool.install(|| methods::run(method, &objective, surrogate, &request.settings)) {
            Ok(run) => {
                if deadline.passed() {
                    progress(Progress::Line(format!(
                        "{label}: cut short by the time limit, with its best design so far"
                    )));
                }
                runs.push(run);
            }
            Err(_) if deadline.passed() => progress(Progress::Line(format!(
                "{label}: cut short by the time limit before it evaluated a design exactly"
            ))),
            Err(e) => return Err(Error::Failed(format!("{label}: {e}"))),
        }
    }
    Ok(OptimizeReport {
        currents: inputs.source.clone(),
        planner: planner.name(),
        horizon: planner.horizon(inputs.grid.steps()),
        depths: inputs.grid.depth_count(),
        record_h: inputs.grid.steps() as f64 * inputs.grid.dt_h,
        seed: request.settings.seed,
        threads,
        runs,
    })
}

/// `octcd sensitivity`: each variable over ±`span` of its base in `points` steps.
pub fn sensitivity_sweep(
    inputs: &Inputs,
    span: f64,
    points: usize,
) -> Result<SensitivityReport, Error> {
    let planner = inputs.exact_planner()?;
    if !(span.is_finite() && span > 0.0 && span < 1.0) {
        return Err(Error::input(
            "--span",
            format_args!(
                "{} must be between 0 and 1 (a fraction of base)",
                crate::input::number(span)
            ),
        ));
    }
    limits::within(points, 2, limits::MAX_SENSITIVITY_POINTS)
        .map_err(|m| Error::input("--points", m))?;
    // Every design the sweep evaluates lies within the design range.
    let constants = &inputs.scenario.constants;
    for (var, change, design) in sensitivity_designs(&inputs.design, span, points) {
        if let Err(e) = constants.validate_design(&design) {
            return Err(Error::input(
                format_args!("--span {}", crate::input::number(span)),
                format_args!(
                    "the sweep of {} around {} reaches {} {} at {:+}%, which {}; narrow --span \
                     or move the design",
                    var.name(),
                    inputs.design_source,
                    e.field,
                    crate::input::rounded(e.value),
                    crate::input::rounded(100.0 * change),
                    e.reason
                ),
            ));
        }
    }
    let space = inputs.space(VarSet::all());
    let objective = ExactObjective::new(&inputs.grid, constants, &space, planner)
        .with_deadline(Deadline::INTERRUPTIBLE);
    inputs.powered(&objective, &inputs.design, &inputs.design_source)?;
    Ok(SensitivityReport {
        currents: inputs.source.clone(),
        planner: planner.name(),
        horizon: planner.horizon(inputs.grid.steps()),
        depths: inputs.grid.depth_count(),
        span,
        centre: inputs.design,
        centre_is_base: inputs.design == inputs.scenario.constants.base_design(),
        points: sensitivity(&objective, span, points)?,
    })
}

/// `octcd certify`'s request.
#[derive(Debug, Clone)]
pub struct CertifyRequest {
    /// The free variables.
    pub vars: VarSet,
    /// Tolerance and limits of the search.
    pub settings: CertifySettings,
    /// Methods whose best designs seed the incumbent (`--seed-from`).
    pub seed_from: Vec<Method>,
    /// The seeding methods' surrogate.
    pub surrogate: SurrogateKind,
    /// Budgets and seed of the seeding methods.
    pub optimize: OptimizeSettings,
    /// Worker threads (`None`: every core).
    pub threads: Option<usize>,
}

/// What `octcd certify` reports: the certificate and the seeding runs.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CertifyReport {
    /// Where the current data came from.
    pub currents: String,
    /// The certificate (docs/cli.md fields at the top level).
    #[serde(flatten)]
    pub certificate: Certificate,
    /// The methods that seeded the incumbent, each verified exactly.
    pub seeds: Vec<MethodRun>,
    /// The box searched (`--bounds`, the scenario's `[bounds]`, else 0.1-1.1 x base); the
    /// held variables sit at the design's values.
    pub bounds: DesignBox,
}

impl CertifyReport {
    /// A short summary: the bound, the best design, the gap, where the bound holds.
    pub fn human(&self) -> String {
        let c = &self.certificate;
        let d = &c.best.design;
        let mut s = format!(
            "certify {} over {} on {} ({})\n",
            c.vars,
            crate::report::box_human(&self.bounds, &c.vars),
            self.currents,
            c.objective
        );
        for r in &self.seeds {
            s += &format!(
                "seed       {}: {:.6e} kW/kg\n",
                r.label(),
                r.best.power_to_weight_kw_per_kg
            );
        }
        s += &format!(
            "bound      no design in the box has P/m_t above {:.6e} kW/kg ({:.4} W/kg)\n",
            c.upper_bound_kw_per_kg,
            1000.0 * c.upper_bound_kw_per_kg
        );
        let m = c.best.metrics();
        s += &format!(
            "best       {}: P {:.2} kW, P/m_t {:.6e} kW/kg ({:.4} W/kg), {}\n",
            crate::report::design_human(d),
            c.best.power_kw,
            c.best.power_to_weight_kw_per_kg,
            m.power_to_weight_w_per_kg,
            m.human()
        );
        s += &format!(
            "gap        {:.4}% ({}; tolerance {}%)\n",
            100.0 * c.gap,
            if c.converged {
                "converged".to_string()
            } else {
                format!("stopped by {}", c.stopped_by)
            },
            100.0 * c.tolerance
        );
        if c.objective != PlannerKind::Dp && c.slew_limit_may_bind {
            s += &format!(
                "holds      for the MPC objective wherever its path uses no slew override; the best design's path uses {}\n",
                c.best_slew_overrides
            );
        }
        let limit = match c.stopped_by {
            // An even limit cannot be reached: the root, then two boxes per split.
            certify::StopReason::BoxLimit if c.boxes < c.max_boxes => format!(
                " (the limit {} allows {}: the root, then two per split)",
                c.max_boxes, c.boxes
            ),
            _ => String::new(),
        };
        s += &format!(
            "search     {} boxes{limit}, {} exact evaluations, {:.2} s\n",
            c.boxes, c.inner_evaluations, c.wall_s
        );
        s
    }
}

/// `octcd certify`: branch and bound over the box (docs/model.md §8.1).
pub fn certify(
    inputs: &Inputs,
    request: &CertifyRequest,
    progress: &mut (dyn FnMut(Progress<'_>) + Send),
) -> Result<CertifyReport, Error> {
    let planner = inputs.exact_planner()?;
    let s = &request.settings;
    limits::within(s.max_boxes, 1, limits::MAX_CERTIFY_BOXES)
        .map_err(|m| Error::input("--max-boxes", m))?;
    check_time_limit("--time-limit-s", s.time_limit_s)?;
    check_tolerance("--tolerance", s.tolerance)?;
    let space = inputs.search_space(&request.vars)?;
    // The time limit counts from the command's start: reading, seeding and the search. Seeding
    // cut short by it keeps each method's best exact design so far; the branch and bound then
    // bounds the root box, takes those designs as its incumbent and stops by the time limit.
    let settings = CertifySettings { started: Some(inputs.started), ..*s };
    let deadline = Deadline::after(inputs.started, s.time_limit_s);
    let seeds = if request.seed_from.is_empty() {
        Vec::new()
    } else {
        let seeding = OptimizeRequest {
            methods: request.seed_from.clone(),
            vars: request.vars.clone(),
            surrogate: request.surrogate,
            settings: request.optimize,
            threads: request.threads,
        };
        optimize_until(inputs, &seeding, deadline, progress)?.runs
    };
    let (pool, threads) = pool(request.threads)?;
    fits_workers(inputs, threads, 0)?;
    // The seeds' best points were evaluated exactly by this planner on this grid.
    let verified: Vec<ExactPoint> = seeds.iter().map(|r| r.best).collect();
    let counter = Counter::default();
    progress(Progress::Stage { label: "branch and bound".into(), counter: counter.clone() });
    let certificate = pool
        .install(|| {
            certify::CertifyProblem::new(&inputs.grid, &inputs.scenario.constants, &space, planner)?
                .with_counter(counter)
                .search(&[], &verified, &settings, &mut |p| progress(Progress::Certify(p)))
        })
        .map_err(|e| match e {
            certify::CertifyError::Setting(_) | certify::CertifyError::SeedOutsideBox { .. } => {
                Error::Input(e.to_string())
            }
            other => Error::Failed(other.to_string()),
        })?;
    Ok(CertifyReport {
        currents: inputs.source.clone(),
        certificate,
        seeds,
        bounds: space.bounds(),
    })
}

/// `octcd reproduce`'s request.
#[derive(Debug, Clone, Default)]
pub struct ReproduceRequest {
    /// Seed of every method.
    pub seed: u64,
    /// Worker threads (`None`: every core).
    pub threads: Option<usize>,
    /// Leave out L-BFGS + polish on the QP relaxation (`--skip qp`).
    pub skip_qp: bool,
    /// Leave out every certificate (`--skip certificate`).
    pub skip_certificate: bool,
    /// Every certificate's tolerance, over the cases' own (`--certify-tolerance`).
    pub certify_tolerance: Option<f64>,
    /// Every certificate's time limit, s, over the cases' own (`--certify-time-limit-s`).
    pub certify_time_limit_s: Option<f64>,
}

impl ReproduceRequest {
    /// Checks the certificate flags against the documented limits (`--threads` is checked
    /// where the pool is made); a certificate flag with `--skip certificate` would be ignored,
    /// and is refused.
    pub fn validate(&self) -> Result<(), Error> {
        if let Some(t) = self.certify_tolerance {
            check_tolerance("--certify-tolerance", t)?;
        }
        if let Some(t) = self.certify_time_limit_s {
            check_time_limit("--certify-time-limit-s", t)?;
        }
        if self.skip_certificate {
            for (given, flag) in [
                (self.certify_tolerance.is_some(), "--certify-tolerance"),
                (self.certify_time_limit_s.is_some(), "--certify-time-limit-s"),
            ] {
                if given {
                    return Err(Error::input(flag, "--skip certificate runs no certificate"));
                }
            }
        }
        Ok(())
    }
}

/// A certificate's relative tolerance: strictly between 0 and 1.
fn check_tolerance(flag: &str, tolerance: f64) -> Result<(), Error> {
    match tolerance.is_finite() && tolerance > 0.0 && tolerance < 1.0 {
        true => Ok(()),
        false => Err(Error::input(
            flag,
            format_args!("{} must be between 0 and 1 (relative)", crate::input::number(tolerance)),
        )),
    }
}

/// A certificate's time limit, s: in (0, a day].
fn check_time_limit(flag: &str, seconds: f64) -> Result<(), Error> {
    match seconds > 0.0 && seconds <= limits::MAX_CERTIFY_TIME_S {
        true => Ok(()),
        false => Err(Error::input(
            flag,
            format_args!(
                "{} is outside (0, {}]",
                crate::input::number(seconds),
                limits::MAX_CERTIFY_TIME_S
            ),
        )),
    }
}

/// The relative gap `reproduce` certifies Case III to (`certify`'s default is 1e-3).
pub const REPRODUCE_CERTIFY_TOLERANCE: f64 = 1e-4;

/// `octcd reproduce`: the whole study into `out`, which ends up either the complete new set of
/// tables and figures or, on any error, untouched (docs/cli.md, "Output files"). Returns the
/// results and the set's note, if it moved something of the user's aside.
pub fn reproduce(
    inputs: &Inputs,
    request: &ReproduceRequest,
    out: OutputSet,
    progress: &mut (dyn FnMut(Progress<'_>) + Send),
) -> Result<(StudyResults, Option<String>), Error> {
    request.validate()?;
    let planner = inputs.exact_planner()?;
    // The study is the paper's, on the paper's box: a box of the scenario's would be ignored.
    if inputs.bounds != inputs.scenario.constants.design_box() {
        return Err(Error::input(
            &inputs.bounds_source,
            "reproduce runs the paper's box, 0.1-1.1 x base; a [bounds] table applies to \
             optimize and certify",
        ));
    }
    let (pool, threads) = pool(request.threads)?;
    // The study runs both surrogates, one after the other.
    let surrogates = surrogate_bytes_per_cell(SurrogateKind::Soft)
        .max(surrogate_bytes_per_cell(SurrogateKind::Qp));
    fits_workers(inputs, threads, surrogates)?;
    // The study's sweep is around the base design (Case I): checked before any of the work.
    let constants = &inputs.scenario.constants;
    let space = DesignSpace::new(constants, VarSet::all());
    let objective = ExactObjective::new(&inputs.grid, constants, &space, planner);
    inputs.powered(&objective, &constants.base_design(), "the base design")?;
    progress(Progress::Line(format!(
        "octcd reproduce: {} ({} steps), exact planner {planner}",
        inputs.source,
        inputs.grid.steps()
    )));
    let config = StudyConfig {
        planner,
        relaxation: inputs.scenario.relaxation.clone(),
        soft: inputs.scenario.soft.clone(),
        optimize: OptimizeSettings { seed: request.seed, ..OptimizeSettings::default() },
        sensitivity_span: 0.1,
        sensitivity_points: 21,
        compared: study::COMPARED
            .into_iter()
            .filter(|&(_, surrogate)| !(request.skip_qp && surrogate == SurrogateKind::Qp))
            .collect(),
        // A 0.01% certificate, ten times finer than `certify`'s default: seeded with the
        // methods' designs it stays cheap (summary.md reports its boxes and time).
        certify: (!request.skip_certificate).then(|| CertifySettings {
            tolerance: REPRODUCE_CERTIFY_TOLERANCE,
            ..CertifySettings::default()
        }),
        certify_override: study::CaseCertificate {
            tolerance: request.certify_tolerance,
            time_limit_s: request.certify_time_limit_s,
        },
    };
    let results = pool
        .install(|| {
            study::run_study(&inputs.source, &inputs.grid, constants, &config, |line| {
                progress(Progress::Line(format!("  {line}")))
            })
        })
        .map_err(|e| Error::Failed(e.to_string()))?;
    study::write_outputs(out.dir(), &inputs.field, &inputs.grid, constants, planner, &results)
        .map_err(|e| match e {
            study::StudyError::Io { path, message } => {
                Error::Io { what: path, source: std::io::Error::other(message) }
            }
            other => Error::Failed(other.to_string()),
        })?;
    let note = out.commit()?;
    Ok((results, note))
}

/// `octcd mass`: the mass breakdown of the setup's design (no data read).
pub fn mass(setup: &Setup) -> Result<(Design, MassBreakdown), Error> {
    let scenario = match &setup.scenario {
        Some(path) => Scenario::from_path(path)?,
        None => Scenario::default(),
    };
    let design = design_of(&scenario, setup.design)?;
    Ok((design, scenario.constants.mass(&design)))
}

/// How `octcd synth` writes its record, chosen by the name of `--out`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SynthFormat {
    /// Long CSV, speeds to 0.1 mm/s, streamed ([`CurrentField::write_csv`]).
    Csv,
    /// CF-1.8 NetCDF, speeds exact, encoded whole first ([`CurrentField::write_netcdf`]).
    Netcdf,
}

impl SynthFormat {
    /// NetCDF if `path` ends in `.nc` (any case), else long CSV: a device such as `/dev/null`
    /// gets CSV.
    pub fn for_path(path: &Path) -> SynthFormat {
        match path.extension().is_some_and(|e| e.eq_ignore_ascii_case("nc")) {
            true => SynthFormat::Netcdf,
            false => SynthFormat::Csv,
        }
    }
}

/// The `source` attribute of a synthetic file: the generator and its settings, then `more`.
fn synth_source(settings: &SynthSettings, more: &str) -> String {
    format!(
        "synthetic Florida Current, octcd {} synth: seed {}, {} days of {}-minute steps, \
         profile {}{more}",
        env!("CARGO_PKG_VERSION"),
        settings.seed,
        crate::input::number(settings.days),
        crate::input::number(settings.step_minutes),
        settings.profile.name()
    )
}

/// `octcd synth --region`: a synthetic region around the site (docs/model.md §10) written to
/// `out` as CF-1.8 NetCDF. `source` names the generator, its settings and the grid; `history`
/// is the command line.
pub fn synth_region(
    settings: &SynthSettings,
    grid: synth::GridSize,
    history: &str,
    mut out: OutputFile,
) -> Result<(), Error> {
    let input = |e: synth::SynthError| Error::Input(e.to_string());
    let (_, cells) = synth::region_cells(settings, grid).map_err(input)?;
    // The packed speeds, the encoder's copies and the encoded file: about 10 bytes a cell
    // (measured, docs/cli.md `synth --region`).
    crate::limits::fits_address_space(cells.saturating_mul(2 * 5))
        .map_err(|m| Error::Failed(format!("--grid {grid}: the region {m}")))?;
    let region = synth::generate_region(settings, grid).map_err(input)?;
    let spacing = crate::input::number(synth::GRID_SPACING_DEG);
    let about = NetcdfAbout {
        source: synth_source(
            settings,
            &format!(", region of {grid} nodes {spacing}° apart centred on the site"),
        ),
        site: None,
        history: history.to_string(),
    };
    out.write_with(|w| region.write_netcdf(w, &about))?;
    out.commit()
}

/// `octcd synth`: a synthetic Florida Current written to `out` as `format`. A NetCDF file
/// names the generator and its settings in `source`, `history` (the command line) in
/// `history`, and the site of docs/model.md §10 in `lat` and `lon`.
pub fn synth(
    settings: &SynthSettings,
    format: SynthFormat,
    history: &str,
    mut out: OutputFile,
) -> Result<CurrentField, Error> {
    let field = synth::generate(settings).map_err(|e| Error::Input(e.to_string()))?;
    match format {
        SynthFormat::Csv => out.write_with(|mut w| field.write_csv(&mut w))?,
        SynthFormat::Netcdf => {
            let about = NetcdfAbout {
                source: synth_source(settings, ""),
                site: Some((settings.profile.parameters().latitude_deg, synth::LONGITUDE_DEG)),
                history: history.to_string(),
            };
            out.write_with(|w| field.write_netcdf(w, &about))?
        }
    }
    out.commit()?;
    Ok(field)
}

/// What `octcd sweep` and `octcd sweep merge` did: the set written and its description.
#[derive(Debug, Clone)]
pub struct SweepReport {
    /// `--out` as the user wrote it.
    pub out: String,
    /// The set's description (`sweep.json`).
    pub info: crate::sweep::SweepInfo,
    /// The best site, if any was co-designed: its place and P/m_t, W/kg.
    pub best: Option<(String, f64)>,
    /// A note for the user when something of theirs was moved aside (`--force`).
    pub note: Option<String>,
}

impl SweepReport {
    /// The human summary: the counts, the best site and where the set is.
    pub fn human(&self) -> String {
        let info = &self.info;
        let counts: Vec<String> = crate::sweep::SiteStatus::ALL
            .iter()
            .map(|s| format!("{} {}", info.counts.get(s.word()).copied().unwrap_or(0), s.label()))
            .collect();
        let mut s = format!(
            "sweep: {} sites of {} × {} (shard {}): {}\n",
            info.sites,
            info.lats_deg.len(),
            info.lons_deg.len(),
            info.identity.shard,
            counts.join(", ")
        );
        if let Some((place, w_per_kg)) = &self.best {
            s += &format!("best site: {place}, P/m_t {w_per_kg:.4} W/kg\n");
        }
        s += &format!(
            "wrote {0}/sites.csv, {0}/sweep.nc, {0}/summary.md and the maps {0}/map_*.png",
            self.out
        );
        s
    }
}

/// Checks a sweep's flags before its region is opened, so that an error names the bad flag:
/// the scenario and the planning flags (as each site would), the reading flags and the
/// certificate's.
pub fn check_sweep(request: &crate::sweep::SweepRequest) -> Result<(), Error> {
    if request.setup.read.site.is_some() {
        return Err(Error::input(
            "--site",
            "sweep visits every water column of the region; leave --site out (plan --site reads one)",
        ));
    }
    limits::threads(request.threads).map_err(|m| Error::input("--threads", m))?;
    if let Some(c) = &request.certify {
        check_tolerance("--certify-tolerance", c.tolerance)?;
        limits::within(c.max_boxes, 1, limits::MAX_CERTIFY_BOXES)
            .map_err(|m| Error::input("--certify-max-boxes", m))?;
    }
    request.setup.read.resample.check_step().map_err(|e| Error::Input(e.to_string()))?;
    request.setup.check()
}

/// `octcd sweep`: every water column of the region `request.currents` co-designed into the
/// output set at `out` (docs/cli.md "sweep"), resuming from the journal beside it, or from a
/// finished set of the same sweep already there.
pub fn sweep(
    request: &crate::sweep::SweepRequest,
    out: &Path,
    set_request: crate::output::SetRequest,
    progress: &mut (dyn FnMut(Progress<'_>) + Send),
) -> Result<SweepReport, Error> {
    use crate::sweep::{self, DataIdentity, Journal, SweepIdentity};
    let started = Instant::now();
    check_sweep(request)?;
    let (pool, threads) = pool(request.threads)?;
    let region = currents::region::Region::open(&request.currents)?;
    let (lats, lons) = (region.lats_deg.len(), region.lons_deg.len());
    if lats.saturating_mul(lons) > sweep::MAX_REGION_SITES {
        return Err(Error::Input(format!(
            "{}: {lats} × {lons} water columns, more than the limit of {} of one sweep; cut the \
             region into parts, each its own sweep",
            crate::input::path(&request.source),
            sweep::MAX_REGION_SITES
        )));
    }
    let data = DataIdentity::of_file(
        &request.currents,
        &request.source,
        &region.velocity,
        (region.lats_deg.len(), region.lons_deg.len()),
    )?;
    let identity = SweepIdentity {
        octcd_version: env!("CARGO_PKG_VERSION").to_string(),
        data,
        settings: sweep_settings(request)?,
        shard: request.shard,
    };
    let flag = crate::input::path(&out.display().to_string());
    // A finished set of this sweep is resumed from; another sweep's is refused.
    let mut finished = sweep::Finished::new();
    if out.join(sweep::set::INFO).exists() {
        let (theirs, records) = sweep::read_set(out, &flag)?;
        let differences = identity.differences(&theirs.identity, true);
        if !differences.is_empty() {
            return Err(Error::Input(format!(
                "--out {flag}: the output of another sweep ({}); choose another folder, or \
                 remove it",
                differences.join("; ")
            )));
        }
        finished.extend(records.into_iter().map(|r| (r.site, r)));
    }
    let set = OutputSet::prepare(out, set_request)?;
    let (mut journal, journaled) = Journal::open(&sweep::journal_path(out), &identity)?;
    finished.extend(journaled);
    let resumed = finished.len();
    progress(Progress::Line(format!(
        "sweep: {} of {} × {} water columns (shard {}), {} threads; finished sites go to {}{}",
        sweep::planned_sites(&region, request.shard).len(),
        region.lats_deg.len(),
        region.lons_deg.len(),
        request.shard,
        threads,
        journal.shown(),
        match resumed {
            0 => String::new(),
            n => format!(", which holds {n} already"),
        }
    )));
    let records = sweep::run(request, &region, &mut journal, finished, &pool, &mut |p| {
        progress(Progress::Sweep(p))
    })?;
    let planned = records.iter().filter(|r| !r.status.is_skipped()).count();
    if planned == 0 && request.shard == sweep::Shard::WHOLE {
        let counts: Vec<String> = sweep::SiteStatus::ALL
            .iter()
            .filter(|s| s.is_skipped())
            .map(|s| format!("{} {}", records.iter().filter(|r| r.status == *s).count(), s.label()))
            .collect();
        let _ = journal.remove();
        return Err(Error::Input(format!(
            "{}: no water column is usable for the band {}–{} m ({}); the first says: {}",
            crate::input::path(&request.source),
            crate::input::number(band_of(request)?.0),
            crate::input::number(band_of(request)?.1),
            counts.join(", "),
            records.first().map_or("", |r| r.reason.as_str())
        )));
    }
    let info = sweep::SweepInfo {
        identity,
        vars: request.vars.label(),
        lats_deg: region.lats_deg.clone(),
        lons_deg: region.lons_deg.clone(),
        shards: vec![request.shard],
        sites: records.len(),
        counts: sweep::counts(&records),
        wall_s: started.elapsed().as_secs_f64(),
        threads,
        resumed_sites: resumed,
    };
    sweep::write_set(&set, &info, &records)?;
    let note = set.commit()?;
    journal.remove()?;
    Ok(SweepReport { out: flag, best: sweep::best(&records), info, note })
}

/// The band of the scenario `request` plans with, m.
fn band_of(request: &crate::sweep::SweepRequest) -> Result<(f64, f64), Error> {
    let scenario = match &request.setup.scenario {
        Some(path) => Scenario::from_path_with_text(path)?.0,
        None => Scenario::default(),
    };
    Ok((scenario.constants.min_depth_m, scenario.constants.max_depth_m))
}

/// The settings that shape a site's result, by the flag (or file) that gives each: the
/// identity's `settings` ([`crate::sweep::SweepIdentity`]).
fn sweep_settings(
    request: &crate::sweep::SweepRequest,
) -> Result<std::collections::BTreeMap<String, String>, Error> {
    let setup = &request.setup;
    // A flag's value as given, or "default" (the scenario's, else the paper's).
    fn given<T: std::fmt::Debug>(value: &Option<T>) -> String {
        value.as_ref().map_or_else(|| "default".to_string(), |v| format!("{v:?}"))
    }
    let scenario = match &setup.scenario {
        Some(path) => {
            let name = crate::input::path(&path.display().to_string());
            let bytes = std::fs::read(path).map_err(|e| Error::io(&name, e))?;
            format!("{} bytes, CRC-32 {:08x}", bytes.len(), crc32fast::hash(&bytes))
        }
        None => "the paper's defaults".to_string(),
    };
    let method = match request.method.is_smoothed() {
        true => methods::label(request.method, Some(request.surrogate)),
        false => methods::label(request.method, None),
    };
    let certify = match &request.certify {
        Some(c) => format!("tolerance {}, at most {} boxes", c.tolerance, c.max_boxes),
        None => "off".to_string(),
    };
    let o = &request.settings;
    let budgets = match request.method {
        Method::Ga => format!("population {}, {} generations", o.ga_population, o.ga_generations),
        Method::Pso => format!("{} particles, {} iterations", o.pso_particles, o.pso_iterations),
        Method::NelderMead | Method::Lbfgs | Method::Bfgs => format!(
            "{} iterations (L-BFGS {}, BFGS {}, Nelder-Mead {}); polish {} iterations, step {}, \
             tolerance {} W/kg",
            request.method.name(),
            o.lbfgs_iterations,
            o.bfgs_iterations,
            o.nelder_mead_iterations,
            o.polish_iterations,
            o.polish_step,
            o.polish_tolerance
        ),
    };
    let read = &setup.read;
    let smoothing = &setup.smoothing;
    Ok([
        ("--scenario", scenario),
        ("--vars", request.vars.label()),
        ("--method", method),
        ("--seed", o.seed.to_string()),
        ("optimizer budgets", budgets),
        ("--certify", certify),
        ("--design", given(&setup.design)),
        ("--bounds", given(&setup.bounds)),
        ("--planner", given(&setup.planner)),
        ("--horizon", given(&setup.horizon)),
        ("--depths", given(&setup.depths)),
        ("--generator-smoothing-kw", given(&smoothing.generator_smoothing_kw)),
        ("--fill-smoothing", given(&smoothing.fill_smoothing)),
        ("--weight-penalty-kw", given(&smoothing.weight_penalty_kw)),
        ("--temperature-kw", given(&smoothing.temperature_kw)),
        ("--step-minutes", given(&read.resample.step_minutes)),
        ("--max-gap", read.resample.max_gap_steps.to_string()),
        ("--qc", given(&read.qc)),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect())
}

/// `octcd sweep merge`: the output sets of one sweep's shards joined into one set at `out`
/// (docs/cli.md "sweep"). Sets of other sweeps (data, settings or version), a set given twice
/// and missing shards are refused, naming the difference.
pub fn sweep_merge(
    dirs: &[PathBuf],
    out: &Path,
    set_request: crate::output::SetRequest,
) -> Result<SweepReport, Error> {
    use crate::sweep::{self, Shard};
    let out_flag = crate::input::path(&out.display().to_string());
    let canonical_out = std::fs::canonicalize(out).ok();
    let mut sets = Vec::new();
    let mut seen: Vec<(PathBuf, String)> = Vec::new();
    for dir in dirs {
        let shown = crate::input::path(&dir.display().to_string());
        if !dir.is_dir() {
            let what = if dir.exists() { "not a folder" } else { "no such folder" };
            return Err(Error::Input(format!(
                "sweep merge: {shown}: {what}; name the shards' output folders"
            )));
        }
        let canonical = std::fs::canonicalize(dir).map_err(|e| Error::io(&shown, e))?;
        if let Some((_, first)) = seen.iter().find(|(c, _)| *c == canonical) {
            return Err(Error::Input(format!(
                "sweep merge: {shown} and {first} are the same set; a set is merged once"
            )));
        }
        if canonical_out.as_ref() == Some(&canonical) {
            return Err(Error::input(
                format_args!("--out {out_flag}"),
                "is one of the sets merged; write the merge to a new folder",
            ));
        }
        let (info, records) = sweep::read_set(dir, &shown)?;
        seen.push((canonical, shown.clone()));
        sets.push((shown, info, records));
    }
    let Some((first_name, first, _)) = sets.first() else {
        return Err(Error::Input("sweep merge: name the shards' folders to merge".into()));
    };
    let mut held: Vec<(Shard, &str)> = Vec::new();
    for (name, info, _) in &sets {
        let differences = first.identity.differences(&info.identity, false);
        if !differences.is_empty() {
            return Err(Error::Input(format!(
                "{name}: not a shard of the sweep of {first_name}: {}",
                differences.join("; ")
            )));
        }
        for &shard in &info.shards {
            if let Some((_, other)) = held.iter().find(|(s, _)| *s == shard) {
                return Err(Error::Input(format!(
                    "{name}: shard {shard} is also in {other}; a shard is merged once"
                )));
            }
            held.push((shard, name));
        }
    }
    let count = first.identity.shard.count;
    let whole = held.iter().any(|(s, _)| *s == Shard::WHOLE);
    let missing: Vec<String> = (1..=count)
        .map(|index| Shard { index, count })
        .filter(|s| !whole && !held.iter().any(|(h, _)| h == s))
        .map(|s| s.to_string())
        .collect();
    if !missing.is_empty() {
        let shown: Vec<&str> = missing.iter().take(8).map(String::as_str).collect();
        return Err(Error::Input(format!(
            "sweep merge: {} of the {count} shards missing ({}{}); merge every shard's folder",
            missing.len(),
            shown.join(", "),
            if missing.len() > 8 { ", ..." } else { "" }
        )));
    }
    let set = OutputSet::prepare(out, set_request)?;
    let mut records: Vec<sweep::SiteRecord> =
        sets.iter().flat_map(|(_, _, r)| r.iter().cloned()).collect();
    records.sort_by_key(|r| r.site);
    let mut identity = first.identity.clone();
    identity.shard = Shard::WHOLE;
    let info = sweep::SweepInfo {
        identity,
        vars: first.vars.clone(),
        lats_deg: first.lats_deg.clone(),
        lons_deg: first.lons_deg.clone(),
        shards: vec![Shard::WHOLE],
        sites: records.len(),
        counts: sweep::counts(&records),
        wall_s: sets.iter().map(|(_, i, _)| i.wall_s).sum(),
        threads: 0,
        resumed_sites: 0,
    };
    sweep::write_set(&set, &info, &records)?;
    let note = set.commit()?;
    Ok(SweepReport { out: out_flag, best: sweep::best(&records), info, note })
}
