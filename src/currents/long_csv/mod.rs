//! The long CSV reader (docs/cli.md "Current data"), in stages that each name file, line and
//! column: text checks ([`check_text`]), the records ([`records`]: the csv crate's dialect,
//! fast), the header ([`header`]), the rows ([`rows`]), and their grouping into [`Profiles`]
//! ([`group`]): the depth bins are every depth the file names, a time without a row for a bin
//! has NaN there, and [`crate::field::regularize`] fills or refuses the gaps.
//!
//! Rows are grouped as they come when they are in (time, depth) order, the common case, with
//! one copy of each speed; otherwise the rows are read again, sorted and grouped.

mod group;
mod header;
mod records;
mod rows;
mod values;

use super::{
    CurrentsError, DepthPositive, Location, MAX_INPUT_BYTES, MAX_RECORD_BYTES, Provenance,
    ReadOptions, UsedVariable,
};
use crate::field::{Clock, FieldError, MAX_CELLS, Profiles};
use group::{Grouped, read_any_order, read_in_order};
use header::{Header, SpeedColumns};
use records::Records;
use rows::{RowReader, Tally, Times};
use values::TimeFormat;
#[cfg(test)]
use {
    super::Columns,
    values::{finite_number, is_missing, parse_time},
};

/// Reads long CSV `bytes` named `name` into profiles, with the columns and the depth
/// convention of `options`, and says what it used.
pub(super) fn read_profiles(
    name: &str,
    bytes: &[u8],
    options: &ReadOptions,
) -> Result<(Profiles, Provenance), CurrentsError> {
    read_with_limits(name, bytes, options, LIMITS)
}

/// What the reader allows, and how it reads.
#[derive(Debug, Clone, Copy)]
struct Limits {
    /// Longest record, bytes.
    record_bytes: usize,
    /// Most data rows.
    rows: usize,
    /// Whether plain rows are read where they lie ([`Records::plain_row`]); else every row
    /// is split first, which reads the same (the tests compare the two).
    plain_rows: bool,
}

/// The limits of [`read_profiles`].
const LIMITS: Limits = Limits { record_bytes: MAX_RECORD_BYTES, rows: MAX_CELLS, plain_rows: true };

/// [`read_profiles`] within `limits`.
fn read_with_limits<'a>(
    name: &'a str,
    bytes: &'a [u8],
    options: &ReadOptions,
    limits: Limits,
) -> Result<(Profiles, Provenance), CurrentsError> {
    let text = check_text(name, bytes)?;
    let mut records = Records::new(name, text, limits.record_bytes);
    let header = Header::read(name, &mut records, options.columns.as_ref())?;
    let body = records.position();
    let reader = |records: Records<'a>| RowReader {
        name,
        header: &header,
        first_row: records.starting_at(body),
        records,
        roles: if limits.plain_rows { header.roles() } else { Vec::new() },
        last_plain_time: &[],
        depth_positive: options.depth_positive,
        max_rows: limits.rows,
        tally: Tally::default(),
    };
    let mut rows = reader(records);
    let new_times =
        || Times { units: options.time_units.as_ref().map(|t| t.units), ..Times::default() };
    let mut times = new_times();
    let (grouped, tally, times) = match read_in_order(&mut rows, &mut times, text.len())? {
        Some(grouped) => (grouped, rows.tally, times),
        None => {
            // Out of order: read again from the first row, and sort.
            let mut rows = reader(rows.records.starting_at(body));
            let mut times = new_times();
            let grouped = read_any_order(&mut rows, &mut times, text.len())?;
            (grouped, rows.tally, times)
        }
    };
    if tally.valid && !tally.moving {
        let speed = header.speed_column();
        let column = Some((speed + 1, header.column_name(speed).into()));
        let at = Location { column, ..at(name, None) };
        return Err(CurrentsError::Field(at, FieldError::NoCurrent));
    }
    let format = times.format.unwrap_or(TimeFormat::Hours);
    let provenance = provenance(&header, options, &times, &tally, &grouped);
    let profiles = Profiles {
        clock: if format.is_date() { Clock::Utc } else { Clock::Hours },
        times_h: grouped.times_h,
        // Numbers of --time-units are labelled as dates, as the clock counts them.
        labels: (format != TimeFormat::Counted).then_some(grouped.labels),
        bin_depths_m: grouped.bins_m,
        speed_m_s: grouped.speed_m_s,
    };
    Ok((profiles, provenance))
}

