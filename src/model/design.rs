//! The design vector (docs/model.md §2) as data: the table of its components, the design, its
//! box and the mass breakdown of a design.
//!
//! Everything that handles the components reads them from [`DesignVar`]'s table: their names on
//! the command line, in the scenario and the JSON, their labels and units, their base values in
//! [`Constants`], their default box, and their part in the mass model (docs/model.md §3). A new
//! component is one more entry here plus its physics in the cells; `tests/suite/design_vars.rs`
//! checks that the rest follows the table.

use std::fmt::Write as _;

use serde::ser::SerializeMap;
use serde::{Serialize, Serializer};

use super::Constants;

/// Number of components of the design vector.
pub const DESIGN_DIM: usize = 4;

/// A vector over the design's components, in the order of [`DesignVar::ALL`]: a design's values
/// ([`Design`]) or a gradient with respect to them (units per component's unit).
pub type DesignVector = nalgebra::SVector<f64, DESIGN_DIM>;

/// One component of the design vector (docs/model.md §2).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, serde::Deserialize,
)]
pub enum DesignVar {
    /// Rotor diameter d, m.
    #[serde(rename = "d")]
    RotorDiameter,
    /// Generator rated power Pg, kW.
    #[serde(rename = "pg")]
    GeneratorRating,
    /// Volume of each of the two buoyancy tanks nu, m³.
    #[serde(rename = "nu")]
    TankVolume,
    /// Length of the mooring cable L, m (docs/model.md §11, this project's extension).
    #[serde(rename = "cable")]
    CableLength,
}

/// What [`DesignVar`]'s table holds for one component.
struct VarInfo {
    /// Short name, as on the command line.
    name: &'static str,
    /// Field in the scenario's `[design]` table and in JSON.
    field: &'static str,
    /// Name for tables and legends.
    label: &'static str,
    /// Symbol in table headers and formulas, e.g. `Pg`.
    symbol: &'static str,
    unit: &'static str,
    /// The unit in ASCII, for plain-text tables and JSON keys (`m3` for m³).
    unit_ascii: &'static str,
    /// Decimals shown in human tables.
    digits: usize,
    /// The base value, from the constants.
    base: fn(&Constants) -> f64,
    /// The default box, as factors of the base value.
    box_factors: (f64, f64),
    /// Whether `--design` may leave it out (then it is at the scenario's design).
    optional: bool,
    /// The component's part of the mass model: its JSON key in [`MassBreakdown`] and label.
    part: &'static str,
    part_label: &'static str,
    /// The part's column in CSV tables, e.g. `rotor_mass_kg`.
    part_column: &'static str,
    /// The part's mass at a value of the component, kg, and its derivative, kg per unit.
    part_mass: fn(&Constants, f64) -> (f64, f64),
    /// The part's mass that the base total m_t_b holds, kg (docs/model.md §3).
    base_part_mass: fn(&Constants) -> f64,
}

/// The paper's box, 0.1–1.1 x base, for every component (docs/model.md §2).
const PAPER_BOX: (f64, f64) = (0.1, 1.1);

