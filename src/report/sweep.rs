//! What `octcd sweep` and `octcd sweep merge` report: the set written and its description
//! (docs/cli.md "sweep").

/// What `octcd sweep` and `octcd sweep merge` did: the set written and its description.
#[derive(Debug, Clone)]
pub struct SweepReport {
    /// `--out` as the user wrote it.
    pub out: String,
    /// The set's description (`sweep.json`).
    pub info: crate::sweep::SweepInfo,
    /// The best site, if any was co-designed: its place and P/m_t, W/kg.
    pub best: Option<(String, f64)>,
    /// A note for the user when something of theirs was moved aside (`--force`).
    pub note: Option<String>,
}

impl SweepReport {
    /// The human summary: the counts, the best site and where the set is.
    pub fn human(&self) -> String {
        let info = &self.info;
        let counts: Vec<String> = crate::sweep::SiteStatus::ALL
            .iter()
            .map(|s| format!("{} {}", info.counts.get(s.word()).copied().unwrap_or(0), s.label()))
            .collect();
        let mut s = format!(
            "sweep: {} sites of {} × {} (shard {}): {}\n",
            info.sites,
            info.lats_deg.len(),
            info.lons_deg.len(),
            info.identity.shard,
            counts.join(", ")
        );
        if let Some((place, w_per_kg)) = &self.best {
            s += &format!("best site: {place}, P/m_t {w_per_kg:.4} W/kg\n");
        }
        s += &format!(
            "wrote {0}/sites.csv, {0}/sweep.nc, {0}/summary.md and the maps {0}/map_*.png",
            self.out
        );
        s
    }
}
