//! The design vector (docs/model.md §2): its components' table, the design, its box and the
//! mass breakdown of a design.

use serde::{Deserialize, Serialize};

/// One component of the design vector (docs/model.md §2), and the table that every part of the
/// project reads to handle the components: their names on the command line, in the scenario
/// file and the JSON, their labels and units, their place in arrays, their base values and box.
/// A new component is one more entry here plus its physics (its part in the mass model and in
/// the cells' formulas); `tests/design_vars.rs` checks that the rest follows the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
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
}

/// What [`DesignVar`]'s table holds for one component.
struct VarInfo {
    name: &'static str,
    field: &'static str,
    label: &'static str,
    unit: &'static str,
}

const VARS: [VarInfo; 3] = [
    VarInfo { name: "d", field: "rotor_diameter_m", label: "rotor diameter d", unit: "m" },
    VarInfo { name: "pg", field: "generator_rating_kw", label: "generator rating Pg", unit: "kW" },
    VarInfo { name: "nu", field: "tank_volume_m3", label: "tank volume nu", unit: "m³" },
];

/// The optimization box of every component, as factors of its base value (paper: 0.1–1.1).
pub const DESIGN_BOX_FACTORS: (f64, f64) = (0.1, 1.1);

impl DesignVar {
    /// Every component, in the order of arrays and tables (d, Pg, nu).
    pub const ALL: [DesignVar; 3] =
        [DesignVar::RotorDiameter, DesignVar::GeneratorRating, DesignVar::TankVolume];

    /// Number of components.
    pub const COUNT: usize = DesignVar::ALL.len();

    /// The scenario-file and JSON field names, in the order of [`DesignVar::ALL`].
    pub const FIELDS: [&'static str; 3] = [VARS[0].field, VARS[1].field, VARS[2].field];

    /// Place in arrays ordered as [`DesignVar::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Short name as on the command line (`--vars`): `d`, `pg`, `nu`.
    pub fn name(self) -> &'static str {
        VARS[self.index()].name
    }

    /// Field name in the scenario's `[design]` table and in JSON, e.g. `rotor_diameter_m`.
    pub fn field(self) -> &'static str {
        VARS[self.index()].field
    }

    /// Name for tables and legends, e.g. `rotor diameter d`.
    pub fn label(self) -> &'static str {
        VARS[self.index()].label
    }

    /// Unit of the component: `m`, `kW`, `m³`.
    pub fn unit(self) -> &'static str {
        VARS[self.index()].unit
    }

    /// The component whose command-line name is exactly `name` (`d`, `pg` or `nu`): `D` or
    /// ` d` name none, so that what the user wrote is what the run reports.
    pub fn from_name(name: &str) -> Option<DesignVar> {
        DesignVar::ALL.into_iter().find(|v| v.name() == name)
    }

    /// The component whose field name is `field`.
    pub fn from_field(field: &str) -> Option<DesignVar> {
        DesignVar::ALL.into_iter().find(|v| v.field() == field)
    }
}

/// The design vector upsilon = (d, Pg, nu) of docs/model.md §2, indexed by [`DesignVar`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Design {
    /// Rotor diameter d, m.
    pub rotor_diameter_m: f64,
    /// Generator rated power Pg, kW.
    pub generator_rating_kw: f64,
    /// Volume of each of the two buoyancy tanks nu, m³.
    pub tank_volume_m3: f64,
}

impl std::ops::Index<DesignVar> for Design {
    type Output = f64;

    fn index(&self, var: DesignVar) -> &f64 {
        match var {
            DesignVar::RotorDiameter => &self.rotor_diameter_m,
            DesignVar::GeneratorRating => &self.generator_rating_kw,
            DesignVar::TankVolume => &self.tank_volume_m3,
        }
    }
}

impl std::ops::IndexMut<DesignVar> for Design {
    fn index_mut(&mut self, var: DesignVar) -> &mut f64 {
        match var {
            DesignVar::RotorDiameter => &mut self.rotor_diameter_m,
            DesignVar::GeneratorRating => &mut self.generator_rating_kw,
            DesignVar::TankVolume => &mut self.tank_volume_m3,
        }
    }
}

impl Design {
    /// A design whose component `var` is `value(var)`.
    pub fn from_fn(mut value: impl FnMut(DesignVar) -> f64) -> Design {
        let mut design =
            Design { rotor_diameter_m: 0.0, generator_rating_kw: 0.0, tank_volume_m3: 0.0 };
        for var in DesignVar::ALL {
            design[var] = value(var);
        }
        design
    }

    /// The components in the order of [`DesignVar::ALL`].
    pub fn to_array(&self) -> [f64; DesignVar::COUNT] {
        DesignVar::ALL.map(|var| self[var])
    }

    /// A design from its components in the order of [`DesignVar::ALL`].
    pub fn from_array(values: [f64; DesignVar::COUNT]) -> Design {
        Design::from_fn(|var| values[var.index()])
    }

    /// Every component multiplied by `factor`.
    pub fn scaled(&self, factor: f64) -> Design {
        Design::from_fn(|var| self[var] * factor)
    }
}

/// Masses of the turbine's parts, kg (docs/model.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MassBreakdown {
    /// Rotor mass m_r, kg.
    #[serde(rename = "rotor")]
    pub rotor_kg: f64,
    /// Generator mass m_g, kg.
    #[serde(rename = "generator")]
    pub generator_kg: f64,
    /// Mass of the buoyancy tanks m_B, kg.
    #[serde(rename = "tanks")]
    pub tanks_kg: f64,
    /// Total mass m_t, kg.
    #[serde(rename = "total")]
    pub total_kg: f64,
}
