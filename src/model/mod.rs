//! The turbine model: constants (docs/model.md §1), the design vector and its box (§2), and the mass
//! model (§3).
//!
//! The constants and the physics formulas are here; the rules [`Constants::validate`] walks
//! are a table in `rules.rs`, the checks in `validate.rs`, the design vector in `design.rs`.

mod design;
mod metrics;
mod rules;
mod text;
mod validate;

use serde::{Deserialize, Serialize};

pub use design::{
    BoundsInput, DESIGN_DIM, Design, DesignBox, DesignInput, DesignVar, DesignVector, MassBreakdown,
};
pub use metrics::{HOURS_PER_YEAR, Metrics};
pub use rules::{
    BETZ_LIMIT, DESIGN_FACTOR_RANGE, MASS_LAW_BASE_FACTOR, MAX_BASE_GENERATOR_RATING_KW,
    MAX_BASE_ROTOR_DIAMETER_M, MAX_BASE_TANK_VOLUME_M3, MAX_CABLE_LENGTH_M,
    MAX_CABLE_MASS_PER_LENGTH_KG_M, MAX_CURRENT_SPEED_M_S, MAX_FILL_PER_DEPTH_PER_M,
    MAX_FILL_PER_SPEED_S_PER_M, MAX_MASS_EXPONENT, MAX_OCEAN_DEPTH_M, MAX_TOTAL_MASS_KG,
    WATER_DENSITY_RANGE_KG_M3,
};
pub use text::{design_human, design_numbers};
pub use validate::InvalidSetting;

