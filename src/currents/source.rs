//! One path from a file to the planning field, whatever its format (docs/cli.md "Current
//! data"): [`load`] tells NetCDF from CSV by the file's first bytes, reads [`Profiles`] with the
//! reader of that format, and puts them on the planning step with [`regularize`]. Every command,
//! `octcd currents` among them, reads its data through it; the reading options, the
//! [`Provenance`] of a read and the [`RawRecord`] before the resampling are here too.

use std::path::Path;

use serde::Serialize;

use super::{CurrentsError, Location, MAX_INPUT_BYTES, netcdf, read_error};
use crate::field::{CurrentField, Profiles, Resample, Resampling, Survey, regularize, survey};
use crate::input;

/// A water column of a gridded file, `--site LAT,LON`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Site {
    /// Latitude, degrees north, −90 to 90.
    pub lat_deg: f64,
    /// Longitude, degrees east, −180 to 360.
    pub lon_deg: f64,
}

/// Which CSV column holds what, `--columns time=NAME,depth=NAME,speed=NAME` (or `u=`, `v=`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Columns {
    /// The time column's name [default: `time`].
    pub time: Option<String>,
    /// The depth column's name [default: `depth_m`].
    pub depth: Option<String>,
    /// The speed column's name [default: `speed_m_s`].
    pub speed: Option<String>,
    /// The eastward velocity column's name [default: `u_m_s`].
    pub u: Option<String>,
    /// The northward velocity column's name [default: `v_m_s`].
    pub v: Option<String>,
}

/// How the depths of a CSV count, `--depth-positive`: the one enum of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DepthPositive {
    /// Depth below the surface, positive down (the long CSV's `depth_m`).
    #[default]
    Down,
    /// Height, positive up: depths are negated.
    Up,
}

impl crate::names::Named for DepthPositive {
    const WHAT: &'static str = "depth directions";
    const ALL: &'static [DepthPositive] = &[DepthPositive::Down, DepthPositive::Up];

    fn name(self) -> &'static str {
        match self {
            DepthPositive::Down => "down",
            DepthPositive::Up => "up",
        }
    }

    fn help(self) -> &'static str {
        match self {
            DepthPositive::Down => "Depths below the surface, positive down",
            DepthPositive::Up => "Heights, positive up: negated",
        }
    }
}

crate::named_words!(DepthPositive);

/// The calendar `--calendar` gives a NetCDF time axis whose own calendar is missing or
/// `none` (GOCD's current meters): the one enum of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Calendar {
    /// CF's standard (mixed Julian/Gregorian) calendar: Gregorian dates from 1582-10-15.
    Standard,
    /// The Gregorian calendar extended before 1582-10-15.
    ProlepticGregorian,
}

impl crate::names::Named for Calendar {
    const WHAT: &'static str = "calendars";
    const ALL: &'static [Calendar] = &[Calendar::Standard, Calendar::ProlepticGregorian];

    fn name(self) -> &'static str {
        match self {
            Calendar::Standard => "standard",
            Calendar::ProlepticGregorian => "proleptic_gregorian",
        }
    }

    fn help(self) -> &'static str {
        match self {
            Calendar::Standard => "CF's standard calendar (Gregorian from 1582-10-15)",
            Calendar::ProlepticGregorian => "The Gregorian calendar, also before 1582-10-15",
        }
    }
}

crate::named_words!(Calendar);

/// The water density `--water-density` defaults to, kg/m³: the usual round value for sea water
/// near the surface (dolfyn's `find_surface_from_P` computes one from temperature and salinity,
/// 1027 at 10 °C and 35 psu; octcd takes one density, given; docs/cli.md "Current data").
pub const DEFAULT_WATER_DENSITY_KG_M3: f64 = 1025.0;

/// The water densities `--water-density` accepts, kg/m³: from fresh water's (998 at 20 °C,
/// less in warm lakes) to the densest brines met at sea.
pub const WATER_DENSITY_RANGE_KG_M3: std::ops::RangeInclusive<f64> = 950.0..=1250.0;

