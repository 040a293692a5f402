//! The report of `octcd currents` (docs/cli.md `currents`): what was read, how, and what the
//! planners get.

use std::fmt::Write as _;

use serde::Serialize;

use super::Provenance;
use crate::field::{Band, Resampling, Survey, time_label};
use crate::input::number;

/// Whether the planning band is covered by the field's bins.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BandCover {
    /// z_min, m.
    pub min_depth_m: f64,
    /// z_max, m.
    pub max_depth_m: f64,
    /// Whether the field's bins reach from z_min to z_max.
    pub covered: bool,
}

/// What `octcd currents` reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CurrentsSummary {
    /// The data, as reports name them.
    pub currents: String,
    /// Format, variables, conventions and site.
    #[serde(flatten)]
    pub provenance: Provenance,
    /// The first step, as the field labels it.
    pub start: String,
    /// The last step.
    pub end: String,
    /// What resampling did, with the bins as read.
    #[serde(flatten)]
    pub resampling: Resampling,
    /// The depths of the field's bins, m (none when the record makes no field).
    pub field_bins_m: Vec<f64>,
    /// Why the record makes no planning field even without a band (every bin unusable, a
    /// single bin), if it makes none.
    pub no_field: Option<String>,
    /// Why the planning commands refuse the data with the scenario's band, if they do.
    pub planners_refuse: Option<String>,
    /// The scenario's band and whether the field covers it.
    pub band: BandCover,
}

impl CurrentsSummary {
    /// The summary of `survey`, read from `currents` with `provenance`, against `band`; with
    /// `planners`, why the planning commands refuse the record with that band, if they do.
    pub fn new(
        currents: String,
        survey: Survey,
        provenance: Provenance,
        band: Band,
        planners: Option<String>,
    ) -> CurrentsSummary {
        let Survey { field, resampling, refusal } = survey;
        let bins = field.as_ref().map_or_else(Vec::new, |f| f.bin_depths_m.clone());
        let covered = bins.first().is_some_and(|&z| z <= band.min_depth_m)
            && bins.last().is_some_and(|&z| z >= band.max_depth_m);
        let step_h = resampling.planning_step_minutes / 60.0;
        let at = |k: usize| time_label(resampling.clock, resampling.start_h + k as f64 * step_h);
        CurrentsSummary {
            currents,
            provenance,
            start: at(0),
            end: at(resampling.steps.saturating_sub(1)),
            resampling,
            field_bins_m: bins,
            no_field: refusal.map(|e| e.to_string()),
            planners_refuse: planners,
            band: BandCover {
                min_depth_m: band.min_depth_m,
                max_depth_m: band.max_depth_m,
                covered,
            },
        }
    }

    /// The human summary, one fact a line, then the bins as a table.
    pub fn human(&self) -> String {
        let p = &self.provenance;
        let r = &self.resampling;
        let mut s = String::new();
        let _ = writeln!(s, "currents     {}", self.currents);
        let _ = writeln!(s, "format       {}", p.format);
        for v in &p.variables {
            let attrs = if v.attributes.is_empty() {
                String::new()
            } else {
                format!(" ({})", v.attributes.join(", "))
            };
            let _ = writeln!(s, "variable     {}: {}{attrs}", v.role, v.name);
        }
        for c in &p.conventions {
            let _ = writeln!(s, "convention   {c}");
        }
        for n in &p.notes {
            let _ = writeln!(s, "note         {n}");
        }
        if let Some(seabed) = &p.seabed {
            let _ = writeln!(s, "seabed       {} m ({})", number(seabed.depth_m), seabed.source);
        }
        if let Some(site) = &p.site {
            let _ = writeln!(
                s,
                "site         {}, {} -> grid point {}, {} ({} km away)",
                number(site.requested.lat_deg),
                number(site.requested.lon_deg),
                crate::input::rounded(site.grid.lat_deg),
                crate::input::rounded(site.grid.lon_deg),
                number((site.distance_km * 100.0).round() / 100.0)
            );
        }
        let _ = writeln!(s, "time         {} to {}", self.start, self.end);
        let _ = writeln!(
            s,
            "steps        {} of {} min (native step {} min, {} profiles{})",
            r.steps,
            number(r.planning_step_minutes),
            number((r.native_step_minutes * 1000.0).round() / 1000.0),
            r.profiles,
            if r.trimmed_profiles > 0 {
                format!(", {} empty ones trimmed", r.trimmed_profiles)
            } else {
                String::new()
            }
        );
        if r.as_read {
            let _ = writeln!(s, "resampling   none: uniform and complete, taken as read");
        } else {
            let done = r.note().unwrap_or_else(|| "none: on the record's own step".into());
            let _ = writeln!(s, "resampling   {done} (cells counted per bin)");
        }
        for d in &r.dropped_bins {
            let _ = writeln!(s, "dropped      bin {} m: {}", number(d.depth_m), d.reason);
        }
        let band = &self.band;
        let _ = writeln!(
            s,
            "band         {}–{} m (the scenario's z_min to z_max): {}",
            number(band.min_depth_m),
            number(band.max_depth_m),
            if band.covered { "covered" } else { "NOT covered" }
        );
        if let Some(why) = &self.no_field {
            let _ = writeln!(s, "field        none: {why}");
        }
        match &self.planners_refuse {
            Some(why) => {
                let _ = writeln!(s, "planners     refuse these data: {why}");
            }
            None => {
                let _ = writeln!(s, "planners     take these data");
            }
        }
        let _ = writeln!(s, "\n   depth_m  valid_%   mean_m_s   p95_m_s   max_m_s  kept");
        for b in &r.bins {
            let f = |x: f64| if x.is_nan() { "-".to_string() } else { format!("{x:.3}") };
            let _ = writeln!(
                s,
                "{:>10} {:>8.1} {:>10} {:>9} {:>9}  {}",
                number(b.depth_m),
                100.0 * b.valid_fraction,
                f(b.mean_m_s),
                f(b.p95_m_s),
                f(b.max_m_s),
                if b.kept { "yes" } else { "no" }
            );
        }
        s
    }
}
