//! The long CSV reader (docs/cli.md "Current data"), in stages that each name file, line and
//! column: text checks ([`check_text`]), the records ([`records`]: the csv crate's dialect,
//! fast), the header ([`Header`]), the rows ([`RowReader`]), and their grouping into
//! [`Profiles`]: the depth bins are every depth the file names, a time without a row for a bin
//! has NaN there, and [`super::profiles::regularize`] fills or refuses the gaps.
//!
//! Rows are grouped as they come when they are in (time, depth) order, the common case, with
//! one copy of each speed; otherwise the rows are read again, sorted and grouped.

mod records;
mod values;

use std::collections::HashMap;

use super::profiles::{Clock, Profiles};
use super::{
    Columns, CurrentsError, DEPTH_LIMIT_RULE, DepthPositive, FieldError, Location, MAX_CELLS,
    MAX_INPUT_BYTES, MAX_RECORD_BYTES, Provenance, ReadOptions, SPEED_LIMIT_RULE, UsedVariable,
};
use crate::input::{echo, escape};
use crate::model::{MAX_CURRENT_SPEED_M_S, MAX_OCEAN_DEPTH_M};
use records::{Record, Records, Role};
use values::{TimeFormat, finite_number, is_missing, parse_time};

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
    let mut times = Times::default();
    let (grouped, tally, times) = match read_in_order(&mut rows, &mut times, text.len())? {
        Some(grouped) => (grouped, rows.tally, times),
        None => {
            // Out of order: read again from the first row, and sort.
            let mut rows = reader(rows.records.starting_at(body));
            let mut times = Times::default();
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
        labels: Some(grouped.labels),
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
    Provenance { format: "long CSV".into(), variables, conventions, site: None }
}

/// A location with no column.
fn at(name: &str, line: Option<u64>) -> Location {
    Location { file: name.to_string(), line, column: None }
}

/// 1-based line of byte `offset`.
fn line_of(bytes: &[u8], offset: usize) -> u64 {
    1 + memchr::memchr_iter(b'\n', &bytes[..offset]).count() as u64
}

/// The input as CSV text: at most [`MAX_INPUT_BYTES`], not blank, no NUL bytes, valid UTF-8;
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
        if let Some(pos) = memchr::memchr(0, bytes) {
            return Err(CurrentsError::Binary(at(name, Some(line_of(bytes, pos)))));
        }
        if let Err(e) = std::str::from_utf8(bytes) {
            return Err(CurrentsError::Binary(at(name, Some(line_of(bytes, e.valid_up_to())))));
        }
    }
    Ok(bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes))
}

/// Where the speed is: one column, or the two velocity components.
#[derive(Debug, Clone, Copy, PartialEq)]
enum SpeedColumns {
    /// `speed_m_s`.
    Speed(usize),
    /// `u_m_s` and `v_m_s`; the speed is their hypot.
    Components(usize, usize),
}

/// The columns the reader needs, 0-based, and the header's width.
#[derive(Debug, Clone, PartialEq)]
struct Header {
    /// Fields in the header; a row must have at least as many.
    fields: usize,
    time: usize,
    depth: usize,
    speed: SpeedColumns,
    /// The used columns' names: (column, as written, echoed for messages).
    names: Vec<(usize, String, String)>,
}

/// The default names of the columns: time, depth, speed, u, v.
const DEFAULT_NAMES: [&str; 5] = ["time", "depth_m", "speed_m_s", "u_m_s", "v_m_s"];

impl Header {
    /// Reads the first record that is not blank as the header.
    fn read(
        name: &str,
        records: &mut Records<'_>,
        columns: Option<&Columns>,
    ) -> Result<Header, CurrentsError> {
        match records.next_record()? {
            Some(record) => Header::parse(name, &record, columns),
            None => Err(CurrentsError::Empty(at(name, None))),
        }
    }