/// The reading flags: which column, which site, which step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReadOptions {
    /// `--site`: the water column of a gridded NetCDF file.
    pub site: Option<Site>,
    /// `--max-site-distance-km`: the farthest the grid point may be from `site`, km; the
    /// default rule of docs/cli.md ("The site's grid point") if `None`.
    pub max_site_distance_km: Option<f64>,
    /// `--qc`: which quality flags keep a value (NetCDF), `None` for the default.
    pub qc: Option<String>,
    /// `--columns` (CSV).
    pub columns: Option<Columns>,
    /// `--depth-positive` (CSV).
    pub depth_positive: DepthPositive,
    /// `--time-units` (CSV): what numeric times count; plain hours if `None`.
    pub time_units: Option<super::cf::NumericTimeUnits>,
    /// `--step-minutes`, `--max-gap` and the band.
    pub resample: Resample,
    /// `--calendar`: the calendar of a NetCDF time axis whose own is missing or `none`.
    pub calendar: Option<Calendar>,
    /// `--allow-moving`: a moving platform's record (a ship's transit) is read at its mean
    /// position instead of refused.
    pub allow_moving: bool,
    /// `--depth-from-pressure`: a dolfyn ADCP file's depth from its `pressure`.
    pub depth_from_pressure: bool,
    /// `--water-density`, kg/m³, for `--depth-from-pressure`
    /// ([`DEFAULT_WATER_DENSITY_KG_M3`] if `None`).
    pub water_density_kg_m3: Option<f64>,
}

/// A variable (or column) a reader used, and for what.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UsedVariable {
    /// What it gave: `time`, `depth`, `speed`, `u`, `v`, `flags of u`, ...
    pub role: String,
    /// Its name in the file.
    pub name: String,
    /// The attributes read, as `name = value` (echoed).
    pub attributes: Vec<String>,
}

/// The grid point a site was read at.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SitePick {
    /// The site asked for.
    pub requested: Site,
    /// The grid point used.
    pub grid: Site,
    /// Great-circle distance between them, km.
    pub distance_km: f64,
}

impl SitePick {
    /// "--site 26,-79.8: grid point 26.01, -79.8, 1.11 km away", as the planning commands say it
    /// (the site as written, the grid point's file values to 12 significant digits).
    pub fn line(&self) -> String {
        use crate::input::{number, rounded};
        format!(
            "--site {},{}: grid point {}, {}, {} km away",
            number(self.requested.lat_deg),
            number(self.requested.lon_deg),
            rounded(self.grid.lat_deg),
            rounded(self.grid.lon_deg),
            number((self.distance_km * 100.0).round() / 100.0)
        )
    }
}

/// What a reader found besides the values: the format, what it used and the conventions it
/// applied.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct Provenance {
    /// The format, e.g. `long CSV`, `NetCDF-4 (HDF5)`, `NetCDF-3 classic (CDF-1)`.
    pub format: String,
    /// The variables or columns used.
    pub variables: Vec<UsedVariable>,
    /// The conventions applied, one sentence each.
    pub conventions: Vec<String>,
    /// The grid point, for a gridded file; the mean position of a moving platform read with
    /// `--allow-moving`.
    pub site: Option<SitePick>,
    /// What the reader assumed on a flag's word (a calendar, the mean position of a moving
    /// platform, depths from pressure), one line each: the commands print them on stderr.
    pub notes: Vec<String>,
    /// The seabed the file gives, if any (docs/cli.md, "The seabed from the file").
    pub seabed: Option<Seabed>,
}

/// The seabed's depth a file gives: a `depth`, `bathymetry` or
/// `sea_floor_depth_below_sea_surface` variable, or an ADCP's water depth.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Seabed {
    /// Depth of the seabed below the surface, m.
    pub depth_m: f64,
    /// Where it came from, in words (`variable sea_floor_depth_below_sea_surface`).
    pub source: String,
}

/// A field read through [`load`], with what was done to it.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The planning field.
    pub field: CurrentField,
    /// What the reader found.
    pub provenance: Provenance,
    /// What resampling did.
    pub resampling: Resampling,
}