const VARS: [VarInfo; DESIGN_DIM] = [
    VarInfo {
        name: "d",
        field: "rotor_diameter_m",
        label: "rotor diameter d",
        symbol: "d",
        unit: "m",
        unit_ascii: "m",
        digits: 3,
        base: |c| c.base_rotor_diameter_m,
        box_factors: PAPER_BOX,
        optional: false,
        part: "rotor",
        part_label: "rotor mass m_r",
        part_column: "rotor_mass_kg",
        // m_r = alpha1 (d/2)^alpha2
        part_mass: |c, d| {
            let (a1, a2) = (c.rotor_mass_coeff, c.rotor_mass_exponent);
            (a1 * (d / 2.0).powf(a2), a1 * a2 / 2.0 * (d / 2.0).powf(a2 - 1.0))
        },
        base_part_mass: |c| c.base_rotor_mass_kg,
    },
    VarInfo {
        name: "pg",
        field: "generator_rating_kw",
        label: "generator rating Pg",
        symbol: "Pg",
        unit: "kW",
        unit_ascii: "kW",
        digits: 1,
        base: |c| c.base_generator_rating_kw,
        box_factors: PAPER_BOX,
        optional: false,
        part: "generator",
        part_label: "generator mass m_g",
        part_column: "generator_mass_kg",
        // m_g = beta1 Pg^beta2
        part_mass: |c, pg| {
            let (b1, b2) = (c.generator_mass_coeff, c.generator_mass_exponent);
            (b1 * pg.powf(b2), b1 * b2 * pg.powf(b2 - 1.0))
        },
        base_part_mass: |c| c.base_generator_mass_kg,
    },
    VarInfo {
        name: "nu",
        field: "tank_volume_m3",
        label: "tank volume nu",
        symbol: "nu",
        unit: "m³",
        unit_ascii: "m3",
        digits: 3,
        base: |c| c.base_tank_volume_m3,
        box_factors: PAPER_BOX,
        optional: false,
        part: "tanks",
        part_label: "tank mass m_B",
        part_column: "tank_mass_kg",
        // m_B = m_B_b + gamma1 (nu - nu_b)
        part_mass: |c, nu| {
            let gamma1 = c.tank_mass_per_volume_kg_m3;
            (c.base_tank_mass_kg + gamma1 * (nu - c.base_tank_volume_m3), gamma1)
        },
        base_part_mass: |c| c.base_tank_mass_kg,
    },
    VarInfo {
        name: "cable",
        field: "cable_length_m",
        label: "cable length L",
        symbol: "L",
        unit: "m",
        unit_ascii: "m",
        digits: 1,
        base: |c| c.base_cable_length_m,
        box_factors: PAPER_BOX,
        // Not one of the paper's three: `--design D,PG,NU` leaves it at the scenario's.
        optional: true,
        part: "cable",
        part_label: "cable mass m_c",
        part_column: "cable_mass_kg",
        // m_c = mu_c L (docs/model.md §11)
        part_mass: |c, l| (c.cable_mass_per_length_kg_m * l, c.cable_mass_per_length_kg_m),
        base_part_mass: |c| c.cable_mass_per_length_kg_m * c.base_cable_length_m,
    },
];

impl DesignVar {
    /// Every component, in the order of arrays and tables.
    pub const ALL: [DesignVar; DESIGN_DIM] = [
        DesignVar::RotorDiameter,
        DesignVar::GeneratorRating,
        DesignVar::TankVolume,
        DesignVar::CableLength,
    ];

    /// Number of components.
    pub const COUNT: usize = DESIGN_DIM;

    /// The scenario-file and JSON field names, in the order of [`DesignVar::ALL`].
    pub const FIELDS: [&'static str; DESIGN_DIM] = {
        let mut fields = [""; DESIGN_DIM];
        let mut i = 0;
        while i < DESIGN_DIM {
            fields[i] = VARS[i].field;
            i += 1;
        }
        fields
    };

