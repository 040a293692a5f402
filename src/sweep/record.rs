//! One site's result, as `sites.csv` holds it (docs/cli.md "sweep"): the row a sweep writes,
//! and reads back to resume or to merge shards.

use serde::{Deserialize, Serialize};

use crate::codesign::ExactPoint;
use crate::model::{Design, DesignVar, DesignVector};

/// What became of a water column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SiteStatus {
    /// Co-designed.
    Computed,
    /// Every value missing: land on a model's grid.
    Land,
    /// The data end above the bottom of the operating band (or start below its top): the
    /// seabed is too shallow for the band.
    TooShallow,
    /// A gap longer than `--max-gap`, or a bin the band needs missing too many values.
    TooManyGaps,
    /// Co-designed, but even the optimum makes no net power: the water is too slow to pay
    /// for the pumping. Its numbers are kept; the maps and the summary's statistics leave it
    /// out with the skipped sites.
    NoNetPower,
}

impl SiteStatus {
    /// Every status, in the order of the NetCDF `status` codes and the maps' legends.
    pub const ALL: [SiteStatus; 5] = [
        SiteStatus::Computed,
        SiteStatus::Land,
        SiteStatus::TooShallow,
        SiteStatus::TooManyGaps,
        SiteStatus::NoNetPower,
    ];

    /// Whether the column was skipped unread by the planners (land, shallow, gaps).
    pub fn is_skipped(self) -> bool {
        matches!(self, SiteStatus::Land | SiteStatus::TooShallow | SiteStatus::TooManyGaps)
    }

    /// The NetCDF `status` code: the index in [`SiteStatus::ALL`].
    pub fn code(self) -> u8 {
        SiteStatus::ALL.iter().position(|&s| s == self).unwrap_or(0) as u8
    }

    /// The CF flag meaning (and the CSV's word).
    pub fn word(self) -> &'static str {
        match self {
            SiteStatus::Computed => "computed",
            SiteStatus::Land => "land",
            SiteStatus::TooShallow => "too_shallow",
            SiteStatus::TooManyGaps => "too_many_gaps",
            SiteStatus::NoNetPower => "no_net_power",
        }
    }

    /// As a legend or a table says it.
    pub fn label(self) -> &'static str {
        match self {
            SiteStatus::Computed => "co-designed",
            SiteStatus::Land => "land",
            SiteStatus::TooShallow => "too shallow for the band",
            SiteStatus::TooManyGaps => "too many gaps",
            SiteStatus::NoNetPower => "no net power at the optimum",
        }
    }
}

/// One site's row of `sites.csv`: where it is, what became of it, and for a co-designed site
/// the optimal and the baseline design's exact values (docs/cli.md "sweep" lists the columns).
/// Skipped sites leave every quantity empty; a site of no net power keeps them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SiteRecord {
    /// The site's index in the region, row-major over (latitude, longitude) as the file
    /// stores them: the order of the outputs and of the shards' shares.
    pub site: usize,
    /// Its latitude index in the file.
    pub lat_index: usize,
    /// Its longitude index in the file.
    pub lon_index: usize,
    /// The grid point, degrees north.
    pub lat_deg: f64,
    /// The grid point, degrees east.
    pub lon_deg: f64,
    /// What became of it.
    pub status: SiteStatus,
    /// Why it was skipped, as the reader said it; empty when co-designed.
    pub reason: String,
    /// The optimal design's rotor diameter d, m.
    pub rotor_diameter_m: Option<f64>,
    /// Its generator rating Pg, kW.
    pub generator_rating_kw: Option<f64>,
    /// Its tank volume nu, m³.
    pub tank_volume_m3: Option<f64>,
    /// Its cable length L, m.
    pub cable_length_m: Option<f64>,
    /// Its mean net power P by the exact planner, kW.
    pub power_kw: Option<f64>,
    /// Its total mass m_t, kg.
    pub total_mass_kg: Option<f64>,
    /// Its P/m_t, W/kg.
    pub power_to_weight_w_per_kg: Option<f64>,
    /// Its annual energy, MWh (P × 8766 h, docs/model.md §8.2).
    pub annual_energy_mwh: Option<f64>,
    /// Its capacity factor P/Pg.
    pub capacity_factor: Option<f64>,
    /// The baseline design's P by the exact planner, kW.
    pub base_power_kw: Option<f64>,
    /// The baseline design's m_t, kg.
    pub base_total_mass_kg: Option<f64>,
    /// The baseline design's P/m_t, W/kg.
    pub base_power_to_weight_w_per_kg: Option<f64>,
    /// What the optimal design gains in P/m_t over the baseline, percent.
    pub gain_over_base_percent: Option<f64>,
    /// The optimal design's P holding 50 m (z_min) all along, kW.
    pub hold_depth_power_kw: Option<f64>,
    /// What depth planning gains over holding 50 m, percent.
    pub planning_gain_percent: Option<f64>,
    /// The mean current speed at z_min (50 m in the paper's scenario), m/s.
    pub mean_speed_z_min_m_s: Option<f64>,
    /// `--certify`: no design in the box beats this P/m_t, W/kg.
    pub certified_bound_w_per_kg: Option<f64>,
    /// `--certify`: (bound − best) / best, percent.
    pub certified_gap_percent: Option<f64>,
    /// `--certify`: whether the branch and bound met its tolerance (else a box limit).
    pub certificate_converged: Option<bool>,
    /// Inner solves spent on the site: the method's, the baseline's and the certificate's.
    pub inner_solves: Option<usize>,
    /// Wall time of the site on its thread, reading included, s.
    pub wall_s: f64,
}

