//! The TOML scenario file: overrides of the model constants and the planner settings.
//!
//! ```toml
//! [constants]            # any field of `model::Constants`; defaults are the paper's
//! water_density_kg_m3 = 1025.0
//!
//! [design]               # any design component by its field; the rest stay at the base design
//! rotor_diameter_m = 22.0
//!
//! [bounds]               # the optimization box of any component, [lower, upper] in its unit;
//! rotor_diameter_m = [18.0, 26.0]   # the rest keep 0.1-1.1 x base
//!
//! [site]                 # the site's band and seabed (the same as --band and --seabed)
//! band = [50.0, 150.0]   # z_min, z_max in m (else [constants] min_depth_m, max_depth_m)
//! seabed = 325.0         # H in m (else [constants] seabed_depth_m)
//!
//! [planner]
//! kind = "dp"            # "dp", "mpc", "relaxed", "soft" or "hold" (default "mpc")
//! horizon_steps = 4      # MPC window T >= 1 (default 2)
//! depth_count = 17       # planning depths n_z >= 2 (default 17)
//! hold_depth_m = 35.0    # the depth "hold" holds, m (default a single-depth record's depth)
//!
//! [relaxation]           # any field of `relax::RelaxSettings`
//! generator_smoothing_kw = 5.0
//!
//! [soft]                 # any field of `soft::SoftSettings`
//! temperature_kw = 1.0
//! ```
//!
//! Unknown keys are rejected; a bad value is named with its line. Every value is checked against
//! its physical range ([`Constants::validate`], [`Constants::validate_design`],
//! [`Constants::validate_box`], the settings'
//! own `validate`); a file is at most [`MAX_SCENARIO_BYTES`]. Command-line flags override what
//! the file says.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use crate::input::{self, ReadError};
use crate::limits::MAX_DEPTH_COUNT;
use crate::names::Named;

use crate::model::{Constants, Design, DesignBox, DesignVar, InvalidSetting};
use crate::plan::PlannerKind;
use crate::relax::RelaxSettings;
use crate::soft::SoftSettings;

/// A whole scenario: what a TOML file may set ([`Scenario::from_toml`] reads one).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scenario {
    /// Model constants (docs/model.md §1).
    pub constants: Constants,
    /// The design to evaluate, component by component.
    pub design: DesignOverrides,
    /// The optimization box, component by component: `field = [lower, upper]`.
    pub bounds: BoundsOverrides,
    /// Planner settings.
    pub planner: PlannerSettings,
    /// Smoothing and solver settings of the convex relaxation (docs/model.md §7).
    pub relaxation: RelaxSettings,
    /// Smoothing of the soft DP (docs/model.md §7.2).
    pub soft: SoftSettings,
}

/// Design components a scenario may set, by their field names ([`DesignVar::field`]); unset
/// ones stay at the base design.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DesignOverrides(BTreeMap<DesignVar, f64>);

impl DesignOverrides {
    /// The value set for `var`, if any.
    pub fn get(&self, var: DesignVar) -> Option<f64> {
        self.0.get(&var).copied()
    }
}

/// Bounds of the optimization box a scenario may set, `field = [lower, upper]` by the
/// components' field names, in their units; unset ones keep the default box (the table's factors
/// of the base, 0.1–1.1).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BoundsOverrides(BTreeMap<DesignVar, (f64, f64)>);

impl BoundsOverrides {
    /// The bounds set for `var`, if any.
    pub fn get(&self, var: DesignVar) -> Option<(f64, f64)> {
        self.0.get(&var).copied()
    }
}

/// The scenario file as TOML lays it out: the `[design]` and `[bounds]` tables keyed by the
/// text of their keys, with the keys' spans, so that [`ScenarioFile::into_scenario`] can name the
/// line of a key that is no design component.
#[derive(Debug, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct ScenarioFile {
    constants: Constants,
    site: SiteTable,
    design: BTreeMap<Spanned<String>, f64>,
    bounds: BTreeMap<Spanned<String>, [f64; 2]>,
    planner: PlannerSettings,
    relaxation: RelaxSettings,
    soft: SoftSettings,
}

/// The scenario's `[site]`: the band and the seabed by the names of `--band` and `--seabed`.
#[derive(Debug, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct SiteTable {
    /// `band = [z_min, z_max]`, m.
    band: Option<[f64; 2]>,
    /// `seabed = H`, m.
    seabed: Option<f64>,
}

