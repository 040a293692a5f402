//! The scenario a sizing writes (docs/cli.md `site`): an ordinary scenario TOML, made with
//! serde, that [`crate::scenario::Scenario`] reads back: `[site] band, seabed`, the derived
//! `[constants]` and the `[bounds]` of the rotor and the cable, under a comment naming the data.

use std::collections::BTreeMap;

use serde::Serialize;

use super::Sizing;
use crate::model::DesignVar;
use crate::names::Named;
use crate::scenario::PlannerName;

/// The file as TOML lays it out.
#[derive(Serialize)]
struct ScenarioFile {
    #[serde(skip_serializing_if = "Option::is_none")]
    planner: Option<PlannerTable>,
    site: SiteTable,
    constants: toml::Table,
    bounds: BTreeMap<&'static str, [f64; 2]>,
}

/// `[site]`: no band for a turbine held at one depth.
#[derive(Serialize)]
struct SiteTable {
    #[serde(skip_serializing_if = "Option::is_none")]
    band: Option<[f64; 2]>,
    seabed: f64,
}

/// `[planner]` of a single-depth record: held at its one level.
#[derive(Serialize)]
struct PlannerTable {
    kind: &'static str,
    hold_depth_m: f64,
}

/// The scenario of `sizing` as TOML text, after a comment naming `sized_to` (the data, as
/// reports name them): the constants the sizing derived (every `constants.` value of its
/// list), the band and the seabed under `[site]` (for a single-depth record, the seabed, and
/// `[planner]` holding the turbine at its level), the rotor's and the cable's box.
pub fn scenario_toml(sizing: &Sizing, sized_to: &str) -> Result<String, toml::ser::Error> {
    let all = toml::Table::try_from(&sizing.constants)?;
    let derived: Vec<&str> =
        sizing.values.iter().filter_map(|v| v.name.strip_prefix("constants.")).collect();
    let constants = all.into_iter().filter(|(key, _)| derived.contains(&key.as_str())).collect();
    let c = &sizing.constants;
    let file = ScenarioFile {
        planner: sizing
            .hold_depth_m
            .map(|hold_depth_m| PlannerTable { kind: PlannerName::Hold.name(), hold_depth_m }),
        site: SiteTable {
            band: sizing.hold_depth_m.is_none().then_some([c.min_depth_m, c.max_depth_m]),
            seabed: c.seabed_depth_m,
        },
        constants,
        bounds: BTreeMap::from([
            (DesignVar::RotorDiameter.field(), [sizing.rotor_bounds_m.0, sizing.rotor_bounds_m.1]),
            (DesignVar::CableLength.field(), [sizing.cable_bounds_m.0, sizing.cable_bounds_m.1]),
        ]),
    };
    let body = toml::to_string(&file)?;
    // The name is escaped: a newline in it cannot end the comment.
    Ok(format!(
        "# Sized by octcd site to {} (docs/model.md §12); octcd site prints each value's rule.\n\n{body}",
        crate::input::escape(sized_to)
    ))
}
