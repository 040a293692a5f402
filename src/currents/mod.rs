//! Current data (docs/model.md §4): the validated current field, its readers (NetCDF with the CF
//! conventions in `netcdf.rs` and [`cf`], long CSV in `long_csv/`, both reached through
//! [`load`]), the resampling onto the planning step ([`profiles`]), the limits every reader
//! keeps, and its writers: long CSV ([`CurrentField::write_csv`]) and CF-1.8 NetCDF
//! ([`CurrentField::write_netcdf`], in `netcdf_out.rs`).
//!
//! A field is built through [`CurrentField::new`], which checks what docs/model.md §4 rejects whatever
//! the source (shape, at least 2 steps and 2 bins, strictly increasing bins and uniform times,
//! finite and plausible speeds): the readers, through [`profiles::regularize`], and the
//! synthetic generator ([`crate::synth`]) all go through it. The CSV reader
//! ([`CurrentField::from_csv_bytes`], [`load_csv_bytes`], in `long_csv/`) reads the file's
//! profiles, gaps and all, and checks what belongs to the file: text checks, the header, the
//! numbers, one row per (time, depth); it names file, line and column in every error. Input is
//! bounded before it is held: [`MAX_INPUT_BYTES`] of text, [`MAX_RECORD_BYTES`] and
//! [`MAX_COLUMNS`] fields a row, [`MAX_CELLS`] rows.

pub mod cf;
pub mod grid_out;
mod long_csv;
mod netcdf;
mod netcdf_out;
pub mod profiles;
pub mod region;
mod source;
pub mod summary;

pub use netcdf_out::{NetcdfAbout, NetcdfError, PackedSpeedGrid, SPEED_FILL, SPEED_SCALE_M_S};
pub use source::{
    Columns, DepthPositive, Loaded, Provenance, RawRecord, ReadOptions, Site, SitePick,
    UsedVariable, is_netcdf_magic, load, load_csv_bytes, load_netcdf_bytes,
};

use std::fmt;
use std::io::Read;
use std::path::Path;

use crate::input::{self, ReadError, echo, number};
use crate::model::{MAX_CURRENT_SPEED_M_S, MAX_OCEAN_DEPTH_M};

/// A current field v(z, t) on depth bins z_1 < ... < z_n at uniformly spaced times.
///
/// Build one with [`CurrentField::new`] (or a reader), which validates it; the fields are public
/// for reading, and [`CurrentField::validate`] checks a field assembled by hand.
#[derive(Debug, Clone, PartialEq)]
pub struct CurrentField {
    /// The time stamp of each step as it appeared in the source (RFC 3339 or hours).
    pub time_labels: Vec<String>,
    /// Hours from the first time stamp to each step (0 for the first).
    pub times_h: Vec<f64>,
    /// Time step in hours (uniform).
    pub dt_h: f64,
    /// Depth of each bin in metres, strictly increasing (positive down).
    pub bin_depths_m: Vec<f64>,
    /// Current speed in m/s, row-major: `speed_m_s[step * bin_depths_m.len() + bin]`.
    pub speed_m_s: Vec<f64>,
}

/// The embedded default dataset: 30 days of hourly synthetic Florida Current from
/// `octcd synth` with the default seed (see `data/README.md`).
pub const EMBEDDED_DEFAULT_CSV: &str = include_str!("../../data/florida_current_synthetic.csv");

/// The name under which the embedded dataset appears in reports and errors.
pub const EMBEDDED_DEFAULT_NAME: &str = "embedded:florida_current_synthetic.csv";

/// Largest current data input, bytes (256 MiB): ten years of hourly 5 m bins to 400 m are about
/// 220 MB of long CSV. A larger file, or a device without end such as `/dev/zero`, is rejected
/// after reading at most one byte more.
pub const MAX_INPUT_BYTES: u64 = 256 * 1024 * 1024;

/// Largest number of data rows (and so of cells, steps × bins) a reader accepts: ten years of
/// hourly 79-bin profiles are 6.9 million. Checked row by row, before the field is allocated.
pub const MAX_CELLS: usize = 10_000_000;

/// Most fields in the header or a row: a long CSV has 3 or 4 columns, an instrument's export a
/// few dozen. A header is checked before it is parsed (the CSV parser holds two copies of it at
/// 8 bytes per field); a longer row is refused once parsed.
pub const MAX_COLUMNS: usize = 1000;