/// A key of `[design]` or `[bounds]` that names no design component: its span in the file and
/// the message naming the components allowed.
struct UnknownComponent {
    span: std::ops::Range<usize>,
    message: String,
}

impl ScenarioFile {
    /// The scenario, each `[design]` and `[bounds]` key resolved to its design component.
    fn into_scenario(self) -> Result<Scenario, UnknownComponent> {
        let ScenarioFile { mut constants, site, design, bounds, planner, relaxation, soft } = self;
        if let Some([top, bottom]) = site.band {
            (constants.min_depth_m, constants.max_depth_m) = (top, bottom);
        }
        if let Some(h) = site.seabed {
            constants.seabed_depth_m = h;
        }
        if planner.kind == PlannerName::Hold {
            // Hold uses no band: it is the water column, as under --planner hold
            // (docs/model.md §7, "The fixed-depth evaluation").
            (constants.min_depth_m, constants.max_depth_m) = (0.0, constants.seabed_depth_m);
        }
        Ok(Scenario {
            constants,
            design: DesignOverrides(components(design)?),
            bounds: BoundsOverrides(
                components(bounds)?.into_iter().map(|(var, [lo, hi])| (var, (lo, hi))).collect(),
            ),
            planner,
            relaxation,
            soft,
        })
    }
}

/// A table keyed by design components' field names ([`DesignVar::field`]), by component.
fn components<T>(
    table: BTreeMap<Spanned<String>, T>,
) -> Result<BTreeMap<DesignVar, T>, UnknownComponent> {
    table
        .into_iter()
        .map(|(key, value)| match DesignVar::from_field(key.get_ref()) {
            Some(var) => Ok((var, value)),
            None => Err(UnknownComponent {
                span: key.span(),
                // Worded as serde words an unknown key of the other tables.
                message: <toml::de::Error as serde::de::Error>::unknown_field(
                    key.get_ref(),
                    &DesignVar::FIELDS,
                )
                .message()
                .to_string(),
            }),
        })
        .collect()
}

/// Largest scenario file, bytes (1 MiB): a scenario sets a few dozen values.
pub const MAX_SCENARIO_BYTES: u64 = 1024 * 1024;

/// The exact planner's settings.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerSettings {
    /// Which planner (paper: MPC).
    pub kind: PlannerName,
    /// MPC window T in steps (paper: 2), 1 to [`crate::limits::MAX_HORIZON_STEPS`].
    pub horizon_steps: usize,
    /// Number of planning depths n_z (paper: 17), 2 to [`MAX_DEPTH_COUNT`].
    pub depth_count: usize,
    /// The depth `hold` holds, m, 0 to [`crate::model::MAX_OCEAN_DEPTH_M`]; `None`: the
    /// record's one depth (docs/model.md §7, "The fixed-depth evaluation").
    pub hold_depth_m: Option<f64>,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        PlannerSettings {
            kind: PlannerName::Mpc,
            horizon_steps: 2,
            depth_count: 17,
            hold_depth_m: None,
        }
    }
}

impl PlannerSettings {
    /// Checks the window and the depth count against the documented limits
    /// ([`crate::limits::MAX_HORIZON_STEPS`], [`MAX_DEPTH_COUNT`]); the error names the field.
    /// The one check of these values: the scenario reader calls it on the file's values and
    /// [`crate::session::Session::prepare`] again once the `--horizon`, `--depths` and
    /// `--hold-depth` flags are applied, so a flag and a scenario value obey the same rule.
    pub fn validate(&self) -> Result<(), InvalidPlannerSetting> {
        use crate::limits::{MAX_HORIZON_STEPS, within};
        let bad = |field| move |message| InvalidPlannerSetting { field, message };
        within(self.horizon_steps, 1, MAX_HORIZON_STEPS)
            .map_err(bad(PlannerField::HorizonSteps))?;
        within(self.depth_count, 2, MAX_DEPTH_COUNT).map_err(bad(PlannerField::DepthCount))?;
        if let Some(z) = self.hold_depth_m
            && !(z.is_finite() && (0.0..=crate::model::MAX_OCEAN_DEPTH_M).contains(&z))
        {
            return Err(InvalidPlannerSetting {
                field: PlannerField::HoldDepth,
                message: format!(
                    "{} is not a depth in m from 0 to {}",
                    input::number(z),
                    input::number(crate::model::MAX_OCEAN_DEPTH_M)
                ),
            });
        }
        Ok(())
    }

