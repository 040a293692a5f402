//! `octcd reproduce`'s request: the paper's whole study (docs/cli.md "reproduce").

use serde::{Deserialize, Serialize};

use super::{ModelRequest, ReadRequest, check_time_limit, check_tolerance};
use crate::error::Error;
use crate::limits;
use crate::names::Named;
use crate::param::Param;

/// The relative gap `reproduce` certifies Case III to (`certify`'s default is 1e-3).
pub const REPRODUCE_CERTIFY_TOLERANCE: f64 = 1e-4;

/// A part of the study that can be left out (`--skip`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StudyPart {
    /// L-BFGS + polish on the QP relaxation, in every method comparison (the slowest of the
    /// compared methods).
    Qp,
    /// The branch and bound of every certified case.
    Certificate,
}

impl Named for StudyPart {
    const WHAT: &'static str = "parts of the study";
    const ALL: &'static [StudyPart] = &[StudyPart::Qp, StudyPart::Certificate];

    fn name(self) -> &'static str {
        match self {
            StudyPart::Qp => "qp",
            StudyPart::Certificate => "certificate",
        }
    }

    fn help(self) -> &'static str {
        match self {
            StudyPart::Qp => "L-BFGS + polish on the QP relaxation, in every method comparison",
            StudyPart::Certificate => "The branch and bound of every certified case",
        }
    }
}

crate::named_words!(StudyPart);

/// What `octcd reproduce` runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ReproduceRequest {
    /// The data (default the embedded record) and how they are read.
    #[serde(flatten)]
    pub read: ReadRequest,
    /// The scenario, the exact planner and the smoothing (the study runs the paper's designs
    /// and box).
    #[serde(flatten)]
    pub model: ModelRequest,
    /// `--seed`: of every method.
    pub seed: u64,
    /// `--threads`: worker threads (default every core).
    pub threads: Option<usize>,
    /// `--skip`: parts of the study left out.
    pub skip: Vec<StudyPart>,
    /// `--certify-tolerance`: every certificate's tolerance, over the cases' own.
    pub certify_tolerance: Option<f64>,
    /// `--certify-time-limit-s`: every certificate's time limit, s, over the cases' own.
    pub certify_time_limit_s: Option<f64>,
}

impl Default for ReproduceRequest {
    fn default() -> Self {
        ReproduceRequest {
            read: ReadRequest::default(),
            model: ModelRequest::default(),
            seed: 1,
            threads: None,
            skip: Vec::new(),
            certify_tolerance: None,
            certify_time_limit_s: None,
        }
    }
}

impl ReproduceRequest {
    /// Whether `part` is left out.
    pub fn skips(&self, part: StudyPart) -> bool {
        self.skip.contains(&part)
    }

    /// Checks the certificate parameters against the documented limits (a certificate
    /// parameter with `--skip certificate` would be ignored, and is refused) and the others
    /// that can be checked before the scenario and the data are read.
    pub fn validate(&self) -> Result<(), Error> {
        if let Some(t) = self.certify_tolerance {
            check_tolerance(Param::CertifyTolerance, t)?;
        }
        if let Some(t) = self.certify_time_limit_s {
            check_time_limit(Param::CertifyTimeLimitS, t)?;
        }
        if self.skips(StudyPart::Certificate) {
            for (given, param) in [
                (self.certify_tolerance.is_some(), Param::CertifyTolerance),
                (self.certify_time_limit_s.is_some(), Param::CertifyTimeLimitS),
            ] {
                if given {
                    return Err(Error::input(param, "--skip certificate runs no certificate"));
                }
            }
        }
        limits::threads(self.threads).map_err(|m| Error::input(Param::Threads, m))?;
        self.read.validate()?;
        self.model.validate()
    }
}