/// What the reader found besides the values: the columns used and the conventions applied.
fn provenance(
    header: &Header,
    options: &ReadOptions,
    times: &Times,
    tally: &Tally,
    grouped: &Grouped,
) -> Provenance {
    let format = times.format.unwrap_or(TimeFormat::Hours);
    let used = |role: &str, i: usize| UsedVariable {
        role: role.into(),
        name: header.raw_name(i).to_string(),
        attributes: vec![],
    };
    let mut variables = vec![used("time", header.time), used("depth", header.depth)];
    match header.speed {
        SpeedColumns::Speed(s) => variables.push(used("speed", s)),
        SpeedColumns::Components(u, v) => variables.extend([used("u", u), used("v", v)]),
    }
    let mut conventions = Vec::new();
    match format {
        TimeFormat::Hours => conventions.push("times are plain numbers of hours".to_string()),
        TimeFormat::Zoned { .. } if times.offset => {
            conventions.push("times with a UTC offset converted to UTC".into())
        }
        TimeFormat::Zoned { .. } => {}
        TimeFormat::Zoneless => conventions.push("times without a zone read as UTC".into()),
        TimeFormat::Counted => conventions.push(format!(
            "times are numbers of `{}` (--time-units), read as UTC",
            options.time_units.as_ref().map_or("", |t| t.text.as_str())
        )),
    }
    if let SpeedColumns::Components(..) = header.speed {
        conventions.push("speed = hypot(u, v)".into());
    }
    if options.depth_positive == DepthPositive::Up {
        conventions.push("depths negated: --depth-positive up".into());
    }
    if !grouped.in_order {
        conventions.push("rows sorted by time and depth".into());
    }
    if tally.missing > 0 {
        conventions.push(format!("{} empty or NaN cells read as missing", tally.missing));
    }
    let absent = grouped.speed_m_s.len() - tally.rows;
    if absent > 0 {
        conventions.push(format!(
            "{absent} (time, depth) cells without a row read as missing (the bins are every \
             depth of the file)"
        ));
    }
    Provenance { format: "long CSV".into(), variables, conventions, ..Provenance::default() }
}

/// A location with no column.
fn at(name: &str, line: Option<u64>) -> Location {
    Location { file: name.to_string(), line, column: None }
}

/// 1-based line of byte `offset`.
fn line_of(bytes: &[u8], offset: usize) -> u64 {
    1 + memchr::memchr_iter(b'\n', &bytes[..offset]).count() as u64
}

/// The input as CSV text: at most [`MAX_INPUT_BYTES`], not blank, not UTF-16 (by its byte
/// order mark), no NUL bytes, valid UTF-8;
/// returns it without its UTF-8 byte order mark.
fn check_text<'a>(name: &str, bytes: &'a [u8]) -> Result<&'a [u8], CurrentsError> {
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(CurrentsError::TooLarge(at(name, None), MAX_INPUT_BYTES));
    }
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(CurrentsError::Empty(at(name, None)));
    }
    // One pass for the common text, ASCII without NUL, a piece at a time while it is in the
    // cache; any other text is checked again whole.
    let plain =
        bytes.chunks(64 * 1024).all(|piece| piece.is_ascii() && memchr::memchr(0, piece).is_none());
    if !plain {
        // UTF-16, as Windows tools write "Unicode" text: its byte order mark tells it, before
        // the NUL bytes of its ASCII characters would call it binary.
        for (mark, order) in [(b"\xFF\xFE", "little-endian"), (b"\xFE\xFF", "big-endian")] {
            if bytes.starts_with(mark) {
                return Err(CurrentsError::Utf16(at(name, Some(1)), order));
            }
        }
        if let Some(pos) = memchr::memchr(0, bytes) {
            return Err(CurrentsError::Binary(at(name, Some(line_of(bytes, pos)))));
        }
        if let Err(e) = std::str::from_utf8(bytes) {
            let pos = e.valid_up_to();
            return Err(CurrentsError::NotUtf8(at(name, Some(line_of(bytes, pos))), bytes[pos]));
        }
    }
    Ok(bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes))
}

#[cfg(test)]
mod tests;