    fn info(self) -> &'static VarInfo {
        &VARS[self.index()]
    }

    /// Place in arrays ordered as [`DesignVar::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Short name as on the command line (`--vars`, `--bounds`): `d`, `pg`, ...
    pub fn name(self) -> &'static str {
        self.info().name
    }

    /// Field name in the scenario's `[design]` table and in JSON, e.g. `rotor_diameter_m`.
    pub fn field(self) -> &'static str {
        self.info().field
    }

    /// Name for tables and legends, e.g. `rotor diameter d`.
    pub fn label(self) -> &'static str {
        self.info().label
    }

    /// Unit of the component: `m`, `kW`, `m³`, ...
    pub fn unit(self) -> &'static str {
        self.info().unit
    }

    /// The label with its unit, for axis titles, colour bars and table rows, e.g.
    /// `rotor diameter d (m)`.
    pub fn label_with_unit(self) -> String {
        format!("{} ({})", self.label(), self.unit())
    }

    /// Symbol for table headers and formulas: `d`, `Pg`, `nu`, ...
    pub fn symbol(self) -> &'static str {
        self.info().symbol
    }

    /// The unit in ASCII for plain-text tables and JSON keys: `m`, `kW`, `m3`, ...
    pub fn unit_ascii(self) -> &'static str {
        self.info().unit_ascii
    }

    /// `value` with the decimals of human tables, e.g. `22.000` for d, `495.3` for Pg.
    pub fn format(self, value: f64) -> String {
        format!("{value:.*}", self.info().digits)
    }

    /// The key of a gradient component in JSON: `d_kw_per_m`, `pg_kw_per_kw`, ...
    pub fn gradient_key(self) -> String {
        format!("{}_kw_per_{}", self.name(), self.unit_ascii().to_lowercase())
    }

    /// The component's base value under `constants`.
    pub fn base(self, constants: &Constants) -> f64 {
        (self.info().base)(constants)
    }

    /// The default box of the component, as factors of its base value (the paper's 0.1–1.1).
    pub fn box_factors(self) -> (f64, f64) {
        self.info().box_factors
    }

    /// Key of the component's part in the mass breakdown (`rotor`, `generator`, ...).
    pub fn part(self) -> &'static str {
        self.info().part
    }

    /// Label of the component's part in the mass breakdown, e.g. `rotor mass m_r`.
    pub fn part_label(self) -> &'static str {
        self.info().part_label
    }

    /// Column of the component's part mass in CSV tables, e.g. `rotor_mass_kg`.
    pub fn part_mass_column(self) -> &'static str {
        self.info().part_column
    }

    /// The mass of the component's part at `value`, kg, and its derivative, kg per unit.
    pub fn part_mass(self, constants: &Constants, value: f64) -> (f64, f64) {
        (self.info().part_mass)(constants, value)
    }

    /// The component whose command-line name is exactly `name`: `D` or ` d` name none, so that
    /// what the user wrote is what the run reports.
    pub fn from_name(name: &str) -> Option<DesignVar> {
        DesignVar::ALL.into_iter().find(|v| v.name() == name)
    }

    /// The component whose field name is `field`.
    pub fn from_field(field: &str) -> Option<DesignVar> {
        DesignVar::ALL.into_iter().find(|v| v.field() == field)
    }

    /// The command-line names joined by `separator`, e.g. `d,pg,nu`.
    pub fn names(separator: &str) -> String {
        DesignVar::ALL.map(DesignVar::name).join(separator)
    }

    /// Whether `--design` may leave the component out (the components after the paper's
    /// three).
    pub fn optional(self) -> bool {
        self.info().optional
    }

    /// The value name of a whole design on the command line, e.g. `D,PG,NU`, with the
    /// optional components in brackets.
    pub fn value_name() -> &'static str {
        static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
        TEXT.get_or_init(|| {
            let mut text = String::new();
            for (i, var) in DesignVar::ALL.into_iter().enumerate() {
                let name = var.name().to_uppercase();
                let separator = if i == 0 { "" } else { "," };
                match var.optional() {
                    true => write!(text, "[{separator}{name}]"),
                    false => write!(text, "{separator}{name}"),
                }
                .ok();
            }
            text
        })
    }

    /// The components with their units for help texts, e.g. `d (m), pg (kW), nu (m³)`.
    pub fn with_units() -> String {
        let mut text = String::new();
        for (i, var) in DesignVar::ALL.into_iter().enumerate() {
            let separator = if i == 0 { "" } else { ", " };
            let _ = write!(text, "{separator}{} ({})", var.name(), var.unit());
        }
        text
    }
}

/// A design: one value per [`DesignVar`] (docs/model.md §2), a nalgebra vector indexed by the
/// table. Serialized as an object under the components' field names.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design(pub DesignVector);

impl std::ops::Index<DesignVar> for Design {
    type Output = f64;

    fn index(&self, var: DesignVar) -> &f64 {
        &self.0[var.index()]
    }
}

impl std::ops::IndexMut<DesignVar> for Design {
    fn index_mut(&mut self, var: DesignVar) -> &mut f64 {
        &mut self.0[var.index()]
    }
}

impl Serialize for Design {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(DESIGN_DIM))?;
        for var in DesignVar::ALL {
            map.serialize_entry(var.field(), &self[var])?;
        }
        map.end()
    }
}

impl Design {
    /// A design whose component `var` is `value(var)`.
    pub fn from_fn(mut value: impl FnMut(DesignVar) -> f64) -> Design {
        Design(DesignVector::from_fn(|i, _| value(DesignVar::ALL[i])))
    }

