//! `octcd synth`'s request: a synthetic Florida Current record, or a region around the site
//! (docs/cli.md "synth").

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::param::Param;
use crate::synth::{GridSize, SiteProfile, SynthSettings};

/// What `octcd synth` generates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SynthRequest {
    /// `--days`: the record's length.
    pub days: f64,
    /// `--step-minutes`: its time step.
    pub step_minutes: f64,
    /// `--seed`: the same seed gives the same file.
    pub seed: u64,
    /// `--profile`: the synthetic site.
    pub profile: SiteProfile,
    /// `--region`: a (time, depth, lat, lon) region around the site instead of its column.
    pub region: bool,
    /// `--grid ROWSxCOLS`: the region's size (default 11x11; only with `region`).
    #[serde(with = "grid")]
    pub grid: Option<GridSize>,
}

impl Default for SynthRequest {
    fn default() -> Self {
        let s = SynthSettings::default();
        SynthRequest {
            days: s.days,
            step_minutes: s.step_minutes,
            seed: s.seed,
            profile: s.profile,
            region: false,
            grid: None,
        }
    }
}

impl SynthRequest {
    /// Refuses a region's size without a region (the generator checks the values).
    pub fn validate(&self) -> Result<(), Error> {
        match (self.region, self.grid) {
            (false, Some(_)) => Err(Error::input(Param::Grid, "only --region uses it")),
            _ => Ok(()),
        }
    }

    /// The generator's settings.
    pub fn settings(&self) -> SynthSettings {
        SynthSettings {
            days: self.days,
            step_minutes: self.step_minutes,
            seed: self.seed,
            profile: self.profile,
            ..SynthSettings::default()
        }
    }

    /// The region's size, with `region`.
    pub fn region_grid(&self) -> Option<GridSize> {
        self.region.then(|| self.grid.unwrap_or(crate::synth::DEFAULT_GRID))
    }
}

/// An `Option<GridSize>` as `"ROWSxCOLS"`.
mod grid {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use crate::synth::GridSize;

    pub fn serialize<S: Serializer>(grid: &Option<GridSize>, s: S) -> Result<S::Ok, S::Error> {
        grid.map(|g| g.to_string()).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<GridSize>, D::Error> {
        let Some(text) = Option::<String>::deserialize(d)? else { return Ok(None) };
        text.parse().map(Some).map_err(serde::de::Error::custom)
    }
}