impl SiteRecord {
    /// A site at indices (`lat_index`, `lon_index`) with nothing computed yet.
    pub fn at(site: usize, lat_index: usize, lon_index: usize, lat_deg: f64, lon_deg: f64) -> Self {
        SiteRecord {
            site,
            lat_index,
            lon_index,
            lat_deg,
            lon_deg,
            status: SiteStatus::Computed,
            reason: String::new(),
            rotor_diameter_m: None,
            generator_rating_kw: None,
            tank_volume_m3: None,
            cable_length_m: None,
            power_kw: None,
            total_mass_kg: None,
            power_to_weight_w_per_kg: None,
            annual_energy_mwh: None,
            capacity_factor: None,
            base_power_kw: None,
            base_total_mass_kg: None,
            base_power_to_weight_w_per_kg: None,
            gain_over_base_percent: None,
            hold_depth_power_kw: None,
            planning_gain_percent: None,
            mean_speed_z_min_m_s: None,
            certified_bound_w_per_kg: None,
            certified_gap_percent: None,
            certificate_converged: None,
            inner_solves: None,
            wall_s: 0.0,
        }
    }

    /// The optimal design, when the site was co-designed.
    pub fn design(&self) -> Option<Design> {
        let mut design = Design(DesignVector::zeros());
        for var in DesignVar::ALL {
            design[var] = self.design_value(var)?;
        }
        Some(design)
    }

    /// The optimal design's value of `var`.
    pub fn design_value(&self, var: DesignVar) -> Option<f64> {
        match var {
            DesignVar::RotorDiameter => self.rotor_diameter_m,
            DesignVar::GeneratorRating => self.generator_rating_kw,
            DesignVar::TankVolume => self.tank_volume_m3,
            DesignVar::CableLength => self.cable_length_m,
        }
    }

    /// Sets the optimal design's values and metrics from its exact point.
    pub fn set_optimum(&mut self, best: &ExactPoint) {
        let d = &best.design;
        self.rotor_diameter_m = Some(d[DesignVar::RotorDiameter]);
        self.generator_rating_kw = Some(d[DesignVar::GeneratorRating]);
        self.tank_volume_m3 = Some(d[DesignVar::TankVolume]);
        self.cable_length_m = Some(d[DesignVar::CableLength]);
        let metrics = best.metrics();
        self.power_kw = Some(best.power_kw);
        self.total_mass_kg = Some(best.total_mass_kg);
        self.power_to_weight_w_per_kg = Some(metrics.power_to_weight_w_per_kg);
        self.annual_energy_mwh = Some(metrics.annual_energy_mwh);
        self.capacity_factor = Some(metrics.capacity_factor);
    }
}
