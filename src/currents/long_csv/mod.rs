//! The long CSV reader (docs/cli.md "Current data"), in four stages that each name file, line and
//! column: text checks ([`check_text`]), the header ([`Header`]), the rows ([`read_rows`]) and
//! the field ([`assemble`], which groups the rows into steps and bins and hands them to
//! [`CurrentField::new`] for the rules of docs/model.md §4).

use std::collections::HashMap;
use std::io::Read;

use ::csv::{ByteRecord, Reader, ReaderBuilder, Trim};

use super::{
    CurrentField, CurrentsError, DEPTH_LIMIT_RULE, FieldError, Location, MAX_CELLS, MAX_COLUMNS,
    MAX_INPUT_BYTES, MAX_RECORD_BYTES, SPEED_LIMIT_RULE,
};
use crate::input::{clean_message, echo};
use crate::model::{MAX_CURRENT_SPEED_M_S, MAX_OCEAN_DEPTH_M};

/// Reads long CSV `bytes` named `name` into profiles. (Shim over [`read`] until the reader
/// reads gaps itself.)
pub(super) fn read_profiles(
    name: &str,
    bytes: &[u8],
    _options: &super::ReadOptions,
) -> Result<(super::profiles::Profiles, super::Provenance), CurrentsError> {
    let field = read(name, bytes)?;
    let utc = chrono::DateTime::parse_from_rfc3339(&field.time_labels[0]).is_ok();
    let clock = if utc { super::profiles::Clock::Utc } else { super::profiles::Clock::Hours };
    let profiles = super::profiles::Profiles {
        clock,
        times_h: field.times_h,
        labels: Some(field.time_labels),
        bin_depths_m: field.bin_depths_m,
        speed_m_s: field.speed_m_s,
    };
    let provenance = super::Provenance { format: "long CSV".into(), ..Default::default() };
    Ok((profiles, provenance))
}

/// Reads long CSV `bytes` named `name` into a validated field.
pub(super) fn read(name: &str, bytes: &[u8]) -> Result<CurrentField, CurrentsError> {
    let text = check_text(name, bytes)?;
    let mut reader = csv_reader(text, MAX_RECORD_BYTES);
    let header = Header::read(name, text, &mut reader)?;
    let rows = read_rows(name, &header, &mut reader, text, MAX_CELLS)?;
    assemble(name, &header, rows)
}

/// The text as the CSV parser reads it: it refuses to hand over more than `limit` bytes (and
/// up to two of the parser's 8 kB buffers) since the last record ended, so that one endless row cannot make the
/// parser hold 16 bytes for each of its millions of fields.
struct RecordLimited<'a> {
    text: &'a [u8],
    since_record: usize,
    limit: usize,
}

impl RecordLimited<'_> {
    /// A record ended: the next one starts counting from here.
    fn record_ended(&mut self) {
        self.since_record = 0;
    }
}

impl Read for RecordLimited<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.since_record > self.limit {
            return Err(std::io::Error::other("a row longer than the limit"));
        }
        let n = self.text.len().min(buf.len());
        buf[..n].copy_from_slice(&self.text[..n]);
        self.text = &self.text[n..];
        self.since_record += n;
        Ok(n)
    }
}

/// The CSV parser of the long format over `text`, rows of at most `record_limit` bytes.
fn csv_reader(text: &[u8], record_limit: usize) -> Reader<RecordLimited<'_>> {
    let input = RecordLimited { text, since_record: 0, limit: record_limit };
    ReaderBuilder::new().flexible(true).trim(Trim::All).from_reader(input)
}

/// The error of a failed parse at line `line`: a row over the limit (the only read error of
/// [`RecordLimited`]), or what the parser says.
fn csv_error(name: &str, e: &::csv::Error, line: Option<u64>, limit: usize) -> CurrentsError {
    match e.kind() {
        ::csv::ErrorKind::Io(_) => CurrentsError::LongRow(at(name, line), limit),
        _ => CurrentsError::Csv(at(name, line), clean_message(&e.to_string())),
    }
}

