//! The rules [`Constants::validate`] walks (docs/cli.md "Validation rules", "Model constants"):
//! the physical limits they cite, then one row per rule, as data. Each row names the constant it
//! blames, reads its value, and says what is wrong; the first rule a set of constants breaks is
//! the error, so the order of the rows is the order of the checks: every constant's range, then
//! the rules that tie constants together (which may then rely on every value being in range).

use super::design::base_part_mass_kg;
use super::{Constants, DesignVar};

/// The Betz limit 16/27: no turbine in an open flow extracts more of the kinetic energy flux
/// (Betz 1920), so it bounds the power coefficient cp.
pub const BETZ_LIMIT: f64 = 16.0 / 27.0;

/// Deepest water there is, m: the Challenger Deep is about 10 935 m. Bounds every depth (depth
/// bins of current data, z_min, z_max, z_eq).
pub const MAX_OCEAN_DEPTH_M: f64 = 11_000.0;

/// Fastest plausible current speed, m/s: five times the Florida Current's core speed
/// (docs/model.md §10); a speed above it is a unit or parsing error, not an ocean current. Bounds current data
/// and v_eq.
pub const MAX_CURRENT_SPEED_M_S: f64 = 10.0;

/// Water densities accepted, kg/m³: fresh water is 1000, the open ocean 1020–1030, the Dead
/// Sea about 1240; a value outside is a unit error (g/cm³ for instance).
pub const WATER_DENSITY_RANGE_KG_M3: (f64, f64) = (950.0, 1300.0);

/// Largest base rotor diameter, m: twice the largest wind rotors (about 250 m).
pub const MAX_BASE_ROTOR_DIAMETER_M: f64 = 500.0;

/// Largest base generator rating, kW: 1 GW, a power station.
pub const MAX_BASE_GENERATOR_RATING_KW: f64 = 1e6;

/// Largest base tank volume, m³: a cube 46 m on a side.
pub const MAX_BASE_TANK_VOLUME_M3: f64 = 1e5;

/// Largest base total mass, kg: above the displacement of the largest ship ever built (about
/// 6.6e8 kg).
pub const MAX_TOTAL_MASS_KG: f64 = 1e9;

/// Largest exponent of the rotor and generator mass laws: masses of scaled designs grow like
/// size to a power between 1 and 3 (Table I: 2.9158 and 0.9223).
pub const MAX_MASS_EXPONENT: f64 = 5.0;

/// Longest base mooring cable, m: twice the deepest ocean.
pub const MAX_CABLE_LENGTH_M: f64 = 20_000.0;

/// Heaviest cable per length, kg/m: 1 t/m, a chain of about 200 mm.
pub const MAX_CABLE_MASS_PER_LENGTH_KG_M: f64 = 1000.0;

/// How far the rotor and generator mass laws may put the base design's part masses from the
/// base part masses m_r_b, m_g_b, as a factor either way.
pub const MASS_LAW_BASE_FACTOR: f64 = 10.0;

/// Largest fill fraction per speed change |kappa1|, s/m: a whole tank per 1 cm/s of current.
pub const MAX_FILL_PER_SPEED_S_PER_M: f64 = 100.0;

/// Largest fill fraction per depth change |kappa2|, 1/m: a whole tank per metre of depth.
pub const MAX_FILL_PER_DEPTH_PER_M: f64 = 1.0;

/// Designs one evaluation accepts, as factors of the base design per component. The
/// optimization box is 0.1–1.1 (docs/model.md §2); `plan` may look outside it, but a rotor of 1e-300 m
/// or 1e300 m is nonsense, not a design.
pub const DESIGN_FACTOR_RANGE: (f64, f64) = (0.01, 10.0);

/// One rule of [`RULES`].
pub(super) struct Rule {
    /// The constant the error names (its field in the scenario's `[constants]`).
    pub field: &'static str,
    /// Its value.
    pub value: fn(&Constants) -> f64,
    /// What it must satisfy.
    pub check: Check,
    /// What is wrong when it does not.
    pub reason: &'static str,
}

/// What a [`Rule`] checks.
pub(super) enum Check {
    /// A finite value from `lowest` (allowed or not) to `highest` (allowed); a value that is
    /// not finite is refused as such.
    Range { lowest: Lowest, highest: f64 },
    /// A rule tying the constants together.
    Holds(fn(&Constants) -> bool),
}

/// The lower end of a [`Check::Range`].
#[derive(Clone, Copy)]
pub(super) enum Lowest {
    /// Above the value: (lowest, ...].
    Above(f64),
    /// The value or above: [lowest, ...].
    AtLeast(f64),
}

use Lowest::{Above, AtLeast};

/// A [`Check::Range`] row.
const fn range(
    field: &'static str,
    value: fn(&Constants) -> f64,
    lowest: Lowest,
    highest: f64,
    reason: &'static str,
) -> Rule {
    Rule { field, value, check: Check::Range { lowest, highest }, reason }
}