/// The first bytes of a NetCDF file: classic (`CDF` 1, 2, 5) or HDF5.
pub fn is_netcdf_magic(head: &[u8]) -> bool {
    head.starts_with(b"CDF\x01")
        || head.starts_with(b"CDF\x02")
        || head.starts_with(b"CDF\x05")
        || head.starts_with(b"\x89HDF\r\n\x1a\n")
}

/// A location naming only the file.
pub(super) fn in_file(name: &str) -> Location {
    Location { file: name.to_string(), line: None, column: None }
}

/// The path `--currents` names for stdin.
pub const STDIN_PATH: &str = "-";

/// The current data at a path as opened once (docs/cli.md, "Pipes, FIFOs and stdin").
pub(super) enum Opened {
    /// A regular file and its first 8 bytes (fewer if it is shorter): its reader reads or maps
    /// it by its path.
    File {
        /// The file, open.
        file: std::fs::File,
        /// Its first bytes.
        head: Vec<u8>,
    },
    /// A pipe, a FIFO, stdin or a device, read once to its end, at most [`MAX_INPUT_BYTES`].
    Bytes(Vec<u8>),
}

/// The path as messages name it: `stdin` for [`STDIN_PATH`], else escaped.
pub(super) fn shown_name(path: &Path) -> String {
    match path.as_os_str() == STDIN_PATH {
        true => "stdin".to_string(),
        false => input::escape(&path.display().to_string()),
    }
}

/// Opens `path` (named `name`) once: a regular file with its first bytes read, anything else
/// read to its end within [`MAX_INPUT_BYTES`]; [`STDIN_PATH`] reads stdin. A directory and an
/// empty input are refused as such.
pub(super) fn open_once(path: &Path, name: &str) -> Result<Opened, CurrentsError> {
    use std::io::Read;
    let unreadable = |e: std::io::Error| CurrentsError::Unreadable(in_file(name), e.to_string());
    let bytes = if path.as_os_str() == STDIN_PATH {
        input::read_at_most(std::io::stdin().lock(), MAX_INPUT_BYTES, 0)
            .map_err(|e| read_error(name, e))?
    } else {
        // A FIFO's open waits for its writer, as `cat` does.
        let mut file = std::fs::File::open(path).map_err(unreadable)?;
        let meta = file.metadata().map_err(unreadable)?;
        if meta.is_dir() {
            return Err(CurrentsError::Unreadable(
                in_file(name),
                "it is a directory, not a file of current data".into(),
            ));
        }
        if meta.is_file() {
            if meta.len() == 0 {
                return Err(CurrentsError::Empty(in_file(name)));
            }
            let mut head = Vec::with_capacity(8);
            (&mut file).take(8).read_to_end(&mut head).map_err(unreadable)?;
            return Ok(Opened::File { file, head });
        }
        input::read_at_most(file, MAX_INPUT_BYTES, 0).map_err(|e| read_error(name, e))?
    };
    if bytes.is_empty() {
        return Err(CurrentsError::Empty(in_file(name)));
    }
    Ok(Opened::Bytes(bytes))
}

/// A regular file whose first bytes were read, read whole from its start (at most
/// [`MAX_INPUT_BYTES`], refused by its size first).
fn read_regular(file: &mut std::fs::File, name: &str) -> Result<Vec<u8>, CurrentsError> {
    use std::io::{Seek, SeekFrom};
    let unreadable = |e: std::io::Error| CurrentsError::Unreadable(in_file(name), e.to_string());
    let size = file.metadata().map_err(unreadable)?.len();
    if size > MAX_INPUT_BYTES {
        return Err(CurrentsError::TooLarge(in_file(name), MAX_INPUT_BYTES));
    }
    file.seek(SeekFrom::Start(0)).map_err(unreadable)?;
    input::read_at_most(file, MAX_INPUT_BYTES, size).map_err(|e| read_error(name, e))
}

