//! `octcd site`: a scenario sized to the data (docs/cli.md "site", docs/model.md §12): the
//! data read as every command reads them, no band required of any bin, sized by
//! [`crate::sizing`], and the scenario checked by the reader every planning command uses.

use crate::error::Error;
use crate::field::CurrentField;
use crate::model::Constants;
use crate::param::Param;
use crate::report::SiteReport;
use crate::request::SiteRequest;
use crate::scenario::Scenario;
use crate::session;
use crate::sizing::{self, SeabedSource, SiteData, SizingError};

/// `octcd site`: reads the data, sizes the seed turbine to them and returns the report with
/// the scenario's text, which the caller writes to `--out`.
pub fn run(request: &SiteRequest) -> Result<SiteReport, Error> {
    let (loaded, source) = session::read_currents(&request.read, None)?;
    let named = crate::input::path(&source);
    let seed = Constants::default();
    // v_r,FL: the statistic of the seed's own record (docs/model.md §12), computed, not copied.
    let reference =
        sizing::rated_speed_m_s(&CurrentField::embedded_default(), seed.nominal_depth_m)
            .ok_or_else(|| {
                Error::Failed("the embedded default record does not reach its nominal depth".into())
            })?;
    let data = SiteData {
        field: &loaded.field,
        seabed: request.seabed.map(|h| (h, SeabedSource::Flag)).or_else(|| {
            let file = loaded.provenance.seabed.as_ref()?;
            Some((file.depth_m, SeabedSource::File(file.source.clone())))
        }),
        band: request.band,
        reference_rated_speed_m_s: reference,
    };
    let sizing = sizing::size(&data, &seed).map_err(|e| match e {
        SizingError::SeabedAboveData { .. } => Error::input(Param::Seabed, e),
        SizingError::BandOutsideData { .. } | SizingError::BandOnOneLevel { .. } => {
            Error::input(Param::Band, e)
        }
        other => Error::data(&named, other),
    })?;
    let text = sizing::scenario_toml(&sizing, &source)
        .map_err(|e| Error::Failed(format!("cannot write the scenario as TOML: {e}")))?;
    // Read back as `--scenario` reads it: what is written is what every command will use.
    let shown = request.out.as_ref().map(|p| crate::input::path(&p.display().to_string()));
    let read_back = Scenario::from_toml(shown.as_deref().unwrap_or("the sized scenario"), &text)?;
    if read_back.constants != sizing.constants {
        return Err(Error::Failed("the sized scenario does not read back as sized".into()));
    }
    Ok(SiteReport::new(source, shown, &loaded.field, sizing, text))
}
