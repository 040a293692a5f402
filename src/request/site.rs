//! `octcd site`'s request: the data a scenario is sized to, and what overrides the sizing
//! (docs/cli.md "site", docs/model.md §12).

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::{ModelRequest, ReadRequest};
use crate::error::Error;

/// What `octcd site` sizes the turbine to.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SiteRequest {
    /// The data and how they are read.
    #[serde(flatten)]
    pub read: ReadRequest,
    /// `--band MIN:MAX`: the operating band, m, instead of the one the data's levels and the
    /// rotor's fit give.
    #[serde(with = "super::serde_as::band")]
    pub band: Option<(f64, f64)>,
    /// `--seabed M`: the seabed's depth H, m, instead of the file's (or the deepest valid
    /// level).
    pub seabed: Option<f64>,
    /// `--out SCENARIO.toml`: where the sized scenario is written (the report names it).
    pub out: Option<PathBuf>,
}

impl SiteRequest {
    /// Checks the reading parameters, the band and the seabed, by the rules the planning
    /// commands apply to the same flags ([`ModelRequest::validate`]).
    pub fn validate(&self) -> Result<(), Error> {
        self.read.validate()?;
        ModelRequest { band: self.band, seabed: self.seabed, ..ModelRequest::default() }.validate()
    }
}
