//! The rotor in the water (docs/model.md §12): the seabed, the rotor bound (the largest rotor
//! whose fit with its clearance holds 2 valid levels, or the band given), the rotor's base and
//! box, and the band the box's largest rotor flies in.

use super::{
    MIN_ROTOR_DIAMETER_M, SeabedSource, SiteData, SizedValue, SizingError, bound_name, kept, step,
};
use crate::input::approx;
use crate::model::{Constants, DesignVar};
use crate::session::{rotor_clearance_m, rotor_fit_m};

/// What the fit gives the rest of the sizing.
pub(super) struct Fit {
    /// The seed's constants with the seabed, the band and the rotor's base.
    pub(super) constants: Constants,
    /// Where the seabed came from.
    pub(super) seabed_source: SeabedSource,
    /// The rotor diameter's box, m.
    pub(super) rotor_box_m: (f64, f64),
    /// A single-depth record's one level, m, at which the turbine is held (docs/model.md §12,
    /// "A single-depth record"); `None` for a band.
    pub(super) held_m: Option<f64>,
}

/// The number of `levels` within [lo, hi].
fn levels_within(levels: &[f64], (lo, hi): (f64, f64)) -> usize {
    levels.iter().filter(|&&z| z >= lo && z <= hi).count()
}

/// The band a rotor of diameter `d_m` flies in: the fit under the seabed of `c` (the session's
/// own rule, [`rotor_fit_m`]) within the data's levels `[shallowest, deepest]`.
fn band_of(c: &Constants, d_m: f64, shallowest: f64, deepest: f64) -> (f64, f64) {
    let (top, bottom) = rotor_fit_m(c, d_m);
    (top.max(shallowest), bottom.min(deepest))
}

/// The rotor diameter with reach `reach_m` (d/2 + max(1 m, 0.1 d)), m: the inverse of the fit's
/// reach, 2 (r − 1) up to d = 10 m, r / 0.6 above.
fn diameter_of_reach(reach_m: f64) -> f64 {
    let at_ten = 10.0 / 2.0 + rotor_clearance_m(10.0);
    if reach_m <= at_ten { 2.0 * (reach_m - 1.0) } else { reach_m / 0.6 }
}

/// The largest rotor, to the centimetre below, for which `fits` holds, starting from the
/// analytic `estimate_m` and stepping down a centimetre while floating point says otherwise;
/// 0 when none of at least [`MIN_ROTOR_DIAMETER_M`] does.
fn largest_rotor_m(estimate_m: f64, fits: impl Fn(f64) -> bool) -> f64 {
    if !estimate_m.is_finite() {
        return 0.0;
    }
    let mut cm = (estimate_m * 100.0 + 1e-6).floor();
    let lowest = (MIN_ROTOR_DIAMETER_M * 100.0).round();
    // The estimate is exact up to rounding: a few steps at most.
    for _ in 0..100 {
        if cm < lowest {
            return 0.0;
        }
        if fits(cm / 100.0) {
            return cm / 100.0;
        }
        cm -= 1.0;
    }
    0.0
}

