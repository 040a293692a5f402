//! Current data in and out (docs/model.md §4, docs/cli.md "Current data"): the I/O layer above
//! the validated field of [`crate::field`]. The readers: NetCDF with the CF conventions
//! ([`netcdf`], its conventions in [`cf`]) and long CSV (`long_csv/`), both reached through
//! [`load`], each handing its [`Profiles`](crate::field::Profiles) to
//! [`regularize`](crate::field::regularize); the NetCDF reader runs on any [`netcdf::Source`]
//! of variables, a file or the arrays a host hands over (the Python package's xarray
//! objects). The writers: long CSV
//! ([`CurrentField::write_csv`]), CF-1.8 NetCDF ([`CurrentField::write_netcdf`] and
//! [`PackedSpeedGrid`], in `netcdf_out/`) and a sweep's grid ([`grid_out`]). Also what they
//! share: the reading options, the [`Provenance`] of a read, the [`RawRecord`] before the
//! resampling, the [`region`] of a gridded file, and the [`summary`] `octcd currents` prints.
//!
//! The CSV reader ([`CurrentField::from_csv_bytes`], [`load_csv_bytes`]) reads the file's
//! profiles, gaps and all, and checks what belongs to the file: text checks, the header, the
//! numbers, one row per (time, depth); it names file, line and column in every error. Input is
//! bounded before it is held: [`MAX_INPUT_BYTES`] of text, [`MAX_RECORD_BYTES`] and
//! [`MAX_COLUMNS`] fields a row, [`MAX_CELLS`](crate::field::MAX_CELLS) rows.

pub mod cf;
mod error;
pub mod grid_out;
mod long_csv;
pub mod netcdf;
mod netcdf_out;
pub mod region;
mod source;
pub mod summary;

pub use error::{CurrentsError, Location};
pub use netcdf_out::{NetcdfAbout, NetcdfError, PackedSpeedGrid, SPEED_FILL, SPEED_SCALE_M_S};
pub use source::{
    Calendar, Columns, DEFAULT_WATER_DENSITY_KG_M3, DepthPositive, Loaded, Provenance, RawRecord,
    ReadOptions, STDIN_PATH, Seabed, Site, SitePick, UsedVariable, WATER_DENSITY_RANGE_KG_M3,
    is_netcdf_magic, load, load_csv_bytes, load_netcdf_bytes,
};

use std::io::Read;
use std::path::Path;

use crate::field::CurrentField;
use crate::input::{self, ReadError};

/// The embedded default dataset: 30 days of hourly synthetic Florida Current from
/// `octcd synth` with the default seed (see `data/README.md`).
pub const EMBEDDED_DEFAULT_CSV: &str = include_str!("../../data/florida_current_synthetic.csv");

/// The name under which the embedded dataset appears in reports and errors.
pub const EMBEDDED_DEFAULT_NAME: &str = "embedded:florida_current_synthetic.csv";

/// Largest current data input, bytes (256 MiB): ten years of hourly 5 m bins to 400 m are about
/// 220 MB of long CSV. A larger file, or a device without end such as `/dev/zero`, is rejected
/// after reading at most one byte more.
pub const MAX_INPUT_BYTES: u64 = 256 * 1024 * 1024;

/// Most fields in the header or a row: a long CSV has 3 or 4 columns, an instrument's export a
/// few dozen. A header is checked before it is parsed (the CSV parser holds two copies of it at
/// 8 bytes per field); a longer row is refused once parsed.
pub const MAX_COLUMNS: usize = 1000;

/// Longest row (or header) of a CSV file, bytes: a row of a long CSV is tens of bytes; 2 MiB
/// leaves room to echo a bad number of a megabyte rather than refuse its row unread, and keeps
/// what the parser holds for one row (16 bytes a field) to tens of megabytes.
pub const MAX_RECORD_BYTES: usize = 2 * 1024 * 1024;

/// The field's constructors from long CSV, and its CSV writer: the I/O of [`CurrentField`],
/// whose type and validation are [`crate::field`]'s.
impl CurrentField {
    /// Reads and validates a long CSV file (docs/model.md §4, docs/cli.md "Current data") of at most
    /// [`MAX_INPUT_BYTES`].
    pub fn from_path(path: &Path) -> Result<CurrentField, CurrentsError> {
        let name = path.display().to_string();
        let bytes =
            input::read_file_at_most(path, MAX_INPUT_BYTES).map_err(|e| read_error(&name, e))?;
        CurrentField::from_csv_bytes(&name, &bytes)
    }