/// Every physical constant of the model, with the paper's values as defaults.
///
/// Field names carry their units. Each default cites its source; a scenario file can override
/// any of them (see [`crate::scenario`]). Each field says the range [`Constants::validate`]
/// accepts; docs/cli.md, "Validation rules", lists them all.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Constants {
    /// Base rotor diameter d_b, m (Table I). Valid: 0 < d_b <= [`MAX_BASE_ROTOR_DIAMETER_M`].
    pub base_rotor_diameter_m: f64,
    /// Base generator rated power Pg_b, kW (Table I). Valid: 0 < Pg_b <=
    /// [`MAX_BASE_GENERATOR_RATING_KW`].
    pub base_generator_rating_kw: f64,
    /// Base volume of each buoyancy tank nu_b, m³ (Table I). Valid: 0 < nu_b <=
    /// [`MAX_BASE_TANK_VOLUME_M3`].
    pub base_tank_volume_m3: f64,
    /// Shallowest operating depth z_min, m (Table I). Valid: 0 <= z_min < z_max.
    pub min_depth_m: f64,
    /// Deepest operating depth z_max, m (Table I). Valid: z_min < z_max <= [`MAX_OCEAN_DEPTH_M`].
    pub max_depth_m: f64,
    /// Lower fill-fraction bound B_min (Table I). Valid: 0 <= B_min < B_max (a fraction of the
    /// tank).
    pub min_fill_fraction: f64,
    /// Upper fill-fraction bound B_max, against the base tank volume (Table I). Valid:
    /// B_min < B_max <= 1.
    pub max_fill_fraction: f64,
    /// Maximum fill-fraction slew rate Bdot_max, 1/s (Table I). Valid: positive, finite.
    pub max_fill_rate_per_s: f64,
    /// Base total mass m_t_b, kg (Table I). Valid: at least m_r_b + m_g_b + m_B_b + mu_c L_b
    /// (the total holds its parts) and at most [`MAX_TOTAL_MASS_KG`].
    pub base_total_mass_kg: f64,
    /// Base rotor mass m_r_b, kg (Table I). Valid: positive, finite.
    pub base_rotor_mass_kg: f64,
    /// Base generator mass m_g_b, kg (Table I). Valid: positive, finite.
    pub base_generator_mass_kg: f64,
    /// Base tank mass m_B_b, kg (Table I). Valid: positive, and large enough that the tank mass
    /// m_B_b + gamma1 (nu - nu_b) stays positive down to the smallest tank of the design box.
    pub base_tank_mass_kg: f64,
    /// Pumping energy for a full fill-fraction change zeta, kWh (Table I). Valid: positive,
    /// finite (pumping costs energy).
    pub pump_energy_full_change_kwh: f64,
    /// Fill fraction per speed change kappa1, s/m (Table I). Valid: 0 <= kappa1 <=
    /// [`MAX_FILL_PER_SPEED_S_PER_M`]: a faster current needs more air, so that the pumping
    /// power P_HD of docs/model.md §6 is never negative.
    pub fill_per_speed_s_per_m: f64,
    /// Fill fraction per depth change kappa2, 1/m (Table I; negative: deeper needs less air).
    /// Valid: -[`MAX_FILL_PER_DEPTH_PER_M`] <= kappa2 <= 0, so that the pumping power P_CD of
    /// docs/model.md §6 is never negative.
    pub fill_per_depth_per_m: f64,
    /// Rotor mass law coefficient alpha1 (Table I): m_r = alpha1 (d/2)^alpha2. Valid: positive,
    /// and m_r(d_b) within [`MASS_LAW_BASE_FACTOR`] of m_r_b either way.
    pub rotor_mass_coeff: f64,
    /// Rotor mass law exponent alpha2 (Table I). Valid: 0 < alpha2 <= [`MAX_MASS_EXPONENT`]
    /// (mass grows with size).
    pub rotor_mass_exponent: f64,
    /// Generator mass law coefficient beta1 (Table I): m_g = beta1 Pg^beta2. Valid: positive,
    /// and m_g(Pg_b) within [`MASS_LAW_BASE_FACTOR`] of m_g_b either way.
    pub generator_mass_coeff: f64,
    /// Generator mass law exponent beta2 (Table I). Valid: 0 < beta2 <= [`MAX_MASS_EXPONENT`].
    pub generator_mass_exponent: f64,
    /// Tank mass per volume gamma1, kg/m³ (Table I). Valid: positive, finite (a larger tank
    /// weighs more; the certified bound of docs/model.md §8 relies on mass growing in every variable).
    pub tank_mass_per_volume_kg_m3: f64,
    /// Water density rho, kg/m³ (TCST paper eq. 11). Valid: within [`WATER_DENSITY_RANGE_KG_M3`].
    pub water_density_kg_m3: f64,
    /// Average power coefficient cp (TCST paper eq. 11). Valid: 0 < cp <= [`BETZ_LIMIT`].
    pub power_coefficient: f64,
    /// Nominal fill fraction B_eq (paper §II-B, u_eq). Valid: 0 <= B_eq <= 1 (a fraction).
    pub nominal_fill_fraction: f64,
    /// Nominal current speed v_eq, m/s (paper §II-B). Valid: 0 <= v_eq <=
    /// [`MAX_CURRENT_SPEED_M_S`].
    pub nominal_speed_m_s: f64,
    /// Nominal depth z_eq, m (paper §II-B, x_eq). Valid: 0 <= z_eq <= [`MAX_OCEAN_DEPTH_M`].
    pub nominal_depth_m: f64,
    /// Base mooring cable length L_b, m (paper §II; docs/model.md §11). Valid: 0 < L_b <=
    /// [`MAX_CABLE_LENGTH_M`].
    pub base_cable_length_m: f64,
    /// Cable mass per length mu_c, kg/m (docs/model.md §11, this project's choice: a
    /// wire-rope-class line). Valid: 0 <= mu_c <= [`MAX_CABLE_MASS_PER_LENGTH_KG_M`].
    pub cable_mass_per_length_kg_m: f64,
    /// Seabed depth H at the anchor, m (docs/model.md §10–§11): a cell shallower than H - L is
    /// out of the cable's reach. Valid: z_max <= H <= [`MAX_OCEAN_DEPTH_M`].
    pub seabed_depth_m: f64,
}

impl Default for Constants {
    fn default() -> Self {
        Constants {
            base_rotor_diameter_m: 20.0,
            base_generator_rating_kw: 700.0,
            base_tank_volume_m3: 31.215,
            min_depth_m: 50.0,
            max_depth_m: 150.0,
            min_fill_fraction: 0.0,
            max_fill_fraction: 1.0,
            max_fill_rate_per_s: 7.45e-4,
            base_total_mass_kg: 497_800.0,
            base_rotor_mass_kg: 61_573.0,
            base_generator_mass_kg: 2_246.9,
            base_tank_mass_kg: 20_427.0,
            pump_energy_full_change_kwh: 14.02,
            fill_per_speed_s_per_m: 0.65,
            fill_per_depth_per_m: -0.0026,
            rotor_mass_coeff: 74.2832,
            rotor_mass_exponent: 2.9158,
            generator_mass_coeff: 5.34,
            generator_mass_exponent: 0.9223,
            tank_mass_per_volume_kg_m3: 650.0721,
            water_density_kg_m3: 1030.0,
            power_coefficient: 0.415,
            nominal_fill_fraction: 0.4677,
            nominal_speed_m_s: 1.6,
            nominal_depth_m: 50.0,
            base_cable_length_m: 607.0,
            cable_mass_per_length_kg_m: 20.0,
            seabed_depth_m: 325.0,
        }
    }
}

