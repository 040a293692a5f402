//! A sweep's results on its (lat, lon) grid as CF-1.8 NetCDF: classic format, written in pure
//! Rust by `netcdf-writer` as `netcdf_out/` writes a current field, so that xarray,
//! netCDF4-python and `ncdump` open it.
//!
//! The file holds dimensions `lat` and `lon`; the coordinate variables `lat(lat)` in
//! degrees_north (axis Y) and `lon(lon)` in degrees_east (axis X), in the order given (either
//! direction, strictly monotonic); each [`GridVariable`] as a double `(lat, lon)` with
//! `long_name`, `units` and `_FillValue` [`QUANTITY_FILL`], NaN written as the fill; and
//! `status(lat, lon)`, a byte whose `flag_values` 0, 1, ... are named by `flag_meanings`, so a
//! CF reader can tell land from a site too shallow or not run. Global attributes:
//! `Conventions = "CF-1.8"`, then [`SiteGrid::global`] in order.
//!
//! **Names.** Variable and attribute names follow the CF naming rule (a letter, then letters,
//! digits and underscores; at most [`MAX_NAME_BYTES`]); no two variables differ only in case,
//! and `lat`, `lon` and `status` are the writer's own. Status meanings are CF flag_meanings
//! words (letters, digits and `_ - . + @`), distinct.
//!
//! **Types.** `status` is the classic formats' signed byte (`ubyte` needs CDF-5, which older
//! readers refuse), so there are at most [`MAX_STATUS_MEANINGS`] codes; `flag_values` is
//! a byte list, the variable's type, as CF requires.
//!
//! **Format.** CDF-1 when the file fits in 2^31 - 1 bytes (a 1000 × 1000 grid of ten
//! quantities is 81 MB), else CDF-2, else CDF-5: the rule of `netcdf_out/`, whose encoder
//! this module shares. Everything is checked, then encoded in memory, before the first byte
//! reaches the sink.

use std::io;

use netcdf_writer::{NC_FILL_DOUBLE, NcAttrValue, NcFileBuilder, NcFormat};

use super::netcdf_out::{
    NetcdfError, classic_format, encode, encoding, lat_lon_axes, text_attributes,
};
use crate::input::{echo, number};

/// The `_FillValue` of every quantity, NetCDF's default fill of a double (`NC_FILL_DOUBLE`):
/// a NaN value is written as it, and CF readers read it back as missing.
pub const QUANTITY_FILL: f64 = NC_FILL_DOUBLE;

/// Most status meanings: codes 0 to 127, the non-negative values of a signed byte.
pub const MAX_STATUS_MEANINGS: usize = 128;

/// Longest variable or attribute name, bytes: NetCDF's `NC_MAX_NAME`.
pub const MAX_NAME_BYTES: usize = 256;

/// The variables the writer names itself.
const OWN_VARIABLES: [&str; 3] = ["lat", "lon", "status"];

/// The global attribute the writer sets itself.
const OWN_GLOBAL: &str = "Conventions";

/// Header bytes besides the free text and names: the fixed parts of each variable (its
/// dimension ids, type, size, offset and the attributes' headers) take under 256 bytes.
const HEADER_BYTES_PER_VARIABLE: u64 = 256;

/// Header bytes of the file's fixed part (magic, counts, the two dimensions), with room.
const HEADER_BYTES_FIXED: u64 = 4 * 1024;

/// One per-site quantity on the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridVariable<'a> {
    /// NetCDF name, e.g. `power_to_weight_w_per_kg`.
    pub name: &'a str,
    /// `long_name`, e.g. `P/m_t of the optimal design`.
    pub long_name: &'a str,
    /// UDUNITS `units`, e.g. `W kg-1`, `kW`, `m`, `m s-1`, `1` (dimensionless), `s`.
    pub units: &'a str,
    /// Row-major `[lat][lon]` values; NaN where there is none (written as the fill value).
    pub values: &'a [f64],
}

