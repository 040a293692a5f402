//! A session: what every planning command works on, made once from its request
//! ([`crate::request`]): the scenario with the request's overrides applied and checked, the
//! design and the box, the current field read and put on the planning step and grid, and the
//! policy of what a command may start (threads, memory) (docs/cli.md, "Limits").
//!
//! ```no_run
//! use octcd::request::PlanRequest;
//! use octcd::session::Session;
//! let request = PlanRequest::default(); // the embedded data, the paper's constants
//! let session = Session::open(&request.read, &request.model).unwrap();
//! let report = octcd::commands::plan::run(&session, &request).unwrap(); // MPC, T = 2
//! println!("{}", report.human());
//! ```

use std::sync::Mutex;
use std::time::Instant;

use crate::cells::SpeedGrid;
use crate::codesign::smoothed::{SoftSurrogate, Surrogate, SurrogateKind};
use crate::codesign::{DesignSpace, ExactObjective, ExactPoint, VarSet};
use crate::currents::{Loaded, Provenance};
use crate::error::Error;
use crate::field::CurrentField;
use crate::field::{Band, Resampling};
use crate::limits;
use crate::model::{Constants, Design, DesignBox};
use crate::param::Param;
use crate::plan::PlannerKind;
use crate::relax::Relaxation;
use crate::request::{ModelRequest, ReadRequest};
use crate::scenario::{PlannerField, PlannerName, Scenario};

mod read;
mod site;

pub use read::{read_currents, read_raw};
use site::{check_design, check_fit, check_hold, held_depth, seabed_of_file};
pub use site::{rotor_clearance_m, rotor_fit_m};

/// Where a setting came from, as messages name it: a parameter (`--design`), a place in the
/// scenario file (`s.toml: [design]`), or the defaults (`the base design`).
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// A parameter of the request, with the value shown where the message needs it.
    Param(Param, Option<String>),
    /// A place in the scenario file, in words.
    Scenario(String),
    /// The defaults, in words.
    Default(&'static str),
}

impl Source {
    /// The error `message` about the setting from this source: a bad parameter, bad
    /// scenario data, or a bad request (the defaults).
    pub fn error(&self, message: impl std::fmt::Display) -> Error {
        match self {
            Source::Param(param, None) => Error::input(*param, message),
            Source::Param(param, Some(shown)) => Error::value(*param, shown, message),
            Source::Scenario(place) => Error::data(place, message),
            Source::Default(what) => Error::usage(format_args!("{what}: {message}")),
        }
    }
}

impl std::fmt::Display for Source {
    /// In the command line's words (a message's flags are translated for other surfaces).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Source::Param(param, None) => write!(f, "{param}"),
            Source::Param(param, Some(shown)) => write!(f, "{param} {shown}"),
            Source::Scenario(place) => f.write_str(place),
            Source::Default(what) => f.write_str(what),
        }
    }
}

/// The scenario with a request's overrides applied and checked, before any data are read
/// ([`Session::prepare`]).
#[derive(Debug, Clone)]
pub struct Model {
    /// The scenario, overrides applied, validated.
    pub scenario: Scenario,
    /// The design to evaluate (or to start a search from, and hold).
    pub design: Design,
    /// The optimization box: `bounds` over the scenario's `[bounds]` over the default box.
    pub bounds: DesignBox,
    /// Where the design came from.
    pub design_source: Source,
    /// Where the box came from.
    pub bounds_source: Source,
    /// Where the planner came from.
    pub planner_source: Source,
}

