//! What a session checks of the site (docs/model.md §7, §12): the rotor's fit in the band over
//! the seabed, the seabed a file gives, what `--planner hold` holds, and the design's ranges.

use super::{Model, Source};
use crate::currents::Provenance;
use crate::error::Error;
use crate::field::{CurrentField, Resampling};
use crate::model::{Constants, Design};
use crate::param::Param;
use crate::request::ModelRequest;
use crate::scenario::{PlannerName, Scenario};

/// The clearance a rotor of diameter `d` m keeps from the surface and from the seabed, m
/// (docs/model.md §12): max(1 m, 0.1 d).
pub fn rotor_clearance_m(d: f64) -> f64 {
    (0.1 * d).max(1.0)
}

/// The depths at which a rotor of diameter `d` m can fly under the constants' seabed, m
/// (docs/model.md §12): from d/2 + c below the surface to d/2 + c above the seabed.
pub fn rotor_fit_m(constants: &Constants, d: f64) -> (f64, f64) {
    let reach = d / 2.0 + rotor_clearance_m(d);
    (reach, constants.seabed_depth_m - reach)
}

/// `Ok` if a rotor of diameter `d` m (from `source`) fits the band of `constants` with its
/// clearance, the surface above it and the seabed below (docs/model.md §12); else the
/// numbers that refuse it. Under `--planner hold` (`hold` the depth held, m) the band is that
/// one depth (docs/model.md §7, "The fixed-depth evaluation").
pub(super) fn check_fit(
    constants: &Constants,
    d: f64,
    source: &Source,
    hold: Option<f64>,
) -> Result<(), Error> {
    let (top, bottom) = rotor_fit_m(constants, d);
    let (z_min, z_max) = hold.map_or((constants.min_depth_m, constants.max_depth_m), |z| (z, z));
    if z_min >= top && z_max <= bottom {
        return Ok(());
    }
    use crate::input::rounded;
    let clearance = rotor_clearance_m(d);
    let reach = match top <= bottom {
        true => format!("it flies only from {} to {} m", rounded(top), rounded(bottom)),
        false => format!(
            "it needs {} m of water, more than the seabed's depth",
            rounded(d + 2.0 * clearance)
        ),
    };
    let (band, other) = match hold {
        Some(z) => (format!("the depth {} m it holds", rounded(z)), "--hold-depth"),
        None => (format!("the band {}–{} m", rounded(z_min), rounded(z_max)), "--band"),
    };
    Err(source.error(format_args!(
        "a {} m rotor does not fit {band} over a seabed at {} m: with its clearance of \
         {} m {reach}; give a smaller rotor, another {other} or --seabed, or size the turbine to \
         the data with octcd site",
        rounded(d),
        rounded(constants.seabed_depth_m),
        rounded(clearance),
    )))
}

/// Where the seabed comes from: `--seabed`, the scenario, else the seabed the file gives
/// (`provenance.seabed`, applied to `model`'s constants and checked with the design's fit), else
/// the defaults; in words, for the reports.
pub(super) fn seabed_of_file(
    model: &mut Model,
    request: &ModelRequest,
    text: &Option<(String, String)>,
    provenance: &Provenance,
    data: &str,
) -> Result<String, Error> {
    let in_scenario = text.as_ref().and_then(|(file, text)| {
        let place = crate::scenario::find_key(text, "site", "seabed")
            .or_else(|| crate::scenario::find_key(text, "constants", "seabed_depth_m"))?;
        Some(format!("{file}, line {}", place.0))
    });
    let constants = &mut model.scenario.constants;
    let depth = crate::input::rounded(constants.seabed_depth_m);
    if request.seabed.is_some() {
        return Ok(format!("--seabed {depth}"));
    }
    if let Some(place) = in_scenario {
        return Ok(format!("the scenario ({place})"));
    }
    let Some(seabed) = &provenance.seabed else {
        return Ok("the defaults (docs/model.md §1)".into());
    };
    let named = crate::input::path(data);
    let source = format!("{named}: {}", seabed.source);
    constants.seabed_depth_m = seabed.depth_m;
    if model.scenario.planner.kind == PlannerName::Hold {
        // The band of hold is the water column (Session::prepare).
        constants.max_depth_m = seabed.depth_m;
    }
    constants.validate().map_err(|e| {
        Error::data(
            format_args!("{source}"),
            format_args!(
                "the seabed at {} m from the file: {} {} {}; give --band, or --seabed",
                crate::input::rounded(seabed.depth_m),
                e.field,
                crate::input::number(e.value),
                e.reason
            ),
        )
    })?;
    if model.scenario.planner.kind != PlannerName::Hold {
        let d = model.design.rotor_diameter_m();
        check_fit(&model.scenario.constants, d, &model.design_source, None)?;
    }
    Ok(source)
}

/// Refuses what `--planner hold` does not use, and `--hold-depth` without it: a value that
/// would be taken silently (docs/cli.md, `--hold-depth`).
pub(super) fn check_hold(
    scenario: &Scenario,
    request: &ModelRequest,
    planner: &Source,
) -> Result<(), Error> {
    let hold = scenario.planner.kind == PlannerName::Hold;
    if !hold && request.hold_depth.is_some() {
        return Err(Error::input(
            Param::HoldDepth,
            format_args!(
                "only --planner hold holds a depth, and the planner is {} ({planner})",
                scenario.planner.kind
            ),
        ));
    }
    if hold && request.band.is_some() {
        return Err(Error::input(
            Param::Band,
            "is the band the planners move the turbine in, and --planner hold holds one \
             depth: give it with --hold-depth",
        ));
    }
    Ok(())
}

/// The depth `--planner hold` holds on `field` (from `named`): `--hold-depth` (or the
/// scenario's `planner.hold_depth_m`), which the reader required the bins to cover, else the
/// record's one depth; a record of several depths without one is refused (docs/model.md §7,
/// "The fixed-depth evaluation").
pub(super) fn held_depth(
    model: &Model,
    field: &CurrentField,
    resampling: &Resampling,
    named: &str,
) -> Result<f64, Error> {
    // Every bin of the record, the unusable ones too: a record of many bins of which one is
    // usable is not a single-depth record.
    let bins: Vec<f64> = resampling.bins.iter().map(|b| b.depth_m).collect();
    match (model.scenario.planner.hold_depth_m, field.bin_depths_m.as_slice(), bins.as_slice()) {
        (Some(z), _, _) => Ok(z),
        (None, [z], [_]) => Ok(*z),
        (None, _, _) => Err(model.planner_source.error(format_args!(
            "{named} has {} depth bins, from {} to {} m: give the depth to hold with \
             --hold-depth M",
            bins.len(),
            crate::input::approx(bins.first().copied().unwrap_or(f64::NAN)),
            crate::input::approx(bins.last().copied().unwrap_or(f64::NAN)),
        ))),
    }
}

/// `design` checked against the physical ranges of `constants`, an error from `source`.
pub(super) fn check_design(
    constants: &Constants,
    design: &Design,
    source: &Source,
) -> Result<(), Error> {
    constants
        .validate_design(design)
        .map_err(|e| source.error(format_args!("{} {}", e.field, e.reason)))
}