    /// Finds the time, depth and speed (or u and v) columns in a header record, by the names
    /// `columns` gives or the defaults.
    fn parse(
        name: &str,
        record: &Record<'_>,
        columns: Option<&Columns>,
    ) -> Result<Header, CurrentsError> {
        let here = || at(name, Some(record.line));
        let none = Columns::default();
        let given = columns.unwrap_or(&none);
        let roles = [&given.time, &given.depth, &given.speed, &given.u, &given.v];
        if roles.iter().any(|r| r.as_deref().is_some_and(|n| n.trim().is_empty())) {
            return Err(CurrentsError::Flag("--columns: a column name is empty".into()));
        }
        let [time, depth, speed, u, v]: [&str; 5] =
            std::array::from_fn(|i| roles[i].as_deref().map_or(DEFAULT_NAMES[i], str::trim));
        if given.speed.is_some() && (given.u.is_some() || given.v.is_some()) {
            return Err(CurrentsError::Flag(
                "--columns: name the speed column or the u and v columns, not both".into(),
            ));
        }
        let find = |column: &str| record.iter().position(|h| h == column.as_bytes());
        // A column the reader may use, given twice: which one holds the data is a guess.
        for column in [time, depth, speed, u, v] {
            let mut places =
                record.iter().enumerate().filter(|(_, h)| *h == column.as_bytes()).map(|(i, _)| i);
            if let (Some(first), Some(second)) = (places.next(), places.next()) {
                return Err(CurrentsError::DuplicateColumn {
                    at: here(),
                    column: echo(column),
                    first: first + 1,
                    second: second + 1,
                });
            }
        }
        let header_text = || {
            let names: Vec<&str> =
                record.iter().map(|h| std::str::from_utf8(h).unwrap_or("")).collect();
            echo(&names.join(","))
        };
        let missing =
            |column: &str| CurrentsError::MissingColumn(here(), echo(column), header_text());
        let time_at = find(time).ok_or_else(|| missing(time))?;
        let depth_at = find(depth).ok_or_else(|| missing(depth))?;
        let components = || match (find(u), find(v)) {
            (Some(u), Some(v)) => Ok(SpeedColumns::Components(u, v)),
            (None, _) => Err(missing(u)),
            (Some(_), None) => Err(missing(v)),
        };
        let speed_at = if given.speed.is_some() {
            SpeedColumns::Speed(find(speed).ok_or_else(|| missing(speed))?)
        } else if given.u.is_some() || given.v.is_some() {
            components()?
        } else {
            match (find(speed), find(u), find(v)) {
                (Some(s), _, _) => SpeedColumns::Speed(s),
                (None, None, None) => return Err(missing(speed)),
                _ => components()?,
            }
        };
        let mut used = vec![("time", time_at), ("depth", depth_at)];
        match speed_at {
            SpeedColumns::Speed(s) => used.push(("speed", s)),
            SpeedColumns::Components(u, v) => used.extend([("u", u), ("v", v)]),
        }
        for (k, &(role, i)) in used.iter().enumerate() {
            if let Some(&(other, _)) = used[..k].iter().find(|(_, j)| *j == i) {
                let column = echo(std::str::from_utf8(record.get(i)).unwrap_or(""));
                return Err(CurrentsError::Flag(format!(
                    "--columns: column `{column}` is named for both {other} and {role}"
                )));
            }
        }
        let names = used
            .iter()
            .map(|&(_, i)| {
                let written = std::str::from_utf8(record.get(i)).unwrap_or("");
                (i, escape(written), echo(written))
            })
            .collect();
        Ok(Header { fields: record.len(), time: time_at, depth: depth_at, speed: speed_at, names })
    }

    /// What each field is, for [`Records::plain_row`].
    fn roles(&self) -> Vec<Role> {
        let mut roles = vec![Role::Other; self.fields];
        roles[self.time] = Role::Time;
        roles[self.depth] = Role::Number(0);
        match self.speed {
            SpeedColumns::Speed(s) => roles[s] = Role::Number(1),
            SpeedColumns::Components(u, v) => {
                roles[u] = Role::Number(1);
                roles[v] = Role::Number(2);
            }
        }
        roles
    }

    /// The name of column `i`, one the reader uses, echoed.
    fn column_name(&self, i: usize) -> String {
        self.names.iter().find(|(j, ..)| *j == i).map_or_else(String::new, |(_, _, e)| e.clone())
    }

    /// The name of column `i`, one the reader uses, as written (escaped).
    fn raw_name(&self, i: usize) -> &str {
        self.names.iter().find(|(j, ..)| *j == i).map_or("", |(_, raw, _)| raw)
    }