/// A CSV text held in memory (read from a pipe) whose parse would not fit the process's
/// address-space limit: refused before parsing, as a regular file is ([`crate::limits`]).
fn fits_memory(name: &str, bytes: &[u8]) -> Result<(), CurrentsError> {
    let lines = memchr::memchr_iter(b'\n', bytes).count() as u64;
    crate::limits::fits_address_space(crate::limits::read_memory_bytes(
        bytes.len() as u64,
        lines + 1,
    ))
    .map_err(|m| {
        CurrentsError::Memory(format!(
            "{}: parsing its {} bytes of {lines} lines {m}",
            input::path(name),
            bytes.len()
        ))
    })
}

/// Input that is not NetCDF under a NetCDF file's name (`.nc`, `.nc4`, `.cdf`, `.netcdf`).
fn refuse_not_netcdf(path: &Path, name: &str) -> Result<(), CurrentsError> {
    let extension = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    if matches!(extension.as_deref(), Some("nc" | "nc4" | "cdf" | "netcdf")) {
        return Err(CurrentsError::Netcdf {
            file: name.to_string(),
            variable: None,
            reason: "is not NetCDF: it starts with neither `CDF` nor the HDF5 signature".into(),
        });
    }
    Ok(())
}

/// Reads the current data at `path` (NetCDF or CSV, by its first bytes) into the planning
/// field.
pub fn load(path: &Path, options: &ReadOptions) -> Result<Loaded, CurrentsError> {
    RawRecord::read(path, options)?.into_loaded(&options.resample)
}

/// Reads long CSV `bytes` named `name` into the planning field.
pub fn load_csv_bytes(
    name: &str,
    bytes: &[u8],
    options: &ReadOptions,
) -> Result<Loaded, CurrentsError> {
    RawRecord::from_csv_bytes(name, bytes, options)?.into_loaded(&options.resample)
}

/// Reads NetCDF `bytes` named `name` into the planning field (the path [`load`] takes for a
/// NetCDF file, from memory: for tests and the fuzz harness).
pub fn load_netcdf_bytes(
    name: &str,
    bytes: &[u8],
    options: &ReadOptions,
) -> Result<Loaded, CurrentsError> {
    RawRecord::from_netcdf_bytes(name, bytes, options)?.into_loaded(&options.resample)
}

/// A record as its reader found it, before the resampling onto the planning step ([`load`] is
/// [`RawRecord::read`] then [`RawRecord::regularize`]). The Python package holds one and
/// resamples it at each call with the band of that call's scenario, as the command line reads
/// a file with it.
#[derive(Debug, Clone, PartialEq)]
pub struct RawRecord {
    /// The source as messages name it (escaped).
    pub name: String,
    /// The profiles, gaps and all.
    pub profiles: Profiles,
    /// What the reader found.
    pub provenance: Provenance,
}

impl RawRecord {
    /// Reads the file at `path`, NetCDF or CSV by its first bytes (the reading half of
    /// [`load`]); `-` is stdin. The path is opened once (`open_once`): a regular file is
    /// read (or, NetCDF, mapped) by its reader, anything else (a pipe, a FIFO, stdin) is read
    /// to its end into memory first, so that no byte of it is lost to the sniffing.
    pub fn read(path: &Path, options: &ReadOptions) -> Result<RawRecord, CurrentsError> {
        let name = shown_name(path);
        let (profiles, provenance) = match open_once(path, &name)? {
            Opened::File { mut file, head } => {
                if is_netcdf_magic(&head) {
                    refuse_csv_flags(options)?;
                    netcdf::read(path, &name, options)?
                } else {
                    refuse_not_netcdf(path, &name)?;
                    refuse_netcdf_flags(options, &name)?;
                    let bytes = read_regular(&mut file, &name)?;
                    super::long_csv::read_profiles(&name, &bytes, options)?
                }
            }
            Opened::Bytes(bytes) => {
                if is_netcdf_magic(&bytes) {
                    refuse_csv_flags(options)?;
                    netcdf::read_vec(bytes, &name, options)?
                } else {
                    refuse_not_netcdf(path, &name)?;
                    refuse_netcdf_flags(options, &name)?;
                    fits_memory(&name, &bytes)?;
                    super::long_csv::read_profiles(&name, &bytes, options)?
                }
            }
        };
        Ok(RawRecord { name, profiles, provenance })
    }