    /// The components in the order of [`DesignVar::ALL`].
    pub fn to_array(&self) -> [f64; DESIGN_DIM] {
        self.0.into()
    }

    /// A design from its components in the order of [`DesignVar::ALL`].
    pub fn from_array(values: [f64; DESIGN_DIM]) -> Design {
        Design(DesignVector::from(values))
    }

    /// This design with component `var` set to `value`.
    pub fn with(mut self, var: DesignVar, value: f64) -> Design {
        self[var] = value;
        self
    }

    /// Every component multiplied by `factor`.
    pub fn scaled(&self, factor: f64) -> Design {
        Design(self.0 * factor)
    }

    /// Rotor diameter d, m.
    pub fn rotor_diameter_m(&self) -> f64 {
        self[DesignVar::RotorDiameter]
    }

    /// Generator rated power Pg, kW.
    pub fn generator_rating_kw(&self) -> f64 {
        self[DesignVar::GeneratorRating]
    }

    /// Volume of each of the two buoyancy tanks nu, m³.
    pub fn tank_volume_m3(&self) -> f64 {
        self[DesignVar::TankVolume]
    }

    /// Length of the mooring cable L, m.
    pub fn cable_length_m(&self) -> f64 {
        self[DesignVar::CableLength]
    }
}

/// A design as `--design` gives it: one value per component, in the table's order; the
/// optional components may be left out and are then taken from the scenario's design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignInput([Option<f64>; DESIGN_DIM]);

impl std::str::FromStr for DesignInput {
    type Err = String;

    /// Parses `D,PG,NU` (the [`DesignVar::value_name`]): positive finite numbers.
    fn from_str(text: &str) -> Result<DesignInput, String> {
        let parts: Vec<&str> = text.split(',').map(str::trim).collect();
        DesignInput::check_count(parts.len())?;
        let mut values = Vec::with_capacity(parts.len());
        for (var, part) in DesignVar::ALL.into_iter().zip(&parts) {
            match part.parse::<f64>() {
                Ok(x) if x.is_finite() && x > 0.0 => values.push(x),
                _ => return Err(DesignInput::not_positive(var, &crate::input::echo(part))),
            }
        }
        DesignInput::from_values(&values)
    }
}

impl DesignInput {
    /// The design of `values`, one per component in the table's order, the optional ones
    /// possibly left out: positive finite numbers, as `--design` takes them.
    pub fn from_values(values: &[f64]) -> Result<DesignInput, String> {
        DesignInput::check_count(values.len())?;
        let mut design = [None; DESIGN_DIM];
        for (var, &x) in DesignVar::ALL.into_iter().zip(values) {
            if !(x.is_finite() && x > 0.0) {
                return Err(DesignInput::not_positive(var, &crate::input::number(x)));
            }
            design[var.index()] = Some(x);
        }
        Ok(DesignInput(design))
    }

    /// The values given, in the table's order (`None` for an optional one left out).
    pub fn values(&self) -> &[Option<f64>; DESIGN_DIM] {
        &self.0
    }

    /// `Ok` if `count` values make a design: every required component, and at most all.
    fn check_count(count: usize) -> Result<(), String> {
        let required = DesignVar::ALL.iter().filter(|v| !v.optional()).count();
        if (required..=DESIGN_DIM).contains(&count) {
            return Ok(());
        }
        let expected = if required == DESIGN_DIM {
            DESIGN_DIM.to_string()
        } else {
            format!("{required} to {DESIGN_DIM}")
        };
        Err(format!("expected {expected} numbers {}, got {count}", DesignVar::value_name()))
    }

    /// The message for a value `shown` of `var` that is no positive finite number.
    fn not_positive(var: DesignVar, shown: &str) -> String {
        format!("{} `{shown}` must be a positive finite number", var.label())
    }

    /// The design, with the components left out taken from `fallback`.
    pub fn resolve(&self, fallback: &Design) -> Design {
        Design::from_fn(|var| self.0[var.index()].unwrap_or(fallback[var]))
    }
}

/// Bounds for some components, as `--bounds` gives them: `NAME=LO:HI,...`, e.g.
/// `d=18:26,nu=10:40`, in the components' units.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BoundsInput(pub Vec<(DesignVar, f64, f64)>);

