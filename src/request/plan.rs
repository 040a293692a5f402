//! `octcd plan`'s request: one design, one dataset, one planner (docs/cli.md "plan").

use serde::{Deserialize, Serialize};

use super::{ModelRequest, ReadRequest};
use crate::error::Error;

/// What `octcd plan` (and the Python package's `plan`, `soft` and `Planner`) plans.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PlanRequest {
    /// The data and how they are read.
    #[serde(flatten)]
    pub read: ReadRequest,
    /// The scenario, the design, the planner and the smoothing.
    #[serde(flatten)]
    pub model: ModelRequest,
}

impl PlanRequest {
    /// Checks every parameter that can be checked before the scenario and the data are read.
    pub fn validate(&self) -> Result<(), Error> {
        self.read.validate()?;
        self.model.validate()
    }
}