    /// The exact planner these settings name; `None` for the relaxation and the soft DP,
    /// which are not exact planners. Hold is exact on the one depth it holds (its grid,
    /// [`crate::cells::SpeedGrid::held`], has no other path).
    pub fn exact_kind(&self) -> Option<PlannerKind> {
        match self.kind {
            PlannerName::Dp => Some(PlannerKind::Dp),
            PlannerName::Mpc => Some(PlannerKind::Mpc { horizon_steps: self.horizon_steps }),
            PlannerName::Hold => Some(PlannerKind::Hold),
            PlannerName::Relaxed | PlannerName::Soft => None,
        }
    }
}

/// A count of [`PlannerSettings`] that [`PlannerSettings::validate`] checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlannerField {
    /// `horizon_steps`, the MPC window.
    HorizonSteps,
    /// `depth_count`, the planning depths.
    DepthCount,
    /// `hold_depth_m`, the depth `hold` holds.
    HoldDepth,
}

impl PlannerField {
    /// The key in the scenario's `[planner]` table.
    pub fn key(self) -> &'static str {
        match self {
            PlannerField::HorizonSteps => "horizon_steps",
            PlannerField::DepthCount => "depth_count",
            PlannerField::HoldDepth => "hold_depth_m",
        }
    }
}

/// A planner setting outside its range: which one and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("planner.{}: {message}", field.key())]
pub struct InvalidPlannerSetting {
    /// The setting.
    pub field: PlannerField,
    /// What is wrong, with the value and the range ([`crate::limits::within`]).
    pub message: String,
}

/// A scenario value that failed its check: a setting of the model or the surrogates, or of the
/// planner.
#[derive(Debug, Clone, PartialEq)]
enum InvalidValue {
    /// Of `[constants]`, `[design]`, `[bounds]`, `[relaxation]` or `[soft]`.
    Setting(InvalidSetting),
    /// Of `[planner]`.
    Planner(InvalidPlannerSetting),
}

impl InvalidValue {
    /// The table and key the value is written under.
    fn key(&self) -> (&'static str, &'static str) {
        match self {
            InvalidValue::Setting(e) => (e.table, e.field),
            InvalidValue::Planner(e) => ("planner", e.field.key()),
        }
    }

    /// `table.key: what is wrong`, as the scenario reader reports it.
    fn message(&self) -> String {
        match self {
            InvalidValue::Setting(e) => {
                format!("{}.{}: {} {}", e.table, e.field, input::number(e.value), e.reason)
            }
            InvalidValue::Planner(e) => e.to_string(),
        }
    }
}

/// The planners, by the names a scenario file, the command line and the Python package give
/// them: the one planner enum (docs/cli.md `--planner`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlannerName {
    /// Full-horizon DP.
    Dp,
    /// Receding-horizon MPC.
    Mpc,
    /// The convex relaxation (Clarabel), rounded to the grid; `plan` only.
    Relaxed,
    /// The soft DP: the exact DP's path with the soft value and its gradient; `plan` only.
    Soft,
    /// The fixed-depth evaluation: the turbine held at one depth, without depth control
    /// (docs/model.md §7): the one planner of a single-depth record, which the searches
    /// co-design with.
    Hold,
}

impl Named for PlannerName {
    const WHAT: &'static str = "planners";
    const ALL: &'static [PlannerName] = &[
        PlannerName::Dp,
        PlannerName::Mpc,
        PlannerName::Relaxed,
        PlannerName::Soft,
        PlannerName::Hold,
    ];

    fn name(self) -> &'static str {
        match self {
            PlannerName::Dp => "dp",
            PlannerName::Mpc => "mpc",
            PlannerName::Relaxed => "relaxed",
            PlannerName::Soft => "soft",
            PlannerName::Hold => "hold",
        }
    }

    fn help(self) -> &'static str {
        match self {
            PlannerName::Dp => "Full-horizon DP",
            PlannerName::Mpc => "Receding-horizon MPC",
            PlannerName::Relaxed => {
                "The convex relaxation (Clarabel), rounded to the grid; `plan` only"
            }
            PlannerName::Soft => {
                "The soft DP: the exact DP's path with the soft value and its gradient; `plan` only"
            }
            PlannerName::Hold => {
                "The turbine held at one depth (--hold-depth, or a single-depth record's)"
            }
        }
    }
}

