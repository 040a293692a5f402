//! The typed requests: one per command, built by every surface (the command line's flags in
//! `crate::cli`, the Python package's keywords through serde) and validated once, by its
//! `validate`, before any data are read (docs/cli.md, "Validation rules"). A rule that needs
//! the scenario or the data (a design against the scenario's base, a band against the bins)
//! is checked once more where those are read, by [`crate::session::Session`]: one rule, one
//! place.
//!
//! A request's fields are its parameters ([`Param`]): the field's name is the Python keyword
//! and, with dashes, the flag. `None` leaves a setting to the scenario (else the paper), so that
//! a rule can tell a value given from a default (`--surrogate` with no method that uses one is
//! refused). Serialized, a request is what a sweep's identity compares
//! ([`crate::sweep::SweepIdentity`]).
//!
//! The shared parts: [`ReadRequest`] (how the current data are read), [`ModelRequest`] (the
//! scenario and what overrides it) and [`SearchRequest`] (the outer methods' settings).

mod certify;
mod currents;
mod optimize;
mod plan;
mod reproduce;
mod serde_as;
mod site;
mod sweep;
mod synth;

pub use certify::{CertifyRequest, DEFAULT_CERTIFY_TOLERANCE};
pub use currents::{CurrentsRequest, MassRequest};
pub use optimize::{OptimizeRequest, SensitivityRequest};
pub use plan::PlanRequest;
pub use reproduce::{REPRODUCE_CERTIFY_TOLERANCE, ReproduceRequest, StudyPart};
pub use serde_as::{from_value, keys, parse_band, parse_columns, parse_site};
pub use site::SiteRequest;
pub use sweep::{
    MAX_SHARDS, SWEEP_CERTIFY_MAX_BOXES, SWEEP_CERTIFY_TOLERANCE, Shard, SweepRequest,
};
pub use synth::SynthRequest;

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::codesign::VarSet;
use crate::codesign::methods::{Method, OptimizeSettings};
use crate::codesign::smoothed::SurrogateKind;
use crate::currents::cf::NumericTimeUnits;
use crate::currents::{
    Calendar, Columns, DepthPositive, ReadOptions, Site, WATER_DENSITY_RANGE_KG_M3,
};
use crate::error::Error;
use crate::field::{DEFAULT_MAX_GAP_STEPS, MAX_GAP_STEPS_LIMIT, Resample};
use crate::limits;
use crate::model::{BoundsInput, DesignInput};
use crate::param::Param;
use crate::scenario::{PlannerName, PlannerSettings};

/// How the current data are read: the file and the reading parameters (docs/cli.md "Current
/// data").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ReadRequest {
    /// `--currents FILE`: NetCDF or long CSV; the embedded default record if `None`.
    pub currents: Option<PathBuf>,
    /// `--site LAT,LON`: the water column of a gridded NetCDF file, degrees.
    #[serde(with = "serde_as::site")]
    pub site: Option<Site>,
    /// `--max-site-distance-km`: the farthest a `--site`'s grid point may be, km (docs/cli.md,
    /// "The site's grid point"); the default rule if `None`.
    pub max_site_distance_km: Option<f64>,
    /// `--step-minutes`: the planning step, minutes; the record's median step if `None`.
    pub step_minutes: Option<f64>,
    /// `--max-gap`: the longest gap filled by interpolation, planning steps.
    pub max_gap: usize,
    /// `--qc`: the NetCDF quality flags kept (`default`, `all`, or meanings or values).
    pub qc: Option<String>,
    /// `--columns`: a CSV's column names by role.
    #[serde(with = "serde_as::columns")]
    pub columns: Option<Columns>,
    /// `--depth-positive`: the direction of a CSV's depths.
    pub depth_positive: DepthPositive,
    /// `--time-units`: what a CSV's numeric times count (CF `UNIT since EPOCH`); hours if
    /// `None`.
    pub time_units: Option<NumericTimeUnits>,
    /// `--calendar`: the calendar of a NetCDF time axis whose own is missing or `none`.
    pub calendar: Option<Calendar>,
    /// `--allow-moving`: a moving platform's record read at its mean position.
    pub allow_moving: bool,
    /// `--depth-from-pressure`: a dolfyn file's depth from its `pressure`.
    pub depth_from_pressure: bool,
    /// `--water-density KG_M3`: for `--depth-from-pressure` (default 1025).
    pub water_density: Option<f64>,
}

