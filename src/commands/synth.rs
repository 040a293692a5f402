//! `octcd synth`: a synthetic Florida Current record (docs/model.md §10) as long CSV or CF-1.8
//! NetCDF, or a region around the site (docs/cli.md "synth").

use std::path::Path;

use crate::currents::NetcdfAbout;
use crate::error::Error;
use crate::field::CurrentField;
use crate::output::OutputFile;
use crate::param::Param;
use crate::request::SynthRequest;
use crate::synth::{self, SynthSettings};

/// How `octcd synth` writes its record, chosen by the name of `--out`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SynthFormat {
    /// Long CSV, speeds to 0.1 mm/s, streamed ([`CurrentField::write_synthetic_csv`]).
    Csv,
    /// CF-1.8 NetCDF, speeds exact, encoded whole first ([`CurrentField::write_netcdf`]).
    Netcdf,
}

impl SynthFormat {
    /// NetCDF if `path` ends in `.nc` (any case), else long CSV: a device such as `/dev/null`
    /// gets CSV.
    pub fn for_path(path: &Path) -> SynthFormat {
        match path.extension().is_some_and(|e| e.eq_ignore_ascii_case("nc")) {
            true => SynthFormat::Netcdf,
            false => SynthFormat::Csv,
        }
    }
}

/// Checks that `out` can take what `request` asks for (a region is NetCDF only), before the
/// output is prepared.
pub fn check(request: &SynthRequest, out: &Path) -> Result<(), Error> {
    request.validate()?;
    if request.region && SynthFormat::for_path(out) != SynthFormat::Netcdf {
        return Err(Error::input(
            Param::Out,
            format_args!(
                "--region writes NetCDF only, and `{}` does not end in .nc",
                crate::input::echo(&out.to_string_lossy())
            ),
        ));
    }
    Ok(())
}

/// `octcd synth` into `out` (prepared at `path`): the record, or with `--region` the region.
/// `history` is the command line, for the NetCDF file's `history`.
pub fn run(
    request: &SynthRequest,
    path: &Path,
    out: OutputFile,
    history: &str,
) -> Result<(), Error> {
    check(request, path)?;
    let settings = request.settings();
    match request.region_grid() {
        None => record(&settings, SynthFormat::for_path(path), history, out).map(|_| ()),
        Some(grid) => region(&settings, grid, history, out),
    }
}

/// The `source` attribute of a synthetic file: the generator and its settings, then `more`.
fn source(settings: &SynthSettings, more: &str) -> String {
    format!(
        "synthetic Florida Current, octcd {} synth: seed {}, {} days of {}-minute steps, \
         profile {}{more}",
        env!("CARGO_PKG_VERSION"),
        settings.seed,
        crate::input::number(settings.days),
        crate::input::number(settings.step_minutes),
        settings.profile.name()
    )
}

/// A synthetic region around the site written to `out` as CF-1.8 NetCDF.
fn region(
    settings: &SynthSettings,
    grid: synth::GridSize,
    history: &str,
    mut out: OutputFile,
) -> Result<(), Error> {
    let input = |e: synth::SynthError| Error::usage(e.to_string());
    let (_, cells) = synth::region_cells(settings, grid).map_err(input)?;
    // The packed speeds, the encoder's copies and the encoded file: about 10 bytes a cell
    // (measured, docs/cli.md `synth --region`).
    crate::limits::fits_address_space(cells.saturating_mul(2 * 5))
        .map_err(|m| Error::Limit(format!("--grid {grid}: the region {m}")))?;
    let region = synth::generate_region(settings, grid).map_err(input)?;
    let spacing = crate::input::number(synth::GRID_SPACING_DEG);
    let about = NetcdfAbout {
        source: source(
            settings,
            &format!(", region of {grid} nodes {spacing}° apart centred on the site"),
        ),
        site: None,
        history: history.to_string(),
    };
    out.write_with(|w| region.write_netcdf(w, &about))?;
    out.commit()
}

/// A synthetic record written to `out` as `format`. A NetCDF file names the generator and its
/// settings in `source`, `history` (the command line) in `history`, and the site of
/// docs/model.md §10 in `lat` and `lon`.
pub fn record(
    settings: &SynthSettings,
    format: SynthFormat,
    history: &str,
    mut out: OutputFile,
) -> Result<CurrentField, Error> {
    let field = synth::generate(settings).map_err(|e| Error::usage(e.to_string()))?;
    match format {
        SynthFormat::Csv => out.write_with(|mut w| field.write_synthetic_csv(&mut w))?,
        SynthFormat::Netcdf => {
            let about = NetcdfAbout {
                source: source(settings, ""),
                site: Some((settings.profile.parameters().latitude_deg, synth::LONGITUDE_DEG)),
                history: history.to_string(),
            };
            out.write_with(|w| field.write_netcdf(w, &about))?
        }
    }
    out.commit()?;
    Ok(field)
}