/// Longest row (or header) of a CSV file, bytes: a row of a long CSV is tens of bytes; 2 MiB
/// leaves room to echo a bad number of a megabyte rather than refuse its row unread, and keeps
/// what the parser holds for one row (16 bytes a field) to tens of megabytes.
pub const MAX_RECORD_BYTES: usize = 2 * 1024 * 1024;

/// Consecutive time steps may differ from the first step by this fraction of it (docs/model.md §4 says
/// 1e-6 h for hourly data; relative, so it stays below a short step).
pub const TIME_STEP_RELATIVE_TOLERANCE: f64 = 1e-6;

/// Shortest time step, h (one second, the finest ADCP sampling): below it the pumping powers
/// zeta kappa dv / dt of docs/model.md §6 run to infinity.
pub const MIN_TIME_STEP_H: f64 = 1.0 / 3600.0;

/// Time stamps as hours lose a few units in the last place (RFC 3339 stamps are hours since
/// 1970, about 4e5); steps are compared to within this many units of the larger stamp besides
/// the relative tolerance.
const TIME_ROUNDING_ULPS: f64 = 8.0;

/// Where in the input a problem is: file, 1-based line and, where it applies, the column.
#[derive(Debug, Clone, PartialEq)]
pub struct Location {
    /// The file as the user named it.
    pub file: String,
    /// 1-based line number, if the problem has one.
    pub line: Option<u64>,
    /// 1-based column number and the column's header name (echoed), if the problem has one.
    pub column: Option<(usize, Box<str>)>,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", input::path(&self.file))?;
        if let Some(line) = self.line {
            write!(f, ", line {line}")?;
        }
        if let Some((index, name)) = &self.column {
            write!(f, ", column {index} ({name})")?;
        }
        Ok(())
    }
}

/// A current field that breaks a rule of docs/model.md §4, whatever its source. Steps and bins are
/// 0-based indices; a reader turns them into its own locations.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FieldError {
    /// The vectors do not fit together.
    #[error(
        "{labels} time labels, {times} times, {bins} bins and {speeds} speeds do not make a \
         steps × bins field"
    )]
    Shape {
        /// Time labels given.
        labels: usize,
        /// Times given.
        times: usize,
        /// Bins given.
        bins: usize,
        /// Speeds given.
        speeds: usize,
    },
    /// Fewer than two time stamps.
    #[error("needs at least 2 time steps, found {0}")]
    TooFewSteps(usize),
    /// Fewer than two depth bins.
    #[error("needs at least 2 depth bins to interpolate, found {0}")]
    TooFewBins(usize),
    /// A bin depth that is not finite, negative, too deep or not above the previous one.
    #[error("depth bin {bin} at {} m {problem}", number(*.depth_m))]
    BinDepth {
        /// The bin.
        bin: usize,
        /// Its depth, m.
        depth_m: f64,
        /// The rule it breaks.
        problem: &'static str,
    },
    /// A time that is not a finite number of hours.
    #[error("the time of step {step} is {} h, not a finite number", number(*.time_h))]
    Time {
        /// The step.
        step: usize,
        /// Its time, h.
        time_h: f64,
    },
    /// Times that do not strictly increase.
    #[error(
        "time step of {} h after `{time}` is not positive: times must strictly increase",
        number(*.got_h)
    )]
    NonPositiveStep {
        /// The step that does not follow its predecessor.
        step: usize,
        /// The previous time stamp as written (echoed).
        time: String,
        /// This step, h.
        got_h: f64,
    },
    /// A time step shorter than [`MIN_TIME_STEP_H`].
    #[error(
        "time step of {} h after `{time}` is shorter than one second ({} h)",
        number(*.got_h),
        number(MIN_TIME_STEP_H)
    )]
    StepTooShort {
        /// The previous time stamp as written (echoed).
        time: String,
        /// The first step, h.
        got_h: f64,
    },
    /// Time stamps not evenly spaced.
    #[error(
        "time step of {} h after `{time}`, expected {} h like the first step",
        number(*.got_h),
        number(*.expected_h)
    )]
    NonUniformStep {
        /// The step that breaks the spacing.
        step: usize,
        /// The previous time stamp as written (echoed).
        time: String,
        /// The first step, h.
        expected_h: f64,
        /// This step, h.
        got_h: f64,
    },
    /// A hand-built field whose times do not start at 0 or whose `dt_h` is not its first step.
    #[error(
        "times_h must start at 0 and dt_h be the first step ({} h); got times_h[0] = {} h, \
         dt_h = {} h",
        number(*.first_step_h),
        number(*.first_h),
        number(*.dt_h)
    )]
    Origin {
        /// `times_h[0]`, h.
        first_h: f64,
        /// `times_h[1] - times_h[0]`, h.
        first_step_h: f64,
        /// The field's dt_h, h.
        dt_h: f64,
    },
    /// A speed that is not finite, negative or implausibly fast.
    #[error("speed {} m/s at step {step}, bin {bin} {problem}", number(*.speed_m_s))]
    Speed {
        /// The step.
        step: usize,
        /// The bin.
        bin: usize,
        /// The speed, m/s.
        speed_m_s: f64,
        /// The rule it breaks.
        problem: &'static str,
    },
    /// Every speed is 0.
    #[error("{NO_CURRENT_RULE}")]
    NoCurrent,
}