impl Default for ReadRequest {
    fn default() -> Self {
        ReadRequest {
            currents: None,
            site: None,
            max_site_distance_km: None,
            step_minutes: None,
            max_gap: DEFAULT_MAX_GAP_STEPS,
            qc: None,
            columns: None,
            depth_positive: DepthPositive::Down,
            time_units: None,
            calendar: None,
            allow_moving: false,
            depth_from_pressure: false,
            water_density: None,
        }
    }
}

impl ReadRequest {
    /// Checks every reading parameter that can be checked without the data.
    pub fn validate(&self) -> Result<(), Error> {
        if self.max_gap > MAX_GAP_STEPS_LIMIT {
            return Err(Error::input(
                Param::MaxGap,
                format_args!(
                    "{} steps, more than the limit of {MAX_GAP_STEPS_LIMIT}: a longer gap is a \
                     different record",
                    self.max_gap
                ),
            ));
        }
        if let Some(site) = self.site {
            serde_as::check_site(site).map_err(|m| Error::input(Param::Site, m))?;
        }
        if let Some(km) = self.max_site_distance_km {
            if self.site.is_none() {
                return Err(Error::input(
                    Param::MaxSiteDistance,
                    "applies only with --site, whose grid point it bounds",
                ));
            }
            if !(km > 0.0 && km <= MAX_SITE_DISTANCE_LIMIT_KM) {
                return Err(Error::value(
                    Param::MaxSiteDistance,
                    crate::input::number(km),
                    format_args!(
                        "must be above 0 km and at most {} km (half the Earth's \
                         circumference, which allows any grid point)",
                        crate::input::number(MAX_SITE_DISTANCE_LIMIT_KM)
                    ),
                ));
            }
        }
        if let Some(rho) = self.water_density {
            if !self.depth_from_pressure {
                return Err(Error::input(
                    Param::WaterDensity,
                    "applies only with --depth-from-pressure, which turns pressure into depth",
                ));
            }
            if !WATER_DENSITY_RANGE_KG_M3.contains(&rho) {
                return Err(Error::value(
                    Param::WaterDensity,
                    crate::input::number(rho),
                    format_args!(
                        "kg/m³ is not the density of water: give one from {} (fresh) to {} \
                         (brine); sea water is about 1025",
                        crate::input::number(*WATER_DENSITY_RANGE_KG_M3.start()),
                        crate::input::number(*WATER_DENSITY_RANGE_KG_M3.end())
                    ),
                ));
            }
        }
        // The step's error names its flag in its text; Python needs the parameter itself.
        self.resample().check_step().map_err(|e| match e {
            crate::field::RecordError::Step(m) => Error::value(
                Param::StepMinutes,
                crate::input::number(m),
                "the planning step must be at least 1 s and at most 1 day",
            ),
            other => Error::usage(other),
        })?;
        Ok(())
    }

    /// The reader's options these parameters ask for, with no band (the session sets the
    /// scenario's).
    pub fn options(&self) -> ReadOptions {
        ReadOptions {
            site: self.site,
            max_site_distance_km: self.max_site_distance_km,
            qc: self.qc.clone(),
            columns: self.columns.clone(),
            depth_positive: self.depth_positive,
            time_units: self.time_units.clone(),
            resample: self.resample(),
            calendar: self.calendar,
            allow_moving: self.allow_moving,
            depth_from_pressure: self.depth_from_pressure,
            water_density_kg_m3: self.water_density,
        }
    }

    /// How the profiles are put on the planning step, with no band.
    pub fn resample(&self) -> Resample {
        Resample { step_minutes: self.step_minutes, max_gap_steps: self.max_gap, band: None }
    }
}