/// A location with no column.
fn at(name: &str, line: Option<u64>) -> Location {
    Location { file: name.to_string(), line, column: None }
}

/// 1-based line of byte `offset`.
fn line_of(bytes: &[u8], offset: usize) -> u64 {
    1 + bytes[..offset].iter().filter(|&&b| b == b'\n').count() as u64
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
    if let Some(pos) = bytes.iter().position(|&b| b == 0) {
        return Err(CurrentsError::Binary(at(name, Some(line_of(bytes, pos)))));
    }
    if let Err(e) = std::str::from_utf8(bytes) {
        return Err(CurrentsError::Binary(at(name, Some(line_of(bytes, e.valid_up_to())))));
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
}

impl Header {
    /// Reads the first record of `reader`, which reads `text`, as the header.
    fn read(
        name: &str,
        text: &[u8],
        reader: &mut Reader<RecordLimited<'_>>,
    ) -> Result<Header, CurrentsError> {
        // Count the first line's fields before the parser holds them: a header of millions of
        // fields would cost the parser 16 bytes each, twice.
        let first_line = text.split(|&b| b == b'\n').next().unwrap_or(&[]);
        if first_line.iter().filter(|&&b| b == b',').count() >= MAX_COLUMNS {
            return Err(CurrentsError::TooManyColumns(at(name, Some(1)), MAX_COLUMNS));
        }
        let limit = reader.get_ref().limit;
        let record =
            reader.byte_headers().map_err(|e| csv_error(name, &e, Some(1), limit))?.clone();
        reader.get_mut().record_ended();
        Header::parse(name, &record)
    }

    /// Finds `time`, `depth_m` and `speed_m_s` (or `u_m_s` and `v_m_s`) in a header record.
    fn parse(name: &str, record: &ByteRecord) -> Result<Header, CurrentsError> {
        let find = |column: &str| record.iter().position(|h| h == column.as_bytes());
        // A column the reader uses, given twice: which one holds the data is a guess.
        for column in ["time", "depth_m", "speed_m_s", "u_m_s", "v_m_s"] {
            let mut places =
                record.iter().enumerate().filter(|(_, h)| *h == column.as_bytes()).map(|(i, _)| i);
            if let (Some(first), Some(second)) = (places.next(), places.next()) {
                return Err(CurrentsError::DuplicateColumn {
                    at: at(name, Some(1)),
                    column,
                    first: first + 1,
                    second: second + 1,
                });
            }
        }
        let missing = |column| CurrentsError::MissingColumn(at(name, Some(1)), column);
        let time = find("time").ok_or_else(|| missing("time"))?;
        let depth = find("depth_m").ok_or_else(|| missing("depth_m"))?;
        // Either a speed column, or both velocity components.
        let speed = match find("speed_m_s") {
            Some(s) => SpeedColumns::Speed(s),
            None => match (find("u_m_s"), find("v_m_s")) {
                (Some(u), Some(v)) => SpeedColumns::Components(u, v),
                (Some(_), None) => return Err(missing("v_m_s")),
                (None, Some(_)) => return Err(missing("u_m_s")),
                (None, None) => return Err(missing("speed_m_s")),
            },
        };
        Ok(Header { fields: record.len(), time, depth, speed })
    }

    /// The name of column `i`, one the reader uses.
    fn column_name(&self, i: usize) -> &'static str {
        match self.speed {
            _ if i == self.time => "time",
            _ if i == self.depth => "depth_m",
            SpeedColumns::Speed(_) => "speed_m_s",
            SpeedColumns::Components(u, _) if i == u => "u_m_s",
            SpeedColumns::Components(..) => "v_m_s",
        }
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
            column: Some((i + 1, self.column_name(i))),
        }
    }
}