crate::named_words!(PlannerName);

impl PlannerName {
    /// The exact planners (dp, mpc, and hold on the one depth it holds), which verify every
    /// design of the searches.
    pub const EXACT: &'static [PlannerName] =
        &[PlannerName::Dp, PlannerName::Mpc, PlannerName::Hold];

    /// The exact planners that move the turbine in a band (dp, mpc): those of `sweep` and
    /// `reproduce`.
    pub const BAND: &'static [PlannerName] = &[PlannerName::Dp, PlannerName::Mpc];

    /// Whether this is an exact planner.
    pub fn is_exact(self) -> bool {
        PlannerName::EXACT.contains(&self)
    }

    /// Peak memory of a plan per depth-time cell, bytes ([`crate::limits`]).
    pub fn bytes_per_cell(self) -> u64 {
        use crate::limits::{PLAN_BYTES_PER_CELL, RELAXED_BYTES_PER_CELL, SOFT_BYTES_PER_CELL};
        match self {
            PlannerName::Dp | PlannerName::Mpc | PlannerName::Hold => PLAN_BYTES_PER_CELL,
            PlannerName::Soft => SOFT_BYTES_PER_CELL,
            PlannerName::Relaxed => RELAXED_BYTES_PER_CELL,
        }
    }
}

/// A scenario file that cannot be used, with file, line and column where known.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}{}: {message}", position.map(|(l, c)| format!(", line {l}, column {c}")).unwrap_or_default())]
pub struct ScenarioError {
    /// The file as the user named it, as messages show it ([`input::path`]).
    pub file: String,
    /// 1-based line and column.
    pub position: Option<(usize, usize)>,
    /// What is wrong.
    pub message: String,
}

impl Scenario {
    /// Reads, parses and validates a scenario file of at most [`MAX_SCENARIO_BYTES`].
    pub fn from_path(path: &Path) -> Result<Scenario, ScenarioError> {
        Scenario::from_path_with_text(path).map(|(scenario, _)| scenario)
    }

    /// [`Scenario::from_path`], also returning the file's text, so that a caller can name the
    /// line of a value ([`find_key`]).
    pub fn from_path_with_text(path: &Path) -> Result<(Scenario, String), ScenarioError> {
        let file = path.display().to_string();
        let error = |position, message: String| ScenarioError {
            file: input::path(&file),
            position,
            message,
        };
        let bytes = input::read_file_at_most(path, MAX_SCENARIO_BYTES).map_err(|e| match e {
            ReadError::Io(e) => error(None, format!("cannot read the file: {e}")),
            ReadError::TooLarge { limit_bytes } => error(None, too_large(limit_bytes)),
        })?;
        let text = std::str::from_utf8(&bytes).map_err(|e| {
            let valid = std::str::from_utf8(&bytes[..e.valid_up_to()]).unwrap_or("");
            let position = line_column(valid, valid.len());
            error(Some(position), "not UTF-8 text: a scenario is a TOML file".into())
        })?;
        Ok((Scenario::from_toml(&file, text)?, text.to_string()))
    }

    /// Parses and validates scenario text of at most [`MAX_SCENARIO_BYTES`]; `file` names it in
    /// errors.
    pub fn from_toml(file: &str, text: &str) -> Result<Scenario, ScenarioError> {
        let error = |position, message: String| ScenarioError {
            file: input::path(file),
            position,
            message,
        };
        if text.len() as u64 > MAX_SCENARIO_BYTES {
            return Err(error(None, too_large(MAX_SCENARIO_BYTES)));
        }
        let file: ScenarioFile = toml::from_str(text).map_err(|e| {
            let position = e.span().map(|span| line_column(text, span.start));
            // The parser quotes keys and values as written: cut and escaped like any echo.
            error(position, input::clean_message(&e.message().trim().replace('\n', " ")))
        })?;
        // A value set twice, in `[site]` and in `[constants]`, is refused: which one holds
        // would be a guess.
        let site = [
            (file.site.band.is_some(), "band", ["min_depth_m", "max_depth_m"].as_slice()),
            (file.site.seabed.is_some(), "seabed", ["seabed_depth_m"].as_slice()),
        ];
        for (given, key, fields) in site {
            if let (true, Some(field)) =
                (given, fields.iter().find(|f| find_key(text, "constants", f).is_some()))
            {
                return Err(error(
                    find_key(text, "site", key),
                    format!("site.{key} and constants.{field} both set it; keep one"),
                ));
            }
        }
        // Hold holds one depth: a band given beside it would be taken silently.
        if file.planner.kind == PlannerName::Hold {
            let band =
                [("site", "band"), ("constants", "min_depth_m"), ("constants", "max_depth_m")]
                    .into_iter()
                    .find_map(|(table, key)| Some((find_key(text, table, key)?, table, key)));
            if let Some((place, table, key)) = band {
                return Err(error(
                    Some(place),
                    format!(
                        "{table}.{key} sets the band the planners move in, and planner.kind = \
                         hold holds one depth: give it with planner.hold_depth_m"
                    ),
                ));
            }
        }
        let scenario = file.into_scenario().map_err(|e| {
            error(Some(line_column(text, e.span.start)), input::clean_message(&e.message))
        })?;
        if let Err(bad) = scenario.validate() {
            let (table, key) = bad.key();
            // A value `[site]` set is named where it was written.
            let place = site
                .iter()
                .find(|(given, _, fields)| *given && table == "constants" && fields.contains(&key))
                .and_then(|(_, site_key, _)| find_key(text, "site", site_key))
                .or_else(|| find_key(text, table, key));
            return Err(error(place, bad.message()));
        }
        Ok(scenario)
    }