/// The scenario and what overrides it: the design, the box, the planner and the smoothing
/// (docs/cli.md "Common flags"). Every `None` keeps the scenario's value, else the paper's.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ModelRequest {
    /// `--scenario FILE.toml`.
    pub scenario: Option<PathBuf>,
    /// `--design`: the design evaluated, or the start of a search and the values it holds.
    #[serde(with = "serde_as::design")]
    pub design: Option<DesignInput>,
    /// `--bounds`: the search box of some variables.
    #[serde(with = "serde_as::bounds")]
    pub bounds: Option<BoundsInput>,
    /// `--planner`.
    pub planner: Option<PlannerName>,
    /// `--horizon`: the MPC window, steps.
    pub horizon: Option<usize>,
    /// `--depths`: the planning depths.
    pub depths: Option<usize>,
    /// `--hold-depth`: the depth `--planner hold` holds, m (`plan` only).
    pub hold_depth: Option<f64>,
    /// `--generator-smoothing-kw`: mu of the relaxation and the soft DP.
    pub generator_smoothing_kw: Option<f64>,
    /// `--fill-smoothing`: tau of the relaxation and the soft DP.
    pub fill_smoothing: Option<f64>,
    /// `--weight-penalty-kw`: lambda of the relaxation.
    pub weight_penalty_kw: Option<f64>,
    /// `--temperature-kw`: gamma of the soft DP.
    pub temperature_kw: Option<f64>,
    /// `--band MIN:MAX`: the operating depth band z_min to z_max, m (the scenario's `[site]
    /// band`, else its constants').
    #[serde(with = "serde_as::band")]
    pub band: Option<(f64, f64)>,
    /// `--seabed M`: the seabed's depth H at the anchor, m (the scenario's `[site] seabed`,
    /// else its constants').
    pub seabed: Option<f64>,
}

/// One smoothing parameter of [`ModelRequest`]: its [`Param`] and the settings it sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Smoothing {
    /// mu of the relaxation and the soft DP.
    Generator,
    /// tau of the relaxation and the soft DP.
    Fill,
    /// lambda of the relaxation.
    WeightPenalty,
    /// gamma of the soft DP.
    Temperature,
}

impl Smoothing {
    /// Every one, in the order they are applied and checked.
    pub(crate) const ALL: [Smoothing; 4] =
        [Smoothing::Generator, Smoothing::Fill, Smoothing::WeightPenalty, Smoothing::Temperature];

    /// The parameter.
    pub(crate) fn param(self) -> Param {
        match self {
            Smoothing::Generator => Param::GeneratorSmoothingKw,
            Smoothing::Fill => Param::FillSmoothing,
            Smoothing::WeightPenalty => Param::WeightPenaltyKw,
            Smoothing::Temperature => Param::TemperatureKw,
        }
    }

    /// The value `model` gives it, if any.
    pub(crate) fn value(self, model: &ModelRequest) -> Option<f64> {
        match self {
            Smoothing::Generator => model.generator_smoothing_kw,
            Smoothing::Fill => model.fill_smoothing,
            Smoothing::WeightPenalty => model.weight_penalty_kw,
            Smoothing::Temperature => model.temperature_kw,
        }
    }

    /// Sets the settings it stands for to `value`.
    pub(crate) fn set(
        self,
        relax: &mut crate::relax::RelaxSettings,
        soft: &mut crate::soft::SoftSettings,
        value: f64,
    ) {
        match self {
            Smoothing::Generator => {
                (relax.generator_smoothing_kw, soft.generator_smoothing_kw) = (value, value)
            }
            Smoothing::Fill => (relax.fill_smoothing, soft.fill_smoothing) = (value, value),
            Smoothing::WeightPenalty => relax.weight_penalty_kw = value,
            Smoothing::Temperature => soft.temperature_kw = value,
        }
    }
}