/// The seabed, the rotor bound, the rotor's base and box, and the band of `data`, each value
/// pushed onto `values` with its rule.
pub(super) fn fit(
    data: &SiteData<'_>,
    seed: &Constants,
    values: &mut Vec<SizedValue>,
) -> Result<Fit, SizingError> {
    let levels = &data.field.bin_depths_m;
    let (shallowest, deepest) = match (levels.first(), levels.last()) {
        (Some(&a), Some(&b)) => (a, b),
        _ => return Err(SizingError::Levels("there are none".into())),
    };
    // Seabed H.
    let (seabed_m, seabed_source) = match &data.seabed {
        Some((h, source)) => (*h, source.clone()),
        None => (deepest, SeabedSource::DeepestLevel),
    };
    if seabed_m < deepest {
        return Err(SizingError::SeabedAboveData { seabed_m, deepest_m: deepest });
    }
    values.push(kept("site.seabed", seabed_m, "m", format!("H: {}", seabed_source.words())));
    let mut c = seed.clone();
    c.seabed_depth_m = seabed_m;
    if let [z] = levels.as_slice() {
        return fit_held(data, seed, c, seabed_source, *z, values);
    }

    // The rotor bound and the band.
    let (bound_m, reach, bound_rule, why) = match data.band {
        Some((lo, hi)) => {
            let n = levels_within(levels, (lo, hi));
            if lo < shallowest || hi > deepest || n < 2 {
                return Err(SizingError::BandOutsideData {
                    band: (lo, hi),
                    levels: n,
                    shallowest_m: shallowest,
                    deepest_m: deepest,
                });
            }
            let reach = lo.min(seabed_m - hi);
            let fits = |d: f64| {
                let (top, bottom) = rotor_fit_m(&c, d);
                top <= lo && bottom >= hi
            };
            let bound = largest_rotor_m(diameter_of_reach(reach), fits);
            let rule = format!(
                "the largest rotor (to the cm) whose fit, d/2 + c below the surface to d/2 + c \
                 above the seabed, holds the band {}–{} m given by --band",
                approx(lo),
                approx(hi)
            );
            let why = format!(
                "the band {}–{} m given by --band has {} m of water above it and {} m below it",
                approx(lo),
                approx(hi),
                approx(lo),
                approx(seabed_m - hi)
            );
            (bound, reach, rule, why)
        }
        None => {
            // The best pair of neighbouring levels: the largest reach r for which both lie
            // within [r, H − r].
            let (reach, pair_m) = levels
                .windows(2)
                .map(|w| (w[0].min(seabed_m - w[1]), (w[0], w[1])))
                .fold((f64::NEG_INFINITY, (f64::NAN, f64::NAN)), |best, x| {
                    if x.0 > best.0 { x } else { best }
                });
            let fits = |d: f64| levels_within(levels, band_of(&c, d, shallowest, deepest)) >= 2;
            let bound = largest_rotor_m(diameter_of_reach(reach), fits);
            let rule = format!(
                "the largest rotor (to the cm) whose fit, d/2 + c below the surface to d/2 + c \
                 above the seabed with c = max(1 m, 0.1 d), holds 2 valid levels of the data \
                 ({} and {} m)",
                approx(pair_m.0),
                approx(pair_m.1)
            );
            let why = format!(
                "the best pair of neighbouring levels, {} and {} m, has {} m of water above it \
                 and {} m below it",
                approx(pair_m.0),
                approx(pair_m.1),
                approx(pair_m.0),
                approx(seabed_m - pair_m.1)
            );
            (bound, reach, rule, why)
        }
    };
    if bound_m < MIN_ROTOR_DIAMETER_M {
        return Err(no_rotor_fits((shallowest, deepest), seabed_m, reach, why));
    }
    values.push(step("rotor_bound_m", bound_m, "m", bound_rule));
    let (d_b, d_lo, d_hi) = rotor_box(seed, bound_m, "the band", values);
    let clearance = rotor_clearance_m(d_hi);
    values.push(step(
        "clearance_m",
        clearance,
        "m",
        format!("c = max(1 m, 0.1 d) for the box's largest rotor, {} m", approx(d_hi)),
    ));
    let (z_lo, z_hi) = match data.band {
        Some(band) => band,
        None => band_of(&c, d_hi, shallowest, deepest),
    };
    let band_rule = match data.band {
        Some(_) => "given by --band".to_string(),
        None => {
            let (top, bottom) = rotor_fit_m(&c, d_hi);
            format!(
                "the data's valid levels {}–{} m within the fit of the box's largest rotor, {}–{} \
                 m (d/2 + c from the surface and from the seabed)",
                approx(shallowest),
                approx(deepest),
                approx(top),
                approx(bottom)
            )
        }
    };
    values.push(kept("site.band[0]", z_lo, "m", format!("z_min: {band_rule}")));
    values.push(kept("site.band[1]", z_hi, "m", format!("z_max: {band_rule}")));
    (c.min_depth_m, c.max_depth_m) = (z_lo, z_hi);
    c.base_rotor_diameter_m = d_b;
    Ok(Fit { constants: c, seabed_source, rotor_box_m: (d_lo, d_hi), held_m: None })
}

