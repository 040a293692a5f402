//! A sweep's output set (docs/cli.md "sweep", "Outputs"), written whole by [`write_set`] and read
//! back by [`read_set`] for `sweep merge` and for resuming into a finished folder:
//!
//! | file | what |
//! |---|---|
//! | `sites.csv` | one row per site of the set ([`SiteRecord`]), full precision |
//! | `sweep.nc` | CF-1.8 NetCDF on the (lat, lon) grid: each quantity and the status |
//! | `map_*.png`, `map_*.svg` | maps of P/m_t, the gains, the speed and each free variable |
//! | `summary.md` | the best sites, and how much the optimal design varies |
//! | `sweep.json` | [`SweepInfo`]: the identity, the grid, the counts |

use std::borrow::Cow;
use std::io;
use std::path::Path;
use std::sync::LazyLock;

use super::identity::Shard;
pub use super::info::SweepInfo;
use super::record::{NOT_RUN, SiteRecord, SiteStatus};
use crate::codesign::VarSet;
use crate::currents::grid_out::{GridVariable, SiteGrid};
use crate::error::Error;
use crate::figures::{MapLayer, map};
use crate::model::DesignVar;
use crate::output::OutputSet;

/// The name of the set's description.
pub const INFO: &str = "sweep.json";
/// The name of its table of sites.
pub const SITES: &str = "sites.csv";

/// One per-site quantity of the NetCDF file and the maps.
struct Quantity {
    name: &'static str,
    long_name: Cow<'static, str>,
    units: &'static str,
    value: Value,
    /// The map's colour-bar label, when the quantity is mapped.
    map: Option<Cow<'static, str>>,
    /// Whether the map's colours follow the values' sign (a gain: [`MapLayer::signed`]).
    signed: bool,
}

/// Where a quantity's value comes from.
#[derive(Clone, Copy)]
enum Value {
    /// A column of the record.
    Of(fn(&SiteRecord) -> Option<f64>),
    /// The optimal design's value of a variable.
    Design(DesignVar),
}

impl Quantity {
    fn of(&self, record: &SiteRecord) -> Option<f64> {
        match self.value {
            Value::Of(value) => value(record),
            Value::Design(var) => record.design_value(var),
        }
    }

    /// The optimal design's `var`, mapped, as the design table names it.
    fn design(var: DesignVar) -> Quantity {
        Quantity {
            name: var.field(),
            long_name: format!("{} of the optimal design", var.label()).into(),
            units: var.unit_ascii(),
            value: Value::Design(var),
            map: Some(var.label_with_unit().into()),
            signed: false,
        }
    }
}

/// A row of [`ROWS`]: one quantity, or the design's variables.
enum Row {
    One(Quantity),
    /// One quantity per variable of the design table ([`Quantity::design`]), in its order.
    Design,
}

