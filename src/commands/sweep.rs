//! `octcd sweep` and `octcd sweep merge`: the co-design of every water column of a region
//! into one output set, resumable and in shards (docs/cli.md "sweep"; the work per site is
//! [`crate::sweep`]'s).

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::error::Error;
use crate::output::{OutputSet, SetRequest};
use crate::param::Param;
use crate::progress::Progress;
use crate::report::SweepReport;
use crate::request::SweepRequest;
use crate::session::{self, Session};
use crate::sweep::{self, DataIdentity, Journal, Shard, SweepIdentity};

/// Checks a sweep's request before its region is opened, so that an error names the bad
/// parameter whatever else is missing: the request's own rules, the scenario and the
/// overrides (as each site would see them), then the region's file.
pub fn check(request: &SweepRequest) -> Result<(), Error> {
    request.validate()?;
    // The scenario is read more than once (here, for the identity, for the maps' band): a
    // FIFO's second open would wait for a writer for ever. Told by its metadata, before any
    // open (docs/cli.md, "Pipes, FIFOs and stdin").
    let special = |path: &Path| crate::input::is_stream(path) == Some(true);
    if let Some(path) = request.model.scenario.as_deref().filter(|p| special(p)) {
        return Err(Error::value(
            Param::Scenario,
            crate::input::path(&path.display().to_string()),
            "is not a regular file (a pipe, a FIFO): a sweep reads its scenario again, for its \
             identity and on a rerun; copy it to a file",
        ));
    }
    let model = Session::prepare(&request.model)?;
    // A scenario naming a planner that does not move in the band is refused before the first
    // site, not at each.
    sweep::band_planner(&model)?;
    if request.read.currents.is_none() {
        return Err(Error::input(
            Param::Currents,
            "sweep needs a gridded NetCDF region (time, depth, lat, lon); octcd synth --region \
             writes one",
        ));
    }
    Ok(())
}