/// What every planning command works on ([`Session::open`]): the model, the current field,
/// and the field on the planning grid.
#[derive(Debug)]
pub struct Session {
    /// The scenario with the request's overrides, the design and the box.
    pub model: Model,
    /// The current field, on the planning step.
    pub field: CurrentField,
    /// Where it came from, as reports name it (escaped).
    pub source: String,
    /// What the reader found (format, variables, conventions, site).
    pub provenance: Provenance,
    /// What resampling onto the planning step did.
    pub resampling: Resampling,
    /// Where it came from, as messages name it (a long path cut, [`crate::input::path`]).
    pub named: String,
    /// The field on the planning depths.
    pub grid: SpeedGrid,
    /// Where the seabed came from, in words: `--seabed`, the scenario, the file (when neither
    /// sets one, docs/cli.md "The seabed from the file"), or the defaults.
    pub seabed_source: String,
    /// Seconds spent reading and validating.
    pub load_s: f64,
    /// When the session was opened: the start of the command, from which `certify
    /// --time-limit-s` counts.
    pub started: Instant,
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

impl Session {
    /// Checks the seabed `provenance` gives, for data named `data`, as [`Session::open_with`]
    /// does (only when neither `--seabed` nor the scenario sets one): the inner `Err` is its
    /// refusal (a seabed above the band, or a rotor that does not fit over it), the outer one
    /// a bad scenario. A sweep skips such a column instead of stopping (docs/cli.md "sweep").
    pub fn check_file_seabed(
        model: &ModelRequest,
        provenance: &Provenance,
        data: &str,
    ) -> Result<Result<(), Error>, Error> {
        let (mut prepared, text) = Session::prepare_with_text(model)?;
        Ok(seabed_of_file(&mut prepared, model, &text, provenance, data).map(|_| ()))
    }

    /// Reads the scenario (or the paper's defaults), applies and checks the request's
    /// overrides, reads the data and puts them on the planning grid.
    pub fn open(read: &ReadRequest, model: &ModelRequest) -> Result<Session, Error> {
        Session::open_with(model, |band| read_currents(read, band))
    }

    /// [`Session::open`] with the data read by `read`, which is given the band the bins must
    /// cover (the scenario's; under `--planner hold` the depth held, or none without one):
    /// the columns of `octcd sweep`, each read from the region by its grid point, and the
    /// records the Python package holds.
    pub fn open_with(
        model: &ModelRequest,
        read: impl FnOnce(Option<Band>) -> Result<(Loaded, String), Error>,
    ) -> Result<Session, Error> {
        let started = Instant::now();
        let (prepared, text) = Session::prepare_with_text(model)?;
        let located = |table: &str, key: &str| located(&text, table, key);
        let loading = Instant::now();
        let constants = &prepared.scenario.constants;
        // Under hold the bins must cover the one depth held, else any record is read (a
        // single-depth one is held at its depth: docs/model.md §7).
        let hold = prepared.scenario.planner.kind == PlannerName::Hold;
        let band = match hold {
            true => prepared.scenario.planner.hold_depth_m.map(Band::at),
            false => Some(Band {
                min_depth_m: constants.min_depth_m,
                max_depth_m: constants.max_depth_m,
            }),
        };
        let (loaded, source) = read(band)?;
        let Loaded { field, provenance, resampling } = loaded;
        let mut prepared = prepared;
        let seabed_source = seabed_of_file(&mut prepared, model, &text, &provenance, &source)?;
        let constants = &prepared.scenario.constants;
        let settings = &prepared.scenario.planner;
        // `source` is already escaped; messages cut it in the middle as well.
        let named = crate::input::path(&source);
        let held_m = match hold {
            true => Some(held_depth(&prepared, &field, &resampling, &named)?),
            false => None,
        };
        let depths = if hold { 1 } else { settings.depth_count };
        let cells = field.steps().saturating_mul(depths);
        if cells > limits::MAX_GRID_CELLS {
            return Err(Error::input(
                Param::Depths,
                format_args!(
                    "{} steps × {depths} depths = {cells} cells, more than the limit of {}",
                    field.steps(),
                    limits::MAX_GRID_CELLS
                ),
            ));
        }
        let window = (settings.kind == PlannerName::Mpc).then_some(settings.horizon_steps);
        let transitions = limits::planner_transitions(field.steps(), depths, window);
        if transitions > limits::MAX_PLANNER_TRANSITIONS {
            let given = |param: Param, value: Option<usize>, key: &str, of_scenario: usize| match (
                value, &text,
            ) {
                (Some(v), _) => format!("{param} {v}"),
                (None, Some(_)) => {
                    format!("{} (planner.{key} = {of_scenario})", located("planner", key))
                }
                (None, None) => format!("{param} {of_scenario} (the default)"),
            };
            return Err(Error::usage(format_args!(
                "{}, {}: the MPC would make {transitions:.2e} transitions ({} steps × horizon \
                 {} × {depths}² depths), more than the limit of {:.0e} (about 100 s); use a \
                 shorter --horizon, fewer --depths or a shorter record",
                given(Param::Horizon, model.horizon, "horizon_steps", settings.horizon_steps),
                given(Param::Depths, model.depths, "depth_count", depths),
                field.steps(),
                settings.horizon_steps.min(field.steps()),
                limits::MAX_PLANNER_TRANSITIONS as f64,
            )));
        }
        fits_memory(&field, depths, settings.kind)?;
        let grid = match held_m {
            Some(z) => {
                let d = prepared.design.rotor_diameter_m();
                check_fit(constants, d, &prepared.design_source, Some(z))?;
                SpeedGrid::held(&field, z)
            }
            None => SpeedGrid::new(&field, constants, depths),
        }
        .map_err(|e| Error::data(format_args!("{named}, column depth_m"), e))?;
        Ok(Session {
            model: prepared,
            field,
            source,
            provenance,
            resampling,
            named,
            grid,
            seabed_source,
            load_s: loading.elapsed().as_secs_f64(),
            started,
        })
    }

