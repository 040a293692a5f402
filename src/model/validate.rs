//! Validation of the model's settings: the constants (the rules of `rules.rs`, walked in
//! order), a design box and one design, and the error every settings struct reports.

use super::rules::{Check, DESIGN_FACTOR_RANGE, Lowest, RULES, Rule};
use super::{Constants, Design, DesignBox, DesignVar};

/// A setting that failed validation: the scenario table and field it is written under, its value
/// and why. One type for every settings struct (constants, relaxation, soft DP), so the scenario
/// reader names any of them the same way.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{table}.{field} = {}: {reason}", crate::input::number(*.value))]
pub struct InvalidSetting {
    /// The scenario table, e.g. `constants`.
    pub table: &'static str,
    /// Field name as written in the scenario file.
    pub field: &'static str,
    /// The offending value.
    pub value: f64,
    /// What is wrong with it.
    pub reason: &'static str,
}

impl Rule {
    /// The error for `constants` if they break this rule.
    fn check(&self, constants: &Constants) -> Result<(), InvalidSetting> {
        let value = (self.value)(constants);
        let bad =
            |reason| Err(InvalidSetting { table: "constants", field: self.field, value, reason });
        match self.check {
            Check::Range { lowest, highest } => {
                if !value.is_finite() {
                    return bad("must be a finite number");
                }
                let above_lowest = match lowest {
                    Lowest::Above(lowest) => value > lowest,
                    Lowest::AtLeast(lowest) => value >= lowest,
                };
                if !above_lowest || value > highest {
                    return bad(self.reason);
                }
            }
            Check::Holds(holds) => {
                if !holds(constants) {
                    return bad(self.reason);
                }
            }
        }
        Ok(())
    }
}

impl Constants {
    /// Checks that every constant is finite and in its physical range (each field's doc says
    /// which), and the rules that tie constants together: z_min < z_max, B_min < B_max, a base
    /// total mass that holds its parts, a tank mass positive over the whole design box of
    /// docs/model.md §2, and mass laws that give the base design its base part masses within
    /// [`super::MASS_LAW_BASE_FACTOR`]. The error names the first bad field.
    pub fn validate(&self) -> Result<(), InvalidSetting> {
        RULES.iter().try_for_each(|rule| rule.check(self))
    }

    /// Checks a design box (`--bounds`, the scenario's `[bounds]`) under constants that
    /// [`Constants::validate`] accepted: for every component, finite bounds with lower < upper,
    /// both within [`DESIGN_FACTOR_RANGE`] of its base value, and a part mass of zero or more at
    /// the lower bound (no part's mass falls as its component grows, so it is not negative
    /// over the box). The error's table is `bounds`, its field the component's, its value the bound at
    /// fault.
    pub fn validate_box(&self, bounds: &DesignBox) -> Result<(), InvalidSetting> {
        let bad =
            |field, value, reason| Err(InvalidSetting { table: "bounds", field, value, reason });
        let (low, high) = DESIGN_FACTOR_RANGE;
        for var in DesignVar::ALL {
            let (lo, hi, base) = (bounds.lower[var], bounds.upper[var], var.base(self));
            for value in [lo, hi] {
                if !value.is_finite() {
                    return bad(var.field(), value, "must be a finite number");
                }
                if !(low * base..=high * base).contains(&value) {
                    return bad(
                        var.field(),
                        value,
                        "must be between 0.01 and 10 times the component's base value",
                    );
                }
            }
            if lo >= hi {
                return bad(var.field(), lo, "the lower bound must be below the upper");
            }
            // A part may weigh nothing (a massless cable, mu_c = 0), never less.
            if var.part_mass(self, lo).0 < 0.0 {
                return bad(
                    var.field(),
                    lo,
                    "is so small a lower bound that the part's mass is negative there",
                );
            }
        }
        Ok(())
    }