    /// Reads long CSV `bytes` named `name`.
    pub fn from_csv_bytes(
        name: &str,
        bytes: &[u8],
        options: &ReadOptions,
    ) -> Result<RawRecord, CurrentsError> {
        refuse_netcdf_flags(options, name)?;
        let (profiles, provenance) = super::long_csv::read_profiles(name, bytes, options)?;
        Ok(RawRecord { name: name.to_string(), profiles, provenance })
    }

    /// Reads NetCDF `bytes` named `name` (an in-memory file: a test's, a fuzzer's).
    pub fn from_netcdf_bytes(
        name: &str,
        bytes: &[u8],
        options: &ReadOptions,
    ) -> Result<RawRecord, CurrentsError> {
        refuse_csv_flags(options)?;
        let (profiles, provenance) = netcdf::read_bytes(bytes, name, options)?;
        Ok(RawRecord { name: name.to_string(), profiles, provenance })
    }

    /// Reads the water column `options` names from a [`netcdf::Source`] named `name` by the
    /// NetCDF reader's rules, as from a file: the arrays a host hands over (the Python
    /// package's xarray objects, encoded as on disk) read as the file they came from.
    pub fn from_source(
        name: &str,
        source: &dyn netcdf::Source,
        options: &ReadOptions,
    ) -> Result<RawRecord, CurrentsError> {
        refuse_csv_flags(options)?;
        let (profiles, provenance) = netcdf::read_source(source, name, options)?;
        Ok(RawRecord { name: name.to_string(), profiles, provenance })
    }

    /// The record on the planning step `how` asks for, the band's bins required.
    pub fn regularize(&self, how: &Resample) -> Result<Loaded, CurrentsError> {
        self.clone().into_loaded(how)
    }

    /// The record on the planning step `how` asks for, as far as it goes: for a report
    /// (`octcd currents`), which shows a record whose bins are all unusable, or that keeps a
    /// single bin, rather than refuse it ([`crate::field::survey`]).
    pub fn survey(&self, how: &Resample) -> Result<Survey, CurrentsError> {
        survey(self.profiles.clone(), how)
            .map_err(|e| CurrentsError::Record(in_file(&self.name), Box::new(e)))
    }

    /// [`RawRecord::regularize`], consuming the record.
    fn into_loaded(self, how: &Resample) -> Result<Loaded, CurrentsError> {
        finish(&self.name, self.profiles, self.provenance, how)
    }
}

/// Regularizes what a reader found.
pub(super) fn finish(
    name: &str,
    profiles: Profiles,
    provenance: Provenance,
    how: &Resample,
) -> Result<Loaded, CurrentsError> {
    let (field, resampling) =
        regularize(profiles, how).map_err(|e| CurrentsError::Record(in_file(name), Box::new(e)))?;
    Ok(Loaded { field, provenance, resampling })
}

/// The flags a CSV reads and a NetCDF file does not: refused, not ignored.
pub(super) fn refuse_csv_flags(options: &ReadOptions) -> Result<(), CurrentsError> {
    let flag = if options.columns.is_some() {
        "--columns"
    } else if options.depth_positive != DepthPositive::Down {
        "--depth-positive"
    } else if options.time_units.is_some() {
        "--time-units"
    } else {
        return Ok(());
    };
    Err(CurrentsError::Flag(format!(
        "{flag}: applies to CSV data only; a NetCDF file names its variables, the direction \
         of its depth axis and its time units itself"
    )))
}

/// The flags only a NetCDF file reads.
fn refuse_netcdf_flags(options: &ReadOptions, name: &str) -> Result<(), CurrentsError> {
    let flag = if options.site.is_some() {
        "--site"
    } else if options.qc.is_some() {
        "--qc"
    } else if options.calendar.is_some() {
        "--calendar"
    } else if options.allow_moving {
        "--allow-moving"
    } else if options.depth_from_pressure {
        "--depth-from-pressure"
    } else {
        return Ok(());
    };
    Err(CurrentsError::Flag(format!(
        "{flag}: applies to NetCDF data only, and {} is read as CSV",
        input::path(name)
    )))
}