/// A sweep's results on its (lat, lon) grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SiteGrid<'a> {
    /// Latitudes, degrees north, as in the input file (ascending or descending).
    pub lats_deg: &'a [f64],
    /// Longitudes, degrees east.
    pub lons_deg: &'a [f64],
    /// The quantities, each written as a double variable (lat, lon).
    pub variables: &'a [GridVariable<'a>],
    /// Row-major `[lat][lon]` status code of each site: an index into `status_meanings`.
    pub status: &'a [u8],
    /// The meanings of status 0, 1, ...: CF flag_meanings words, e.g.
    /// `["computed", "land", "too_shallow", "too_many_gaps", "not_run"]`.
    pub status_meanings: &'a [&'a str],
    /// Global attributes besides Conventions (title, source, history, octcd_version, ...).
    pub global: &'a [(&'a str, String)],
}

/// A [`SiteGrid`] the file cannot describe. Carried inside the [`io::Error`] of kind
/// `InvalidInput` that [`SiteGrid::write_netcdf`] returns (`get_ref` and `downcast_ref`
/// recover it). Sites are named by row (latitude index) and column (longitude index), 0-based.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GridOutError {
    /// An axis without coordinates.
    #[error("the {axis} axis is empty: a grid needs at least one {axis}")]
    EmptyAxis {
        /// `latitude` or `longitude`.
        axis: &'static str,
    },
    /// A coordinate that is not finite, off the globe, or breaks the axis' monotony.
    #[error("{axis} {index} is {}: {problem}", number(*.value_deg))]
    Coordinate {
        /// `latitude` or `longitude`.
        axis: &'static str,
        /// Its index on the axis.
        index: usize,
        /// Its value, degrees.
        value_deg: f64,
        /// The rule it breaks.
        problem: &'static str,
    },
    /// Per-site values that are not one per site.
    #[error("{what} has {got} values, expected one per site: {lats} latitudes × {lons} longitudes")]
    Length {
        /// What was counted: `status` or the quantity's name (echoed).
        what: String,
        /// How many there are.
        got: usize,
        /// Latitudes of the grid.
        lats: usize,
        /// Longitudes of the grid.
        lons: usize,
    },
    /// A variable or global attribute name that NetCDF or CF do not accept.
    #[error("{kind} name `{name}` {problem}")]
    Name {
        /// `variable` or `global attribute`.
        kind: &'static str,
        /// The name (echoed).
        name: String,
        /// The rule it breaks.
        problem: &'static str,
    },
    /// A name already taken, by the writer or an earlier entry, up to case.
    #[error("{kind} name `{name}` is taken by `{taken_by}`: names must differ other than in case")]
    DuplicateName {
        /// `variable` or `global attribute`.
        kind: &'static str,
        /// The name (echoed).
        name: String,
        /// The name it collides with (echoed).
        taken_by: String,
    },
    /// No status meanings, or more than a byte's codes.
    #[error(
        "{count} status meanings: needs 1 to {MAX_STATUS_MEANINGS} (status is a byte of codes \
         0 to {})",
        MAX_STATUS_MEANINGS - 1
    )]
    MeaningCount {
        /// Meanings given.
        count: usize,
    },
    /// A status meaning that is not a CF flag_meanings word.
    #[error("status meaning {code}, `{meaning}`, is not a flag_meanings word: {problem}")]
    Meaning {
        /// The code it names.
        code: usize,
        /// The meaning (echoed).
        meaning: String,
        /// The rule it breaks.
        problem: &'static str,
    },
    /// Two codes with the same meaning.
    #[error("status meanings {first} and {code} are both `{meaning}`: each code needs its own")]
    RepeatedMeaning {
        /// The earlier code.
        first: usize,
        /// The later code.
        code: usize,
        /// The meaning (echoed).
        meaning: String,
    },
    /// A site whose status code has no meaning.
    #[error(
        "status {code} of the site at row {row}, column {column} ({} °N, {} °E) has no \
         meaning: there are {meanings} (codes 0 to {})",
        number(*.lat_deg),
        number(*.lon_deg),
        .meanings - 1
    )]
    Status {
        /// The code.
        code: u8,
        /// Latitude index of the site.
        row: usize,
        /// Longitude index of the site.
        column: usize,
        /// Latitude of the site, degrees north.
        lat_deg: f64,
        /// Longitude of the site, degrees east.
        lon_deg: f64,
        /// Meanings given.
        meanings: usize,
    },
    /// A value equal to the fill value, which a CF reader would read back as missing.
    #[error(
        "`{variable}` of the site at row {row}, column {column} ({} °N, {} °E) is {}, the \
         _FillValue: it would read back as missing (a missing value is NaN)",
        number(*.lat_deg),
        number(*.lon_deg),
        number(QUANTITY_FILL)
    )]
    FillValue {
        /// The quantity's name.
        variable: String,
        /// Latitude index of the site.
        row: usize,
        /// Longitude index of the site.
        column: usize,
        /// Latitude of the site, degrees north.
        lat_deg: f64,
        /// Longitude of the site, degrees east.
        lon_deg: f64,
    },
}