    /// The scenario with `model`'s overrides applied and checked, before any data are read:
    /// `octcd sweep` checks it once, before it opens its region.
    pub fn prepare(model: &ModelRequest) -> Result<Model, Error> {
        Session::prepare_with_text(model).map(|(m, _)| m)
    }

    /// [`Session::prepare`], with the scenario file's name and text for the places of its
    /// keys.
    fn prepare_with_text(
        request: &ModelRequest,
    ) -> Result<(Model, Option<(String, String)>), Error> {
        let (mut scenario, text) = match &request.scenario {
            Some(path) => {
                let (scenario, text) = Scenario::from_path_with_text(path)?;
                (scenario, Some((crate::input::path(&path.display().to_string()), text)))
            }
            None => (Scenario::default(), None),
        };
        let located = |table: &str, key: &str| located(&text, table, key);
        let design_source = match (&request.design, &text) {
            (Some(_), _) => Source::Param(Param::Design, None),
            (None, Some((file, _))) => Source::Scenario(format!("{file}: [design]")),
            (None, None) => Source::Default("the base design"),
        };
        let design = match request.design {
            Some(input) => {
                let design = input.resolve(&scenario.design());
                check_design(&scenario.constants, &design, &design_source)?;
                design
            }
            None => scenario.design(),
        };
        let mut bounds = scenario.design_box();
        if let Some(flag) = &request.bounds {
            for &(var, lower, upper) in &flag.0 {
                bounds = bounds.with_bounds(var, lower, upper);
            }
            scenario.constants.validate_box(&bounds).map_err(|e| {
                Error::input(
                    Param::Bounds,
                    format_args!("{} {} {}", e.field, crate::input::number(e.value), e.reason),
                )
            })?;
        }
        let bounds_source = match (&request.bounds, &text) {
            (Some(_), _) => Source::Param(Param::Bounds, None),
            (None, Some((file, _))) => Source::Scenario(format!("{file}: [bounds]")),
            (None, None) => Source::Default("the default box"),
        };
        let planner_source = match request.planner {
            Some(kind) => {
                scenario.planner.kind = kind;
                Source::Param(Param::Planner, Some(kind.to_string()))
            }
            None => Source::Scenario(format!(
                "{}: planner.kind = {}",
                located("planner", "kind"),
                scenario.planner.kind
            )),
        };
        // The overrides go through the scenario's own check of these values
        // (`PlannerSettings::validate`): one rule for both, the error naming where the value
        // came from.
        let settings = &mut scenario.planner;
        settings.horizon_steps = request.horizon.unwrap_or(settings.horizon_steps);
        settings.depth_count = request.depths.unwrap_or(settings.depth_count);
        settings.hold_depth_m = request.hold_depth.or(settings.hold_depth_m);
        settings.validate().map_err(|e| {
            let param = match e.field {
                PlannerField::HorizonSteps => request.horizon.map(|_| Param::Horizon),
                PlannerField::DepthCount => request.depths.map(|_| Param::Depths),
                PlannerField::HoldDepth => request.hold_depth.map(|_| Param::HoldDepth),
            };
            match param {
                Some(param) => Error::input(param, e.message),
                None => Error::data(located("planner", e.field.key()), e),
            }
        })?;
        request.apply_smoothing(&mut scenario.relaxation, &mut scenario.soft)?;
        check_hold(&scenario, request, &planner_source)?;
        if scenario.planner.kind == PlannerName::Hold {
            // Hold uses no band: it is the whole water column, so that `--seabed` alone sets
            // the site (docs/model.md §7, "The fixed-depth evaluation").
            let c = &mut scenario.constants;
            let seabed_m = request.seabed.unwrap_or(c.seabed_depth_m);
            (c.min_depth_m, c.max_depth_m) = (0.0, seabed_m);
        }
        request.apply_site(&mut scenario.constants)?;
        // Under hold the rotor must fit the depth held, known once the data are read.
        if scenario.planner.kind != PlannerName::Hold {
            check_fit(&scenario.constants, design.rotor_diameter_m(), &design_source, None)?;
        }
        let model =
            Model { scenario, design, bounds, design_source, bounds_source, planner_source };
        Ok((model, text))
    }