/// The refusal of data whose `levels` (shallowest, deepest, m) over `seabed_m` leave a reach
/// of `reach_m` for a rotor, `why` in words.
fn no_rotor_fits(levels: (f64, f64), seabed_m: f64, reach_m: f64, why: String) -> SizingError {
    SizingError::NoRotorFits {
        shallowest_m: levels.0,
        deepest_m: levels.1,
        seabed_m,
        bound_m: diameter_of_reach(reach_m).max(0.0),
        why,
    }
}

/// The rotor's base and box scaled from the seed's to the rotor bound `bound_m`, each pushed
/// onto `values` with its rule.
/// `flies_in` names where the turbine flies, for the rule of the box's top (`the band`).
fn rotor_box(
    seed: &Constants,
    bound_m: f64,
    flies_in: &str,
    values: &mut Vec<SizedValue>,
) -> (f64, f64, f64) {
    let seed_d = seed.base_rotor_diameter_m;
    let d_b = seed_d.min(bound_m);
    values.push(kept(
        "constants.base_rotor_diameter_m",
        d_b,
        "m",
        format!("d_b = min({} m, the rotor bound {} m)", approx(seed_d), approx(bound_m)),
    ));
    let seed_box = seed.design_box();
    let (lo_f, hi_f) = (
        seed_box.lower[DesignVar::RotorDiameter] / seed_d,
        seed_box.upper[DesignVar::RotorDiameter] / seed_d,
    );
    let (d_lo, d_hi) = (lo_f * d_b, (hi_f * d_b).min(bound_m));
    values.push(kept(
        &bound_name(DesignVar::RotorDiameter, 0),
        d_lo,
        "m",
        format!("the seed box's factor {} of d_b", approx(lo_f)),
    ));
    values.push(kept(
        &bound_name(DesignVar::RotorDiameter, 1),
        d_hi,
        "m",
        format!(
            "min(the seed box's factor {} of d_b, the rotor bound {} m): every rotor of the box \
             fits {flies_in}",
            approx(hi_f),
            approx(bound_m)
        ),
    ));
    (d_b, d_lo, d_hi)
}

/// [`fit`] of a single-depth record, its one level at `z_m` (docs/model.md §12, "A
/// single-depth record"): the turbine is held there, so the rotor bound is the largest rotor
/// whose fit holds that depth, and the scenario's band is the water column that hold uses.
fn fit_held(
    data: &SiteData<'_>,
    seed: &Constants,
    mut c: Constants,
    seabed_source: SeabedSource,
    z_m: f64,
    values: &mut Vec<SizedValue>,
) -> Result<Fit, SizingError> {
    let seabed_m = c.seabed_depth_m;
    if data.band.is_some() {
        return Err(SizingError::BandOnOneLevel { level_m: z_m });
    }
    let reach = z_m.min(seabed_m - z_m);
    let fits = |d: f64| {
        let (top, bottom) = rotor_fit_m(&c, d);
        top <= z_m && z_m <= bottom
    };
    let bound_m = largest_rotor_m(diameter_of_reach(reach), fits);
    if bound_m < MIN_ROTOR_DIAMETER_M {
        let why = format!(
            "the record's one level, {} m, has {} m of water above it and {} m below it",
            approx(z_m),
            approx(z_m),
            approx(seabed_m - z_m)
        );
        return Err(no_rotor_fits((z_m, z_m), seabed_m, reach, why));
    }
    values.push(step(
        "rotor_bound_m",
        bound_m,
        "m",
        format!(
            "the largest rotor (to the cm) whose fit, d/2 + c below the surface to d/2 + c above \
             the seabed with c = max(1 m, 0.1 d), holds the record's one level, {} m",
            approx(z_m)
        ),
    ));
    let (d_b, d_lo, d_hi) = rotor_box(seed, bound_m, "the depth held", values);
    values.push(kept(
        "planner.hold_depth_m",
        z_m,
        "m",
        "the record's one level: a single-depth record is planned and co-designed held there \
         (planner.kind = hold, docs/model.md §7)"
            .to_string(),
    ));
    // Hold's band is the water column (docs/model.md §7), as the scenario reads it back.
    (c.min_depth_m, c.max_depth_m) = (0.0, seabed_m);
    c.base_rotor_diameter_m = d_b;
    Ok(Fit { constants: c, seabed_source, rotor_box_m: (d_lo, d_hi), held_m: Some(z_m) })
}