    /// The first column that holds the speed.
    fn speed_column(&self) -> usize {
        match self.speed {
            SpeedColumns::Speed(s) | SpeedColumns::Components(s, _) => s,
        }
    }

    /// File, line and column `i` (0-based) with its name.
    fn locate(&self, name: &str, line: u64, i: usize) -> Location {
        Location {
            file: name.to_string(),
            line: Some(line),
            column: Some((i + 1, self.column_name(i).into())),
        }
    }
}

/// What the rows held besides their values.
#[derive(Debug, Default, Clone)]
struct Tally {
    /// Data rows read.
    rows: usize,
    /// Speeds missing (empty or NaN cells).
    missing: usize,
    /// Whether any speed is given.
    valid: bool,
    /// Whether any speed is above 0.
    moving: bool,
}

/// One data row's values: its time as written, depth and speed (NaN if missing), checked.
struct RowValues<'r> {
    line: u64,
    time: &'r [u8],
    /// Whether `time` is known to be the previous row's, byte for byte.
    same_time: bool,
    depth_m: f64,
    speed_m_s: f64,
}

/// The data rows after the header, each checked: long enough, finite numbers, a depth and a
/// speed in the ocean's range (or a missing speed); at most `max_rows` rows ([`MAX_CELLS`]),
/// refused before more are held.
struct RowReader<'a, 'h> {
    name: &'a str,
    header: &'h Header,
    records: Records<'a>,
    /// The records from the first row, never read: to look at every depth if one is negative.
    first_row: Records<'a>,
    /// What each field of the header is, for [`Records::plain_row`]; empty for none.
    roles: Vec<Role>,
    /// The time of the last plain row.
    last_plain_time: &'a [u8],
    depth_positive: DepthPositive,
    max_rows: usize,
    tally: Tally,
}

impl RowReader<'_, '_> {
    /// The next data row, or `None` after the last.
    #[inline(always)]
    fn next_row(&mut self) -> Result<Option<RowValues<'_>>, CurrentsError> {
        if let Some(row) = self.plain_row() {
            return Ok(Some(row));
        }
        // The next plain row compares its time with none: this one may differ.
        self.last_plain_time = &[];
        let header = self.header;
        let Some(record) = self.records.next_record()? else {
            return Ok(None);
        };
        if record.len() < header.fields {
            return Err(short_row(self.name, header, &record));
        }
        if self.tally.rows >= self.max_rows {
            return Err(CurrentsError::TooManyRows(
                at(self.name, Some(record.line)),
                self.max_rows,
            ));
        }
        let bad = |i: usize| bad_number(self.name, header, &record, i);
        let written = finite_number(record.get(header.depth)).ok_or_else(|| bad(header.depth))?;
        let depth_m = match self.depth_positive {
            DepthPositive::Down => written,
            DepthPositive::Up => -written + 0.0,
        };
        if !(0.0..=MAX_OCEAN_DEPTH_M).contains(&depth_m) {
            let (name, up) = (self.name, self.depth_positive);
            return Err(bad_depth(name, header, up, &self.first_row, &record, depth_m));
        }
        let speed = |i: usize| {
            let text = record.get(i);
            if is_missing(text) {
                Ok(None)
            } else {
                finite_number(text).ok_or_else(|| bad(i)).map(Some)
            }
        };
        let speed_m_s = match header.speed {
            SpeedColumns::Speed(s) => match speed(s)? {
                Some(v) if (0.0..=MAX_CURRENT_SPEED_M_S).contains(&v) => Some(v),
                Some(v) => return Err(bad_speed(self.name, header, &record, v, s, None)),
                None => None,
            },
            SpeedColumns::Components(u, v) => match (speed(u)?, speed(v)?) {
                (Some(u_m_s), Some(v_m_s)) => {
                    let speed = u_m_s.hypot(v_m_s);
                    if speed > MAX_CURRENT_SPEED_M_S {
                        // Blame the larger component; the hypot of two finite ones may still
                        // overflow.
                        let column = if u_m_s.abs() >= v_m_s.abs() { u } else { v };
                        let both = Some((u, v));
                        return Err(bad_speed(self.name, header, &record, speed, column, both));
                    }
                    Some(speed)
                }
                _ => None,
            },
        };
        self.tally.rows += 1;
        let speed_m_s = match speed_m_s {
            Some(v) => {
                self.tally.valid = true;
                self.tally.moving |= v > 0.0;
                v
            }
            None => {
                self.tally.missing += 1;
                f64::NAN
            }
        };
        let (line, time) = (record.line, record.get(header.time));
        Ok(Some(RowValues { line, time, same_time: false, depth_m, speed_m_s }))
    }
}