/// Every numeric column of [`SiteRecord`] in the NetCDF file, in its order; those with a
/// `map` drawn (a design variable only where free).
const ROWS: [Row; 19] = [
    q(
        "power_to_weight_w_per_kg",
        "P/m_t of the optimal design",
        "W kg-1",
        |r| r.power_to_weight_w_per_kg,
        Some("P/m_t (W/kg)"),
        false,
    ),
    q(
        "gain_over_base_percent",
        "gain in P/m_t of the optimal design over the baseline design",
        "percent",
        |r| r.gain_over_base_percent,
        Some("gain over the baseline (%)"),
        true,
    ),
    q(
        "planning_gain_percent",
        "gain in P of depth planning over holding z_min",
        "percent",
        |r| r.planning_gain_percent,
        Some("planning gain over holding z_min (%)"),
        true,
    ),
    q(
        "mean_speed_z_min_m_s",
        "mean current speed at z_min",
        "m s-1",
        |r| r.mean_speed_z_min_m_s,
        Some("mean speed at z_min (m/s)"),
        false,
    ),
    Row::Design,
    q(
        "power_kw",
        "mean net power P of the optimal design (exact planner)",
        "kW",
        |r| r.power_kw,
        None,
        false,
    ),
    q(
        "total_mass_kg",
        "total mass m_t of the optimal design",
        "kg",
        |r| r.total_mass_kg,
        None,
        false,
    ),
    q(
        "annual_energy_mwh",
        "annual energy of the optimal design (P x 8766 h)",
        "MW h",
        |r| r.annual_energy_mwh,
        Some("annual energy (MWh)"),
        false,
    ),
    q(
        "capacity_factor",
        "capacity factor P/Pg of the optimal design",
        "1",
        |r| r.capacity_factor,
        None,
        false,
    ),
    q(
        "base_power_kw",
        "mean net power P of the baseline design",
        "kW",
        |r| r.base_power_kw,
        None,
        false,
    ),
    q(
        "base_total_mass_kg",
        "total mass m_t of the baseline design",
        "kg",
        |r| r.base_total_mass_kg,
        None,
        false,
    ),
    q(
        "base_power_to_weight_w_per_kg",
        "P/m_t of the baseline design",
        "W kg-1",
        |r| r.base_power_to_weight_w_per_kg,
        None,
        false,
    ),
    q(
        "hold_depth_power_kw",
        "mean net power P of the optimal design holding z_min",
        "kW",
        |r| r.hold_depth_power_kw,
        None,
        false,
    ),
    q(
        "certified_bound_w_per_kg",
        "certified upper bound on P/m_t in the box",
        "W kg-1",
        |r| r.certified_bound_w_per_kg,
        None,
        false,
    ),
    q(
        "certified_gap_percent",
        "certified gap (bound - best) / best",
        "percent",
        |r| r.certified_gap_percent,
        Some("certified gap (%)"),
        false,
    ),
    q(
        "certificate_converged",
        "1 if the certificate met its tolerance, 0 if a box limit stopped it",
        "1",
        |r| r.certificate_converged.map(|c| f64::from(u8::from(c))),
        None,
        false,
    ),
    q(
        "inner_solves",
        "inner solves spent on the site",
        "1",
        |r| r.inner_solves.map(|n| n as f64),
        None,
        false,
    ),
    q("wall_s", "wall time of the site on its thread", "s", |r| Some(r.wall_s), None, false),
    q(
        "site",
        "index of the site, row-major over (lat, lon)",
        "1",
        |r| Some(r.site as f64),
        None,
        false,
    ),
];

/// [`ROWS`] with the design's row spread over the design table.
static QUANTITIES: LazyLock<Vec<Quantity>> = LazyLock::new(|| {
    let mut quantities = Vec::new();
    for row in ROWS {
        match row {
            Row::One(q) => quantities.push(q),
            Row::Design => quantities.extend(DesignVar::ALL.map(Quantity::design)),
        }
    }
    quantities
});

/// The per-site quantities of `sweep.nc`, in its order, as (name, long_name, units): for the
/// other writers of the same grid (the Python package's `sweep`).
pub fn quantity_table() -> Vec<(&'static str, &'static str, &'static str)> {
    QUANTITIES.iter().map(|q| (q.name, &*q.long_name, q.units)).collect()
}

/// `record`'s value of each quantity of [`quantity_table`], NaN where it has none.
pub fn quantity_values(record: &SiteRecord) -> Vec<f64> {
    QUANTITIES.iter().map(|q| q.of(record).unwrap_or(f64::NAN)).collect()
}

/// A row of one [`Quantity`] (a function, so that the table stays one line per quantity).
const fn q(
    name: &'static str,
    long_name: &'static str,
    units: &'static str,
    value: fn(&SiteRecord) -> Option<f64>,
    map: Option<&'static str>,
    signed: bool,
) -> Row {
    let map = match map {
        Some(label) => Some(Cow::Borrowed(label)),
        None => None,
    };
    let long_name = Cow::Borrowed(long_name);
    Row::One(Quantity { name, long_name, units, value: Value::Of(value), map, signed })
}

