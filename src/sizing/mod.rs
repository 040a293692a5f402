//! Sizing the turbine to another site (docs/model.md §12, this project's rules): from a
//! regularized current field (its valid depth levels and its speeds), the seabed and where it
//! came from, every value a scenario needs to describe a turbine made for that water, each with
//! the rule that gave it and the numbers it used. Pure: nothing here reads or writes a file;
//! `octcd site` ([`crate::commands::site`]) reads the data and writes the scenario
//! ([`scenario_toml`]).
//!
//! The seed turbine's values (the 20 m rotor, 700 kW, 31.215 m³, kappa1 0.65 s/m, v_eq 1.6
//! m/s, the 607 m cable) are read from [`Constants::default`], never written here again.

mod fit;
mod scenario;
mod stats;

pub use scenario::scenario_toml;
pub use stats::rated_speed_m_s;

use serde::Serialize;

use crate::field::CurrentField;
use crate::input::approx;
use crate::model::{Constants, Design, DesignVar};
use stats::{nearest_rank, speeds_at_middle};

/// Smallest rotor diameter sized, m: a rotor under a metre is an instrument, not a turbine,
/// and water that leaves room for none is refused (this project's choice).
pub const MIN_ROTOR_DIAMETER_M: f64 = 1.0;

/// Slowest median speed at the nominal depth sized to, m/s: below 5 cm/s a rotor makes under
/// a ten-thousandth of its power at the seed's 1.6 m/s, and the tank (∝ v_eq²) vanishes (this
/// project's choice).
pub const MIN_NOMINAL_SPEED_M_S: f64 = 0.05;

/// The percentile of the speed at the nominal depth that sets the generator's rating, v_r
/// (docs/model.md §12).
pub const RATED_SPEED_PERCENTILE: f64 = 0.95;

/// Where the seabed depth H came from.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SeabedSource {
    /// `--seabed M`.
    Flag,
    /// The file (a bathymetry or `sea_floor_depth_below_sea_surface` variable, a water-depth
    /// attribute, an ADCP's water depth), in the reader's words (``variable `deptho` ``).
    File(String),
    /// The deepest valid level of the data.
    DeepestLevel,
}

impl SeabedSource {
    /// Where it came from, in words, for the rule of H.
    fn words(&self) -> String {
        match self {
            SeabedSource::Flag => "given by --seabed".to_string(),
            SeabedSource::File(what) => format!("from the file, its {what}"),
            SeabedSource::DeepestLevel => {
                "the deepest valid level of the data (no --seabed, no bathymetry in the file)"
                    .to_string()
            }
        }
    }
}

/// What the sizing starts from.
#[derive(Debug, Clone)]
pub struct SiteData<'a> {
    /// The regularized field: its bins are the data's valid depth levels.
    pub field: &'a CurrentField,
    /// The seabed depth H, m, and where it came from; `None`: the deepest valid level.
    pub seabed: Option<(f64, SeabedSource)>,
    /// `--band MIN:MAX`, m: the band, instead of the one the data and the fit give.
    pub band: Option<(f64, f64)>,
    /// v_r,FL: the 95th percentile speed of the seed's default record at its nominal depth,
    /// m/s ([`rated_speed_m_s`] of the embedded record).
    pub reference_rated_speed_m_s: f64,
}

/// One derived value: its name (the scenario's key where it is written there), its value and
/// unit, and the rule that gave it with the numbers used.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SizedValue {
    /// The value's name: the scenario's key (`constants.nominal_speed_m_s`, `site.band[0]`,
    /// `bounds.rotor_diameter_m[1]`) where the scenario holds it, else a name of its own.
    pub name: String,
    /// Whether the scenario holds it (else it is a step of a rule, shown for the numbers).
    pub in_scenario: bool,
    /// The value, in its unit.
    pub value: f64,
    /// The unit (`m`, `m/s`, `kW`, `m³`, `kg`, `s/m`).
    pub unit: &'static str,
    /// The rule, one sentence with its numbers.
    pub rule: String,
}

/// What the sizing derived: the constants and the design box of a scenario sized to the data,
/// and every value with its rule.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sizing {
    /// Where the seabed came from.
    pub seabed_source: SeabedSource,
    /// A single-depth record's one level, m: the scenario holds the turbine there
    /// (`planner.kind = "hold"`, docs/model.md §12 "A single-depth record"); absent for a band.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hold_depth_m: Option<f64>,
    /// The seed's constants with every derived value.
    #[serde(skip)]
    pub constants: Constants,
    /// The rotor diameter's box, m.
    pub rotor_bounds_m: (f64, f64),
    /// The cable length's box, m.
    pub cable_bounds_m: (f64, f64),
    /// Every derived value with its rule, in the order derived.
    pub values: Vec<SizedValue>,
}

