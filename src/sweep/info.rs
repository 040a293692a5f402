//! A sweep's description of its output set, `sweep.json` (docs/cli.md "sweep"): which sweep,
//! which grid, which shards, what became of the sites.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::identity::{Shard, SweepIdentity};

/// The set's own description, `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepInfo {
    /// The sweep (a merged set's shard is `1/1`).
    pub identity: SweepIdentity,
    /// The free variables, as `--vars` writes them.
    pub vars: String,
    /// The region's latitudes, degrees north, in the file's order.
    pub lats_deg: Vec<f64>,
    /// Its longitudes, degrees east.
    pub lons_deg: Vec<f64>,
    /// The shards whose sites the set holds (the merged ones, for a merge).
    pub shards: Vec<Shard>,
    /// Sites in the set.
    pub sites: usize,
    /// Sites by status word (`computed`, `land`, ...).
    pub counts: BTreeMap<String, usize>,
    /// Wall time of the run (or the shards' sum, for a merge), s.
    pub wall_s: f64,
    /// Worker threads of the run (0 for a merge).
    pub threads: usize,
    /// Sites read back from a journal rather than run.
    pub resumed_sites: usize,
}