impl From<GridOutError> for io::Error {
    fn from(e: GridOutError) -> io::Error {
        io::Error::new(io::ErrorKind::InvalidInput, e)
    }
}

impl SiteGrid<'_> {
    /// Checks lengths and names, then writes the file (module documentation).
    ///
    /// Checked before anything is encoded, in this order: both axes non-empty, finite, on the
    /// globe (latitudes within -90 to 90, longitudes within -180 to 360) and strictly
    /// monotonic; `status` and every quantity's values one per site (row-major, latitudes
    /// outer); names valid and distinct up to case; 1 to [`MAX_STATUS_MEANINGS`] meanings,
    /// each a distinct flag_meanings word; every status below the number of meanings; no
    /// value equal to [`QUANTITY_FILL`] (a missing value is NaN).
    ///
    /// Errors: one of kind `InvalidInput` carrying a [`GridOutError`]; the sink's own
    /// [`io::Error`], passed on unchanged; or, should the encoder refuse a checked grid, one
    /// of kind `Other` carrying a [`NetcdfError::Encode`].
    pub fn write_netcdf(&self, out: &mut dyn io::Write) -> io::Result<()> {
        self.check()?;
        let builder = self.builder()?;
        encode(&builder, self.format(), out)
    }

    /// Number of sites; None when the product overflows, so that no slice can match it.
    fn sites(&self) -> Option<usize> {
        self.lats_deg.len().checked_mul(self.lons_deg.len())
    }

    /// The checks of [`SiteGrid::write_netcdf`].
    fn check(&self) -> Result<(), GridOutError> {
        check_axis("latitude", self.lats_deg, 90.0, -90.0)?;
        check_axis("longitude", self.lons_deg, 360.0, -180.0)?;
        let (lats, lons) = (self.lats_deg.len(), self.lons_deg.len());
        let per_site = |what: &str, got: usize| match Some(got) == self.sites() {
            true => Ok(()),
            false => Err(GridOutError::Length { what: echo(what), got, lats, lons }),
        };
        per_site("status", self.status.len())?;
        for variable in self.variables {
            per_site(variable.name, variable.values.len())?;
        }

        let mut taken: Vec<&str> = OWN_VARIABLES.to_vec();
        for variable in self.variables {
            check_name("variable", variable.name, &mut taken)?;
        }
        let mut taken = vec![OWN_GLOBAL];
        for (name, _) in self.global {
            check_name("global attribute", name, &mut taken)?;
        }

        self.check_meanings()?;
        let meanings = self.status_meanings.len();
        if let Some(site) = self.status.iter().position(|&code| usize::from(code) >= meanings) {
            let (row, column, lat_deg, lon_deg) = self.site(site);
            let code = self.status[site];
            return Err(GridOutError::Status { code, row, column, lat_deg, lon_deg, meanings });
        }
        for variable in self.variables {
            if let Some(site) = variable.values.iter().position(|&v| v == QUANTITY_FILL) {
                let (row, column, lat_deg, lon_deg) = self.site(site);
                let variable = variable.name.to_string();
                return Err(GridOutError::FillValue { variable, row, column, lat_deg, lon_deg });
            }
        }
        Ok(())
    }

    /// Checks the status meanings: their count, each a flag_meanings word, none repeated.
    fn check_meanings(&self) -> Result<(), GridOutError> {
        let count = self.status_meanings.len();
        if !(1..=MAX_STATUS_MEANINGS).contains(&count) {
            return Err(GridOutError::MeaningCount { count });
        }
        for (code, meaning) in self.status_meanings.iter().enumerate() {
            let problem = if meaning.is_empty() {
                "it is empty"
            } else if !meaning.chars().all(|c| c.is_ascii_alphanumeric() || "_-.+@".contains(c)) {
                "it may hold only letters, digits and `_ - . + @` (no blanks: they separate \
                 the words)"
            } else if let Some(first) =
                self.status_meanings[..code].iter().position(|m| m == meaning)
            {
                let meaning = echo(meaning);
                return Err(GridOutError::RepeatedMeaning { first, code, meaning });
            } else {
                continue;
            };
            return Err(GridOutError::Meaning { code, meaning: echo(meaning), problem });
        }
        Ok(())
    }

    /// Row, column, latitude and longitude of site `index` (row-major) of a checked grid.
    fn site(&self, index: usize) -> (usize, usize, f64, f64) {
        let (row, column) = (index / self.lons_deg.len(), index % self.lons_deg.len());
        (row, column, self.lats_deg[row], self.lons_deg[column])
    }

    /// The file's definition and data, ready to encode (of a checked grid).
    fn builder(&self) -> Result<NcFileBuilder, NetcdfError> {
        let mut b = NcFileBuilder::new();
        let text = |s: &str| NcAttrValue::Chars(s.to_string());
        b.add_attribute(OWN_GLOBAL, text("CF-1.8")).map_err(encoding)?;
        for (name, value) in self.global {
            b.add_attribute(*name, text(value)).map_err(encoding)?;
        }
        let (lat_dim, lon_dim) = lat_lon_axes(&mut b, self.lats_deg, self.lons_deg)?;
        let dims = [lat_dim, lon_dim];
        for variable in self.variables {
            let var = b.add_variable::<f64>(variable.name, &dims).map_err(encoding)?;
            text_attributes(
                &mut b,
                var,
                &[("long_name", variable.long_name), ("units", variable.units)],
            )?;
            b.set_variable_fill_value(var, QUANTITY_FILL).map_err(encoding)?;
            let filled: Vec<f64> = variable
                .values
                .iter()
                .map(|&v| if v.is_nan() { QUANTITY_FILL } else { v })
                .collect();
            b.write_variable(var, &filled).map_err(encoding)?;
        }
        // Last, so that CDF-2 may hold it past 4 GiB (`classic_format`).
        let var = b.add_variable::<i8>("status", &dims).map_err(encoding)?;
        text_attributes(&mut b, var, &[("long_name", "status of the site in the sweep")])?;
        let codes: Vec<i8> = (0..=i8::MAX).take(self.status_meanings.len()).collect();
        b.add_variable_attribute(var, "flag_values", NcAttrValue::Bytes(codes))
            .map_err(encoding)?;
        text_attributes(&mut b, var, &[("flag_meanings", &self.status_meanings.join(" "))])?;
        // Checked: every code is below MAX_STATUS_MEANINGS = 128, so it is the same byte.
        let status: Vec<i8> = self.status.iter().map(|&code| code as i8).collect();
        b.write_variable(var, &status).map_err(encoding)?;
        Ok(b)
    }

    /// The classic format that holds the file (`classic_format`), from a bound on its header.
    fn format(&self) -> NcFormat {
        let sites = self.sites().unwrap_or(usize::MAX) as u64;
        let (lats, lons) = (self.lats_deg.len() as u64, self.lons_deg.len() as u64);
        let doubles = |n: u64| n.saturating_mul(8);
        let mut leading = vec![doubles(lats), doubles(lons)];
        leading.extend(self.variables.iter().map(|_| doubles(sites)));
        let bytes = |s: &str| s.len() as u64;
        let text = self
            .variables
            .iter()
            .map(|v| bytes(v.name) + bytes(v.long_name) + bytes(v.units))
            .chain(self.global.iter().map(|(name, value)| bytes(name) + bytes(value)))
            .chain(self.status_meanings.iter().map(|m| bytes(m) + 1))
            .fold(0, u64::saturating_add);
        let variables = self.variables.len() as u64 + OWN_VARIABLES.len() as u64;
        let header = HEADER_BYTES_PER_VARIABLE
            .saturating_mul(variables)
            .saturating_add(text)
            .saturating_add(HEADER_BYTES_FIXED);
        classic_format(&[lats, lons], &leading, sites, header)
    }
}

