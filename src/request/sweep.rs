//! `octcd sweep`'s request: the co-design of every water column of a region (docs/cli.md
//! "sweep"), each site as `optimize` with one method, certified when asked.

use std::fmt;

use serde::{Deserialize, Serialize};

use super::{ModelRequest, ReadRequest, SearchRequest, check_tolerance, chosen};
use crate::codesign::certify::CertifySettings;
use crate::codesign::methods::Method;
use crate::error::Error;
use crate::limits;
use crate::param::Param;

/// Default tolerance of a sweep's certificates: 1%, coarser than `certify`'s 0.1%, since a
/// sweep certifies thousands of sites.
pub const SWEEP_CERTIFY_TOLERANCE: f64 = 0.01;
/// Default box limit of a sweep's certificates.
pub const SWEEP_CERTIFY_MAX_BOXES: usize = 20_000;

/// What `octcd sweep` runs at every site (and the Python package's `sweep_site`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SweepRequest {
    /// The region's file and how each column is read (`site` is each grid point's).
    #[serde(flatten)]
    pub read: ReadRequest,
    /// The scenario, the start and held values, the box and the exact planner.
    #[serde(flatten)]
    pub model: ModelRequest,
    /// The method's settings and the free variables.
    #[serde(flatten)]
    pub search: SearchRequest,
    /// `--method`: the outer method at every site (default L-BFGS on the soft DP).
    pub method: Method,
    /// `--certify`: also the branch and bound at every site.
    pub certify: bool,
    /// `--certify-tolerance`: each certificate's relative gap (default 1%).
    pub certify_tolerance: Option<f64>,
    /// `--certify-max-boxes`: each certificate's box limit (default 20 000; no time limit, so
    /// that the results do not depend on the machine's speed).
    pub certify_max_boxes: Option<usize>,
    /// `--shard I/N`: this run's share of the sites.
    pub shard: Shard,
}

impl Default for SweepRequest {
    fn default() -> Self {
        SweepRequest {
            read: ReadRequest::default(),
            model: ModelRequest::default(),
            search: SearchRequest::default(),
            method: Method::Lbfgs,
            certify: false,
            certify_tolerance: None,
            certify_max_boxes: None,
            shard: Shard::WHOLE,
        }
    }
}

impl SweepRequest {
    /// Checks every parameter that can be checked before the scenario and the region are
    /// read, in the order a user meets them: what would be ignored, then each value.
    pub fn validate(&self) -> Result<(), Error> {
        for (given, param) in [
            (self.certify_tolerance.is_some(), Param::CertifyTolerance),
            (self.certify_max_boxes.is_some(), Param::CertifyMaxBoxes),
        ] {
            if given && !self.certify {
                return Err(Error::input(param, "only --certify uses it"));
            }
        }
        let methods = [self.method];
        self.search.refuse_unused(&methods, &chosen(&methods, Param::Method, ""))?;
        if self.read.site.is_some() {
            return Err(Error::input(
                Param::Site,
                "sweep visits every water column of the region; leave --site out (plan --site \
                 reads one)",
            ));
        }
        limits::threads(self.search.threads).map_err(|m| Error::input(Param::Threads, m))?;
        if let Some(c) = self.certify_settings() {
            check_tolerance(Param::CertifyTolerance, c.tolerance)?;
            limits::within(c.max_boxes, 1, limits::MAX_CERTIFY_BOXES)
                .map_err(|m| Error::input(Param::CertifyMaxBoxes, m))?;
        }
        self.read.validate()?;
        self.model.validate()?;
        self.search.validate()
    }

    /// The certificate's settings at every site, with `--certify`: bounded by boxes, never by
    /// time.
    pub fn certify_settings(&self) -> Option<CertifySettings> {
        self.certify.then(|| CertifySettings {
            tolerance: self.certify_tolerance.unwrap_or(SWEEP_CERTIFY_TOLERANCE),
            max_boxes: self.certify_max_boxes.unwrap_or(SWEEP_CERTIFY_MAX_BOXES),
            time_limit_s: f64::INFINITY,
            ..CertifySettings::default()
        })
    }
}

/// Most shards a sweep is split into.
pub const MAX_SHARDS: usize = 1_000_000;

/// `--shard I/N`: the share `index` of `count`. `index` counts from 1, as a scheduler's array
/// does (`--array=1-N`); a site's index counts from 0, as the grid's (`site` of sites.csv,
/// beside `lat_index` and `lon_index`). Shard I takes the sites whose index is I − 1 modulo N
/// (1/N takes site 0), so that land and sea fall evenly on every shard.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// I, 1 to N.
    pub index: usize,
    /// N, 1 to [`MAX_SHARDS`].
    pub count: usize,
}

impl Shard {
    /// The whole sweep, `1/1`.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Reads `I/N` (`--shard`); the error says what is wrong.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let (i, n) = text
            .split_once('/')
            .ok_or_else(|| format!("`{}` is not I/N, e.g. 3/8", crate::input::echo(text)))?;
        let number = |s: &str, what: &str| {
            s.trim().parse::<usize>().map_err(|_| {
                format!(
                    "{what} `{}` of `{}` is not a whole number",
                    crate::input::echo(s),
                    crate::input::echo(text)
                )
            })
        };
        let (index, count) = (number(i, "I")?, number(n, "N")?);
        if count == 0 || count > MAX_SHARDS {
            return Err(format!("N = {count}: the shards number 1 to {MAX_SHARDS}"));
        }
        if index == 0 || index > count {
            return Err(format!(
                "I = {index}: the shards of {count} are 1/{count} to {count}/{count}"
            ));
        }
        Ok(Shard { index, count })
    }

    /// Whether site `site` (counting from 0) is this shard's.
    pub fn holds(self, site: usize) -> bool {
        site % self.count == self.index - 1
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}
