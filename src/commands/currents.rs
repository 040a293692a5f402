//! `octcd currents`: the data read as every command reads them, and what was read (docs/cli.md
//! "currents").

use crate::currents::summary::CurrentsSummary;
use crate::error::Error;
use crate::field::Band;
use crate::field::CurrentField;
use crate::request::CurrentsRequest;
use crate::scenario::Scenario;
use crate::session;

/// `octcd currents`: reads the data without requiring the band of any bin, and reports what
/// was read (the scenario's band checked for cover); returns the field with its steps labelled
/// in RFC 3339 UTC (or hours), as `--out` writes it.
pub fn run(request: &CurrentsRequest) -> Result<(CurrentsSummary, CurrentField), Error> {
    let scenario = match &request.scenario {
        Some(path) => Scenario::from_path(path)?,
        None => Scenario::default(),
    };
    let band = Band {
        min_depth_m: scenario.constants.min_depth_m,
        max_depth_m: scenario.constants.max_depth_m,
    };
    let (loaded, source) = session::read_currents(&request.read, None)?;
    let mut field = loaded.field.clone();
    field.time_labels = loaded.resampling.labels(&field);
    Ok((CurrentsSummary::new(source, loaded, band), field))
}
