//! `octcd certify`'s request: branch and bound over the design box (docs/cli.md "certify").

use serde::{Deserialize, Serialize};

use super::{ModelRequest, ReadRequest, SearchRequest, check_time_limit, check_tolerance, chosen};
use crate::codesign::certify::CertifySettings;
use crate::codesign::methods::Method;
use crate::error::Error;
use crate::limits;
use crate::param::Param;

/// The default relative tolerance of `certify`: "no design does more than 0.1% better".
pub const DEFAULT_CERTIFY_TOLERANCE: f64 = 1e-3;

/// What `octcd certify` searches.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CertifyRequest {
    /// The data and how they are read.
    #[serde(flatten)]
    pub read: ReadRequest,
    /// The scenario, the held values, the box and the exact planner.
    #[serde(flatten)]
    pub model: ModelRequest,
    /// The seeding methods' settings (and the free variables).
    #[serde(flatten)]
    pub search: SearchRequest,
    /// `--tolerance`: the certified relative gap.
    pub tolerance: f64,
    /// `--max-boxes`: the most boxes bounded.
    pub max_boxes: usize,
    /// `--time-limit-s`: the wall-time limit, s, from the command's start.
    pub time_limit_s: f64,
    /// `--seed-from`: methods whose best designs seed the incumbent.
    #[serde(with = "super::serde_as::methods")]
    pub seed_from: Vec<Method>,
}

impl Default for CertifyRequest {
    fn default() -> Self {
        let settings = CertifySettings::default();
        CertifyRequest {
            read: ReadRequest::default(),
            model: ModelRequest::default(),
            search: SearchRequest::default(),
            tolerance: DEFAULT_CERTIFY_TOLERANCE,
            max_boxes: settings.max_boxes,
            time_limit_s: settings.time_limit_s,
            seed_from: Vec::new(),
        }
    }
}

impl CertifyRequest {
    /// Checks every parameter that can be checked before the scenario and the data are read,
    /// a seeding parameter no seeding method uses included.
    pub fn validate(&self) -> Result<(), Error> {
        let how = chosen(&self.seed_from, Param::SeedFrom, "certify without --seed-from");
        self.search.refuse_unused(&self.seed_from, &how)?;
        self.read.validate()?;
        self.model.validate()?;
        self.search.validate()?;
        limits::within(self.max_boxes, 1, limits::MAX_CERTIFY_BOXES)
            .map_err(|m| Error::input(Param::MaxBoxes, m))?;
        check_time_limit(Param::TimeLimitS, self.time_limit_s)?;
        check_tolerance(Param::Tolerance, self.tolerance)
    }

    /// The branch and bound's settings.
    pub fn settings(&self) -> CertifySettings {
        CertifySettings {
            tolerance: self.tolerance,
            max_boxes: self.max_boxes,
            time_limit_s: self.time_limit_s,
            ..CertifySettings::default()
        }
    }
}