/// A field whose every speed is 0: no design generates anything on it, so every P/m_t is 0
/// and every comparison of designs (a change in percent, a gap) is 0/0.
const NO_CURRENT_RULE: &str = "every speed is 0 m/s: a field without current generates no power, \
     so no design can be compared with another";

/// What a speed at or above [`MAX_CURRENT_SPEED_M_S`] breaks, in words.
const SPEED_LIMIT_RULE: &str = "is above the limit of 10 m/s: ocean currents stay far below it (docs/model.md §10: about 2 m/s)";

/// What a bin deeper than [`MAX_OCEAN_DEPTH_M`] breaks, in words.
const DEPTH_LIMIT_RULE: &str = "is deeper than any ocean (11000 m)";

/// What is wrong with a current data file. Each names where, as [`Location`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CurrentsError {
    /// The file could not be read (missing, unreadable).
    #[error("{0}: cannot read the file: {1}")]
    Unreadable(Location, String),
    /// The input is longer than the reader accepts.
    #[error(
        "{0}: the input is larger than the limit of {1} bytes ({mib} MiB); read a shorter record",
        mib = .1 / (1024 * 1024)
    )]
    TooLarge(Location, u64),
    /// A row (or header) longer than [`MAX_RECORD_BYTES`], refused while it is read.
    #[error("{0}: a row longer than {1} bytes; a row of a long CSV is tens of bytes")]
    LongRow(Location, usize),
    /// A header or row with more fields than [`MAX_COLUMNS`].
    #[error("{0}: more than {1} fields; a long CSV needs 3 or 4")]
    TooManyColumns(Location, usize),
    /// More data rows than [`MAX_CELLS`].
    #[error("{0}: more than {1} data rows (steps × bins), the limit of one record")]
    TooManyRows(Location, usize),
    /// The file holds no data at all.
    #[error("{0}: the file is empty")]
    Empty(Location),
    /// The file is not text (NUL bytes or invalid UTF-8).
    #[error("{0}: this is a binary file, not CSV text")]
    Binary(Location),
    /// A required column is not in the header: its name and the header's columns (both
    /// echoed).
    #[error(
        "{0}: missing column `{1}`; the header is `{2}` (the defaults are `time,depth_m,speed_m_s` \
         or `time,depth_m,u_m_s,v_m_s`; --columns names others)"
    )]
    MissingColumn(Location, String, String),
    /// A column the reader uses appears twice in the header.
    #[error("{at}: column `{column}` appears twice (columns {first} and {second}); keep one")]
    DuplicateColumn {
        /// The header's line.
        at: Location,
        /// The column's name (echoed).
        column: String,
        /// Its first place, 1-based.
        first: usize,
        /// Its second place, 1-based.
        second: usize,
    },
    /// A row has fewer fields than the header.
    #[error("{at}: short row: {got} fields, the header has {expected}")]
    ShortRow {
        /// Where.
        at: Location,
        /// Fields in the header.
        expected: usize,
        /// Fields in the row.
        got: usize,
    },
    /// A field that should be a number is not a finite one.
    #[error("{0}: `{1}` is not a finite number")]
    BadNumber(Location, String),
    /// A time stamp that is neither a date and time nor a number of hours.
    #[error(
        "{0}: `{1}` is neither a date and time (RFC 3339, or `YYYY-MM-DD HH:MM[:SS]` read as UTC) \
         nor a number of hours"
    )]
    BadTime(Location, String),
    /// Some rows give times as dates and others as hours.
    #[error("{0}: time stamps mix dates and plain hours; use one format")]
    MixedTimeFormats(Location),
    /// Some stamps have a zone (`Z`, an offset) and others none.
    #[error(
        "{0}: time stamps mix stamps with a zone (`Z`, `+01:00`) and stamps without one; give \
         every stamp a zone, or none (read as UTC)"
    )]
    MixedTimeZones(Location),
    /// A negative speed, or a negative depth.
    #[error("{0}: {1} must not be negative, got {value}", value = number(*.2))]
    Negative(Location, &'static str, f64),
    /// A negative depth in a file whose depths are all 0 or negative: heights, positive up.
    #[error(
        "{0}: depth (positive down) must not be negative, got {value}; every depth of the file \
         is 0 or negative, as heights are: read them with --depth-positive up",
        value = number(*.1)
    )]
    DepthsAsHeights(Location, f64),
    /// A speed or depth beyond what the ocean has.
    #[error("{at}: {quantity} of {} {unit} {rule}", number(*.value))]
    Implausible {
        /// Where.
        at: Location,
        /// What, e.g. `speed`, `depth_m` or `hypot(u_m_s, v_m_s)` (the columns' names, echoed).
        quantity: Box<str>,
        /// The value.
        value: f64,
        /// Its unit.
        unit: &'static str,
        /// The limit it breaks, in words.
        rule: &'static str,
    },
    /// Two rows with the same time and depth.
    #[error(
        "{at}: duplicate row for time `{time}` at depth {} m (first at line {first_line})",
        number(*.depth_m)
    )]
    Duplicate {
        /// Where the second row is.
        at: Location,
        /// Time stamp as written (echoed).
        time: String,
        /// Depth, m.
        depth_m: f64,
        /// Line of the first row with this time and depth.
        first_line: u64,
    },
    /// The distinct times and depths make more cells than [`MAX_CELLS`].
    #[error(
        "{at}: {times} distinct times × {bins} distinct depths make more than the limit of \
         {MAX_CELLS} cells (each depth written at any time is a bin at every time)"
    )]
    TooManyCells {
        /// The file.
        at: Location,
        /// Distinct times.
        times: usize,
        /// Distinct depths.
        bins: usize,
    },
    /// The rows break a rule of docs/model.md §4 that a reader checks itself (every speed 0),
    /// located at the column concerned.
    #[error("{0}: {1}")]
    Field(Location, FieldError),
    /// The record cannot be put on a planning step (a long gap, a sparse bin, the band not
    /// covered): [`profiles::regularize`]'s rules.
    #[error("{0}: {1}")]
    Record(Location, Box<profiles::RecordError>),
    /// A NetCDF file that cannot be read, or whose variables break a convention: the file, the
    /// variable if one is concerned, and the reason.
    #[error("{file}{}: {reason}", .variable.as_ref().map_or(String::new(), |v| format!(", variable `{v}`")))]
    Netcdf {
        /// The file as the user named it.
        file: String,
        /// The variable concerned, echoed.
        variable: Option<String>,
        /// What is wrong.
        reason: String,
    },
    /// A NetCDF water column whose every value is missing (land, on a model's grid): the
    /// file, the velocity variable and the reason.
    #[error("{file}{}: {reason}", .variable.as_ref().map_or(String::new(), |v| format!(", variable `{v}`")))]
    NoValues {
        /// The file as the user named it.
        file: String,
        /// The velocity variable, echoed.
        variable: Option<String>,
        /// What is missing.
        reason: String,
    },
    /// Reading would not fit this process's address-space limit (`ulimit -v`): the machine's
    /// limit, not bad input (exit status 1).
    #[error("{0}")]
    Memory(String),
    /// A reading flag that does not apply to the data's format, or names columns that
    /// cannot be.
    #[error("{0}")]
    Flag(String),
}