/// One data row before grouping. 32 bytes: a record's worth of rows stays within memory.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Row {
    time_h: f64,
    depth_m: f64,
    speed_m_s: f64,
    /// 1-based line (input is at most [`MAX_INPUT_BYTES`], so it fits).
    line: u32,
    /// Index of the time's label in [`Rows::labels`].
    label: u32,
}

/// The data rows in file order, and one label per distinct time as first written.
#[derive(Debug, Default)]
struct Rows {
    rows: Vec<Row>,
    labels: Vec<String>,
}

/// Time formats, so a file cannot mix them.
#[derive(Clone, Copy, PartialEq, Debug)]
enum TimeFormat {
    Hours,
    Rfc3339,
}

/// A time stamp in hours: a plain number of hours, or RFC 3339 as hours since the Unix epoch.
fn parse_time(text: &str) -> Option<(f64, TimeFormat)> {
    if let Ok(hours) = text.parse::<f64>() {
        return hours.is_finite().then_some((hours, TimeFormat::Hours));
    }
    let t = chrono::DateTime::parse_from_rfc3339(text).ok()?;
    let hours = t.timestamp() as f64 / 3600.0 + f64::from(t.timestamp_subsec_nanos()) / 3.6e12;
    Some((hours, TimeFormat::Rfc3339))
}

/// Field `i` of `record` as a finite number.
fn number(
    name: &str,
    header: &Header,
    record: &ByteRecord,
    line: u64,
    i: usize,
) -> Result<f64, CurrentsError> {
    let text = std::str::from_utf8(&record[i]).unwrap_or("");
    match text.parse::<f64>() {
        // Adding 0 turns -0 into 0, so that "-0" and "0" sort and group as one.
        Ok(x) if x.is_finite() => Ok(x + 0.0),
        _ => Err(CurrentsError::BadNumber(header.locate(name, line, i), echo(text))),
    }
}

/// Depth and speed of one row, each checked against the ocean's range.
fn depth_and_speed(
    name: &str,
    header: &Header,
    record: &ByteRecord,
    line: u64,
) -> Result<(f64, f64), CurrentsError> {
    let depth_m = number(name, header, record, line, header.depth)?;
    if depth_m < 0.0 {
        let at = header.locate(name, line, header.depth);
        return Err(CurrentsError::Negative(at, "depth_m (positive down)", depth_m));
    }
    if depth_m > MAX_OCEAN_DEPTH_M {
        return Err(CurrentsError::Implausible {
            at: header.locate(name, line, header.depth),
            quantity: "depth_m",
            value: depth_m,
            unit: "m",
            rule: DEPTH_LIMIT_RULE,
        });
    }
    let (speed_m_s, column, quantity) = match header.speed {
        SpeedColumns::Speed(s) => {
            let speed = number(name, header, record, line, s)?;
            if speed < 0.0 {
                return Err(CurrentsError::Negative(header.locate(name, line, s), "speed", speed));
            }
            (speed, s, "speed")
        }
        SpeedColumns::Components(u, v) => {
            let (u_m_s, v_m_s) =
                (number(name, header, record, line, u)?, number(name, header, record, line, v)?);
            // Blame the larger component; the hypot of two finite ones may still overflow.
            let column = if u_m_s.abs() >= v_m_s.abs() { u } else { v };
            (u_m_s.hypot(v_m_s), column, "hypot(u_m_s, v_m_s)")
        }
    };
    if speed_m_s > MAX_CURRENT_SPEED_M_S {
        return Err(CurrentsError::Implausible {
            at: header.locate(name, line, column),
            quantity,
            value: speed_m_s,
            unit: "m/s",
            rule: SPEED_LIMIT_RULE,
        });
    }
    Ok((depth_m, speed_m_s))
}