impl ModelRequest {
    /// Checks every parameter that can be checked without the scenario: the window and the
    /// depths by the scenario's own rule ([`PlannerSettings::validate`]), each smoothing value
    /// by its settings' rule on the paper's other values.
    pub fn validate(&self) -> Result<(), Error> {
        let planner = PlannerSettings {
            horizon_steps: self.horizon.unwrap_or(PlannerSettings::default().horizon_steps),
            depth_count: self.depths.unwrap_or(PlannerSettings::default().depth_count),
            hold_depth_m: self.hold_depth,
            ..PlannerSettings::default()
        };
        planner.validate().map_err(|e| {
            let param = match e.field {
                crate::scenario::PlannerField::HorizonSteps => Param::Horizon,
                crate::scenario::PlannerField::DepthCount => Param::Depths,
                crate::scenario::PlannerField::HoldDepth => Param::HoldDepth,
            };
            Error::input(param, e.message)
        })?;
        let mut relax = crate::relax::RelaxSettings::default();
        let mut soft = crate::soft::SoftSettings::default();
        self.apply_smoothing(&mut relax, &mut soft)?;
        if let Some((top, bottom)) = self.band
            && !(top.is_finite() && bottom.is_finite() && top >= 0.0 && top < bottom)
        {
            return Err(Error::input(
                Param::Band,
                format_args!(
                    "{}:{} must be MIN:MAX depths in m with 0 <= MIN < MAX",
                    crate::input::number(top),
                    crate::input::number(bottom)
                ),
            ));
        }
        if let Some(h) = self.seabed
            && !(h.is_finite() && h > 0.0 && h <= crate::model::MAX_OCEAN_DEPTH_M)
        {
            return Err(Error::input(
                Param::Seabed,
                format_args!(
                    "{} m must be a depth in (0, {}] m",
                    crate::input::number(h),
                    crate::input::number(crate::model::MAX_OCEAN_DEPTH_M)
                ),
            ));
        }
        Ok(())
    }

    /// Sets `constants`' band and seabed from `--band` and `--seabed`, then checks the
    /// constants as the scenario's are checked; an error names the parameter that broke them.
    pub(crate) fn apply_site(&self, constants: &mut crate::model::Constants) -> Result<(), Error> {
        if let Some((top, bottom)) = self.band {
            (constants.min_depth_m, constants.max_depth_m) = (top, bottom);
        }
        if let Some(h) = self.seabed {
            constants.seabed_depth_m = h;
        }
        if self.band.is_none() && self.seabed.is_none() {
            return Ok(());
        }
        constants.validate().map_err(|e| {
            let param = match (e.field, self.band.is_some()) {
                ("min_depth_m" | "max_depth_m", true) => Param::Band,
                ("seabed_depth_m", _) if self.seabed.is_some() => Param::Seabed,
                (_, true) => Param::Band,
                _ => Param::Seabed,
            };
            Error::input(
                param,
                format_args!("{} {} {}", e.field, crate::input::number(e.value), e.reason),
            )
        })
    }

    /// Sets `relax` and `soft` from the smoothing parameters, one at a time, each checked once
    /// set: settings that were valid and fail after a parameter is set were broken by it, and
    /// the error names it.
    pub(crate) fn apply_smoothing(
        &self,
        relax: &mut crate::relax::RelaxSettings,
        soft: &mut crate::soft::SoftSettings,
    ) -> Result<(), Error> {
        for smoothing in Smoothing::ALL {
            let Some(value) = smoothing.value(self) else { continue };
            smoothing.set(relax, soft, value);
            relax.validate().and_then(|()| soft.validate()).map_err(|e| {
                Error::input(
                    smoothing.param(),
                    format_args!("{} {}", crate::input::number(e.value), e.reason),
                )
            })?;
        }
        Ok(())
    }
}

/// The outer methods' parameters: the free variables, the surrogate, the seed, the threads and
/// the GA's budget (docs/cli.md "optimize").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SearchRequest {
    /// `--vars`: the free design variables (default d, pg, nu).
    #[serde(with = "serde_as::vars")]
    pub vars: VarSet,
    /// `--surrogate`: the gradient methods' smoothed objective (default soft).
    pub surrogate: Option<SurrogateKind>,
    /// `--seed`: of every random choice.
    pub seed: u64,
    /// `--threads`: worker threads (default every core).
    pub threads: Option<usize>,
    /// `--population`: the GA's (default 40).
    pub population: Option<usize>,
    /// `--generations`: the GA's (default 60).
    pub generations: Option<u64>,
}