impl<'a> RowReader<'a, '_> {
    /// The next row if [`Records::plain_row`] reads it and its values are in range: the same
    /// values [`RowReader::next_row`] reads from the record, faster.
    #[inline(always)]
    fn plain_row(&mut self) -> Option<RowValues<'a>> {
        if self.roles.is_empty() || self.tally.rows >= self.max_rows {
            return None;
        }
        let (row, after) = self.records.plain_row(&self.roles, self.last_plain_time)?;
        let [written, a, b] = row.numbers;
        let depth_m = match self.depth_positive {
            DepthPositive::Down => written,
            DepthPositive::Up => -written + 0.0,
        };
        let speed_m_s = match self.header.speed {
            SpeedColumns::Speed(_) => a,
            SpeedColumns::Components(..) => a.hypot(b),
        };
        if !(0.0..=MAX_OCEAN_DEPTH_M).contains(&depth_m)
            || !(0.0..=MAX_CURRENT_SPEED_M_S).contains(&speed_m_s)
        {
            return None;
        }
        self.records.set_position(after);
        self.last_plain_time = row.time;
        self.tally.rows += 1;
        self.tally.valid = true;
        self.tally.moving |= speed_m_s > 0.0;
        Some(RowValues {
            line: row.line,
            time: row.time,
            same_time: row.same_time,
            depth_m,
            speed_m_s,
        })
    }
}

/// The error of a depth outside 0 to [`MAX_OCEAN_DEPTH_M`]; `first_row` the records from the
/// first row, to tell heights read as depths.
#[cold]
#[inline(never)]
fn bad_depth(
    name: &str,
    header: &Header,
    depth_positive: DepthPositive,
    first_row: &Records<'_>,
    record: &Record<'_>,
    depth_m: f64,
) -> CurrentsError {
    let at = header.locate(name, record.line, header.depth);
    if depth_m > MAX_OCEAN_DEPTH_M {
        return CurrentsError::Implausible {
            at,
            quantity: header.column_name(header.depth).into(),
            value: depth_m,
            unit: "m",
            rule: DEPTH_LIMIT_RULE,
        };
    }
    match depth_positive {
        DepthPositive::Up => CurrentsError::Negative(
            at,
            "depth (the column negated by --depth-positive up)",
            depth_m,
        ),
        DepthPositive::Down if first_row.all_heights(header) => {
            CurrentsError::DepthsAsHeights(at, depth_m)
        }
        DepthPositive::Down => CurrentsError::Negative(at, "depth (positive down)", depth_m),
    }
}

/// The error of a row shorter than the header.
#[cold]
#[inline(never)]
fn short_row(name: &str, header: &Header, record: &Record<'_>) -> CurrentsError {
    CurrentsError::ShortRow {
        at: at(name, Some(record.line)),
        expected: header.fields,
        got: record.len(),
    }
}

/// The error of field `i`, not a finite number.
#[cold]
#[inline(never)]
fn bad_number(name: &str, header: &Header, record: &Record<'_>, i: usize) -> CurrentsError {
    let text = std::str::from_utf8(record.get(i)).unwrap_or("");
    CurrentsError::BadNumber(header.locate(name, record.line, i), echo(text))
}

/// The error of a speed below 0 or above [`MAX_CURRENT_SPEED_M_S`], in `column`; `components`
/// if it is the hypot of u and v.
#[cold]
#[inline(never)]
fn bad_speed(
    name: &str,
    header: &Header,
    record: &Record<'_>,
    speed_m_s: f64,
    column: usize,
    components: Option<(usize, usize)>,
) -> CurrentsError {
    let at = header.locate(name, record.line, column);
    if speed_m_s < 0.0 {
        return CurrentsError::Negative(at, "speed", speed_m_s);
    }
    let quantity = match components {
        None => "speed".into(),
        Some((u, v)) => {
            format!("hypot({}, {})", header.column_name(u), header.column_name(v)).into()
        }
    };
    CurrentsError::Implausible {
        at,
        quantity,
        value: speed_m_s,
        unit: "m/s",
        rule: SPEED_LIMIT_RULE,
    }
}