/// Why the data cannot be sized to.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SizingError {
    /// A seabed above some of the data's levels.
    #[error(
        "{} m is above the deepest valid level of the data at {} m: the seabed lies below the \
         water measured",
        approx(*.seabed_m),
        approx(*.deepest_m)
    )]
    SeabedAboveData {
        /// H, m.
        seabed_m: f64,
        /// The deepest valid level, m.
        deepest_m: f64,
    },
    /// A given band outside the data's valid levels, or holding fewer than two of them.
    #[error(
        "{}:{} m holds {levels} of the data's valid levels ({}–{} m); the band must lie within \
         them and hold at least 2 (docs/model.md §12)",
        approx(.band.0),
        approx(.band.1),
        approx(*.shallowest_m),
        approx(*.deepest_m)
    )]
    BandOutsideData {
        /// The band, m.
        band: (f64, f64),
        /// Levels inside it.
        levels: usize,
        /// The shallowest valid level, m.
        shallowest_m: f64,
        /// The deepest valid level, m.
        deepest_m: f64,
    },
    /// A band given for a single-depth record, which is held at its one level.
    #[error(
        "sets a band of depths, and the record has one level, at {} m, at which the scenario \
         holds the turbine (docs/model.md §12); leave it out",
        approx(*.level_m)
    )]
    BandOnOneLevel {
        /// The record's one level, m.
        level_m: f64,
    },
    /// No rotor of [`MIN_ROTOR_DIAMETER_M`] or more fits the water with its clearance.
    #[error(
        "no rotor of at least {} m fits these data: a rotor of diameter d needs d/2 + max(1 m, \
         0.1 d) of water above and below it{}, and the data's {} over a seabed at {} m {} \
         room for {} ({}); give a deeper --seabed or other data",
        approx(MIN_ROTOR_DIAMETER_M),
        if .shallowest_m == .deepest_m { "" } else { " and 2 valid levels between" },
        if .shallowest_m == .deepest_m {
            format!("one level, at {} m,", approx(*.shallowest_m))
        } else {
            format!("levels {}–{} m", approx(*.shallowest_m), approx(*.deepest_m))
        },
        approx(*.seabed_m),
        if .shallowest_m == .deepest_m { "leaves" } else { "leave" },
        if *.bound_m > 0.0 { format!("a {} m rotor at most", approx(*.bound_m)) } else { "none".to_string() },
        .why
    )]
    NoRotorFits {
        /// The shallowest valid level, m.
        shallowest_m: f64,
        /// The deepest valid level, m.
        deepest_m: f64,
        /// H, m.
        seabed_m: f64,
        /// The largest rotor that would fit, m (0 or less: none).
        bound_m: f64,
        /// What limits it, in words.
        why: String,
    },
    /// Water too slow at the nominal depth.
    #[error(
        "the median speed at the nominal depth, {} m (the band's middle, or a single-depth \
         record's level), is {} m/s over the record, under the {} m/s a turbine can be sized to \
         (docs/model.md §12)",
        approx(*.depth_m),
        approx(*.speed_m_s),
        approx(MIN_NOMINAL_SPEED_M_S)
    )]
    TooSlow {
        /// z_eq, m.
        depth_m: f64,
        /// v_eq, m/s.
        speed_m_s: f64,
    },
    /// The field's levels cannot be interpolated at the band (a field built by hand).
    #[error("the field's depth levels: {0}")]
    Levels(String),
    /// The derived constants break a rule of the model (docs/cli.md "Model constants").
    #[error("the sized constants break a rule: {0}")]
    Constants(String),
}

/// The name of bound `end` (0 lower, 1 upper) of `var` in the scenario: `bounds.FIELD[end]`.
fn bound_name(var: DesignVar, end: usize) -> String {
    format!("bounds.{}[{end}]", var.field())
}

/// A [`SizedValue`] written into the scenario.
fn kept(name: &str, value: f64, unit: &'static str, rule: String) -> SizedValue {
    SizedValue { name: name.to_string(), in_scenario: true, value, unit, rule }
}

/// A [`SizedValue`] that is a step of a rule.
fn step(name: &str, value: f64, unit: &'static str, rule: String) -> SizedValue {
    SizedValue { name: name.to_string(), in_scenario: false, value, unit, rule }
}