impl Default for SearchRequest {
    fn default() -> Self {
        SearchRequest {
            vars: VarSet::paper(),
            surrogate: None,
            seed: OptimizeSettings::default().seed,
            threads: None,
            population: None,
            generations: None,
        }
    }
}

impl SearchRequest {
    /// Refuses a parameter that no method of `methods` uses (`chosen` says how they were
    /// chosen: `--method lbfgs`, `certify without --seed-from`), which would be ignored.
    pub fn refuse_unused(&self, methods: &[Method], chosen: &str) -> Result<(), Error> {
        let unused = |param: Param, users: &str| {
            Error::input(param, format_args!("{chosen} runs no method that uses it ({users})"))
        };
        if self.surrogate.is_some() && !methods.iter().any(|m| m.is_smoothed()) {
            return Err(unused(Param::Surrogate, "only lbfgs, bfgs and nelder-mead do"));
        }
        let ga = methods.contains(&Method::Ga);
        if self.population.is_some() && !ga {
            return Err(unused(Param::Population, "only ga does"));
        }
        if self.generations.is_some() && !ga {
            return Err(unused(Param::Generations, "only ga does"));
        }
        Ok(())
    }

    /// Checks the budgets and the threads against the documented limits.
    pub fn validate(&self) -> Result<(), Error> {
        let s = self.settings();
        limits::within(s.ga_population, 4, limits::MAX_POPULATION)
            .map_err(|m| Error::input(Param::Population, m))?;
        limits::within(s.ga_generations, 1, limits::MAX_GENERATIONS)
            .map_err(|m| Error::input(Param::Generations, m))?;
        limits::threads(self.threads).map_err(|m| Error::input(Param::Threads, m))?;
        Ok(())
    }

    /// The surrogate of the gradient methods.
    pub fn surrogate(&self) -> SurrogateKind {
        self.surrogate.unwrap_or_default()
    }

    /// The optimizers' budgets and seed.
    pub fn settings(&self) -> OptimizeSettings {
        let defaults = OptimizeSettings::default();
        OptimizeSettings {
            seed: self.seed,
            ga_population: self.population.unwrap_or(defaults.ga_population),
            ga_generations: self.generations.unwrap_or(defaults.ga_generations),
            ..defaults
        }
    }
}

/// How a list of methods was chosen, for messages: `--method lbfgs`, or `certify without
/// --seed-from`.
pub(crate) fn chosen(methods: &[Method], param: Param, none: &str) -> String {
    match methods.is_empty() {
        true => none.to_string(),
        false => {
            let names: Vec<&str> = methods.iter().map(|m| m.name()).collect();
            format!("{param} {}", names.join(","))
        }
    }
}

/// A relative tolerance (of a certificate) strictly between 0 and 1.
pub(crate) fn check_tolerance(param: Param, tolerance: f64) -> Result<(), Error> {
    match tolerance.is_finite() && tolerance > 0.0 && tolerance < 1.0 {
        true => Ok(()),
        false => Err(Error::input(
            param,
            format_args!("{} must be between 0 and 1 (relative)", crate::input::number(tolerance)),
        )),
    }
}

/// A certificate's time limit, s, in (0, a day].
pub(crate) fn check_time_limit(param: Param, seconds: f64) -> Result<(), Error> {
    match seconds > 0.0 && seconds <= limits::MAX_CERTIFY_TIME_S {
        true => Ok(()),
        false => Err(Error::input(
            param,
            format_args!(
                "{} is outside (0, {}]",
                crate::input::number(seconds),
                limits::MAX_CERTIFY_TIME_S
            ),
        )),
    }
}

/// The largest `--max-site-distance-km`, km: half the Earth's circumference (20 015 km), past
/// which no two points on the globe are.
pub const MAX_SITE_DISTANCE_LIMIT_KM: f64 = 20_016.0;