impl CurrentField {
    /// A field from its parts, validated against docs/model.md §4 whatever their source.
    ///
    /// `times_h` may start anywhere (hours since 1970 for instance); the field stores them from
    /// the first, and its step `dt_h` is the first difference. Checked, in this order: the
    /// lengths fit (`speed_m_s` has `times_h.len() * bin_depths_m.len()` values, one label per
    /// time), at least 2 steps and 2 bins, bins finite in [0, [`MAX_OCEAN_DEPTH_M`]] and
    /// strictly increasing, times finite and strictly increasing, the first step at least
    /// [`MIN_TIME_STEP_H`], every step within [`TIME_STEP_RELATIVE_TOLERANCE`] of the first,
    /// speeds finite in [0, [`MAX_CURRENT_SPEED_M_S`]] and not all 0.
    pub fn new(
        time_labels: Vec<String>,
        times_h: Vec<f64>,
        bin_depths_m: Vec<f64>,
        speed_m_s: Vec<f64>,
    ) -> Result<CurrentField, FieldError> {
        let t0 = times_h.first().copied().unwrap_or(0.0);
        let dt_h = if times_h.len() >= 2 { times_h[1] - t0 } else { 0.0 };
        let mut field = CurrentField { time_labels, times_h, dt_h, bin_depths_m, speed_m_s };
        field.check()?;
        if t0 != 0.0 {
            for t in &mut field.times_h {
                *t -= t0;
            }
        }
        Ok(field)
    }