    /// Checks one design to evaluate (the scenario's `[design]`, the `--design` flag) under
    /// constants that [`Constants::validate`] accepted: every component finite and within
    /// [`DESIGN_FACTOR_RANGE`] of its base value, and a positive tank mass (the design box of
    /// docs/model.md §2 guarantees it; designs below 0.1 nu_b may lose it). The error's table is
    /// `design` and its field the component's name.
    pub fn validate_design(&self, design: &Design) -> Result<(), InvalidSetting> {
        let bad =
            |field, value, reason| Err(InvalidSetting { table: "design", field, value, reason });
        let (low, high) = DESIGN_FACTOR_RANGE;
        let base = self.base_design();
        for (field, value, base_value) in
            DesignVar::ALL.map(|var| (var.field(), design[var], base[var]))
        {
            if !value.is_finite() {
                return bad(field, value, "must be a finite number");
            }
            if !(low * base_value..=high * base_value).contains(&value) {
                return bad(
                    field,
                    value,
                    "must be between 0.01 and 10 times its base value (the optimization box is \
                     0.1 to 1.1 times)",
                );
            }
        }
        if self.tank_mass_kg(design.tank_volume_m3()) <= 0.0 {
            return bad(
                "tank_volume_m3",
                design.tank_volume_m3(),
                "is so small that the tank mass m_B_b + gamma1 (nu - nu_b) is not positive",
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::design::base_part_mass_kg;
    use crate::model::{
        BETZ_LIMIT, MAX_BASE_ROTOR_DIAMETER_M, MAX_CABLE_LENGTH_M, MAX_CURRENT_SPEED_M_S,
        MAX_FILL_PER_DEPTH_PER_M, MAX_MASS_EXPONENT, MAX_OCEAN_DEPTH_M, MAX_TOTAL_MASS_KG,
        WATER_DENSITY_RANGE_KG_M3,
    };

    /// The table's rows name the constant they read: each rule's `value` is its `field`'s, and
    /// every constant has its range (set every field to a distinct value and read it back).
    #[test]
    fn every_rule_reads_the_constant_it_names_and_every_constant_has_a_range() {
        let mut json = serde_json::to_value(Constants::default()).unwrap();
        let fields: Vec<String> = json.as_object().unwrap().keys().cloned().collect();
        for (k, field) in fields.iter().enumerate() {
            json[field] = serde_json::json!(1000.0 + k as f64);
        }
        let distinct: Constants = serde_json::from_value(json.clone()).unwrap();
        for rule in &RULES {
            assert_eq!(json[rule.field].as_f64(), Some((rule.value)(&distinct)), "{}", rule.field);
        }
        for field in &fields {
            let ranged =
                RULES.iter().any(|r| r.field == field && matches!(r.check, Check::Range { .. }));
            assert!(ranged, "{field} has no range");
        }
    }

    #[test]
    fn validation_names_the_field() {
        let c = Constants { water_density_kg_m3: -1.0, ..Constants::default() };
        assert_eq!(c.validate().unwrap_err().field, "water_density_kg_m3");
        let c = Constants { max_depth_m: 40.0, ..Constants::default() };
        assert_eq!(c.validate().unwrap_err().field, "max_depth_m");
        let c = Constants { fill_per_depth_per_m: f64::NAN, ..Constants::default() };
        assert_eq!(c.validate().unwrap_err().field, "fill_per_depth_per_m");
        assert!(Constants::default().validate().is_ok());
    }

    /// The field `validate` names for `c`, or `None` if it passes.
    fn rejected(c: Constants) -> Option<&'static str> {
        c.validate().err().map(|e| e.field)
    }

    #[test]
    fn each_range_holds_at_its_ends_and_fails_past_them() {
        let d = Constants::default;
        // (constants at an end of a range, the same just past it, the field named)
        let cases: Vec<(Constants, Constants, &str)> = vec![
            (
                Constants { power_coefficient: BETZ_LIMIT, ..d() },
                Constants { power_coefficient: BETZ_LIMIT * (1.0 + 1e-12), ..d() },
                "power_coefficient",
            ),
            (
                Constants { min_depth_m: 0.0, ..d() },
                Constants { min_depth_m: -1e-9, ..d() },
                "min_depth_m",
            ),
            (
                Constants {
                    max_depth_m: MAX_OCEAN_DEPTH_M,
                    seabed_depth_m: MAX_OCEAN_DEPTH_M,
                    ..d()
                },
                Constants {
                    max_depth_m: MAX_OCEAN_DEPTH_M + 1.0,
                    seabed_depth_m: MAX_OCEAN_DEPTH_M,
                    ..d()
                },
                "max_depth_m",
            ),
            (
                Constants { seabed_depth_m: 150.0, ..d() },
                Constants { seabed_depth_m: 149.0, ..d() },
                "seabed_depth_m",
            ),
            (
                Constants { cable_mass_per_length_kg_m: 0.0, ..d() },
                Constants { cable_mass_per_length_kg_m: -1e-9, ..d() },
                "cable_mass_per_length_kg_m",
            ),
            (
                // The base total holds the longest cable's 400 t.
                Constants {
                    base_cable_length_m: MAX_CABLE_LENGTH_M,
                    base_total_mass_kg: MAX_TOTAL_MASS_KG,
                    ..d()
                },
                Constants { base_cable_length_m: 0.0, ..d() },
                "base_cable_length_m",
            ),
            (
                Constants { min_fill_fraction: 0.0, max_fill_fraction: 1.0, ..d() },
                Constants { max_fill_fraction: 1.0 + 1e-12, ..d() },
                "max_fill_fraction",
            ),
            (
                Constants { water_density_kg_m3: WATER_DENSITY_RANGE_KG_M3.1, ..d() },
                Constants { water_density_kg_m3: 1.03, ..d() },
                "water_density_kg_m3",
            ),
            (
                Constants { fill_per_speed_s_per_m: 0.0, ..d() },
                Constants { fill_per_speed_s_per_m: -0.65, ..d() },
                "fill_per_speed_s_per_m",
            ),
            (
                Constants { fill_per_depth_per_m: 0.0, ..d() },
                Constants { fill_per_depth_per_m: 0.0026, ..d() },
                "fill_per_depth_per_m",
            ),
            (
                Constants { fill_per_depth_per_m: -MAX_FILL_PER_DEPTH_PER_M, ..d() },
                Constants { fill_per_depth_per_m: -2.0, ..d() },
                "fill_per_depth_per_m",
            ),
            (
                Constants { nominal_speed_m_s: MAX_CURRENT_SPEED_M_S, ..d() },
                Constants { nominal_speed_m_s: 11.0, ..d() },
                "nominal_speed_m_s",
            ),
            (
                Constants { nominal_fill_fraction: 1.0, ..d() },
                Constants { nominal_fill_fraction: 1.5, ..d() },
                "nominal_fill_fraction",
            ),
            (
                Constants {
                    base_rotor_diameter_m: MAX_BASE_ROTOR_DIAMETER_M,
                    rotor_mass_coeff: 61_573.0 / 250f64.powf(2.9158),
                    ..d()
                },
                Constants { base_rotor_diameter_m: 1e300, ..d() },
                "base_rotor_diameter_m",
            ),
            (
                // 61573 kg at (20 m / 2)^5, so the law still describes the base rotor.
                Constants {
                    rotor_mass_exponent: MAX_MASS_EXPONENT,
                    rotor_mass_coeff: 0.61573,
                    ..d()
                },
                Constants { rotor_mass_exponent: 6.0, rotor_mass_coeff: 0.061573, ..d() },
                "rotor_mass_exponent",
            ),
            (
                Constants { max_fill_rate_per_s: 1e-12, ..d() },
                Constants { max_fill_rate_per_s: 0.0, ..d() },
                "max_fill_rate_per_s",
            ),
        ];
        for (at_end, past, field) in cases {
            assert_eq!(rejected(at_end), None, "{field} at the end of its range");
            assert_eq!(rejected(past), Some(field));
        }
    }

    #[test]
    fn the_total_mass_must_hold_its_parts() {
        let c = Constants { base_total_mass_kg: 1.0, ..Constants::default() };
        assert_eq!(rejected(c), Some("base_total_mass_kg"));
        // Every part of the design table at its base: at the paper's values the rotor, the
        // generator and the tanks of Table I and the cable's 20 kg/m x 607 m.
        let d = Constants::default();
        let parts: f64 = DesignVar::ALL.map(|var| base_part_mass_kg(&d, var)).iter().sum();
        assert!(parts >= 61_573.0 + 2_246.9 + 20_427.0 + 12_140.0);
        assert_eq!(rejected(Constants { base_total_mass_kg: parts, ..Constants::default() }), None);
        let c = Constants { base_total_mass_kg: parts - 1.0, ..Constants::default() };
        assert_eq!(rejected(c), Some("base_total_mass_kg"));
    }

    /// Bug: a base total that held the rotor, the generator and the tanks but not the cable
    /// passed, and a heavy cable (1 t/m, 20 km at base) then gave a design of 2 km a total of
    /// -1.8e7 kg.
    #[test]
    fn a_heavy_cable_cannot_make_the_total_negative() {
        let heavy = Constants {
            base_total_mass_kg: 90_000.0,
            cable_mass_per_length_kg_m: 1000.0,
            base_cable_length_m: 20_000.0,
            seabed_depth_m: 11_000.0,
            ..Constants::default()
        };
        assert_eq!(rejected(heavy.clone()), Some("base_total_mass_kg"));
        let holds = Constants { base_total_mass_kg: 2.1e7, ..heavy };
        assert_eq!(rejected(holds.clone()), None);
        let lower = holds.design_box().lower;
        assert!(holds.mass(&lower).total_kg > 0.0);
    }

    /// Bug: a massless cable (mu_c = 0, in its valid range) weighs nothing at every length, and
    /// `validate_box` took that for a lower bound too small, refusing every box.
    #[test]
    fn a_massless_cable_is_in_every_box() {
        let c = Constants { cable_mass_per_length_kg_m: 0.0, ..Constants::default() };
        assert_eq!(rejected(c.clone()), None);
        assert_eq!(c.validate_box(&c.design_box()), Ok(()));
        let lower = c.design_box().lower;
        assert!(c.mass(&lower).total_kg > 0.0);
    }

    #[test]
    fn the_smallest_tank_of_the_box_must_weigh_something() {
        let c = Constants::default();
        // m_B(0.1 nu_b) = m_B_b - 0.9 gamma1 nu_b: zero at this base tank mass.
        let zero_at_the_corner = 0.9 * c.tank_mass_per_volume_kg_m3 * c.base_tank_volume_m3;
        let light = Constants { base_tank_mass_kg: zero_at_the_corner * 0.999, ..c.clone() };
        assert_eq!(rejected(light), Some("base_tank_mass_kg"));
        let heavy = Constants { base_tank_mass_kg: zero_at_the_corner * 1.001, ..c.clone() };
        assert_eq!(rejected(heavy.clone()), None);
        let lower = heavy.design_box().lower;
        assert!(
            heavy.mass(&lower).part_kg(DesignVar::TankVolume) > 0.0
                && heavy.mass(&lower).total_kg > 0.0
        );
    }

    #[test]
    fn mass_laws_must_describe_the_base_parts() {
        let d = Constants::default;
        assert_eq!(
            rejected(Constants { rotor_mass_coeff: 1e300, ..d() }),
            Some("rotor_mass_coeff")
        );
        assert_eq!(rejected(Constants { rotor_mass_coeff: 7.0, ..d() }), Some("rotor_mass_coeff"));
        assert_eq!(rejected(Constants { rotor_mass_coeff: 8.0, ..d() }), None, "0.8 m_r_b");
        let c = Constants { rotor_mass_exponent: 4.0, ..d() };
        assert_eq!(rejected(c), Some("rotor_mass_coeff"), "74.3 * 10^4 is 12 times m_r_b");
        let c = Constants { generator_mass_coeff: 1e306, ..d() };
        assert_eq!(rejected(c), Some("generator_mass_coeff"));
        // Masses stay finite over every design validate_design accepts.
        let c = Constants { rotor_mass_exponent: 5.0, rotor_mass_coeff: 6.1573, ..d() };
        assert_eq!(rejected(c.clone()), None);
        let largest = Constants {
            base_rotor_diameter_m: MAX_BASE_ROTOR_DIAMETER_M,
            rotor_mass_coeff: 61_573.0 / 250f64.powi(5),
            ..c
        };
        assert_eq!(rejected(largest.clone()), None);
        let m = largest.mass(&largest.base_design().scaled(DESIGN_FACTOR_RANGE.1));
        assert!(m.total_kg.is_finite() && m.total_kg > 0.0);
    }

    #[test]
    fn designs_are_checked_against_the_base() {
        let c = Constants::default();
        let field = |design: Design| c.validate_design(&design).err().map(|e| (e.table, e.field));
        let base = c.base_design();
        assert_eq!(field(base), None);
        assert_eq!(field(base.scaled(DESIGN_FACTOR_RANGE.0)), None);
        assert_eq!(field(base.scaled(DESIGN_FACTOR_RANGE.1)), None);
        let with = |i: usize, x: f64| {
            let mut a = base.to_array();
            a[i] = x;
            Design::from_array(a)
        };
        let names = ["rotor_diameter_m", "generator_rating_kw", "tank_volume_m3"];
        for (i, name) in names.into_iter().enumerate() {
            for x in [1e300, 1e-300, 0.0, -1.0, f64::NAN, f64::INFINITY] {
                assert_eq!(field(with(i, x)), Some(("design", name)), "{name} = {x}");
            }
        }
        // Within the factors but below the tank volume that still weighs something.
        let c = Constants { base_tank_mass_kg: 19_000.0, ..Constants::default() };
        assert!(c.validate().is_ok());
        let tiny_tank = base.with(DesignVar::TankVolume, 0.02 * c.base_tank_volume_m3);
        let e = c.validate_design(&tiny_tank).unwrap_err();
        assert_eq!(e.field, "tank_volume_m3");
        assert!(e.reason.contains("tank mass"), "{e}");
    }

    #[test]
    fn invalid_settings_print_values_short() {
        let e = Constants { water_density_kg_m3: 1e300, ..Constants::default() }
            .validate()
            .unwrap_err();
        assert!(
            e.to_string().starts_with("constants.water_density_kg_m3 = 1e300: must be in"),
            "{e}"
        );
    }
}