impl Records<'_> {
    /// Whether no depth of the rows from here on is above 0 (of those that read as numbers):
    /// heights, positive up, read as depths.
    fn all_heights(&self, header: &Header) -> bool {
        let mut records = self.starting_at(self.position());
        while let Ok(Some(record)) = records.next_record() {
            if finite_number(record.get(header.depth)).is_some_and(|z| z > 0.0) {
                return false;
            }
        }
        true
    }
}

/// Largest time as a number of hours, either way (about a million years): past it an `f64`
/// keeps hours to less than a few milliseconds, and a record's steps of one second
/// ([`super::MIN_TIME_STEP_H`]) no longer count. Dates are within it (chrono's ±262 143 years).
const MAX_TIME_HOURS: f64 = 1e10;

/// What a time past [`MAX_TIME_HOURS`] breaks, in words.
const TIME_LIMIT_RULE: &str = "is beyond ±1e10 h (about a million years), where a time in hours \
     no longer keeps its seconds";

/// The time stamps read so far: their format, one per file.
#[derive(Debug, Default)]
struct Times {
    format: Option<TimeFormat>,
    /// Whether a stamp had an offset other than 0.
    offset: bool,
}

impl Times {
    /// The time of `text`, at `line`, in hours; refused if not a time or in another format
    /// than the stamps before.
    fn parse(
        &mut self,
        name: &str,
        header: &Header,
        line: u64,
        text: &[u8],
    ) -> Result<f64, CurrentsError> {
        let text = std::str::from_utf8(text).unwrap_or("");
        let here = || header.locate(name, line, header.time);
        let (t, format) =
            parse_time(text).ok_or_else(|| CurrentsError::BadTime(here(), echo(text)))?;
        if t.abs() > MAX_TIME_HOURS {
            return Err(CurrentsError::Implausible {
                at: here(),
                quantity: "time".into(),
                value: t,
                unit: "h",
                rule: TIME_LIMIT_RULE,
            });
        }
        let known = *self.format.get_or_insert(format);
        if known.is_date() != format.is_date() {
            return Err(CurrentsError::MixedTimeFormats(here()));
        }
        if (known == TimeFormat::Zoneless) != (format == TimeFormat::Zoneless) {
            return Err(CurrentsError::MixedTimeZones(here()));
        }
        self.offset |= format == TimeFormat::Zoned { offset: true };
        // Adding 0 turns -0 into 0.
        Ok(t + 0.0)
    }
}

/// The rows grouped by time and depth.
#[derive(Debug)]
struct Grouped {
    times_h: Vec<f64>,
    /// One per time, as first written.
    labels: Vec<String>,
    /// Every depth of the file, increasing.
    bins_m: Vec<f64>,
    /// Row-major `[time * bins + bin]`, NaN where missing.
    speed_m_s: Vec<f64>,
    /// Whether the rows came in (time, depth) order.
    in_order: bool,
}

/// Pushes `x` onto `v`, growing it by doubling but never past `max` values.
fn push_bounded<T>(v: &mut Vec<T>, x: T, max: usize) {
    if v.len() == v.capacity() {
        let extra = v.capacity().max(1024).min(max.saturating_sub(v.len()).max(1));
        v.reserve_exact(extra);
    }
    v.push(x);
}

/// The label of a time as written.
fn label(text: &[u8]) -> String {
    std::str::from_utf8(text).unwrap_or("").to_string()
}