    /// Checks a field against the rules of [`CurrentField::new`], and that its times start at
    /// 0 with `dt_h` the first step; for fields assembled by hand.
    pub fn validate(&self) -> Result<(), FieldError> {
        self.check()?;
        let first_step_h = self.times_h[1] - self.times_h[0];
        if self.times_h[0] != 0.0 || self.dt_h != first_step_h {
            return Err(FieldError::Origin {
                first_h: self.times_h[0],
                first_step_h,
                dt_h: self.dt_h,
            });
        }
        Ok(())
    }

    /// The checks of [`CurrentField::new`], on times from any origin.
    fn check(&self) -> Result<(), FieldError> {
        let (steps, bins) = (self.times_h.len(), self.bin_depths_m.len());
        if self.time_labels.len() != steps || steps.checked_mul(bins) != Some(self.speed_m_s.len())
        {
            return Err(FieldError::Shape {
                labels: self.time_labels.len(),
                times: steps,
                bins,
                speeds: self.speed_m_s.len(),
            });
        }
        if steps < 2 {
            return Err(FieldError::TooFewSteps(steps));
        }
        if bins < 2 {
            return Err(FieldError::TooFewBins(bins));
        }
        for (bin, &depth_m) in self.bin_depths_m.iter().enumerate() {
            let problem = if !depth_m.is_finite() {
                "is not a finite number"
            } else if depth_m < 0.0 {
                "is negative (depth is positive down)"
            } else if depth_m > MAX_OCEAN_DEPTH_M {
                DEPTH_LIMIT_RULE
            } else if bin > 0 && depth_m <= self.bin_depths_m[bin - 1] {
                "is not deeper than the bin before: bins must strictly increase"
            } else {
                continue;
            };
            return Err(FieldError::BinDepth { bin, depth_m, problem });
        }
        if let Some(step) = self.times_h.iter().position(|t| !t.is_finite()) {
            return Err(FieldError::Time { step, time_h: self.times_h[step] });
        }
        let dt_h = self.times_h[1] - self.times_h[0];
        for step in 1..steps {
            let (before, now) = (self.times_h[step - 1], self.times_h[step]);
            let got_h = now - before;
            let time = || echo(&self.time_labels[step - 1]);
            if got_h <= 0.0 {
                return Err(FieldError::NonPositiveStep { step, time: time(), got_h });
            }
            if step == 1 && got_h < MIN_TIME_STEP_H {
                return Err(FieldError::StepTooShort { time: time(), got_h });
            }
            let rounding = TIME_ROUNDING_ULPS * f64::EPSILON * before.abs().max(now.abs());
            if (got_h - dt_h).abs() > TIME_STEP_RELATIVE_TOLERANCE * dt_h + rounding {
                let expected_h = dt_h;
                return Err(FieldError::NonUniformStep { step, time: time(), expected_h, got_h });
            }
        }
        let plausible = 0.0..=MAX_CURRENT_SPEED_M_S;
        if let Some(i) = self.speed_m_s.iter().position(|v| !plausible.contains(v)) {
            let speed_m_s = self.speed_m_s[i];
            let problem = if !speed_m_s.is_finite() {
                "is not a finite number"
            } else if speed_m_s < 0.0 {
                "is negative"
            } else {
                SPEED_LIMIT_RULE
            };
            return Err(FieldError::Speed { step: i / bins, bin: i % bins, speed_m_s, problem });
        }
        if self.speed_m_s.iter().all(|&v| v == 0.0) {
            return Err(FieldError::NoCurrent);
        }
        Ok(())
    }