impl Constants {
    /// Tank mass m_B(nu) = m_B_b + gamma1 (nu - nu_b), kg (docs/model.md §3).
    fn tank_mass_kg(&self, tank_volume_m3: f64) -> f64 {
        DesignVar::TankVolume.part_mass(self, tank_volume_m3).0
    }

    /// The base design: each component's base value.
    pub fn base_design(&self) -> Design {
        Design::from_fn(|var| var.base(self))
    }

    /// The default design box of docs/model.md §2: each component within its table factors of
    /// its base (the paper's 0.1 and 1.1); `--bounds` and a scenario's `[bounds]` change it.
    pub fn design_box(&self) -> DesignBox {
        DesignBox::default_for(self)
    }

    /// Mass breakdown of a design (docs/model.md §3): each component's part, and the total.
    ///
    /// The total is built from differences against the base part masses of Table I, so at the
    /// base design it is 497 418 kg, not m_t_b = 497 800 kg: the paper's own arithmetic, kept.
    pub fn mass(&self, design: &Design) -> MassBreakdown {
        let parts_kg = DesignVar::ALL.map(|var| var.part_mass(self, design[var]).0);
        let total_kg = DesignVar::ALL.into_iter().fold(self.base_total_mass_kg, |total, var| {
            total + (parts_kg[var.index()] - design::base_part_mass_kg(self, var))
        });
        MassBreakdown { parts_kg, total_kg }
    }

    /// Slew limit on the fill fraction per time step: Bdot_max * dt * 3600 (docs/model.md §6).
    pub fn fill_slew_limit(&self, dt_h: f64) -> f64 {
        self.max_fill_rate_per_s * dt_h * 3600.0
    }

    /// Rotor power per cubed speed, ½ rho pi (d/2)² cp / 1000, in kW/(m/s)³ (docs/model.md §5).
    pub fn rotor_power_per_speed_cubed_kw(&self, rotor_diameter_m: f64) -> f64 {
        let radius_m = rotor_diameter_m / 2.0;
        0.5 * self.water_density_kg_m3
            * std::f64::consts::PI
            * radius_m
            * radius_m
            * self.power_coefficient
            / 1000.0
    }

    /// P_rotor = ½ rho pi (d/2)² cp v³ / 1000, kW: what the rotor would make before the
    /// generator cap (docs/model.md §5).
    pub fn rotor_power_kw(&self, rotor_diameter_m: f64, speed_m_s: f64) -> f64 {
        self.rotor_power_per_speed_cubed_kw(rotor_diameter_m) * speed_m_s.powi(3)
    }

    /// Fill fraction B = B_eq + kappa1 (v - v_eq) + kappa2 (z - z_eq) needed to hold depth
    /// `depth_m` in a current of `speed_m_s` (docs/model.md §5), with the base kappa1.
    pub fn fill_fraction(&self, speed_m_s: f64, depth_m: f64) -> f64 {
        self.fill_fraction_with(self.fill_per_speed_s_per_m, speed_m_s, depth_m)
    }

    /// The fill fraction of docs/model.md §5 with fill per speed change `kappa1` (s/m): the
    /// design's, [`Constants::fill_per_speed`].
    pub fn fill_fraction_with(&self, kappa1: f64, speed_m_s: f64, depth_m: f64) -> f64 {
        self.nominal_fill_fraction
            + kappa1 * (speed_m_s - self.nominal_speed_m_s)
            + self.fill_per_depth_per_m * (depth_m - self.nominal_depth_m)
    }

    /// The fill fraction per speed change kappa1 of `design`, s/m, and its gradient with
    /// respect to the design (docs/model.md §5): the blow-down of the turbine, which the hull
    /// and tanks of the paper's three components leave at the constant `fill_per_speed_s_per_m`.
    /// The planners, the relaxation and the soft DP take kappa1 and its gradient from here, so a
    /// component that changes the blow-down needs no code of its own there.
    ///
    /// The cable (docs/model.md §11): at fixed fill, the turbine's height above the anchor is L
    /// sin phi, so its depth change per speed change is proportional to L: kappa1 (L / L_b).
    pub fn fill_per_speed(&self, design: &Design) -> (f64, DesignVector) {
        let l_b = self.base_cable_length_m;
        let mut gradient = DesignVector::zeros();
        gradient[DesignVar::CableLength.index()] = self.fill_per_speed_s_per_m / l_b;
        (self.fill_per_speed_s_per_m * (design.cable_length_m() / l_b), gradient)
    }

    /// The shallowest depth the cable lets the turbine reach, H - L, m (docs/model.md §11): a
    /// cell above it is infeasible. Negative (no limit) at the base cable.
    pub fn reach_top_depth_m(&self, design: &Design) -> f64 {
        self.seabed_depth_m - design.cable_length_m()
    }