/// The line a record's data starts on. The csv crate puts a record after blank lines at the
/// first blank line; the newlines from there to the data are counted here.
fn record_line(text: &[u8], position: &::csv::Position) -> u64 {
    let start = usize::try_from(position.byte()).unwrap_or(usize::MAX).min(text.len());
    let skipped = text[start..].iter().take_while(|&&b| b == b'\n' || b == b'\r');
    position.line() + skipped.filter(|&&b| b == b'\n').count() as u64
}

/// Reads the data rows after the header: each long enough, with finite numbers, a depth and a
/// speed in the ocean's range, a time in one format; at most `max_rows` rows ([`MAX_CELLS`]),
/// refused before more are held. `text` is what `reader` reads, for line numbers and the first
/// allocation.
fn read_rows(
    name: &str,
    header: &Header,
    reader: &mut Reader<RecordLimited<'_>>,
    text: &[u8],
    max_rows: usize,
) -> Result<Rows, CurrentsError> {
    // Rows are about 24 bytes or more of text.
    let capacity = (text.len() / 24).min(max_rows);
    let mut out = Rows { rows: Vec::with_capacity(capacity), labels: vec![] };
    // Labels by time, so that shuffled rows keep one label per time, not one per row.
    let mut label_of_time: HashMap<u64, u32> = HashMap::new();
    // The previous row's time text, hours and label: consecutive rows mostly share a time.
    let mut last_text: Vec<u8> = Vec::new();
    let mut last: Option<(f64, u32)> = None;
    let mut format: Option<TimeFormat> = None;
    let mut record = ByteRecord::new();
    let limit = reader.get_ref().limit;
    loop {
        let next = reader.position().clone();
        match reader.read_byte_record(&mut record) {
            Ok(true) => reader.get_mut().record_ended(),
            Ok(false) => break,
            Err(e) => {
                let line = e.position().map_or_else(|| record_line(text, &next), |p| p.line());
                return Err(csv_error(name, &e, Some(line), limit));
            }
        }
        let line = record.position().map_or(0, |p| record_line(text, p));
        if record.len() == 1 && record[0].is_empty() {
            continue; // a blank line
        }
        if record.len() > MAX_COLUMNS {
            return Err(CurrentsError::TooManyColumns(at(name, Some(line)), MAX_COLUMNS));
        }
        if record.len() < header.fields {
            return Err(CurrentsError::ShortRow {
                at: at(name, Some(line)),
                expected: header.fields,
                got: record.len(),
            });
        }
        if out.rows.len() >= max_rows {
            return Err(CurrentsError::TooManyRows(at(name, Some(line)), max_rows));
        }
        let (depth_m, speed_m_s) = depth_and_speed(name, header, &record, line)?;
        let time_text = &record[header.time];
        let (time_h, label) = match last {
            Some(known) if last_text.as_slice() == time_text => known,
            _ => {
                let text = std::str::from_utf8(time_text).unwrap_or("");
                let bad_time =
                    || CurrentsError::BadTime(header.locate(name, line, header.time), echo(text));
                let (t, this_format) = parse_time(text).ok_or_else(bad_time)?;
                if format.get_or_insert(this_format) != &this_format {
                    let at = header.locate(name, line, header.time);
                    return Err(CurrentsError::MixedTimeFormats(at));
                }
                let t = t + 0.0;
                let label = *label_of_time.entry(t.to_bits()).or_insert_with(|| {
                    out.labels.push(text.to_string());
                    (out.labels.len() - 1) as u32
                });
                last_text.clear();
                last_text.extend_from_slice(time_text);
                last = Some((t, label));
                (t, label)
            }
        };
        let line = u32::try_from(line).unwrap_or(u32::MAX);
        if out.rows.len() == out.rows.capacity() {
            // Grow by doubling, but never past the limit: at most max_rows rows are ever held.
            let extra = out.rows.capacity().max(1024).min(max_rows - out.rows.len());
            out.rows.reserve_exact(extra);
        }
        out.rows.push(Row { time_h, depth_m, speed_m_s, line, label });
    }
    Ok(out)
}

