//! The requests of the searches around a design: `octcd optimize` (the outer methods on the
//! box) and `octcd sensitivity` (each variable swept around the design).

use serde::{Deserialize, Serialize};

use super::{ModelRequest, ReadRequest, SearchRequest, chosen};
use crate::codesign::methods::Method;
use crate::error::Error;
use crate::limits;
use crate::param::Param;

/// What `octcd optimize` searches.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct OptimizeRequest {
    /// The data and how they are read.
    #[serde(flatten)]
    pub read: ReadRequest,
    /// The scenario, the start and held values, the box and the exact planner.
    #[serde(flatten)]
    pub model: ModelRequest,
    /// The methods' settings.
    #[serde(flatten)]
    pub search: SearchRequest,
    /// `--method`: the methods, in order (default every one: `all`).
    #[serde(with = "super::serde_as::methods")]
    pub method: Vec<Method>,
}

impl Default for OptimizeRequest {
    fn default() -> Self {
        OptimizeRequest {
            read: ReadRequest::default(),
            model: ModelRequest::default(),
            search: SearchRequest::default(),
            method: Method::ALL.to_vec(),
        }
    }
}

impl OptimizeRequest {
    /// Checks every parameter that can be checked before the scenario and the data are read,
    /// a parameter no chosen method uses included.
    pub fn validate(&self) -> Result<(), Error> {
        if self.method.is_empty() {
            return Err(Error::input(Param::Method, "names no method"));
        }
        self.search.refuse_unused(&self.method, &chosen(&self.method, Param::Method, ""))?;
        self.read.validate()?;
        self.model.validate()?;
        self.search.validate()
    }
}

/// What `octcd sensitivity` sweeps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SensitivityRequest {
    /// The data and how they are read.
    #[serde(flatten)]
    pub read: ReadRequest,
    /// The scenario, the centre design and the exact planner.
    #[serde(flatten)]
    pub model: ModelRequest,
    /// `--span`: each sweep's half-width, a fraction of the centre's value.
    pub span: f64,
    /// `--points`: points per sweep.
    pub points: usize,
}

impl Default for SensitivityRequest {
    fn default() -> Self {
        SensitivityRequest {
            read: ReadRequest::default(),
            model: ModelRequest::default(),
            span: 0.1,
            points: 21,
        }
    }
}

impl SensitivityRequest {
    /// Checks every parameter that can be checked before the scenario and the data are read.
    pub fn validate(&self) -> Result<(), Error> {
        self.read.validate()?;
        self.model.validate()?;
        if !(self.span.is_finite() && self.span > 0.0 && self.span < 1.0) {
            return Err(Error::input(
                Param::Span,
                format_args!(
                    "{} must be between 0 and 1 (a fraction of base)",
                    crate::input::number(self.span)
                ),
            ));
        }
        limits::within(self.points, 2, limits::MAX_SENSITIVITY_POINTS)
            .map_err(|m| Error::input(Param::Points, m))?;
        Ok(())
    }
}