    /// The fill-fraction bounds (B_min nu/nu_b, B_max nu/nu_b) of tanks of `tank_volume_m3`
    /// (docs/model.md §5): a larger tank widens the upper bound.
    pub fn fill_bounds(&self, tank_volume_m3: f64) -> (f64, f64) {
        let ratio = tank_volume_m3 / self.base_tank_volume_m3;
        (self.min_fill_fraction * ratio, self.max_fill_fraction * ratio)
    }

    /// dm_t/d(design), kg per unit of each component (docs/model.md §3): each part's derivative.
    pub fn mass_gradient(&self, design: &Design) -> DesignVector {
        DesignVector::from_fn(|i, _| {
            let var = DesignVar::ALL[i];
            var.part_mass(self, design[var]).1
        })
    }

    /// Gradient of P / m_t(design) from P (kW) and its gradient `power_gradient_kw` (kW per
    /// unit of each component): (P' m_t - P m_t') / m_t², in kW/kg per unit.
    pub fn power_to_weight_gradient(
        &self,
        power_kw: f64,
        power_gradient_kw: &DesignVector,
        design: &Design,
    ) -> DesignVector {
        let mass_kg = self.mass(design).total_kg;
        (power_gradient_kw * mass_kg - self.mass_gradient(design) * power_kw) / (mass_kg * mass_kg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Paper Table II, rounded to the kilogram as printed there.
    ///
    /// Case III prints Pg = 495 kW, m_g = 1633 kg and m_t = 508353 kg, but beta1 495^beta2 =
    /// 1632.2 kg and the total 508352.1 kg: the paper's optimum lay between 495.10 and 495.42 kW
    /// and was printed rounded. So m_g and m_t of case III are checked to within 1 kg, as is
    /// the total of case II (517021.75 against the printed 517021).
    #[test]
    fn masses_reproduce_table_ii() {
        let c = Constants::default();
        let cases = [
            ((20.0, 700.0, 31.215), (61191.0, 2247.0, 20427.0, 497418.0)),
            ((22.0, 700.0, 31.215), (80795.0, 2247.0, 20427.0, 517021.0)),
            ((22.0, 495.0, 18.824), (80795.0, 1633.0, 12372.0, 508353.0)),
        ];
        // The paper's three variables; the others (the cable) at base.
        let paper = |d, pg, nu| {
            use DesignVar::{GeneratorRating, RotorDiameter, TankVolume};
            c.base_design().with(RotorDiameter, d).with(GeneratorRating, pg).with(TankVolume, nu)
        };
        for ((d, pg, nu), (mr, mg, mb, mt)) in cases {
            let m = c.mass(&paper(d, pg, nu));
            assert_eq!(m.part_kg(DesignVar::RotorDiameter).round(), mr, "rotor mass at d = {d}");
            assert!(
                (m.part_kg(DesignVar::GeneratorRating) - mg).abs() <= 1.0,
                "generator mass {} at Pg = {pg}",
                m.part_kg(DesignVar::GeneratorRating)
            );
            assert_eq!(m.part_kg(DesignVar::TankVolume).round(), mb, "tank mass at nu = {nu}");
            assert!((m.total_kg - mt).abs() <= 1.0, "total {} vs {mt}", m.total_kg);
        }
        // Where the inputs are printed exactly, the roundings match exactly.
        let base = c.mass(&c.base_design());
        assert_eq!(
            (base.part_kg(DesignVar::GeneratorRating).round(), base.total_kg.round()),
            (2247.0, 497418.0)
        );
        // The generator rating that reproduces the printed 1633 kg.
        let m = c.mass(&paper(22.0, 495.3, 18.824));
        assert_eq!(
            (m.part_kg(DesignVar::GeneratorRating).round(), m.total_kg.round()),
            (1633.0, 508353.0)
        );
    }

    #[test]
    fn mass_gradient_matches_the_mass_model() {
        let c = Constants::default();
        // Every component off its base, so that each term of the gradient is exercised.
        let design = Design::from_fn(|var| (0.8 + 0.05 * var.index() as f64) * var.base(&c));
        let grad = c.mass_gradient(&design);
        for (i, &g) in grad.iter().enumerate() {
            let h = 1e-4 * design.to_array()[i];
            let mut up = design.to_array();
            let mut down = up;
            up[i] += h;
            down[i] -= h;
            let fd = (c.mass(&Design::from_array(up)).total_kg
                - c.mass(&Design::from_array(down)).total_kg)
                / (2.0 * h);
            assert!((g - fd).abs() < 1e-6 * g.abs().max(1.0), "component {i}: {g} vs {fd}");
        }
    }
}