    /// The scenario, overrides applied.
    pub fn scenario(&self) -> &Scenario {
        &self.model.scenario
    }

    /// The depth held under `--planner hold` (the grid's one depth), m; `None` for the
    /// planners that move.
    pub fn held_depth_m(&self) -> Option<f64> {
        match self.model.scenario.planner.kind {
            PlannerName::Hold => self.grid.depths_m.first().copied(),
            _ => None,
        }
    }

    /// Where the turbine flies, for the hints of messages: `the band`, or under hold `the depth
    /// held`.
    pub fn where_it_flies(&self) -> &'static str {
        match self.held_depth_m() {
            Some(_) => "the depth held",
            None => "the band",
        }
    }

    /// The model constants.
    pub fn constants(&self) -> &Constants {
        &self.model.scenario.constants
    }

    /// The design the request names (or the scenario's).
    pub fn design(&self) -> Design {
        self.model.design
    }

    /// What was done to the data to put them on the planning step, in one line, when anything
    /// was (a record taken as read has nothing to say): the planning commands print it on
    /// stderr, so that filled gaps are never silent.
    pub fn data_note(&self) -> Option<String> {
        let note = self.resampling.note()?;
        Some(format!("{}: {note} (octcd currents shows each bin)", self.named))
    }

    /// When more than [`ENVELOPE_WARNING_SHARE`] of the steps are out of the envelope for the
    /// session's design (docs/model.md §5), a line naming the share and the constants that
    /// decide the envelope: they describe the seed turbine's buoyancy design in the Florida
    /// Current, and on other water most steps can fall outside it, where the turbine makes
    /// nothing. The planning commands print it on stderr.
    pub fn envelope_note(&self) -> Option<String> {
        let out = crate::cells::Cells::count_out_of_envelope(
            &self.grid,
            self.constants(),
            &self.design(),
        );
        let steps = self.grid.steps();
        if steps == 0 || (out as f64) <= ENVELOPE_WARNING_SHARE * steps as f64 {
            return None;
        }
        let c = self.constants();
        use crate::input::approx;
        Some(format!(
            "{}: {out} of {steps} steps ({:.0}%) are out of the envelope for this design, where it \
             makes nothing: the envelope is set by nominal_speed_m_s {}, nominal_depth_m {}, \
             fill_per_speed_s_per_m {} and fill_per_depth_per_m {} (the seed turbine's buoyancy \
             design in the Florida Current); octcd site sizes them to these data",
            self.named,
            100.0 * out as f64 / steps as f64,
            approx(c.nominal_speed_m_s),
            approx(c.nominal_depth_m),
            approx(c.fill_per_speed_s_per_m),
            approx(c.fill_per_depth_per_m),
        ))
    }