impl std::str::FromStr for BoundsInput {
    type Err = String;

    fn from_str(text: &str) -> Result<BoundsInput, String> {
        let mut bounds: Vec<(DesignVar, f64, f64)> = Vec::new();
        for item in text.split(',') {
            let echo = crate::input::echo(item);
            let (name, range) = item
                .split_once('=')
                .ok_or_else(|| format!("`{echo}` is not NAME=LO:HI (for example d=18:26)"))?;
            let var = DesignVar::from_name(name).ok_or_else(|| {
                format!(
                    "unknown design variable `{}` (use {}, lower case, without spaces)",
                    crate::input::echo(name),
                    DesignVar::names(", ")
                )
            })?;
            let (lo, hi) = range
                .split_once(':')
                .ok_or_else(|| format!("`{echo}` is not NAME=LO:HI (for example d=18:26)"))?;
            let number = |part: &str| {
                part.trim().parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| {
                    format!(
                        "{} bound `{}` is not a finite number",
                        var.name(),
                        crate::input::echo(part)
                    )
                })
            };
            let (lo, hi) = (number(lo)?, number(hi)?);
            if bounds.iter().any(|b| b.0 == var) {
                return Err(format!("design variable `{name}` given twice"));
            }
            bounds.push((var, lo, hi));
        }
        Ok(BoundsInput(bounds))
    }
}

/// A box of designs, `lower <= design <= upper` componentwise: the optimization box of
/// docs/model.md §2 (the table's factors of the base design unless `--bounds` or the scenario's
/// `[bounds]` set it), or a box of the certificate's branch and bound.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DesignBox {
    /// Lower corner.
    pub lower: Design,
    /// Upper corner.
    pub upper: Design,
}

impl DesignBox {
    /// The default box of `constants`: each component's [`DesignVar::box_factors`] of its base.
    pub fn default_for(constants: &Constants) -> DesignBox {
        let base = constants.base_design();
        DesignBox {
            lower: Design::from_fn(|var| var.box_factors().0 * base[var]),
            upper: Design::from_fn(|var| var.box_factors().1 * base[var]),
        }
    }

    /// This box with component `var` bounded by [`lower`, `upper`].
    pub fn with_bounds(mut self, var: DesignVar, lower: f64, upper: f64) -> DesignBox {
        self.lower[var] = lower;
        self.upper[var] = upper;
        self
    }

    /// The 2ⁿ corners of the box (n = [`DESIGN_DIM`]): corner c takes component i from the
    /// upper corner where bit i of c is set.
    pub fn corners(&self) -> impl Iterator<Item = Design> + '_ {
        (0..1usize << DESIGN_DIM).map(|corner| {
            Design::from_fn(|var| {
                if corner >> var.index() & 1 == 0 { self.lower[var] } else { self.upper[var] }
            })
        })
    }
}

/// Masses of the turbine's parts, kg (docs/model.md §3): one part per design component (the
/// table's [`DesignVar::part`]), and the total. Serialized as an object with one key per part
/// and `total`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassBreakdown {
    /// The parts' masses, kg, in the order of [`DesignVar::ALL`].
    pub parts_kg: [f64; DESIGN_DIM],
    /// Total mass m_t, kg.
    pub total_kg: f64,
}

impl MassBreakdown {
    /// The mass of `var`'s part, kg.
    pub fn part_kg(&self, var: DesignVar) -> f64 {
        self.parts_kg[var.index()]
    }

    /// The rest of the structure: the total less the parts, kg.
    pub fn rest_kg(&self) -> f64 {
        self.total_kg - self.parts_kg.iter().sum::<f64>()
    }
}

impl Serialize for MassBreakdown {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(DESIGN_DIM + 1))?;
        for var in DesignVar::ALL {
            map.serialize_entry(var.part(), &self.part_kg(var))?;
        }
        map.serialize_entry("total", &self.total_kg)?;
        map.end()
    }
}

/// The base part masses that the base total holds, kg, per component.
pub(super) fn base_part_mass_kg(constants: &Constants, var: DesignVar) -> f64 {
    (var.info().base_part_mass)(constants)
}
