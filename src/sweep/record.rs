//! One site's result, as `sites.csv` holds it (docs/cli.md "sweep"): the row a sweep writes,
//! and reads back to resume or to merge shards.
//!
//! The optimal design is one [`Design`], written as one column per variable of the design
//! table under its field name (`rotor_diameter_m`, ..., `cable_length_m`), between the site's
//! place and its results: the columns, and the journal's JSON keys, that the sweep has always
//! written. Since neither the csv crate nor serde's derive can spread one field over a table's
//! columns, the record's (de)serialization is written out here, once for CSV and JSON.

use serde::de::{self, IgnoredAny, MapAccess, Visitor};
use serde::ser::SerializeStruct;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::codesign::ExactPoint;
use crate::model::{DESIGN_DIM, Design, DesignVar};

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

/// The maps' legend and the summary's row for the sites another shard computes (after each
/// skip reason): not skipped, and counted apart from the skipped ones.
pub(super) const NOT_RUN: &str = "not in this shard";

/// One site's row of `sites.csv`: where it is, what became of it, and for a co-designed site
/// the optimal and the baseline design's exact values (docs/cli.md "sweep" lists the columns).
/// Skipped sites leave every quantity empty; a site of no net power keeps them.
#[derive(Debug, Clone, PartialEq)]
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
    /// The optimal design, every variable of the table (those not free at the baseline's
    /// value), when the site was co-designed.
    pub design: Option<Design>,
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
            design: None,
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

    /// The optimal design's value of `var`, when the site was co-designed.
    pub fn design_value(&self, var: DesignVar) -> Option<f64> {
        self.design.map(|d| d[var])
    }

    /// Sets the optimal design and its metrics from its exact point.
    pub fn set_optimum(&mut self, best: &ExactPoint) {
        let metrics = best.metrics();
        self.design = Some(best.design);
        self.power_kw = Some(best.power_kw);
        self.total_mass_kg = Some(best.total_mass_kg);
        self.power_to_weight_w_per_kg = Some(metrics.power_to_weight_w_per_kg);
        self.annual_energy_mwh = Some(metrics.annual_energy_mwh);
        self.capacity_factor = Some(metrics.capacity_factor);
    }
}

/// The columns before the design's, and those after it.
const PLACE: [&str; 7] =
    ["site", "lat_index", "lon_index", "lat_deg", "lon_deg", "status", "reason"];
const RESULTS: [&str; 17] = [
    "power_kw",
    "total_mass_kg",
    "power_to_weight_w_per_kg",
    "annual_energy_mwh",
    "capacity_factor",
    "base_power_kw",
    "base_total_mass_kg",
    "base_power_to_weight_w_per_kg",
    "gain_over_base_percent",
    "hold_depth_power_kw",
    "planning_gain_percent",
    "mean_speed_z_min_m_s",
    "certified_bound_w_per_kg",
    "certified_gap_percent",
    "certificate_converged",
    "inner_solves",
    "wall_s",
];

/// The columns of `sites.csv` (and the keys of a journal's site), in order: the site's place,
/// one per design variable (its field), then its results.
pub const COLUMNS: [&str; PLACE.len() + DESIGN_DIM + RESULTS.len()] = {
    let mut columns = [""; PLACE.len() + DESIGN_DIM + RESULTS.len()];
    let mut i = 0;
    while i < columns.len() {
        columns[i] = if i < PLACE.len() {
            PLACE[i]
        } else if i < PLACE.len() + DESIGN_DIM {
            DesignVar::FIELDS[i - PLACE.len()]
        } else {
            RESULTS[i - PLACE.len() - DESIGN_DIM]
        };
        i += 1;
    }
    columns
};

impl Serialize for SiteRecord {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut row = serializer.serialize_struct("SiteRecord", COLUMNS.len())?;
        row.serialize_field("site", &self.site)?;
        row.serialize_field("lat_index", &self.lat_index)?;
        row.serialize_field("lon_index", &self.lon_index)?;
        row.serialize_field("lat_deg", &self.lat_deg)?;
        row.serialize_field("lon_deg", &self.lon_deg)?;
        row.serialize_field("status", &self.status)?;
        row.serialize_field("reason", &self.reason)?;
        for var in DesignVar::ALL {
            row.serialize_field(var.field(), &self.design_value(var))?;
        }
        row.serialize_field("power_kw", &self.power_kw)?;
        row.serialize_field("total_mass_kg", &self.total_mass_kg)?;
        row.serialize_field("power_to_weight_w_per_kg", &self.power_to_weight_w_per_kg)?;
        row.serialize_field("annual_energy_mwh", &self.annual_energy_mwh)?;
        row.serialize_field("capacity_factor", &self.capacity_factor)?;
        row.serialize_field("base_power_kw", &self.base_power_kw)?;
        row.serialize_field("base_total_mass_kg", &self.base_total_mass_kg)?;
        row.serialize_field("base_power_to_weight_w_per_kg", &self.base_power_to_weight_w_per_kg)?;
        row.serialize_field("gain_over_base_percent", &self.gain_over_base_percent)?;
        row.serialize_field("hold_depth_power_kw", &self.hold_depth_power_kw)?;
        row.serialize_field("planning_gain_percent", &self.planning_gain_percent)?;
        row.serialize_field("mean_speed_z_min_m_s", &self.mean_speed_z_min_m_s)?;
        row.serialize_field("certified_bound_w_per_kg", &self.certified_bound_w_per_kg)?;
        row.serialize_field("certified_gap_percent", &self.certified_gap_percent)?;
        row.serialize_field("certificate_converged", &self.certificate_converged)?;
        row.serialize_field("inner_solves", &self.inner_solves)?;
        row.serialize_field("wall_s", &self.wall_s)?;
        row.end()
    }
}