    /// The exact planner the settings name, or an error naming where `relaxed` or `soft` came
    /// from, for the commands that need an exact one.
    pub fn exact_planner(&self) -> Result<PlannerKind, Error> {
        self.model.scenario.planner.exact_kind().ok_or_else(|| {
            self.model
                .planner_source
                .error("not an exact planner; this command takes dp, mpc or hold")
        })
    }

    /// `design` checked as the request's design is (docs/cli.md, "Validation rules"), an
    /// error naming `param` if it is refused: the Python package's planner takes a new design
    /// at each call on the same session.
    pub fn check_design(&self, design: &Design, param: Param) -> Result<(), Error> {
        check_design(self.constants(), design, &Source::Param(param, None))
    }

    /// `Ok` if planning this session's field with `planner` (not necessarily the scenario's)
    /// fits the process's address-space limit, as [`Session::open`] checked for the
    /// scenario's planner.
    pub fn fits_memory(&self, planner: PlannerName) -> Result<(), Error> {
        fits_memory(&self.field, self.grid.depth_count(), planner)
    }

    /// Checks that `threads` exact evaluations at once, each with its own cells and DP tables,
    /// and a surrogate of `surrogate_bytes_per_cell` fit the process's address-space limit
    /// (docs/cli.md, "Limits"): [`Session::open`] checked one plan.
    pub fn fits_workers(&self, threads: usize, surrogate_bytes_per_cell: u64) -> Result<(), Error> {
        let cells = self.grid.steps() * self.grid.depth_count();
        let per_cell = limits::PLAN_BYTES_PER_CELL * threads as u64 + surrogate_bytes_per_cell;
        let bytes = field_bytes(&self.field).saturating_add(per_cell.saturating_mul(cells as u64));
        limits::fits_address_space(bytes).map_err(|m| {
            Error::Limit(format!("{threads} threads (--threads) on {cells} cells each: {m}"))
        })
    }

    /// The design space of `vars` around this design.
    pub fn space(&self, vars: VarSet) -> DesignSpace {
        DesignSpace::with_box(self.model.design, self.model.bounds, vars)
    }

    /// The design space of a search of the box over `vars`: the design's free variables are
    /// the search's start, and one outside the box is refused rather than dropped (docs/cli.md,
    /// "Validation rules").
    pub fn search_space(&self, vars: &VarSet) -> Result<DesignSpace, Error> {
        let space = self.space(vars.clone());
        // Every rotor of the box fits the band (under hold, the depth held): the largest is
        // the one to check.
        check_fit(
            self.constants(),
            space.upper[crate::model::DesignVar::RotorDiameter],
            &self.model.bounds_source,
            self.held_depth_m(),
        )?;
        for &var in vars.vars() {
            let (x, lo, hi) = (self.model.design[var], space.lower[var], space.upper[var]);
            if !(lo..=hi).contains(&x) {
                use crate::input::{number, rounded};
                return Err(self.model.design_source.error(format_args!(
                    "{} {} is outside the box {}-{} that --vars {} searches and would be \
                     dropped; move it inside, or hold {} by leaving it out of --vars",
                    var.field(),
                    number(x),
                    rounded(lo),
                    rounded(hi),
                    vars,
                    var.name()
                )));
            }
        }
        Ok(space)
    }