/// Writes the set's files into `set` (not committing it): `records` in site order, the sites
/// of `info`'s shards.
pub fn write_set(set: &OutputSet, info: &SweepInfo, records: &[SiteRecord]) -> Result<(), Error> {
    let csv_error = |e: csv::Error| match e.into_kind() {
        csv::ErrorKind::Io(e) => e,
        other => io::Error::other(format!("{other:?}")),
    };
    set.write_with(SITES, |out| {
        let mut writer = csv::Writer::from_writer(out);
        for r in records {
            writer.serialize(r).map_err(csv_error)?;
        }
        writer.flush()
    })?;
    let (nlat, nlon) = (info.lats_deg.len(), info.lons_deg.len());
    let mut by_cell: Vec<Option<&SiteRecord>> = vec![None; nlat * nlon];
    for r in records {
        if let Some(cell) = by_cell.get_mut(r.site) {
            *cell = Some(r);
        }
    }
    let column = |q: &Quantity| -> Vec<f64> {
        by_cell.iter().map(|r| r.and_then(|r| q.of(r)).unwrap_or(f64::NAN)).collect()
    };
    let values: Vec<Vec<f64>> = QUANTITIES.iter().map(column).collect();
    let not_run = SiteStatus::ALL.len() as u8;
    let status: Vec<u8> = by_cell.iter().map(|r| r.map_or(not_run, |r| r.status.code())).collect();
    let meanings: Vec<&str> = SiteStatus::ALL.iter().map(|s| s.word()).chain(["not_run"]).collect();
    let variables: Vec<GridVariable<'_>> = QUANTITIES
        .iter()
        .zip(&values)
        .map(|(q, v)| GridVariable {
            name: q.name,
            long_name: &q.long_name,
            units: q.units,
            values: v,
        })
        .collect();
    let global = [
        ("title", "octcd sweep: the co-design of every water column".to_string()),
        ("source", format!("octcd {}", info.identity.octcd_version)),
        ("octcd_data", info.identity.data.to_string()),
        ("octcd_shards", info.shards.iter().map(Shard::to_string).collect::<Vec<_>>().join(" ")),
        ("octcd_vars", info.vars.clone()),
    ];
    let grid = SiteGrid {
        lats_deg: &info.lats_deg,
        lons_deg: &info.lons_deg,
        variables: &variables,
        status: &status,
        status_meanings: &meanings,
        global: &global,
    };
    set.write_with("sweep.nc", |out| grid.write_netcdf(out))?;
    set.in_dir(|dir| draw_maps(dir, info, records, &by_cell, &values))?;
    let summary = super::summary::markdown(info, records);
    set.write_with("summary.md", |out| out.write_all(summary.as_bytes()))?;
    let json = serde_json::to_string_pretty(info).map_err(|e| Error::Failed(e.to_string()))?;
    set.write_with(INFO, |out| writeln!(out, "{json}"))
}

/// The maps: every quantity with a map that has a value somewhere, the design variables only
/// when free.
fn draw_maps(
    dir: &Path,
    info: &SweepInfo,
    records: &[SiteRecord],
    by_cell: &[Option<&SiteRecord>],
    values: &[Vec<f64>],
) -> Result<(), Error> {
    let free: VarSet = info.vars.parse().unwrap_or_else(|_| VarSet::paper());
    let labels: Vec<&str> =
        SiteStatus::ALL[1..].iter().map(|s| s.label()).chain([NOT_RUN]).collect();
    let skipped: Vec<Option<usize>> = by_cell
        .iter()
        .map(|r| match r {
            None => Some(labels.len() - 1),
            Some(r) if r.status == SiteStatus::Computed => None,
            Some(r) => Some(r.status.code() as usize - 1),
        })
        .collect();
    let best = super::summary::best_sites(records, 5);
    let marked: Vec<(usize, usize)> = best.iter().map(|r| (r.lat_index, r.lon_index)).collect();
    for (q, v) in QUANTITIES.iter().zip(values) {
        let Some(quantity) = &q.map else { continue };
        if let Value::Design(var) = q.value
            && !free.vars().contains(&var)
        {
            continue;
        }
        if q.name.starts_with("certified") && v.iter().all(|x| x.is_nan()) {
            continue;
        }
        let stem = format!("map_{}", q.name);
        let title = format!("{} at each site", capitalized(&q.long_name));
        let layer = MapLayer {
            stem: &stem,
            title: &title,
            quantity,
            lats_deg: &info.lats_deg,
            lons_deg: &info.lons_deg,
            values: v,
            skipped: &skipped,
            skip_labels: &labels,
            other_shards: Some(labels.len() - 1),
            marked: if q.name == "power_to_weight_w_per_kg" { &marked[..] } else { &[] },
            signed: q.signed,
        };
        map(dir, &layer)?;
    }
    Ok(())
}