    /// Checks every value; the error names the first bad one.
    fn validate(&self) -> Result<(), InvalidValue> {
        let setting = InvalidValue::Setting;
        self.constants.validate().map_err(setting)?;
        // Unset components are the base design, which the constants' ranges keep valid.
        self.constants.validate_design(&self.design()).map_err(setting)?;
        self.constants.validate_box(&self.design_box()).map_err(setting)?;
        self.relaxation.validate().map_err(setting)?;
        self.soft.validate().map_err(setting)?;
        self.planner.validate().map_err(InvalidValue::Planner)
    }

    /// The optimization box: the scenario's `[bounds]` over the default box of its constants.
    pub fn design_box(&self) -> DesignBox {
        let mut bounds = self.constants.design_box();
        for var in DesignVar::ALL {
            if let Some((lower, upper)) = self.bounds.get(var) {
                bounds = bounds.with_bounds(var, lower, upper);
            }
        }
        bounds
    }

    /// The design: the scenario's components over the base design of its constants.
    pub fn design(&self) -> Design {
        let base = self.constants.base_design();
        Design::from_fn(|var| self.design.get(var).unwrap_or(base[var]))
    }
}

/// The message for a scenario longer than `limit_bytes`.
fn too_large(limit_bytes: u64) -> String {
    format!("the file is larger than the limit of {limit_bytes} bytes for a scenario")
}

