//! The requests of the commands that plan nothing: `octcd currents` (read the data and say
//! what was read) and `octcd mass` (a design's masses).

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::ReadRequest;
use crate::error::Error;
use crate::model::DesignInput;

/// What `octcd currents` reads (and the Python package's fields).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CurrentsRequest {
    /// The data and how they are read.
    #[serde(flatten)]
    pub read: ReadRequest,
    /// `--scenario`: its band is checked for cover.
    pub scenario: Option<PathBuf>,
}

impl CurrentsRequest {
    /// Checks the reading parameters.
    pub fn validate(&self) -> Result<(), Error> {
        self.read.validate()
    }
}

/// What `octcd mass` weighs.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MassRequest {
    /// `--scenario`: its constants and design.
    pub scenario: Option<PathBuf>,
    /// `--design` (default the scenario's).
    #[serde(with = "super::serde_as::design")]
    pub design: Option<DesignInput>,
}