/// `text` with its first letter in upper case.
fn capitalized(text: &str) -> String {
    let mut chars = text.chars();
    chars.next().map_or_else(String::new, |c| c.to_uppercase().chain(chars).collect())
}

/// Reads the set at `dir` (named `shown`): its description and its sites, checked against
/// each other (every site on the grid, once, in one of the set's shards).
pub fn read_set(dir: &Path, shown: &str) -> Result<(SweepInfo, Vec<SiteRecord>), Error> {
    let info_path = dir.join(INFO);
    let named = format!("{shown}/{INFO}");
    let text = match std::fs::read_to_string(&info_path) {
        Ok(text) => text,
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            return Err(Error::Data(format!(
                "{shown}: not a sweep's output set (it has no {INFO})"
            )));
        }
        Err(e) => return Err(Error::io(&named, e)),
    };
    let info: SweepInfo = serde_json::from_str(&text).map_err(|e| {
        Error::Data(format!(
            "{named}, line {}, column {}: not a sweep's description ({})",
            e.line(),
            e.column(),
            crate::input::clean_message(&e.to_string())
        ))
    })?;
    let sites_named = format!("{shown}/{SITES}");
    let mut reader = csv::Reader::from_path(dir.join(SITES)).map_err(|e| match e.into_kind() {
        // A set without its table is not a whole sweep set: bad input, as a set without its
        // sweep.json is.
        csv::ErrorKind::Io(e) if e.kind() == io::ErrorKind::NotFound => Error::Data(format!(
            "{sites_named}: missing: {shown} is not a whole sweep output set (its table of sites \
             is gone); run that shard again"
        )),
        csv::ErrorKind::Io(e) => Error::io(&sites_named, e),
        other => Error::Data(format!("{sites_named}: {other:?}")),
    })?;
    let cells = info.lats_deg.len() * info.lons_deg.len();
    let nlon = info.lons_deg.len();
    let mut records: Vec<SiteRecord> = Vec::new();
    let mut seen = vec![false; cells];
    for row in reader.deserialize::<SiteRecord>() {
        let r = row.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            Error::Data(format!(
                "{sites_named}, line {line}: not a row of a sweep ({})",
                crate::input::clean_message(&e.to_string())
            ))
        })?;
        let bad = |why: String| Error::Data(format!("{sites_named}: site {}: {why}", r.site));
        if r.site >= cells || (r.lat_index, r.lon_index) != (r.site / nlon, r.site % nlon) {
            return Err(bad(format!(
                "at ({}, {}), not on the {} × {} grid of {INFO}",
                r.lat_index,
                r.lon_index,
                info.lats_deg.len(),
                nlon
            )));
        }
        if !info.shards.iter().any(|s| s.holds(r.site)) {
            return Err(bad("belongs to none of the set's shards".into()));
        }
        if std::mem::replace(&mut seen[r.site], true) {
            return Err(bad("appears twice".into()));
        }
        records.push(r);
    }
    // Each shard holds every site of its residue class (`Shard::holds`): a site of the set's
    // shards that has no row is a row the table lost.
    let lost = (0..cells).find(|&site| !seen[site] && info.shards.iter().any(|s| s.holds(site)));
    if let Some(site) = lost {
        let shard = info.shards.iter().find(|s| s.holds(site)).copied().unwrap_or(Shard::WHOLE);
        let missing = seen
            .iter()
            .enumerate()
            .filter(|&(k, &held)| !held && info.shards.iter().any(|s| s.holds(k)));
        return Err(Error::Data(format!(
            "{sites_named}: site {site} (latitude index {}, longitude index {}) of shard {shard} \
             is missing ({} of the set's {} sites have no row): the table lost rows; run that \
             shard again",
            site / nlon,
            site % nlon,
            missing.count(),
            info.sites
        )));
    }
    records.sort_by_key(|r| r.site);
    Ok((info, records))
}