impl<'de> Deserialize<'de> for SiteRecord {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<SiteRecord, D::Error> {
        deserializer.deserialize_struct("SiteRecord", &COLUMNS, RecordVisitor)
    }
}

/// Reads a site from a CSV row (by its header) or a JSON object. As serde's derive would: an
/// unknown key is ignored, a quantity left out is empty, and the place, the status, the reason
/// and the wall time are required. The design is every variable of the table or none, as
/// every sweep writes it.
struct RecordVisitor;

impl<'de> Visitor<'de> for RecordVisitor {
    type Value = SiteRecord;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("a site of a sweep")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<SiteRecord, A::Error> {
        let mut r = SiteRecord::at(0, 0, 0, 0.0, 0.0);
        let mut seen = [false; COLUMNS.len()];
        let mut design: [Option<f64>; DESIGN_DIM] = [None; DESIGN_DIM];
        while let Some(key) = map.next_key::<std::borrow::Cow<'de, str>>()? {
            let Some(column) = COLUMNS.iter().position(|c| *c == key) else {
                map.next_value::<IgnoredAny>()?;
                continue;
            };
            if std::mem::replace(&mut seen[column], true) {
                return Err(de::Error::duplicate_field(COLUMNS[column]));
            }
            if let Some(var) = DesignVar::from_field(&key) {
                design[var.index()] = map.next_value()?;
                continue;
            }
            match &*key {
                "site" => r.site = map.next_value()?,
                "lat_index" => r.lat_index = map.next_value()?,
                "lon_index" => r.lon_index = map.next_value()?,
                "lat_deg" => r.lat_deg = map.next_value()?,
                "lon_deg" => r.lon_deg = map.next_value()?,
                "status" => r.status = map.next_value()?,
                "reason" => r.reason = map.next_value()?,
                "power_kw" => r.power_kw = map.next_value()?,
                "total_mass_kg" => r.total_mass_kg = map.next_value()?,
                "power_to_weight_w_per_kg" => r.power_to_weight_w_per_kg = map.next_value()?,
                "annual_energy_mwh" => r.annual_energy_mwh = map.next_value()?,
                "capacity_factor" => r.capacity_factor = map.next_value()?,
                "base_power_kw" => r.base_power_kw = map.next_value()?,
                "base_total_mass_kg" => r.base_total_mass_kg = map.next_value()?,
                "base_power_to_weight_w_per_kg" => {
                    r.base_power_to_weight_w_per_kg = map.next_value()?
                }
                "gain_over_base_percent" => r.gain_over_base_percent = map.next_value()?,
                "hold_depth_power_kw" => r.hold_depth_power_kw = map.next_value()?,
                "planning_gain_percent" => r.planning_gain_percent = map.next_value()?,
                "mean_speed_z_min_m_s" => r.mean_speed_z_min_m_s = map.next_value()?,
                "certified_bound_w_per_kg" => r.certified_bound_w_per_kg = map.next_value()?,
                "certified_gap_percent" => r.certified_gap_percent = map.next_value()?,
                "certificate_converged" => r.certificate_converged = map.next_value()?,
                "inner_solves" => r.inner_solves = map.next_value()?,
                "wall_s" => r.wall_s = map.next_value()?,
                _ => map.next_value::<IgnoredAny>().map(|_| ())?,
            }
        }
        for (column, seen) in COLUMNS.iter().zip(seen) {
            if !seen && (PLACE.contains(column) || *column == "wall_s") {
                return Err(de::Error::missing_field(column));
            }
        }
        let given = design.iter().flatten().count();
        r.design = match design.iter().position(Option::is_none) {
            None => Some(Design::from_fn(|var| design[var.index()].unwrap_or_default())),
            Some(_) if given == 0 => None,
            Some(missing) => {
                return Err(de::Error::custom(format_args!(
                    "the optimal design has some variables but not {} (a site has every \
                     variable of the design table, {}, or none)",
                    DesignVar::ALL[missing].field(),
                    DesignVar::FIELDS.join(", ")
                )));
            }
        };
        Ok(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Constants;

    /// A co-designed site with every quantity set, each to its own value.
    fn computed() -> SiteRecord {
        let mut r = SiteRecord::at(7, 1, 2, 26.5, -79.75);
        r.design = Some(Design::from_fn(|var| 1.5 * var.base(&Constants::default())));
        let quantities = [
            &mut r.power_kw,
            &mut r.total_mass_kg,
            &mut r.power_to_weight_w_per_kg,
            &mut r.annual_energy_mwh,
            &mut r.capacity_factor,
            &mut r.base_power_kw,
            &mut r.base_total_mass_kg,
            &mut r.base_power_to_weight_w_per_kg,
            &mut r.gain_over_base_percent,
            &mut r.hold_depth_power_kw,
            &mut r.planning_gain_percent,
            &mut r.mean_speed_z_min_m_s,
            &mut r.certified_bound_w_per_kg,
            &mut r.certified_gap_percent,
        ];
        for (k, q) in quantities.into_iter().enumerate() {
            *q = Some(0.1 + k as f64 / 3.0);
        }
        r.certificate_converged = Some(false);
        r.inner_solves = Some(1234);
        r.wall_s = 2.5;
        r
    }

    fn skipped() -> SiteRecord {
        let mut r = SiteRecord::at(8, 1, 3, 26.5, -79.7);
        r.status = SiteStatus::TooShallow;
        r.reason = "the data end at 40 m, above 150 m, the band's bottom".into();
        r.wall_s = 0.01;
        r
    }

    fn csv_text(records: &[SiteRecord]) -> String {
        let mut writer = csv::Writer::from_writer(Vec::new());
        for r in records {
            writer.serialize(r).unwrap();
        }
        String::from_utf8(writer.into_inner().unwrap()).unwrap()
    }

    fn from_csv(text: &str) -> Result<Vec<SiteRecord>, csv::Error> {
        csv::Reader::from_reader(text.as_bytes()).deserialize().collect()
    }

    /// `sites.csv` keeps the columns it always had: the place, then one column per design
    /// variable under its field name, then the results, in this order (docs/cli.md "sweep").
    #[test]
    fn the_columns_are_the_place_the_design_table_and_the_results() {
        let text = csv_text(&[computed()]);
        let header = text.lines().next().unwrap();
        let expected = format!(
            "site,lat_index,lon_index,lat_deg,lon_deg,status,reason,{},power_kw,total_mass_kg,\
             power_to_weight_w_per_kg,annual_energy_mwh,capacity_factor,base_power_kw,\
             base_total_mass_kg,base_power_to_weight_w_per_kg,gain_over_base_percent,\
             hold_depth_power_kw,planning_gain_percent,mean_speed_z_min_m_s,\
             certified_bound_w_per_kg,certified_gap_percent,certificate_converged,inner_solves,\
             wall_s",
            DesignVar::FIELDS.join(",")
        );
        assert_eq!(header, expected);
        assert_eq!(header, COLUMNS.join(","));
        // JSON (the journal) has the same keys in the same order.
        let json = serde_json::to_value(computed()).unwrap();
        let keys: Vec<&String> = json.as_object().unwrap().keys().collect();
        let mut sorted = COLUMNS.to_vec();
        sorted.sort_unstable();
        assert_eq!(keys, sorted, "serde_json sorts its keys");
    }

    #[test]
    fn a_record_reads_back_exactly_from_csv_and_from_json() {
        let records = [computed(), skipped()];
        assert_eq!(from_csv(&csv_text(&records)).unwrap(), records);
        for r in records {
            let line = serde_json::to_string(&r).unwrap();
            assert_eq!(serde_json::from_str::<SiteRecord>(&line).unwrap(), r);
        }
        // A skipped site's design columns are empty, as they always were.
        let text = csv_text(&[skipped()]);
        let row = text.lines().nth(1).unwrap();
        let empty = ",".repeat(DESIGN_DIM + 1);
        assert!(row.contains(&format!("band's bottom\"{empty}")), "{row}");
    }

    #[test]
    fn a_row_is_read_by_its_header_and_a_partial_design_refused() {
        let records = [computed()];
        let text = csv_text(&records);
        // An extra column is ignored, as serde's derive did.
        let extra = text.replacen("site,", "note,site,", 1).replacen("\n7,", "\nhello,7,", 1);
        assert_eq!(from_csv(&extra).unwrap(), records);
        // A design with one variable left empty is no design a sweep writes.
        for var in DesignVar::ALL {
            let mut json = serde_json::to_value(computed()).unwrap();
            json[var.field()] = serde_json::Value::Null;
            let e = serde_json::from_value::<SiteRecord>(json).unwrap_err().to_string();
            assert!(e.contains(&format!("but not {}", var.field())), "{e}");
        }
        // The place, the status, the reason and the wall time are required.
        for name in PLACE.into_iter().chain(["wall_s"]) {
            let mut json = serde_json::to_value(computed()).unwrap();
            json.as_object_mut().unwrap().remove(name);
            let e = serde_json::from_value::<SiteRecord>(json).unwrap_err().to_string();
            assert!(e.contains(&format!("missing field `{name}`")), "{e}");
        }
        let line = serde_json::to_string(&computed()).unwrap();
        let twice = line.replacen("{", "{\"site\":3,", 1);
        assert!(serde_json::from_str::<SiteRecord>(&twice).is_err());
    }
}