/// Groups the rows into steps (by time) and bins (by depth): one row per (time, depth), every
/// time with the bins of the first; then builds the field with [`CurrentField::new`] and
/// locates any rule it breaks at the row, or the first row of the time stamp, concerned.
fn assemble(name: &str, header: &Header, rows: Rows) -> Result<CurrentField, CurrentsError> {
    let Rows { mut rows, mut labels } = rows;
    if rows.is_empty() {
        return Err(CurrentsError::Empty(at(name, None)));
    }
    let line_at = |line: u32| Some(u64::from(line));
    rows.sort_unstable_by(|a, b| {
        a.time_h
            .total_cmp(&b.time_h)
            .then(a.depth_m.total_cmp(&b.depth_m))
            .then(a.line.cmp(&b.line))
    });
    let label_of = |row: &Row| &labels[row.label as usize];
    for pair in rows.windows(2) {
        if pair[0].time_h == pair[1].time_h && pair[0].depth_m == pair[1].depth_m {
            return Err(CurrentsError::Duplicate {
                at: at(name, line_at(pair[1].line)),
                time: echo(label_of(&pair[1])),
                depth_m: pair[1].depth_m,
                first_line: u64::from(pair[0].line),
            });
        }
    }

    // Group by time; every time must have exactly the bins of the first.
    let groups: Vec<&[Row]> = rows.chunk_by(|a, b| a.time_h == b.time_h).collect();
    let first_line_of = |g: &[Row]| u64::from(g.iter().map(|r| r.line).min().unwrap_or(0));
    let bins: Vec<f64> = groups[0].iter().map(|r| r.depth_m).collect();
    for group in &groups[1..] {
        if group.len() == bins.len() && group.iter().zip(&bins).all(|(r, &b)| r.depth_m == b) {
            continue;
        }
        let mine: Vec<f64> = group.iter().map(|r| r.depth_m).collect();
        let (lacking, depth_m) = match bins.iter().find(|b| !mine.contains(b)) {
            Some(&b) => (*group, b),
            None => {
                let extra = mine.iter().find(|d| !bins.contains(d)).copied().unwrap_or(mine[0]);
                (groups[0], extra)
            }
        };
        return Err(CurrentsError::MissingBin {
            at: header.locate(name, first_line_of(lacking), header.time),
            time: echo(label_of(&lacking[0])),
            depth_m,
        });
    }

    let field = CurrentField::new(
        // Moved, not copied: one label per step, so a copy would double them at the peak.
        groups.iter().map(|g| std::mem::take(&mut labels[g[0].label as usize])).collect(),
        groups.iter().map(|g| g[0].time_h).collect(),
        bins,
        rows.iter().map(|r| r.speed_m_s).collect(),
    );
    field.map_err(|e| {
        let n = groups[0].len();
        let time_at = |step: usize| header.locate(name, first_line_of(groups[step]), header.time);
        let location = match &e {
            FieldError::Shape { .. }
            | FieldError::TooFewSteps(_)
            | FieldError::TooFewBins(_)
            | FieldError::Origin { .. } => at(name, None),
            FieldError::NoCurrent => Location {
                column: Some((
                    header.speed_column() + 1,
                    header.column_name(header.speed_column()),
                )),
                ..at(name, None)
            },
            FieldError::BinDepth { bin, .. } => {
                header.locate(name, u64::from(rows[*bin].line), header.depth)
            }
            FieldError::Time { step, .. }
            | FieldError::NonPositiveStep { step, .. }
            | FieldError::NonUniformStep { step, .. } => time_at(*step),
            FieldError::StepTooShort { .. } => time_at(1),
            FieldError::Speed { step, bin, .. } => {
                let line = u64::from(rows[step * n + bin].line);
                header.locate(name, line, header.speed_column())
            }
        };
        CurrentsError::Field(location, e)
    })
}

#[cfg(test)]
mod tests;