/// Sizes the turbine to `data` by the rules of docs/model.md §12, from the seed's `seed`
/// constants (the scenario's others stay theirs).
pub fn size(data: &SiteData<'_>, seed: &Constants) -> Result<Sizing, SizingError> {
    let mut values = Vec::new();
    let fit::Fit { constants: mut c, seabed_source, rotor_box_m: (d_lo, d_hi), held_m } =
        fit::fit(data, seed, &mut values)?;
    let field = data.field;
    // The band the turbine flies in: a single-depth record's one level (held there).
    let (z_lo, z_hi) = held_m.map_or((c.min_depth_m, c.max_depth_m), |z| (z, z));
    let (seabed_m, d_b) = (c.seabed_depth_m, c.base_rotor_diameter_m);
    let seed_d = seed.base_rotor_diameter_m;

    // The nominal point.
    let (z_eq, speeds) = match held_m {
        Some(z) => (z, field.speed_m_s.clone()),
        None => speeds_at_middle(field, &c, (z_lo, z_hi))?,
    };
    let steps = speeds.len();
    values.push(kept(
        "constants.nominal_depth_m",
        z_eq,
        "m",
        match held_m {
            Some(_) => "z_eq: the depth held".to_string(),
            None => format!("z_eq: the band's middle, ({} + {}) / 2", approx(z_lo), approx(z_hi)),
        },
    ));
    let v_eq = nearest_rank(&speeds, 0.5);
    if v_eq.is_nan() || v_eq < MIN_NOMINAL_SPEED_M_S {
        return Err(SizingError::TooSlow { depth_m: z_eq, speed_m_s: v_eq });
    }
    values.push(kept(
        "constants.nominal_speed_m_s",
        v_eq,
        "m/s",
        match held_m {
            Some(_) => {
                format!("v_eq: the median speed (nearest rank) over the record's {steps} steps")
            }
            None => format!(
                "v_eq: the median speed (nearest rank) at z_eq over the record's {steps} steps, \
                 interpolated between levels"
            ),
        },
    ));
    let v_r = nearest_rank(&speeds, RATED_SPEED_PERCENTILE);
    values.push(step(
        "rated_speed_m_s",
        v_r,
        "m/s",
        format!("v_r: the 95th percentile speed (nearest rank) at z_eq over {steps} steps"),
    ));
    let v_r_fl = data.reference_rated_speed_m_s;
    values.push(step(
        "reference_rated_speed_m_s",
        v_r_fl,
        "m/s",
        format!(
            "v_r,FL: the same statistic of the embedded default record at its z_eq, {} m",
            approx(seed.nominal_depth_m)
        ),
    ));

    // The cable.
    let l_b = seabed_m - z_lo;
    values.push(kept(
        "constants.base_cable_length_m",
        l_b,
        "m",
        format!(
            "L_b = H − z_min = {} − {}: the base cable just reaches the {}",
            approx(seabed_m),
            approx(z_lo),
            if held_m.is_some() { "depth held" } else { "band's top" }
        ),
    ));
    let seed_box = seed.design_box();
    let seed_l = seed.base_cable_length_m;
    let cable_factor = |bound: f64| bound / seed_l;
    let (l_lo_f, l_hi_f) = (
        cable_factor(seed_box.lower[DesignVar::CableLength]),
        cable_factor(seed_box.upper[DesignVar::CableLength]),
    );
    let l_lo = (l_lo_f * l_b).max(seabed_m - z_eq);
    let l_hi = l_hi_f * l_b;
    values.push(kept(
        &bound_name(DesignVar::CableLength, 0),
        l_lo,
        "m",
        format!(
            "max(the seed box's factor {} of L_b, H − z_eq = {} m): the shortest cable of the \
             box still reaches the {}",
            approx(l_lo_f),
            approx(seabed_m - z_eq),
            if held_m.is_some() { "depth held" } else { "band's middle" }
        ),
    ));
    values.push(kept(
        &bound_name(DesignVar::CableLength, 1),
        l_hi,
        "m",
        format!("the seed box's factor {} of L_b", approx(l_hi_f)),
    ));

    // The buoyancy and the bases, scaled from the seed.
    let area = (d_b / seed_d).powi(2);
    let kappa1 =
        seed.fill_per_speed_s_per_m * (l_b / seed_l) * area * (v_eq / seed.nominal_speed_m_s);
    values.push(kept(
        "constants.fill_per_speed_s_per_m",
        kappa1,
        "s/m",
        format!(
            "kappa1 = {} s/m × L_b/{} × (d_b/{})² × (v_eq/{}) = {} × {} × {} × {}",
            approx(seed.fill_per_speed_s_per_m),
            approx(seed_l),
            approx(seed_d),
            approx(seed.nominal_speed_m_s),
            approx(seed.fill_per_speed_s_per_m),
            approx(l_b / seed_l),
            approx(area),
            approx(v_eq / seed.nominal_speed_m_s)
        ),
    ));
    let pg_b = seed.base_generator_rating_kw * area * (v_r / v_r_fl).powi(3);
    values.push(kept(
        "constants.base_generator_rating_kw",
        pg_b,
        "kW",
        format!(
            "Pg_b = {} kW × (d_b/{})² × (v_r/v_r,FL)³ = {} × {} × ({} / {})³",
            approx(seed.base_generator_rating_kw),
            approx(seed_d),
            approx(seed.base_generator_rating_kw),
            approx(area),
            approx(v_r),
            approx(v_r_fl)
        ),
    ));
    let nu_b = seed.base_tank_volume_m3 * area * (v_eq / seed.nominal_speed_m_s).powi(2);
    values.push(kept(
        "constants.base_tank_volume_m3",
        nu_b,
        "m³",
        format!(
            "nu_b = {} m³ × (d_b/{})² × (v_eq/{})² = {} × {} × {}²",
            approx(seed.base_tank_volume_m3),
            approx(seed_d),
            approx(seed.nominal_speed_m_s),
            approx(seed.base_tank_volume_m3),
            approx(area),
            approx(v_eq / seed.nominal_speed_m_s)
        ),
    ));

    // The masses: the seed's mass model (docs/model.md §3) at the sized base design, so that
    // every design weighs what it weighed before.
    let base = Design::from_fn(|var| match var {
        DesignVar::RotorDiameter => d_b,
        DesignVar::GeneratorRating => pg_b,
        DesignVar::TankVolume => nu_b,
        DesignVar::CableLength => l_b,
    });
    let mass = seed.mass(&base);
    let m_r = mass.part_kg(DesignVar::RotorDiameter);
    let m_g = mass.part_kg(DesignVar::GeneratorRating);
    let m_tank = mass.part_kg(DesignVar::TankVolume);
    values.push(kept(
        "constants.base_rotor_mass_kg",
        m_r,
        "kg",
        format!(
            "m_r(d_b) = {} (d_b/2)^{} (docs/model.md §3)",
            approx(seed.rotor_mass_coeff),
            approx(seed.rotor_mass_exponent)
        ),
    ));
    values.push(kept(
        "constants.base_generator_mass_kg",
        m_g,
        "kg",
        format!(
            "m_g(Pg_b) = {} Pg_b^{} (docs/model.md §3)",
            approx(seed.generator_mass_coeff),
            approx(seed.generator_mass_exponent)
        ),
    ));
    values.push(kept(
        "constants.base_tank_mass_kg",
        m_tank,
        "kg",
        format!(
            "m_B(nu_b) = {} + {} (nu_b − {}) (docs/model.md §3)",
            approx(seed.base_tank_mass_kg),
            approx(seed.tank_mass_per_volume_kg_m3),
            approx(seed.base_tank_volume_m3)
        ),
    ));
    values.push(kept(
        "constants.base_total_mass_kg",
        mass.total_kg,
        "kg",
        format!(
            "m_t of docs/model.md §3 at the sized base design: {} kg with the parts' differences \
             and the cable's {} kg/m; the hull's share is the seed's",
            approx(seed.base_total_mass_kg),
            approx(seed.cable_mass_per_length_kg_m)
        ),
    ));

    c.nominal_depth_m = z_eq;
    c.nominal_speed_m_s = v_eq;
    c.base_cable_length_m = l_b;
    c.fill_per_speed_s_per_m = kappa1;
    c.base_rotor_diameter_m = d_b;
    c.base_generator_rating_kw = pg_b;
    c.base_tank_volume_m3 = nu_b;
    c.base_rotor_mass_kg = m_r;
    c.base_generator_mass_kg = m_g;
    c.base_tank_mass_kg = m_tank;
    c.base_total_mass_kg = mass.total_kg;
    c.validate().map_err(|e| {
        SizingError::Constants(format!(
            "constants.{} {} {}",
            e.field,
            crate::input::number(e.value),
            e.reason
        ))
    })?;
    Ok(Sizing {
        seabed_source,
        hold_depth_m: held_m,
        constants: c,
        rotor_bounds_m: (d_lo, d_hi),
        cable_bounds_m: (l_lo, l_hi),
        values,
    })
}

#[cfg(test)]
mod tests;