/// Reads the rows if they come in (time, depth) order (strictly: a repeated (time, depth) is
/// out of order, for [`read_any_order`] to name), grouping them as they come; `None` at the
/// first row out of order. `text_bytes` sizes the first allocation.
fn read_in_order(
    rows: &mut RowReader<'_, '_>,
    times: &mut Times,
    text_bytes: usize,
) -> Result<Option<Grouped>, CurrentsError> {
    let (name, header, max_rows) = (rows.name, rows.header, rows.max_rows);
    // Rows are about 24 bytes or more of text.
    let capacity = (text_bytes / 24).min(max_rows);
    let mut speeds: Vec<f64> = Vec::with_capacity(capacity);
    let (mut times_h, mut labels, mut starts) = (Vec::new(), Vec::new(), Vec::new());
    // The depths of the first time; while every time has exactly these, no depth is kept per
    // row.
    let mut first_bins: Vec<f64> = Vec::new();
    let mut depths: Option<Vec<f64>> = None;
    let mut last_text: Vec<u8> = Vec::new();
    let mut last_depth = f64::NEG_INFINITY;
    // Keeps a depth per row from here on: those before are the first time's.
    let ragged = |first_bins: &[f64], groups: usize, in_last: usize, capacity: usize| {
        let mut d = Vec::with_capacity(capacity);
        for _ in 0..groups {
            d.extend_from_slice(first_bins);
        }
        d.extend_from_slice(&first_bins[..in_last]);
        d
    };
    while let Some(row) = rows.next_row()? {
        let RowValues { line, time, same_time, depth_m, speed_m_s } = row;
        if !same_time && (times_h.is_empty() || time != last_text.as_slice()) {
            let t = times.parse(name, header, line, time)?;
            last_text.clear();
            last_text.extend_from_slice(time);
            match times_h.last() {
                Some(&before) if t == before => {}
                Some(&before) if t < before => return Ok(None),
                _ => {
                    let in_last = speeds.len() - starts.last().copied().unwrap_or(0);
                    if depths.is_none() && times_h.len() >= 2 && in_last != first_bins.len() {
                        let groups = times_h.len() - 1;
                        depths = Some(ragged(&first_bins, groups, in_last, speeds.capacity()));
                    }
                    times_h.push(t);
                    labels.push(label(time));
                    starts.push(speeds.len());
                    last_depth = f64::NEG_INFINITY;
                }
            }
        }
        if depth_m <= last_depth {
            return Ok(None);
        }
        last_depth = depth_m;
        let in_group = speeds.len() - starts.last().copied().unwrap_or(0);
        match &mut depths {
            None if times_h.len() == 1 => first_bins.push(depth_m),
            None if first_bins.get(in_group) == Some(&depth_m) => {}
            None => {
                let groups = times_h.len() - 1;
                let mut d = ragged(&first_bins, groups, in_group, speeds.capacity());
                push_bounded(&mut d, depth_m, max_rows);
                depths = Some(d);
            }
            Some(d) => push_bounded(d, depth_m, max_rows),
        }
        push_bounded(&mut speeds, speed_m_s, max_rows);
    }
    if times_h.is_empty() {
        return Err(CurrentsError::Empty(at(name, None)));
    }
    let in_last = speeds.len() - starts.last().copied().unwrap_or(0);
    if depths.is_none() && times_h.len() >= 2 && in_last != first_bins.len() {
        depths = Some(ragged(&first_bins, times_h.len() - 1, in_last, speeds.len()));
    }
    let grouped = match depths {
        None => Grouped { times_h, labels, bins_m: first_bins, speed_m_s: speeds, in_order: true },
        Some(depths) => {
            let cells = depths.iter().zip(&speeds).map(|(&z, &v)| (z, v));
            let (bins_m, speed_m_s) = spread(name, &starts, cells, depths.clone())?;
            Grouped { times_h, labels, bins_m, speed_m_s, in_order: true }
        }
    };
    Ok(Some(grouped))
}

/// The bins, every depth in `all_depths` once, increasing, and the dense speeds of the groups
/// of `cells` (depth, speed) that start at `starts`, NaN where a group lacks a bin.
fn spread(
    name: &str,
    starts: &[usize],
    cells: impl Iterator<Item = (f64, f64)>,
    mut all_depths: Vec<f64>,
) -> Result<(Vec<f64>, Vec<f64>), CurrentsError> {
    all_depths.sort_unstable_by(f64::total_cmp);
    all_depths.dedup();
    let bins = all_depths;
    let times = starts.len();
    if times.checked_mul(bins.len()).is_none_or(|n| n > MAX_CELLS) {
        return Err(CurrentsError::TooManyCells { at: at(name, None), times, bins: bins.len() });
    }
    let mut speeds = vec![f64::NAN; times * bins.len()];
    let mut group = 0;
    for (row, (depth_m, speed_m_s)) in cells.enumerate() {
        while group + 1 < times && starts[group + 1] <= row {
            group += 1;
        }
        if let Ok(b) = bins.binary_search_by(|z| z.total_cmp(&depth_m)) {
            speeds[group * bins.len() + b] = speed_m_s;
        }
    }
    Ok((bins, speeds))
}