    /// Number of time steps.
    pub fn steps(&self) -> usize {
        self.times_h.len()
    }

    /// The speeds of all bins at one step.
    pub fn speeds_at(&self, step: usize) -> &[f64] {
        let n = self.bin_depths_m.len();
        &self.speed_m_s[step * n..(step + 1) * n]
    }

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

    /// Writes the field as long CSV (`time,depth_m,speed_m_s`), speeds to 0.1 mm/s.
    pub fn write_csv(&self, out: &mut impl std::io::Write) -> std::io::Result<()> {
        writeln!(out, "time,depth_m,speed_m_s")?;
        for (k, label) in self.time_labels.iter().enumerate() {
            for (z, v) in self.bin_depths_m.iter().zip(self.speeds_at(k)) {
                writeln!(out, "{label},{z},{v:.4}")?;
            }
        }
        Ok(())
    }
}

/// The error of a failed bounded read of `name`.
fn read_error(name: &str, e: ReadError) -> CurrentsError {
    let at = Location { file: name.to_string(), line: None, column: None };
    match e {
        ReadError::Io(e) => CurrentsError::Unreadable(at, e.to_string()),
        ReadError::TooLarge { limit_bytes } => CurrentsError::TooLarge(at, limit_bytes),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parts(steps: usize) -> (Vec<String>, Vec<f64>, Vec<f64>, Vec<f64>) {
        let labels = (0..steps).map(|k| format!("{k}")).collect();
        let times = (0..steps).map(|k| k as f64).collect();
        (labels, times, vec![40.0, 100.0, 160.0], vec![1.2; steps * 3])
    }

    #[test]
    fn a_valid_field_is_built_from_its_first_time() {
        let (labels, _, bins, speeds) = parts(3);
        let f =
            CurrentField::new(labels, vec![420_000.0, 420_000.5, 420_001.0], bins, speeds).unwrap();
        assert_eq!((f.times_h.clone(), f.dt_h), (vec![0.0, 0.5, 1.0], 0.5));
        assert!(f.validate().is_ok());
    }

    #[test]
    fn shape_and_counts_are_checked() {
        let (labels, times, bins, mut speeds) = parts(3);
        speeds.pop();
        assert!(matches!(
            CurrentField::new(labels.clone(), times.clone(), bins.clone(), speeds),
            Err(FieldError::Shape { speeds: 8, .. })
        ));
        let (l1, t1, _, _) = parts(1);
        assert_eq!(
            CurrentField::new(l1, t1, bins.clone(), vec![1.0; 3]),
            Err(FieldError::TooFewSteps(1))
        );
        assert_eq!(
            CurrentField::new(labels, times, vec![40.0], vec![1.0; 3]),
            Err(FieldError::TooFewBins(1))
        );
    }

    #[test]
    fn bins_must_be_finite_shallow_enough_and_increasing() {
        for (bins, bad_bin) in [
            (vec![40.0, 40.0, 160.0], 1),
            (vec![40.0, 30.0, 160.0], 1),
            (vec![-1.0, 100.0, 160.0], 0),
            (vec![40.0, 100.0, f64::NAN], 2),
            (vec![40.0, 100.0, 20_000.0], 2),
        ] {
            let (labels, times, _, speeds) = parts(3);
            match CurrentField::new(labels, times, bins, speeds) {
                Err(FieldError::BinDepth { bin, .. }) => assert_eq!(bin, bad_bin),
                other => panic!("{other:?}"),
            }
        }
    }

    #[test]
    fn times_must_strictly_increase_by_a_positive_uniform_step() {
        let (labels, _, bins, speeds) = parts(3);
        let with = |times: Vec<f64>| {
            CurrentField::new(labels.clone(), times, bins.clone(), speeds.clone()).unwrap_err()
        };
        assert!(matches!(with(vec![0.0, 0.0, 1.0]), FieldError::NonPositiveStep { step: 1, .. }));
        assert!(matches!(with(vec![1.0, 0.0, -1.0]), FieldError::NonPositiveStep { step: 1, .. }));
        assert!(matches!(with(vec![0.0, 1.0, 1.0]), FieldError::NonPositiveStep { step: 2, .. }));
        assert!(matches!(with(vec![0.0, 1.0, 2.5]), FieldError::NonUniformStep { step: 2, .. }));
        assert!(matches!(with(vec![0.0, f64::INFINITY, 2.0]), FieldError::Time { step: 1, .. }));
        assert!(matches!(with(vec![0.0, 1e-6, 2e-6]), FieldError::StepTooShort { .. }));
    }

    #[test]
    fn time_tolerance_is_relative_to_the_step() {
        let (labels, _, bins, speeds) = parts(3);
        let build = |times: Vec<f64>| {
            CurrentField::new(labels.clone(), times, bins.clone(), speeds.clone())
        };
        // Hourly: 0.5e-6 h off is within 1e-6 of the step.
        assert!(build(vec![0.0, 1.0, 2.0 + 0.5e-6]).is_ok());
        assert!(build(vec![0.0, 1.0, 2.0 + 2e-6]).is_err());
        // One-second steps: the same 0.5e-6 h is 0.18 % of the step, far off; the former
        // absolute 1e-6 h tolerance accepted it.
        let s = 1.0 / 3600.0;
        assert!(build(vec![0.0, s, 2.0 * s]).is_ok());
        assert!(matches!(
            build(vec![0.0, s, 2.0 * s + 0.5e-6]),
            Err(FieldError::NonUniformStep { step: 2, .. })
        ));
        // Hours since 1970 in 1 s steps round in the last places, and are still uniform.
        let t0 = 480_000.0;
        assert!(build(vec![t0, t0 + s, t0 + 2.0 * s]).is_ok());
    }

    #[test]
    fn speeds_must_be_finite_non_negative_and_plausible() {
        for (value, problem) in [
            (f64::NAN, "finite"),
            (-0.1, "negative"),
            (1e6, "10 m/s"),
            (f64::INFINITY, "finite"),
            (10.000_001, "10 m/s"),
        ] {
            let (labels, times, bins, mut speeds) = parts(3);
            speeds[5] = value;
            let e = CurrentField::new(labels, times, bins, speeds).unwrap_err();
            assert!(matches!(e, FieldError::Speed { step: 1, bin: 2, .. }), "{e:?}");
            assert!(e.to_string().contains(problem), "{e}");
        }
        let (labels, times, bins, mut speeds) = parts(3);
        speeds[5] = MAX_CURRENT_SPEED_M_S;
        assert!(CurrentField::new(labels, times, bins, speeds).is_ok());
    }

    #[test]
    fn a_field_without_current_is_refused() {
        let (labels, times, bins, _) = parts(3);
        let e = CurrentField::new(labels.clone(), times.clone(), bins.clone(), vec![0.0; 9]);
        assert_eq!(e.unwrap_err(), FieldError::NoCurrent);
        let mut speeds = vec![0.0; 9];
        speeds[8] = 0.01; // one moving cell is a field
        assert!(CurrentField::new(labels, times, bins, speeds).is_ok());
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
    fn the_limit_rules_say_the_limits() {
        assert!(SPEED_LIMIT_RULE.contains(&number(MAX_CURRENT_SPEED_M_S)));
        assert!(DEPTH_LIMIT_RULE.contains(&number(MAX_OCEAN_DEPTH_M)));
    }

    #[test]
    fn hand_built_fields_are_checked_for_their_origin_and_step() {
        let (labels, times, bins, speeds) = parts(3);
        let mut f = CurrentField::new(labels, times, bins, speeds).unwrap();
        f.dt_h = 2.0;
        assert!(matches!(f.validate(), Err(FieldError::Origin { .. })));
        f.dt_h = 1.0;
        f.times_h = vec![1.0, 2.0, 3.0];
        assert!(matches!(f.validate(), Err(FieldError::Origin { .. })));
    }

    #[test]
    fn dev_zero_is_cut_at_the_input_limit() {
        let zeros = std::io::repeat(0).take(u64::MAX);
        let e = CurrentField::from_reader("/dev/zero", zeros, 1 << 20).unwrap_err();
        assert!(matches!(e, CurrentsError::TooLarge(_, 1_048_576)), "{e:?}");
        assert!(e.to_string().contains("/dev/zero") && e.to_string().contains("1048576"), "{e}");
    }
}
