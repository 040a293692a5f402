//! `octcd currents`: the data read as every command reads them, and what was read (docs/cli.md
//! "currents").

use crate::currents::summary::CurrentsSummary;
use crate::error::Error;
use crate::field::{Band, CurrentField, Resample};
use crate::request::CurrentsRequest;
use crate::scenario::Scenario;
use crate::session;

/// `octcd currents`: reads the data without requiring the band of any bin, and reports what
/// was read, every bin with its reason if the planners could not use it, and whether they take
/// the data with the scenario's band (a record they refuse is shown, not refused); returns
/// the field, if the record makes one, with its steps labelled in RFC 3339 UTC (or hours), as
/// `--out` writes it.
pub fn run(request: &CurrentsRequest) -> Result<(CurrentsSummary, Option<CurrentField>), Error> {
    let scenario = match &request.scenario {
        Some(path) => Scenario::from_path(path)?,
        None => Scenario::default(),
    };
    let band = Band {
        min_depth_m: scenario.constants.min_depth_m,
        max_depth_m: scenario.constants.max_depth_m,
    };
    let raw = session::read_raw(&request.read)?;
    let how = request.read.resample();
    let survey = raw.survey(&how)?;
    // What the planners say of the same record, the band's bins required.
    let planners = match raw.regularize(&Resample { band: Some(band), ..how }) {
        Ok(_) => None,
        Err(e) => Some(e.to_string()),
    };
    let field = survey.field.as_ref().map(|f| {
        let mut field = f.clone();
        field.time_labels = survey.resampling.labels(&field);
        field
    });
    let summary = CurrentsSummary::new(raw.name.clone(), survey, raw.provenance, band, planners);
    Ok((summary, field))
}