/// One data row before grouping. 32 bytes: a record's worth of rows stays within memory.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Row {
    time_h: f64,
    depth_m: f64,
    speed_m_s: f64,
    /// 1-based line (input is at most [`MAX_INPUT_BYTES`], so it fits).
    line: u32,
    /// Index of the time's label.
    label: u32,
}

/// Reads the rows in any order, then sorts them by time and depth, refuses a repeated (time,
/// depth) naming both lines, and groups them.
fn read_any_order(
    rows: &mut RowReader<'_, '_>,
    times: &mut Times,
    text_bytes: usize,
) -> Result<Grouped, CurrentsError> {
    let (name, header, max_rows) = (rows.name, rows.header, rows.max_rows);
    let capacity = (text_bytes / 24).min(max_rows);
    let mut all: Vec<Row> = Vec::with_capacity(capacity);
    let mut labels: Vec<String> = Vec::new();
    // Times by text, and labels by time, so that shuffled rows parse each stamp once and keep
    // one label per time, not one per row.
    let mut time_of_text: HashMap<Box<[u8]>, (f64, u32)> = HashMap::new();
    let mut label_of_time: HashMap<u64, u32> = HashMap::new();
    let mut last_text: Vec<u8> = Vec::new();
    let mut last: Option<(f64, u32)> = None;
    while let Some(row) = rows.next_row()? {
        let RowValues { line, time, same_time, depth_m, speed_m_s } = row;
        let (time_h, label) = match last {
            Some(known) if same_time || last_text.as_slice() == time => known,
            _ => {
                let known = match time_of_text.get(time) {
                    Some(&known) => known,
                    None => {
                        let t = times.parse(name, header, line, time)?;
                        let label = *label_of_time.entry(t.to_bits()).or_insert_with(|| {
                            labels.push(self::label(time));
                            (labels.len() - 1) as u32
                        });
                        time_of_text.insert(time.into(), (t, label));
                        (t, label)
                    }
                };
                last_text.clear();
                last_text.extend_from_slice(time);
                last = Some(known);
                known
            }
        };
        let line = u32::try_from(line).unwrap_or(u32::MAX);
        push_bounded(&mut all, Row { time_h, depth_m, speed_m_s, line, label }, max_rows);
    }
    drop(time_of_text);
    drop(label_of_time);
    if all.is_empty() {
        return Err(CurrentsError::Empty(at(name, None)));
    }
    all.sort_unstable_by(|a, b| {
        a.time_h
            .total_cmp(&b.time_h)
            .then(a.depth_m.total_cmp(&b.depth_m))
            .then(a.line.cmp(&b.line))
    });
    for pair in all.windows(2) {
        if pair[0].time_h == pair[1].time_h && pair[0].depth_m == pair[1].depth_m {
            return Err(CurrentsError::Duplicate {
                at: at(name, Some(u64::from(pair[1].line))),
                time: echo(&labels[pair[1].label as usize]),
                depth_m: pair[1].depth_m,
                first_line: u64::from(pair[0].line),
            });
        }
    }
    let mut starts = Vec::new();
    let mut times_h = Vec::new();
    let mut group_labels = Vec::new();
    for (i, row) in all.iter().enumerate() {
        if times_h.last() != Some(&row.time_h) {
            starts.push(i);
            times_h.push(row.time_h);
            // Moved, not copied: one label per time.
            group_labels.push(std::mem::take(&mut labels[row.label as usize]));
        }
    }
    let depths = all.iter().map(|r| r.depth_m).collect();
    let cells = all.iter().map(|r| (r.depth_m, r.speed_m_s));
    let (bins_m, speed_m_s) = spread(name, &starts, cells, depths)?;
    Ok(Grouped { times_h, labels: group_labels, bins_m, speed_m_s, in_order: false })
}

#[cfg(test)]
mod tests;