    /// Reads long CSV from `reader` up to `limit_bytes` (at most [`MAX_INPUT_BYTES`] counts:
    /// [`CurrentField::from_csv_bytes`] rejects more), then parses and validates it; `name`
    /// is used in error messages.
    pub fn from_reader(
        name: &str,
        reader: impl Read,
        limit_bytes: u64,
    ) -> Result<CurrentField, CurrentsError> {
        let bytes = input::read_at_most(reader, limit_bytes, 0).map_err(|e| read_error(name, e))?;
        CurrentField::from_csv_bytes(name, &bytes)
    }

    /// The embedded default dataset.
    pub fn embedded_default() -> CurrentField {
        CurrentField::from_csv_bytes(EMBEDDED_DEFAULT_NAME, EMBEDDED_DEFAULT_CSV.as_bytes())
            .expect("the embedded default dataset is valid (checked by a test)")
    }

    /// Parses and validates long CSV text of at most [`MAX_INPUT_BYTES`]; `name` is used in
    /// error messages.
    pub fn from_csv_bytes(name: &str, bytes: &[u8]) -> Result<CurrentField, CurrentsError> {
        Ok(load_csv_bytes(name, bytes, &ReadOptions::default())?.field)
    }

    /// Writes the field as long CSV (`time,depth_m,speed_m_s`), each depth and speed in the
    /// shortest decimal that reads back to the same double (Rust's `Display` of `f64`), so
    /// that the file reads back as this field, bit for bit. A time no file holds is refused
    /// first ([`CurrentField::check_writable_times`]), with nothing written.
    pub fn write_csv(&self, out: &mut impl std::io::Write) -> std::io::Result<()> {
        self.write_csv_with(out, |out, v| write!(out, "{v}"))
    }

    /// [`CurrentField::write_csv`] with speeds to 0.1 mm/s (`1.5500`): the form of `octcd
    /// synth`'s CSV, whose defaults make the embedded record byte for byte (docs/cli.md
    /// `synth`); it reads back to the speeds rounded, not to the generator's.
    pub fn write_synthetic_csv(&self, out: &mut impl std::io::Write) -> std::io::Result<()> {
        self.write_csv_with(out, |out, v| write!(out, "{v:.4}"))
    }

    /// The rows of the CSV writers, each speed written by `speed`.
    fn write_csv_with<W: std::io::Write>(
        &self,
        out: &mut W,
        speed: impl Fn(&mut W, f64) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        self.check_writable_times()?;
        writeln!(out, "time,depth_m,speed_m_s")?;
        for (k, label) in self.time_labels.iter().enumerate() {
            for (z, &v) in self.bin_depths_m.iter().zip(self.speeds_at(k)) {
                write!(out, "{label},{z},")?;
                speed(out, v)?;
                writeln!(out)?;
            }
        }
        Ok(())
    }
}

/// The error of a failed bounded read of `name`.
fn read_error(name: &str, e: ReadError) -> CurrentsError {
    let at = Location { file: name.to_string(), line: None, column: None };
    match e {
        // The machine's memory, not the file (exit 1).
        ReadError::Io(e) if e.kind() == std::io::ErrorKind::OutOfMemory => {
            let limit = crate::limits::address_space_limit()
                .map_or(String::new(), |bytes| format!(" of {} MB", bytes / 1_000_000));
            CurrentsError::Memory(format!(
                "{at}: holding the input in memory needs more than this process's address-space \
                 limit{limit} (ulimit -v); raise it or read a shorter record"
            ))
        }
        ReadError::Io(e) => CurrentsError::Unreadable(at, e.to_string()),
        ReadError::TooLarge { limit_bytes } => CurrentsError::TooLarge(at, limit_bytes),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::NO_CURRENT_RULE;

    #[test]
    fn a_field_without_current_is_refused() {
        let e = CurrentField::from_csv_bytes(
            "z.csv",
            b"time,depth_m,speed_m_s\n0,40,0\n0,90,0\n1,40,0\n1,90,0\n",
        );
        assert_eq!(
            e.unwrap_err().to_string(),
            format!("z.csv, column 3 (speed_m_s): {NO_CURRENT_RULE}")
        );
    }

    #[test]
    fn dev_zero_is_cut_at_the_input_limit() {
        let zeros = std::io::repeat(0).take(u64::MAX);
        let e = CurrentField::from_reader("/dev/zero", zeros, 1 << 20).unwrap_err();
        assert!(matches!(e, CurrentsError::TooLarge(_, 1_048_576)), "{e:?}");
        assert!(e.to_string().contains("/dev/zero") && e.to_string().contains("1048576"), "{e}");
    }
}
