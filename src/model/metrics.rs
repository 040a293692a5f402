//! The figures of merit the field reports beside P/m_t (docs/model.md §8.2): P/m_t in W/kg,
//! the annual energy production scaled from the record's mean net power, and the capacity
//! factor.

use serde::Serialize;

use super::Design;

/// Hours in the year that the annual energy is scaled to: 365.25 days.
pub const HOURS_PER_YEAR: f64 = 8766.0;

/// A design's mean net power P over a record, as the field reports it (docs/model.md §8.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Metrics {
    /// P / m_t in W/kg: the kW/kg value × 1000.
    pub power_to_weight_w_per_kg: f64,
    /// Annual energy production, MWh per year: P × [`HOURS_PER_YEAR`] / 1000. The record's
    /// mean scaled to a year, so it holds only the variability the record holds (a 30-day
    /// record has no seasons).
    pub annual_energy_mwh: f64,
    /// Capacity factor P / Pg, a fraction in [0, 1] (net of pumping, so slightly below the
    /// generated power's).
    pub capacity_factor: f64,
}

impl Metrics {
    /// The metrics of mean net power `power_kw` of `design`, whose total mass is
    /// `total_mass_kg`.
    pub fn of(design: &Design, power_kw: f64, total_mass_kg: f64) -> Metrics {
        Metrics {
            power_to_weight_w_per_kg: 1000.0 * power_kw / total_mass_kg,
            annual_energy_mwh: power_kw * HOURS_PER_YEAR / 1000.0,
            capacity_factor: power_kw / design.generator_rating_kw(),
        }
    }

    /// One line for the human outputs: "AEP 1895 MWh/yr, capacity factor 30.9%".
    pub fn human(&self) -> String {
        format!(
            "AEP {:.0} MWh/yr, capacity factor {:.1}%",
            self.annual_energy_mwh,
            100.0 * self.capacity_factor
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Constants;

    #[test]
    fn the_base_design_at_its_rating_runs_a_full_year() {
        let design = Constants::default().base_design();
        let m = Metrics::of(&design, 700.0, 497_418.0);
        assert_eq!(m.capacity_factor, 1.0);
        assert_eq!(m.annual_energy_mwh, 700.0 * 8766.0 / 1000.0);
        assert!((m.power_to_weight_w_per_kg - 1.40727).abs() < 1e-5);
        assert_eq!(m.human(), "AEP 6136 MWh/yr, capacity factor 100.0%");
    }
}