    /// Refuses data on which `design` (from `source`) generates no power: a sweep's changes in
    /// percent are against its P/m_t, which would be 0 (docs/cli.md, "Validation rules").
    pub fn powered(
        &self,
        objective: &ExactObjective<'_>,
        design: &Design,
        source: &Source,
    ) -> Result<ExactPoint, Error> {
        let point = objective.point(design)?;
        if point.power_to_weight_kw_per_kg > 0.0 {
            return Ok(point);
        }
        Err(Error::NoNetPower(format!(
            "{}: no net power: {} ({}) makes {} kW on this data, so a sweep's change in percent \
             has no base; check {}, or size the turbine to the data with octcd site",
            self.named,
            source,
            crate::model::design_numbers(design),
            crate::input::approx(point.power_kw),
            self.where_it_flies()
        )))
    }

    /// The surrogate of `kind` on this session's grid.
    pub fn surrogate(&self, kind: SurrogateKind) -> Result<Mutex<Box<dyn Surrogate + '_>>, Error> {
        let (grid, constants) = (&self.grid, self.constants());
        let scenario = self.scenario();
        let boxed: Box<dyn Surrogate + '_> = match kind {
            SurrogateKind::Soft => Box::new(
                SoftSurrogate::new(grid, constants, scenario.soft.clone())
                    .map_err(|e| Error::usage(e.to_string()))?,
            ),
            // The relaxation's program is a band of depths; held at one there is no path to
            // relax, and the soft DP's value is the held one, smoothed.
            SurrogateKind::Qp if self.held_depth_m().is_some() => {
                return Err(Error::input(
                    Param::Surrogate,
                    "qp relaxes the choice of depth, and --planner hold holds one: use \
                     --surrogate soft (the default)",
                ));
            }
            SurrogateKind::Qp => {
                Box::new(Relaxation::new(grid, constants, &scenario.relaxation).map_err(|e| {
                    match Error::from(e) {
                        input @ Error::Input(_) => input.context("--surrogate qp"),
                        other => other,
                    }
                })?)
            }
        };
        Ok(Mutex::new(boxed))
    }
}

/// The share of out-of-envelope steps above which the planning commands warn
/// ([`Session::envelope_note`]).
pub const ENVELOPE_WARNING_SHARE: f64 = 0.2;

/// The surrogate's memory per cell, bytes ([`limits`]).
pub fn surrogate_bytes_per_cell(kind: SurrogateKind) -> u64 {
    match kind {
        SurrogateKind::Soft => limits::SOFT_BYTES_PER_CELL,
        SurrogateKind::Qp => limits::RELAXED_BYTES_PER_CELL,
    }
}

/// A thread pool of `threads` workers (or every core), and their number.
pub fn pool(threads: Option<usize>) -> Result<(rayon::ThreadPool, usize), Error> {
    let threads = limits::threads(threads).map_err(|m| Error::input(Param::Threads, m))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Limit(format!("cannot start {threads} threads: {e}")))?;
    Ok((pool, threads))
}

/// `Ok` if planning `field` on `depths` depths with `planner` fits the process's address-space
/// limit (docs/cli.md, "Limits"), else the failure (exit 1) saying what it needs.
fn fits_memory(field: &CurrentField, depths: usize, planner: PlannerName) -> Result<(), Error> {
    let cells = field.steps().saturating_mul(depths);
    let bytes = limits::plan_memory_bytes(field_bytes(field), cells, planner.bytes_per_cell());
    limits::fits_address_space(bytes).map_err(|m| {
        Error::Limit(format!("{} steps × {depths} depths = {cells} cells: {m}", field.steps()))
    })
}

/// The bytes a current field holds: its speeds and its time stamps' labels.
fn field_bytes(field: &CurrentField) -> u64 {
    (field.speed_m_s.len() * 8 + field.steps() * 64) as u64
}