/// 1-based line and column of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// Where `key` is set inside `[table]`, for naming the line of a value that failed validation.
pub fn find_key(text: &str, table: &str, key: &str) -> Option<(usize, usize)> {
    let mut current = "";
    for (i, line) in text.lines().enumerate() {
        let trimmed = line.trim_start();
        if let Some(rest) = trimmed.strip_prefix('[') {
            current = rest.split(']').next().unwrap_or("").trim();
            continue;
        }
        let bare = trimmed.split('=').next().unwrap_or("").trim().trim_matches('"');
        if current == table && bare == key {
            return Some((i + 1, line.len() - trimmed.len() + 1));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_file_is_the_paper() {
        let s = Scenario::from_toml("s.toml", "").unwrap();
        assert_eq!(s, Scenario::default());
        assert_eq!(s.design(), Constants::default().base_design());
    }

    #[test]
    fn overrides_apply() {
        let s = Scenario::from_toml(
            "s.toml",
            "[constants]\nwater_density_kg_m3 = 1025\n[design]\nrotor_diameter_m = 22\n[planner]\nkind = \"dp\"\n",
        )
        .unwrap();
        assert_eq!(s.constants.water_density_kg_m3, 1025.0);
        assert_eq!(s.design().rotor_diameter_m(), 22.0);
        assert_eq!(s.design().generator_rating_kw(), 700.0);
        assert_eq!(s.planner.exact_kind(), Some(PlannerKind::Dp));
    }

    #[test]
    fn unknown_key_is_named_with_its_line() {
        let e = Scenario::from_toml("s.toml", "[constants]\n\nrho = 1025\n").unwrap_err();
        assert_eq!(e.position.map(|p| p.0), Some(3));
        assert!(e.message.contains("rho"), "{e}");
    }

    #[test]
    fn bad_value_is_named_with_its_line() {
        let e = Scenario::from_toml(
            "s.toml",
            "[constants]\npower_coefficient = 0.4\nwater_density_kg_m3 = -3\n",
        )
        .unwrap_err();
        assert_eq!(e.position, Some((3, 1)));
        assert!(e.message.contains("constants.water_density_kg_m3"), "{e}");
        let e = Scenario::from_toml("s.toml", "[planner]\ndepth_count = 1\n").unwrap_err();
        assert_eq!(e.position, Some((2, 1)));
    }

    #[test]
    fn designs_far_outside_the_base_are_named_with_their_line() {
        for (value, needle) in [("1e300", "1e300"), ("1e-300", "1e-300"), ("0.1", "0.1")] {
            let text = format!("[design]\ngenerator_rating_kw = 500\nrotor_diameter_m = {value}\n");
            let e = Scenario::from_toml("s.toml", &text).unwrap_err();
            assert_eq!(e.position, Some((3, 1)), "{e}");
            assert!(e.message.starts_with("design.rotor_diameter_m: "), "{e}");
            assert!(e.message.contains(needle) && e.message.len() < 200, "{e}");
        }
        // Outside the optimization box but a design: plan may evaluate it.
        assert!(Scenario::from_toml("s.toml", "[design]\nrotor_diameter_m = 30\n").is_ok());
    }

    #[test]
    fn the_design_is_checked_against_the_scenario_base() {
        let text =
            "[constants]\nbase_generator_rating_kw = 7000\n[design]\ngenerator_rating_kw = 50000\n";
        assert!(Scenario::from_toml("s.toml", text).is_ok(), "7.1 times a 7 MW base");
        let text = "[design]\ngenerator_rating_kw = 50000\n";
        assert!(Scenario::from_toml("s.toml", text).is_err(), "71 times the paper's 700 kW");
    }

    #[test]
    fn depth_count_is_bounded() {
        let text = format!("[planner]\ndepth_count = {}\n", MAX_DEPTH_COUNT + 1);
        let e = Scenario::from_toml("s.toml", &text).unwrap_err();
        assert_eq!(e.position, Some((2, 1)));
        assert!(e.message.contains("outside 2..=1000"), "{e}");
        let text = format!("[planner]\ndepth_count = {MAX_DEPTH_COUNT}\n");
        assert!(Scenario::from_toml("s.toml", &text).is_ok());
    }

    #[test]
    fn scenarios_over_a_megabyte_are_refused() {
        let text = format!("# {}\n", "x".repeat(MAX_SCENARIO_BYTES as usize));
        let e = Scenario::from_toml("big.toml", &text).unwrap_err();
        assert!(e.to_string().contains("limit of 1048576 bytes"), "{e}");
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("big.toml");
        std::fs::write(&path, &text).unwrap();
        let e = Scenario::from_path(&path).unwrap_err();
        assert!(e.to_string().contains("big.toml") && e.to_string().contains("1048576"), "{e}");
    }

    #[test]
    fn a_long_unknown_key_is_echoed_short() {
        let text = format!("[constants]\n{} = 1\n", "k".repeat(1_000_000));
        let e = Scenario::from_toml("s.toml", &text).unwrap_err();
        assert_eq!(e.position.map(|p| p.0), Some(2));
        assert!(e.message.contains("kkkk") && e.message.contains("1000000 characters"), "{e}");
        assert!(e.to_string().chars().count() <= input::MESSAGE_MAX_CHARS + 40, "{e}");
    }

    #[test]
    fn control_characters_in_a_scenario_are_escaped() {
        let e = Scenario::from_toml("s\x1b[2J.toml", "[planner]\nkind = \"\\u001b[31mdp\"\n")
            .unwrap_err()
            .to_string();
        assert!(!e.contains('\x1b'), "{e:?}");
        assert!(e.contains("s\\u{1b}[2J.toml") && e.contains("\\u{1b}[31mdp"), "{e}");
    }

    #[test]
    fn invalid_utf8_is_named_with_its_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("latin1.toml");
        std::fs::write(&path, b"[design]\n# caf\xe9\n").unwrap();
        let e = Scenario::from_path(&path).unwrap_err();
        assert_eq!(e.position, Some((2, 6)), "{e}");
        assert!(e.message.contains("UTF-8"), "{e}");
    }
}