/// A [`Check::Holds`] row.
const fn holds(
    field: &'static str,
    value: fn(&Constants) -> f64,
    holds: fn(&Constants) -> bool,
    reason: &'static str,
) -> Rule {
    Rule { field, value, check: Check::Holds(holds), reason }
}

/// Whether the mass law of `var`'s part gives the base design a mass within
/// [`MASS_LAW_BASE_FACTOR`] of the base part mass `base_kg` either way: the laws scale from the
/// base parts (docs/model.md §3), so they must describe them (at the paper's values 61191
/// against 61573 kg for the rotor, 2247 against 2246.9 kg for the generator).
fn describes_base_part(c: &Constants, var: DesignVar, base_kg: f64) -> bool {
    let ratio = c.mass(&c.base_design()).part_kg(var) / base_kg;
    (1.0 / MASS_LAW_BASE_FACTOR..=MASS_LAW_BASE_FACTOR).contains(&ratio)
}

/// Every rule on the constants, in the order they are checked.
pub(super) const RULES: [Rule; 35] = [
    range(
        "base_rotor_diameter_m",
        |c| c.base_rotor_diameter_m,
        Above(0.0),
        MAX_BASE_ROTOR_DIAMETER_M,
        "must be in (0, 500] m",
    ),
    range(
        "base_generator_rating_kw",
        |c| c.base_generator_rating_kw,
        Above(0.0),
        MAX_BASE_GENERATOR_RATING_KW,
        "must be in (0, 1e6] kW",
    ),
    range(
        "base_tank_volume_m3",
        |c| c.base_tank_volume_m3,
        Above(0.0),
        MAX_BASE_TANK_VOLUME_M3,
        "must be in (0, 1e5] m³",
    ),
    range(
        "min_depth_m",
        |c| c.min_depth_m,
        AtLeast(0.0),
        MAX_OCEAN_DEPTH_M,
        "must be in [0, 11000] m (depth is positive down)",
    ),
    range(
        "max_depth_m",
        |c| c.max_depth_m,
        AtLeast(0.0),
        MAX_OCEAN_DEPTH_M,
        "must be in [0, 11000] m (depth is positive down; the deepest ocean is 11000 m)",
    ),
    range(
        "min_fill_fraction",
        |c| c.min_fill_fraction,
        AtLeast(0.0),
        1.0,
        "must be in [0, 1] (a fraction of the tank)",
    ),
    range(
        "max_fill_fraction",
        |c| c.max_fill_fraction,
        AtLeast(0.0),
        1.0,
        "must be in [0, 1] (a fraction of the tank)",
    ),
    range(
        "max_fill_rate_per_s",
        |c| c.max_fill_rate_per_s,
        Above(0.0),
        f64::MAX,
        "must be a positive finite rate",
    ),
    range(
        "base_total_mass_kg",
        |c| c.base_total_mass_kg,
        Above(0.0),
        MAX_TOTAL_MASS_KG,
        "must be in (0, 1e9] kg",
    ),
    range(
        "base_rotor_mass_kg",
        |c| c.base_rotor_mass_kg,
        Above(0.0),
        f64::MAX,
        "must be a positive finite mass",
    ),
    range(
        "base_generator_mass_kg",
        |c| c.base_generator_mass_kg,
        Above(0.0),
        f64::MAX,
        "must be a positive finite mass",
    ),
    range(
        "base_tank_mass_kg",
        |c| c.base_tank_mass_kg,
        Above(0.0),
        f64::MAX,
        "must be a positive finite mass",
    ),
    range(
        "pump_energy_full_change_kwh",
        |c| c.pump_energy_full_change_kwh,
        Above(0.0),
        f64::MAX,
        "must be a positive finite energy (pumping costs energy)",
    ),
    range(
        "fill_per_speed_s_per_m",
        |c| c.fill_per_speed_s_per_m,
        AtLeast(0.0),
        MAX_FILL_PER_SPEED_S_PER_M,
        "must be in [0, 100] s/m (>= 0 keeps the pumping power P_HD >= 0)",
    ),
    range(
        "fill_per_depth_per_m",
        |c| c.fill_per_depth_per_m,
        AtLeast(-MAX_FILL_PER_DEPTH_PER_M),
        0.0,
        "must be in [-1, 0] 1/m (<= 0 keeps the pumping power P_CD >= 0)",
    ),
    range(
        "rotor_mass_coeff",
        |c| c.rotor_mass_coeff,
        Above(0.0),
        f64::MAX,
        "must be a positive finite number",
    ),
    range(
        "rotor_mass_exponent",
        |c| c.rotor_mass_exponent,
        Above(0.0),
        MAX_MASS_EXPONENT,
        "must be in (0, 5] (mass grows with size)",
    ),
    range(
        "generator_mass_coeff",
        |c| c.generator_mass_coeff,
        Above(0.0),
        f64::MAX,
        "must be a positive finite number",
    ),
    range(
        "generator_mass_exponent",
        |c| c.generator_mass_exponent,
        Above(0.0),
        MAX_MASS_EXPONENT,
        "must be in (0, 5] (mass grows with size)",
    ),
    range(
        "tank_mass_per_volume_kg_m3",
        |c| c.tank_mass_per_volume_kg_m3,
        Above(0.0),
        f64::MAX,
        "must be a positive finite number (a larger tank weighs more)",
    ),
    range(
        "water_density_kg_m3",
        |c| c.water_density_kg_m3,
        AtLeast(WATER_DENSITY_RANGE_KG_M3.0),
        WATER_DENSITY_RANGE_KG_M3.1,
        "must be in [950, 1300] kg/m³ (fresh water 1000, sea water about 1025)",
    ),
    range(
        "power_coefficient",
        |c| c.power_coefficient,
        Above(0.0),
        BETZ_LIMIT,
        "must be in (0, 16/27]: no turbine beats the Betz limit 16/27 = 0.593",
    ),
    range(
        "nominal_fill_fraction",
        |c| c.nominal_fill_fraction,
        AtLeast(0.0),
        1.0,
        "must be in [0, 1] (a fraction of the tank)",
    ),
    range(
        "nominal_speed_m_s",
        |c| c.nominal_speed_m_s,
        AtLeast(0.0),
        MAX_CURRENT_SPEED_M_S,
        "must be in [0, 10] m/s",
    ),
    range(
        "nominal_depth_m",
        |c| c.nominal_depth_m,
        AtLeast(0.0),
        MAX_OCEAN_DEPTH_M,
        "must be in [0, 11000] m (depth is positive down)",
    ),
    range(
        "base_cable_length_m",
        |c| c.base_cable_length_m,
        Above(0.0),
        MAX_CABLE_LENGTH_M,
        "must be in (0, 20000] m",
    ),
    range(
        "cable_mass_per_length_kg_m",
        |c| c.cable_mass_per_length_kg_m,
        AtLeast(0.0),
        MAX_CABLE_MASS_PER_LENGTH_KG_M,
        "must be in [0, 1000] kg/m (a longer cable weighs no less)",
    ),
    range(
        "seabed_depth_m",
        |c| c.seabed_depth_m,
        AtLeast(0.0),
        MAX_OCEAN_DEPTH_M,
        "must be in [0, 11000] m (depth is positive down)",
    ),
    holds(
        "max_depth_m",
        |c| c.max_depth_m,
        |c| c.max_depth_m > c.min_depth_m,
        "must exceed min_depth_m",
    ),
    holds(
        "seabed_depth_m",
        |c| c.seabed_depth_m,
        |c| c.seabed_depth_m >= c.max_depth_m,
        "must be at least max_depth_m: the operating band lies above the seabed",
    ),
    holds(
        "max_fill_fraction",
        |c| c.max_fill_fraction,
        |c| c.max_fill_fraction > c.min_fill_fraction,
        "must exceed min_fill_fraction",
    ),
    // Every part of the design table (the cable's mu_c L_b too): the total is the rest of the
    // base total plus the parts, which are positive over the box (next rules).
    holds(
        "base_total_mass_kg",
        |c| c.base_total_mass_kg,
        |c| {
            let parts_kg: f64 = DesignVar::ALL.map(|var| base_part_mass_kg(c, var)).iter().sum();
            c.base_total_mass_kg >= parts_kg
        },
        "must be at least the sum of the base masses of the design's parts (base_rotor_mass_kg, \
         base_generator_mass_kg, base_tank_mass_kg and every other part's mass at its base, \
         docs/model.md §3: the total holds its parts), or some designs weigh nothing",
    ),
    // The tank mass falls with the volume: positive at the smallest tank of the box, it is
    // positive over the box, and so is every total (the rest of the base total plus positive
    // parts).
    holds(
        "base_tank_mass_kg",
        |c| c.base_tank_mass_kg,
        |c| c.tank_mass_kg(c.design_box().lower.tank_volume_m3()) > 0.0,
        "must exceed tank_mass_per_volume_kg_m3 * 0.9 * base_tank_volume_m3, or the smallest \
         tank of the design box (0.1 nu_b) weighs nothing or less",
    ),
    holds(
        "rotor_mass_coeff",
        |c| c.rotor_mass_coeff,
        |c| describes_base_part(c, DesignVar::RotorDiameter, c.base_rotor_mass_kg),
        "with rotor_mass_exponent gives the base rotor a mass alpha1 (d_b/2)^alpha2 more than \
         10 times off base_rotor_mass_kg",
    ),
    holds(
        "generator_mass_coeff",
        |c| c.generator_mass_coeff,
        |c| describes_base_part(c, DesignVar::GeneratorRating, c.base_generator_mass_kg),
        "with generator_mass_exponent gives the base generator a mass beta1 Pg_b^beta2 more \
         than 10 times off base_generator_mass_kg",
    ),
];
