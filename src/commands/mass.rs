//! `octcd mass`: the mass breakdown of a design (docs/model.md §3), no data read.

use crate::error::Error;
use crate::model::{Design, MassBreakdown};
use crate::request::{MassRequest, ModelRequest};
use crate::session::Session;

/// `octcd mass`: the design (`--design`, else the scenario's) and its masses.
pub fn run(request: &MassRequest) -> Result<(Design, MassBreakdown), Error> {
    let model = Session::prepare(&ModelRequest {
        scenario: request.scenario.clone(),
        design: request.design,
        ..ModelRequest::default()
    })?;
    Ok((model.design, model.scenario.constants.mass(&model.design)))
}
