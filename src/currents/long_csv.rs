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
    let Rows { mut rows, labels } = rows;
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
        groups.iter().map(|g| label_of(&g[0]).clone()).collect(),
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
mod tests {
    use super::*;

    fn reader(text: &str) -> Reader<RecordLimited<'_>> {
        csv_reader(text.as_bytes(), MAX_RECORD_BYTES)
    }

    fn header_of(text: &str) -> Result<Header, CurrentsError> {
        Header::read("h.csv", text.as_bytes(), &mut reader(text))
    }

    /// Rows of `body` under the header `time,depth_m,speed_m_s`.
    fn rows_of(body: &str) -> Result<Rows, CurrentsError> {
        let text = format!("time,depth_m,speed_m_s\n{body}");
        let mut r = reader(&text);
        let header = Header::read("r.csv", text.as_bytes(), &mut r).unwrap();
        read_rows("r.csv", &header, &mut r, text.as_bytes(), MAX_CELLS)
    }

    #[test]
    fn text_checks_catch_empty_binary_and_bad_utf8_with_the_line() {
        assert!(matches!(check_text("t", b" \n\t"), Err(CurrentsError::Empty(_))));
        match check_text("t", b"time\n0\n1\0") {
            Err(CurrentsError::Binary(l)) => assert_eq!(l.line, Some(3)),
            other => panic!("{other:?}"),
        }
        match check_text("t", b"time\n\xff") {
            Err(CurrentsError::Binary(l)) => assert_eq!(l.line, Some(2)),
            other => panic!("{other:?}"),
        }
        assert_eq!(check_text("t", b"\xEF\xBB\xBFtime").unwrap(), b"time");
        assert_eq!(check_text("t", b"a,b").unwrap(), b"a,b");
    }

    #[test]
    fn header_finds_the_columns_in_any_order() {
        let h = header_of("depth_m, extra ,speed_m_s,time\n").unwrap();
        assert_eq!((h.fields, h.time, h.depth, h.speed), (4, 3, 0, SpeedColumns::Speed(2)));
        let h = header_of("time,v_m_s,depth_m,u_m_s\n").unwrap();
        assert_eq!(h.speed, SpeedColumns::Components(3, 1));
        assert_eq!(
            (h.column_name(3), h.column_name(1), h.column_name(0)),
            ("u_m_s", "v_m_s", "time")
        );
        assert_eq!(h.locate("h.csv", 7, 2).to_string(), "h.csv, line 7, column 3 (depth_m)");
    }

    #[test]
    fn headers_and_rows_of_too_many_fields_are_refused() {
        let wide = format!("time,depth_m,speed_m_s{}\n", ",x".repeat(MAX_COLUMNS - 3));
        assert_eq!(header_of(&wide).unwrap().fields, MAX_COLUMNS);
        let wider = format!("time,depth_m,speed_m_s{}\n", ",x".repeat(MAX_COLUMNS - 2));
        match header_of(&wider) {
            Err(CurrentsError::TooManyColumns(at, MAX_COLUMNS)) => assert_eq!(at.line, Some(1)),
            other => panic!("{other:?}"),
        }
        let row = format!("0,40,1{}\n", ",9".repeat(MAX_COLUMNS - 2));
        match rows_of(&format!("0,40,1\n{row}")) {
            Err(CurrentsError::TooManyColumns(at, MAX_COLUMNS)) => assert_eq!(at.line, Some(3)),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn rows_longer_than_the_limit_are_refused_while_read() {
        // A 40 kB row against a 10 kB limit (plus up to two of the parser's 8 kB buffers).
        let long = "9,".repeat(20_000);
        let text = format!("time,depth_m,speed_m_s\n0,40,1\n{long}\n0,100,1\n");
        let mut r = csv_reader(text.as_bytes(), 10_000);
        let header = Header::read("l.csv", text.as_bytes(), &mut r).unwrap();
        match read_rows("l.csv", &header, &mut r, text.as_bytes(), MAX_CELLS) {
            Err(e @ CurrentsError::LongRow(..)) => {
                assert!(e.to_string().starts_with("l.csv, line 3: a row longer than 10000 bytes"))
            }
            other => panic!("{other:?}"),
        }
        // A quoted newline does not end a row: the limit counts rows, not lines.
        let quoted = format!("0,40,\"{}\"\n", "1\n".repeat(20_000));
        let text = format!("time,depth_m,speed_m_s\n{quoted}");
        let mut r = csv_reader(text.as_bytes(), 10_000);
        let header = Header::read("q.csv", text.as_bytes(), &mut r).unwrap();
        assert!(matches!(
            read_rows("q.csv", &header, &mut r, text.as_bytes(), MAX_CELLS),
            Err(CurrentsError::LongRow(..))
        ));
        // Under the limit, the same rows read.
        let text = format!("time,depth_m,speed_m_s\n0,40,1\n{long}\n0,100,1\n");
        let mut r = csv_reader(text.as_bytes(), 1_000_000);
        let header = Header::read("l.csv", text.as_bytes(), &mut r).unwrap();
        assert!(matches!(
            read_rows("l.csv", &header, &mut r, text.as_bytes(), MAX_CELLS),
            Err(CurrentsError::TooManyColumns(..))
        ));
    }

    #[test]
    fn header_names_the_missing_column() {
        for (text, column) in [
            ("depth_m,speed_m_s\n", "time"),
            ("time,speed_m_s\n", "depth_m"),
            ("time,depth_m\n", "speed_m_s"),
            ("time,depth_m,u_m_s\n", "v_m_s"),
            ("time,depth_m,v_m_s\n", "u_m_s"),
        ] {
            match header_of(text) {
                Err(CurrentsError::MissingColumn(l, c)) => {
                    assert_eq!((l.line, c), (Some(1), column))
                }
                other => panic!("{text}: {other:?}"),
            }
        }
    }

    #[test]
    fn rows_keep_lines_and_share_one_label_per_time() {
        let r = rows_of("1,100,1.5\n\n0,40,1.0\n1,40,1.25\n1.0,160,1\n").unwrap();
        let lines: Vec<u32> = r.rows.iter().map(|row| row.line).collect();
        assert_eq!(lines, [2, 4, 5, 6]);
        assert_eq!(r.labels, ["1", "0"], "`1.0` is the time `1`, labelled as first written");
        assert_eq!(r.rows[3].label, 0);
        assert_eq!((r.rows[0].time_h, r.rows[0].depth_m, r.rows[0].speed_m_s), (1.0, 100.0, 1.5));
    }

    #[test]
    fn a_row_after_blank_lines_is_named_by_its_own_line() {
        let e = rows_of("0,40,1\n\n\r\n\n0,100,fast\n").unwrap_err();
        assert!(e.to_string().contains("line 6, column 3"), "{e}");
        let r = rows_of("\n\n0,40,1\n").unwrap();
        assert_eq!(r.rows[0].line, 4);
    }

    #[test]
    fn rows_reject_bad_values_naming_line_and_column() {
        for (body, line, column, needle) in [
            ("0,40,1\n0,100,fast\n", 3, 3, "fast"),
            ("0,-5,1\n", 2, 2, "negative"),
            ("0,20000,1\n", 2, 2, "deeper than any ocean"),
            ("0,40,-0.5\n", 2, 3, "negative"),
            ("0,40,1e6\n", 2, 3, "above the limit of 10 m/s"),
            ("noon,40,1\n", 2, 1, "noon"),
            ("0,40,1\n2017-09-01T00:00:00Z,40,1\n", 3, 1, "mix"),
        ] {
            let e = rows_of(body).unwrap_err();
            let text = e.to_string();
            assert!(text.contains(&format!("line {line}, column {column}")), "{body}: {text}");
            assert!(text.contains(needle), "{body}: {text}");
        }
        match rows_of("0,40,1\n0,100\n") {
            Err(CurrentsError::ShortRow { at, expected: 3, got: 2 }) => {
                assert_eq!(at.line, Some(3))
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn velocity_components_must_have_a_plausible_hypot() {
        let text = "time,depth_m,u_m_s,v_m_s\n0,40,3,-4\n0,100,1.5e308,1.5e308\n";
        let mut r = reader(text);
        let header = Header::read("uv.csv", text.as_bytes(), &mut r).unwrap();
        let e = read_rows("uv.csv", &header, &mut r, text.as_bytes(), MAX_CELLS)
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 3, column 3 (u_m_s)") && e.contains("hypot"), "{e}");
        assert!(e.contains("inf m/s"), "an overflowing hypot is named as inf: {e}");
        let text = "time,depth_m,u_m_s,v_m_s\n0,40,3,-4\n0,100,0.5,-9.99\n";
        let mut r = reader(text);
        let header = Header::read("uv.csv", text.as_bytes(), &mut r).unwrap();
        let e = read_rows("uv.csv", &header, &mut r, text.as_bytes(), MAX_CELLS)
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 3, column 4 (v_m_s)") && e.contains("of 10.002"), "{e}");
    }

    #[test]
    fn times_parse_as_hours_or_rfc_3339() {
        assert_eq!(parse_time("1.5"), Some((1.5, TimeFormat::Hours)));
        assert_eq!(parse_time("1970-01-01T01:30:00Z"), Some((1.5, TimeFormat::Rfc3339)));
        assert_eq!(parse_time("1970-01-01T02:30:00+01:00"), Some((1.5, TimeFormat::Rfc3339)));
        assert_eq!(parse_time("inf"), None);
        assert_eq!(parse_time("NaN"), None);
        assert_eq!(parse_time("monday"), None);
    }

    fn assembled(body: &str) -> Result<CurrentField, CurrentsError> {
        let header = header_of("time,depth_m,speed_m_s\n").unwrap();
        assemble("a.csv", &header, rows_of(body).unwrap())
    }

    #[test]
    fn assembly_sorts_rows_into_steps_and_bins() {
        let f = assembled("1,100,4\n0,100,2\n1,40,3\n0,40,1\n").unwrap();
        assert_eq!(f.bin_depths_m, [40.0, 100.0]);
        assert_eq!(f.speed_m_s, [1.0, 2.0, 3.0, 4.0]);
        assert_eq!((f.time_labels.clone(), f.dt_h), (vec!["0".to_string(), "1".into()], 1.0));
        // "-0" and "0" are one depth.
        assert!(matches!(
            assembled("0,0,1\n0,-0,1\n"),
            Err(CurrentsError::Duplicate { first_line: 2, .. })
        ));
    }

    #[test]
    fn assembly_locates_what_the_field_rejects() {
        let e = assembled("0,40,1\n0,100,1\n1,40,1\n1,100,1\n3,40,1\n3,100,1\n").unwrap_err();
        assert!(matches!(e, CurrentsError::Field(_, FieldError::NonUniformStep { step: 2, .. })));
        assert!(
            e.to_string().starts_with("a.csv, line 6, column 1 (time): time step of 2 h"),
            "{e}"
        );
        let e = assembled("0,40,1\n0,100,1\n").unwrap_err();
        assert_eq!(e.to_string(), "a.csv: needs at least 2 time steps, found 1");
        let e = assembled("0,40,1\n1,40,1\n").unwrap_err();
        assert_eq!(e.to_string(), "a.csv: needs at least 2 depth bins to interpolate, found 1");
        let e = assembled("0,40,1\n0,100,1\n0.0001,40,1\n0.0001,100,1\n").unwrap_err();
        assert!(
            e.to_string().contains("line 4, column 1 (time)")
                && e.to_string().contains("one second"),
            "{e}"
        );
        assert!(matches!(assembled(""), Err(CurrentsError::Empty(_))));
    }

    #[test]
    fn assembly_names_duplicates_and_missing_bins() {
        let e = assembled("0,40,1\n0,100,1\n1,40,1\n1,100,1\n0,40,2\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "a.csv, line 6: duplicate row for time `0` at depth 40 m (first at line 2)"
        );
        let e = assembled("0,40,1\n0,100,1\n1,40,1\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "a.csv, line 4, column 1 (time): time `1` has no row for depth bin 100 m (other times \
             have one)"
        );
        // A bin the first time lacks is blamed on the first time.
        let e = assembled("0,40,1\n1,40,1\n1,100,1\n").unwrap_err();
        assert!(
            e.to_string()
                .contains("line 2, column 1 (time): time `0` has no row for depth bin 100"),
            "{e}"
        );
    }

    #[test]
    fn too_many_rows_are_refused_before_they_are_held() {
        let text = "time,depth_m,speed_m_s\n0,40,1\n0,100,1\n\n1,40,1\n1,100,1\n";
        let mut r = reader(text);
        let header = Header::read("n.csv", text.as_bytes(), &mut r).unwrap();
        assert_eq!(read_rows("n.csv", &header, &mut r, text.as_bytes(), 4).unwrap().rows.len(), 4);
        let mut r = reader(text);
        let header = Header::read("n.csv", text.as_bytes(), &mut r).unwrap();
        match read_rows("n.csv", &header, &mut r, text.as_bytes(), 3) {
            Err(CurrentsError::TooManyRows(at, 3)) => assert_eq!(at.line, Some(6)),
            other => panic!("{other:?}"),
        }
        // A record at the limit holds 320 MB of rows, no more.
        assert_eq!(std::mem::size_of::<Row>(), 32);
    }
}
