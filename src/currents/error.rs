//! What is wrong with current data, wherever it came from: [`CurrentsError`], each variant
//! naming where as a [`Location`] (file, line, column) or the file and variable.

use std::fmt;

#[cfg(doc)]
use super::{MAX_COLUMNS, MAX_RECORD_BYTES};
use crate::field::{FieldError, MAX_CELLS, RecordError};
use crate::input::{self, number};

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
    /// A quoted field that no quote closes: it would take the rest of the text (or a row past
    /// the limit), whose rows then go missing. The line of the quote and its column, 1-based.
    #[error(
        "{at}, column {column}: a quote opens a field that no quote closes, so the rest of the \
         file would be read as that field; close the quote (a quote inside a quoted field is \
         written twice, `\"\"`) or remove it"
    )]
    UnterminatedQuote {
        /// The file and the line of the quote.
        at: Location,
        /// The field it opens, 1-based.
        column: usize,
    },
    /// A header or row with more fields than [`MAX_COLUMNS`].
    #[error("{0}: more than {1} fields; a long CSV needs 3 or 4")]
    TooManyColumns(Location, usize),
    /// More data rows than [`MAX_CELLS`].
    #[error("{0}: more than {1} data rows (steps × bins), the limit of one record")]
    TooManyRows(Location, usize),
    /// The file holds no data at all.
    #[error("{0}: the file is empty")]
    Empty(Location),
    /// The file is not text (a NUL byte, not in UTF-16 text).
    #[error("{0}: this is a binary file (a NUL byte), not CSV text")]
    Binary(Location),
    /// UTF-16 text, told by its byte order mark: `LE` or `BE`.
    #[error(
        "{0}: the text is UTF-16 ({1}, by its byte order mark), and a CSV must be UTF-8: convert \
         it, e.g. `iconv -f UTF-16 -t UTF-8 FILE > FILE_utf8.csv`"
    )]
    Utf16(Location, &'static str),
    /// A byte that is not UTF-8 (Latin-1 or Windows-1252 text, most often): the byte.
    #[error(
        "{0}: byte 0x{1:02X} is not UTF-8, and a CSV must be UTF-8 (a Latin-1 or Windows-1252 \
         file?): convert it, e.g. `iconv -f LATIN1 -t UTF-8 FILE > FILE_utf8.csv`"
    )]
    NotUtf8(Location, u8),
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
    #[error("{at}: short row: {got} field{}, the header has {expected}", if *got == 1 { "" } else { "s" })]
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
    /// A date where `--time-units` says the times are numbers.
    #[error(
        "{0}: `{1}` is a date, but --time-units says the times are numbers of its units; give \
         --time-units only for numeric times"
    )]
    DateWithTimeUnits(Location, String),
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
    /// Two stamps that read as one time: closer than a double of hours since 1970 tells apart.
    #[error(
        "{at}: time stamps `{}` and `{}` read as one time (octcd counts time in hours \
         since 1970 in a double, which tells apart instants {} µs apart there), so this row \
         repeats a (time, depth) of another; give times at least that far apart",
        .stamps[0],
        .stamps[1],
        number(*.resolution_us)
    )]
    SameTime {
        /// Where the second row is.
        at: Location,
        /// The two stamps, as written (echoed), in byte order.
        stamps: Box<[String; 2]>,
        /// The resolution of times there, µs.
        resolution_us: f64,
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
    /// covered): [`crate::field::regularize`]'s rules.
    #[error("{0}: {1}")]
    Record(Location, Box<RecordError>),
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
