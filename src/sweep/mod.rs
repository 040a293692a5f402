//! `octcd sweep`: the co-design of every water column of a region (docs/cli.md "sweep").
//!
//! The data flow:
//!
//! ```text
//! region.nc ──Region::open──▶ lat, lon axes ──plan: the shard's sites, minus the journal's──┐
//!   ┌─────────────────────────────────────────────────────────────────────────────────────┘
//!   └─▶ batches of sites, in parallel (rayon) ──site::co_design──▶ SiteRecord ──▶ journal
//!         (one column read at a time)          (skip, or optimize + verify + certify)
//!   ──▶ set::write: sites.csv, sweep.nc, maps, summary.md, sweep.json, as one output set
//! ```
//!
//! Each site's result depends on its column and the settings only, never on the thread that
//! ran it or on the other sites: the same sweep gives the same records (but `wall_s`) on any
//! number of threads, in one run, resumed, or split into shards and merged.

mod identity;
mod info;
mod journal;
mod record;
pub mod set;
mod site;
mod summary;

use std::time::Instant;

use rayon::prelude::*;

pub use crate::request::{MAX_SHARDS, Shard};
pub use identity::{DataIdentity, SweepIdentity, identity_settings};
pub use journal::{Finished, Journal, path_for as journal_path};
pub use record::{SiteRecord, SiteStatus};
pub use set::{SweepInfo, quantity_table, quantity_values, read_set, write_set};
pub use site::{co_design, co_design_with, skip_reason, source_of};

use crate::currents::region::Region;
use crate::error::Error;
use crate::request::SweepRequest;

/// Most water columns (latitudes × longitudes) of one sweep's region: a 2000 × 2000 grid, a
/// national assessment at HYCOM's 0.08°. A set holds about 0.6 kB per site (its record and
/// its cells of `sweep.nc`), so 2.4 GB at the limit; checked before anything is allocated.
pub const MAX_REGION_SITES: usize = 4_000_000;

/// A sweep's state, after each batch.
#[derive(Debug, Clone, Copy)]
pub struct SweepProgress {
    /// Sites of the shard finished, the journal's included.
    pub done: usize,
    /// Sites of the shard.
    pub total: usize,
    /// Of those done, how many were skipped.
    pub skipped: usize,
    /// Sites read back from the journal.
    pub resumed: usize,
    /// Seconds since this run started.
    pub elapsed_s: f64,
}

impl SweepProgress {
    /// Sites per second of this run.
    pub fn rate(&self) -> f64 {
        (self.done - self.resumed) as f64 / self.elapsed_s.max(1e-9)
    }

    /// Seconds left at this run's rate, if it has one.
    pub fn eta_s(&self) -> Option<f64> {
        let rate = self.rate();
        (self.done > self.resumed && rate > 0.0).then(|| (self.total - self.done) as f64 / rate)
    }

    /// One line: sites done, the rate and the time left.
    pub fn line(&self) -> String {
        let eta = match self.eta_s() {
            Some(s) => format!(
                ", {} left",
                indicatif::HumanDuration(std::time::Duration::from_secs_f64(s))
            ),
            None => String::new(),
        };
        let resumed = match self.resumed {
            0 => String::new(),
            n => format!(" ({n} from the journal)"),
        };
        format!(
            "sweep: {} of {} sites{resumed}, {} skipped, {:.2} sites/s{eta}",
            self.done,
            self.total,
            self.skipped,
            self.rate()
        )
    }
}

/// The exact planner of the sweep `model` names, which must move in the band (dp or mpc): a
/// sweep's results are the gains of moving in each column's band over holding a depth, so the
/// relaxation, the soft DP and the fixed-depth evaluation are refused, before the first site
/// (`octcd sweep`, the Python package's `sweep_check`) and at each (docs/cli.md "sweep").
pub fn band_planner(model: &crate::session::Model) -> Result<crate::plan::PlannerKind, Error> {
    use crate::plan::PlannerKind;
    match model.scenario.planner.exact_kind() {
        Some(kind @ (PlannerKind::Dp | PlannerKind::Mpc { .. })) => Ok(kind),
        _ => Err(model.planner_source.error(
            "not a planner of a band; a sweep co-designs each column over its band, with dp or \
             mpc (hold is for one record: plan, optimize, certify, sensitivity)",
        )),
    }
}

/// The sites of `region` that `shard` holds, row-major: (site, (lat, lon)).
pub fn planned_sites(region: &Region, shard: Shard) -> Vec<(usize, (usize, usize))> {
    let lons = region.lons_deg.len();
    (0..region.columns())
        .filter(|&site| shard.holds(site))
        .map(|site| (site, (site / lons, site % lons)))
        .collect()
}

/// Sites run at once: enough per thread to keep every core busy between journal writes.
const SITES_PER_THREAD_PER_BATCH: usize = 4;

/// Runs the shard's sites that `journal` lacks, in batches on `pool`, appending each batch to
/// the journal; returns every site of the shard (the journal's and the new), in site order.
pub fn run(
    request: &SweepRequest,
    region: &Region,
    journal: &mut Journal,
    finished: journal::Finished,
    pool: &rayon::ThreadPool,
    progress: &mut dyn FnMut(&SweepProgress),
) -> Result<Vec<SiteRecord>, Error> {
    let started = Instant::now();
    let planned = planned_sites(region, request.shard);
    let mut done: std::collections::BTreeMap<usize, SiteRecord> = finished
        .into_iter()
        .filter(|(site, r)| {
            planned
                .binary_search_by_key(site, |p| p.0)
                .is_ok_and(|k| planned[k].1 == (r.lat_index, r.lon_index))
        })
        .collect();
    let resumed = done.len();
    let todo: Vec<(usize, (usize, usize))> =
        planned.iter().copied().filter(|(site, _)| !done.contains_key(site)).collect();
    let mut skipped = done.values().filter(|r| r.status.is_skipped()).count();
    let state = |done: usize, skipped: usize| SweepProgress {
        done,
        total: planned.len(),
        skipped,
        resumed,
        elapsed_s: started.elapsed().as_secs_f64(),
    };
    progress(&state(done.len(), skipped));
    let batch = SITES_PER_THREAD_PER_BATCH * pool.current_num_threads().max(1);
    for chunk in todo.chunks(batch) {
        let records: Vec<SiteRecord> = pool.install(|| {
            chunk
                .par_iter()
                .map(|&(site, at)| site::co_design(region, request, site, at))
                .collect::<Result<_, _>>()
        })?;
        journal.append(&records)?;
        skipped += records.iter().filter(|r| r.status.is_skipped()).count();
        done.extend(records.into_iter().map(|r| (r.site, r)));
        progress(&state(done.len(), skipped));
    }
    Ok(done.into_values().collect())
}

/// Sites by status word, for `sweep.json`.
pub fn counts(records: &[SiteRecord]) -> std::collections::BTreeMap<String, usize> {
    SiteStatus::ALL
        .iter()
        .map(|s| (s.word().to_string(), records.iter().filter(|r| r.status == *s).count()))
        .collect()
}

/// The best co-designed site: its place and P/m_t, W/kg.
pub fn best(records: &[SiteRecord]) -> Option<(String, f64)> {
    let r = summary::best_sites(records, 1).into_iter().next()?;
    Some((summary::place(r.lat_deg, r.lon_deg), r.power_to_weight_w_per_kg?))
}