/// Checks a coordinate axis: not empty, finite, within `low..=high` and strictly monotonic in
/// the direction of its first two values.
fn check_axis(
    axis: &'static str,
    values_deg: &[f64],
    high: f64,
    low: f64,
) -> Result<(), GridOutError> {
    if values_deg.is_empty() {
        return Err(GridOutError::EmptyAxis { axis });
    }
    let ascending = values_deg.len() < 2 || values_deg[0] < values_deg[1];
    let monotonic = |before: f64, now: f64| match ascending {
        true => before < now,
        false => before > now,
    };
    for (index, &value_deg) in values_deg.iter().enumerate() {
        let problem = if !value_deg.is_finite() {
            "not a finite number"
        } else if !(low..=high).contains(&value_deg) {
            match axis {
                "latitude" => "off the globe: latitudes are within -90 to 90 degrees north",
                _ => "off the globe: longitudes are within -180 to 360 degrees east",
            }
        } else if index > 0 && !monotonic(values_deg[index - 1], value_deg) {
            "the axis is not strictly monotonic there (coordinates must all increase or all \
             decrease; a longitude axis across the antimeridian is written from 0 to 360)"
        } else {
            continue;
        };
        return Err(GridOutError::Coordinate { axis, index, value_deg, problem });
    }
    Ok(())
}

/// Checks `name` of a `kind` against the CF naming rule and NetCDF's length, and that no name
/// in `taken` equals it up to case; then takes it.
fn check_name<'a>(
    kind: &'static str,
    name: &'a str,
    taken: &mut Vec<&'a str>,
) -> Result<(), GridOutError> {
    let mut chars = name.chars();
    let problem = match chars.next() {
        None => Some("is empty"),
        Some(_) if name.len() > MAX_NAME_BYTES => Some("is longer than NetCDF's 256 bytes"),
        Some(first) if !first.is_ascii_alphabetic() => Some("does not begin with a letter"),
        Some(_) if !chars.all(|c| c.is_ascii_alphanumeric() || c == '_') => {
            Some("may hold only letters, digits and underscores")
        }
        Some(_) => None,
    };
    if let Some(problem) = problem {
        return Err(GridOutError::Name { kind, name: echo(name), problem });
    }
    if let Some(other) = taken.iter().find(|t| t.eq_ignore_ascii_case(name)) {
        return Err(GridOutError::DuplicateName { kind, name: echo(name), taken_by: echo(other) });
    }
    taken.push(name);
    Ok(())
}