/// `octcd sweep`: every water column of the region co-designed into the output set at `out`
/// (prepared by `set_request`), resuming from the journal beside it, or from a finished set of
/// the same sweep already there.
pub fn run(
    request: &SweepRequest,
    out: &Path,
    set_request: SetRequest,
    progress: &mut (dyn FnMut(Progress<'_>) + Send),
) -> Result<SweepReport, Error> {
    let started = Instant::now();
    check(request)?;
    let currents = request.read.currents.clone().unwrap_or_default();
    let source = sweep::source_of(request);
    let (pool, threads) = session::pool(request.search.threads)?;
    let region = crate::currents::region::Region::open(&currents)?;
    let (lats, lons) = (region.lats_deg.len(), region.lons_deg.len());
    if lats.saturating_mul(lons) > sweep::MAX_REGION_SITES {
        return Err(Error::data(
            crate::input::path(&source),
            format_args!(
                "{lats} × {lons} water columns, more than the limit of {} of one sweep; cut the \
                 region into parts, each its own sweep",
                sweep::MAX_REGION_SITES
            ),
        ));
    }
    let data = DataIdentity::of_file(&currents, &source, &region.velocity, (lats, lons))?;
    let identity = SweepIdentity {
        octcd_version: env!("CARGO_PKG_VERSION").to_string(),
        data,
        settings: sweep::identity_settings(request)?,
        shard: request.shard,
    };
    let flag = crate::input::path(&out.display().to_string());
    // A finished set of this sweep is resumed from; another sweep's is refused.
    let mut finished = sweep::Finished::new();
    if out.join(sweep::set::INFO).exists() {
        let (theirs, records) = sweep::read_set(out, &flag)?;
        let differences = identity.differences(&theirs.identity, true);
        if !differences.is_empty() {
            return Err(Error::value(
                Param::Out,
                &flag,
                format_args!(
                    "the output of another sweep ({}); choose another folder, or remove it",
                    differences.join("; ")
                ),
            ));
        }
        finished.extend(records.into_iter().map(|r| (r.site, r)));
    }
    // The machine's limit is checked before the journal is made: a sweep that cannot read
    // its first column leaves nothing behind (each site checks its read again).
    let column_bytes = (region.times as u64).saturating_mul(region.depths as u64) * 16;
    crate::limits::fits_address_space(column_bytes).map_err(|m| {
        Error::Limit(format!(
            "{}: a sweep reading columns of {} times × {} depths {m}",
            crate::input::path(&source),
            region.times,
            region.depths
        ))
    })?;
    let set = OutputSet::prepare(out, set_request)?;
    let (mut journal, journaled) = Journal::open(&sweep::journal_path(out), &identity)?;
    finished.extend(journaled);
    let resumed = finished.len();
    progress(Progress::Line(format!(
        "sweep: {} of {lats} × {lons} water columns (shard {}), {threads} threads; finished \
         sites go to {}{}",
        sweep::planned_sites(&region, request.shard).len(),
        request.shard,
        journal.shown(),
        match resumed {
            0 => String::new(),
            n => format!(", which holds {n} already"),
        }
    )));
    let records = sweep::run(request, &region, &mut journal, finished, &pool, &mut |p| {
        progress(Progress::Sweep(p))
    })?;
    let planned = records.iter().filter(|r| !r.status.is_skipped()).count();
    if planned == 0 && request.shard == Shard::WHOLE {
        let counts: Vec<String> = sweep::SiteStatus::ALL
            .iter()
            .filter(|s| s.is_skipped())
            .map(|s| format!("{} {}", records.iter().filter(|r| r.status == *s).count(), s.label()))
            .collect();
        let _ = journal.remove();
        let band = Session::prepare(&request.model)?.scenario.constants;
        return Err(Error::data(
            crate::input::path(&source),
            format_args!(
                "no water column is usable for the band {}–{} m ({}); the first says: {}",
                crate::input::number(band.min_depth_m),
                crate::input::number(band.max_depth_m),
                counts.join(", "),
                records.first().map_or("", |r| r.reason.as_str())
            ),
        ));
    }
    let info = sweep::SweepInfo {
        identity,
        vars: request.search.vars.label(),
        lats_deg: region.lats_deg.clone(),
        lons_deg: region.lons_deg.clone(),
        shards: vec![request.shard],
        sites: records.len(),
        counts: sweep::counts(&records),
        wall_s: started.elapsed().as_secs_f64(),
        threads,
        resumed_sites: resumed,
    };
    sweep::write_set(&set, &info, &records)?;
    let note = set.commit()?;
    journal.remove()?;
    Ok(SweepReport { out: flag, best: sweep::best(&records), info, note })
}

/// `octcd sweep merge`: the output sets of one sweep's shards joined into one set at `out`
/// (docs/cli.md "sweep"). Sets of other sweeps (data, settings or version), a set given twice
/// and missing shards are refused, naming the difference.
pub fn merge(dirs: &[PathBuf], out: &Path, set_request: SetRequest) -> Result<SweepReport, Error> {
    let out_flag = crate::input::path(&out.display().to_string());
    let canonical_out = std::fs::canonicalize(out).ok();
    let mut sets = Vec::new();
    let mut seen: Vec<(PathBuf, String)> = Vec::new();
    for dir in dirs {
        let shown = crate::input::path(&dir.display().to_string());
        if !dir.is_dir() {
            let what = if dir.exists() { "not a folder" } else { "no such folder" };
            return Err(Error::usage(format_args!(
                "sweep merge: {shown}: {what}; name the shards' output folders"
            )));
        }
        let canonical = std::fs::canonicalize(dir).map_err(|e| Error::io(&shown, e))?;
        if let Some((_, first)) = seen.iter().find(|(c, _)| *c == canonical) {
            return Err(Error::usage(format_args!(
                "sweep merge: {shown} and {first} are the same set; a set is merged once"
            )));
        }
        if canonical_out.as_ref() == Some(&canonical) {
            return Err(Error::value(
                Param::Out,
                &out_flag,
                "is one of the sets merged; write the merge to a new folder",
            ));
        }
        let (info, records) = sweep::read_set(dir, &shown)?;
        seen.push((canonical, shown.clone()));
        sets.push((shown, info, records));
    }
    let Some((first_name, first, _)) = sets.first() else {
        return Err(Error::usage("sweep merge: name the shards' folders to merge"));
    };
    let mut held: Vec<(Shard, &str)> = Vec::new();
    for (name, info, _) in &sets {
        let differences = first.identity.differences(&info.identity, false);
        if !differences.is_empty() {
            return Err(Error::data(
                name,
                format_args!(
                    "not a shard of the sweep of {first_name}: {}",
                    differences.join("; ")
                ),
            ));
        }
        for &shard in &info.shards {
            if let Some((_, other)) = held.iter().find(|(s, _)| *s == shard) {
                return Err(Error::data(
                    name,
                    format_args!("shard {shard} is also in {other}; a shard is merged once"),
                ));
            }
            held.push((shard, name));
        }
    }
    let count = first.identity.shard.count;
    let whole = held.iter().any(|(s, _)| *s == Shard::WHOLE);
    let missing: Vec<String> = (1..=count)
        .map(|index| Shard { index, count })
        .filter(|s| !whole && !held.iter().any(|(h, _)| h == s))
        .map(|s| s.to_string())
        .collect();
    if !missing.is_empty() {
        let shown: Vec<&str> = missing.iter().take(8).map(String::as_str).collect();
        return Err(Error::usage(format_args!(
            "sweep merge: {} of the {count} shards missing ({}{}); merge every shard's folder",
            missing.len(),
            shown.join(", "),
            if missing.len() > 8 { ", ..." } else { "" }
        )));
    }
    // The merged set's tables and maps need the address space every command needs: refused
    // before the set is begun, not an allocation's abort while its maps are drawn.
    crate::limits::fits_address_space(0)
        .map_err(|m| Error::Limit(format!("sweep merge: writing the merged set {m}")))?;
    let set = OutputSet::prepare(out, set_request)?;
    let mut records: Vec<sweep::SiteRecord> =
        sets.iter().flat_map(|(_, _, r)| r.iter().cloned()).collect();
    records.sort_by_key(|r| r.site);
    let mut identity = first.identity.clone();
    identity.shard = Shard::WHOLE;
    let info = sweep::SweepInfo {
        identity,
        vars: first.vars.clone(),
        lats_deg: first.lats_deg.clone(),
        lons_deg: first.lons_deg.clone(),
        shards: vec![Shard::WHOLE],
        sites: records.len(),
        counts: sweep::counts(&records),
        wall_s: sets.iter().map(|(_, i, _)| i.wall_s).sum(),
        threads: 0,
        resumed_sites: 0,
    };
    sweep::write_set(&set, &info, &records)?;
    let note = set.commit()?;
    Ok(SweepReport { out: out_flag, best: sweep::best(&records), info, note })
}
