//! Current data (MODEL.md §4): reading the long CSV, validating it, and interpolating it to the
//! planning depth grid.

/// A current field v(z, t) on depth bins z_1 < ... < z_n at uniformly spaced times.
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

impl CurrentField {
    /// Number of time steps.
    pub fn steps(&self) -> usize {
        self.times_h.len()
    }

    /// The speeds of all bins at one step.
    pub fn speeds_at(&self, step: usize) -> &[f64] {
        let n = self.bin_depths_m.len();
        &self.speed_m_s[step * n..(step + 1) * n]
    }
}

use std::fmt;
use std::path::Path;

/// The embedded default dataset: 30 days of hourly synthetic Florida Current from
/// `octcd synth` with the default seed (see `data/README.md`).
pub const EMBEDDED_DEFAULT_CSV: &str = include_str!("../data/florida_current_synthetic.csv");

/// The name under which the embedded dataset appears in reports and errors.
pub const EMBEDDED_DEFAULT_NAME: &str = "embedded:florida_current_synthetic.csv";

/// Time stamps within this many hours of a uniform grid count as uniform (MODEL §4).
pub const TIME_STEP_TOLERANCE_H: f64 = 1e-6;

/// Where in the input a problem is: file, 1-based line and, where it applies, the column.
#[derive(Debug, Clone, PartialEq)]
pub struct Location {
    /// The file as the user named it.
    pub file: String,
    /// 1-based line number, if the problem has one.
    pub line: Option<u64>,
    /// 1-based column number and the column's header name, if the problem has one.
    pub column: Option<(usize, String)>,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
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
    /// The file holds no data at all.
    #[error("{0}: the file is empty")]
    Empty(Location),
    /// The file is not text (NUL bytes or invalid UTF-8).
    #[error("{0}: this is a binary file, not CSV text")]
    Binary(Location),
    /// A required column is not in the header.
    #[error(
        "{0}: missing column `{1}` (expected `time,depth_m,speed_m_s` or `time,depth_m,u_m_s,v_m_s`)"
    )]
    MissingColumn(Location, &'static str),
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
    /// A time stamp that is neither RFC 3339 nor a number of hours.
    #[error("{0}: `{1}` is neither an RFC 3339 time stamp nor a number of hours")]
    BadTime(Location, String),
    /// Some rows give times as RFC 3339 and others as hours.
    #[error("{0}: time stamps mix RFC 3339 and plain hours; use one format")]
    MixedTimeFormats(Location),
    /// A negative speed, or a negative depth.
    #[error("{0}: {1} must not be negative, got {2}")]
    Negative(Location, &'static str, f64),
    /// Two rows with the same time and depth.
    #[error(
        "{at}: duplicate row for time `{time}` at depth {depth_m} m (first at line {first_line})"
    )]
    Duplicate {
        /// Where the second row is.
        at: Location,
        /// Time stamp as written.
        time: String,
        /// Depth, m.
        depth_m: f64,
        /// Line of the first row with this time and depth.
        first_line: u64,
    },
    /// A time stamp lacks a depth bin that another time stamp has.
    #[error("{at}: time `{time}` has no row for depth bin {depth_m} m (other times have one)")]
    MissingBin {
        /// The first row of that time stamp.
        at: Location,
        /// Time stamp as written.
        time: String,
        /// The missing bin, m.
        depth_m: f64,
    },
    /// Time stamps not evenly spaced.
    #[error(
        "{at}: time step of {got_h} h after `{time}`, expected {expected_h} h like the first step"
    )]
    NonUniformStep {
        /// The first row of the offending time stamp.
        at: Location,
        /// The previous time stamp as written.
        time: String,
        /// The first step, h.
        expected_h: f64,
        /// This step, h.
        got_h: f64,
    },
    /// Fewer than two time stamps.
    #[error("{0}: needs at least 2 time steps, found {1}")]
    TooFewSteps(Location, usize),
    /// Fewer than two depth bins.
    #[error("{0}: needs at least 2 depth bins to interpolate, found {1}")]
    TooFewBins(Location, usize),
    /// A CSV-level problem (for example an unterminated quote).
    #[error("{0}: {1}")]
    Csv(Location, String),
}

/// One data row before grouping.
struct Row {
    time_h: f64,
    depth_m: f64,
    speed_m_s: f64,
    line: u64,
    label: u32,
}

/// Time formats, so a file cannot mix them.
#[derive(Clone, Copy, PartialEq)]
enum TimeFormat {
    Hours,
    Rfc3339,
}

impl CurrentField {
    /// Reads and validates a long CSV file (MODEL §4, CONTRACT "Current data").
    pub fn from_path(path: &Path) -> Result<CurrentField, CurrentsError> {
        let name = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|e| {
            CurrentsError::Unreadable(
                Location { file: name.clone(), line: None, column: None },
                e.to_string(),
            )
        })?;
        CurrentField::from_csv_bytes(&name, &bytes)
    }

    /// The embedded default dataset.
    pub fn embedded_default() -> CurrentField {
        CurrentField::from_csv_bytes(EMBEDDED_DEFAULT_NAME, EMBEDDED_DEFAULT_CSV.as_bytes())
            .expect("the embedded default dataset is valid (checked by a test)")
    }

    /// Parses and validates CSV text; `name` is used in error messages.
    pub fn from_csv_bytes(name: &str, bytes: &[u8]) -> Result<CurrentField, CurrentsError> {
        let at = |line: Option<u64>| Location { file: name.to_string(), line, column: None };
        if bytes.iter().all(|b| b.is_ascii_whitespace()) {
            return Err(CurrentsError::Empty(at(None)));
        }
        if let Some(pos) = bytes.iter().position(|&b| b == 0) {
            let line = 1 + bytes[..pos].iter().filter(|&&b| b == b'\n').count() as u64;
            return Err(CurrentsError::Binary(at(Some(line))));
        }
        if let Err(e) = std::str::from_utf8(bytes) {
            let line = 1 + bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count() as u64;
            return Err(CurrentsError::Binary(at(Some(line))));
        }
        let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);

        let mut reader =
            csv::ReaderBuilder::new().flexible(true).trim(csv::Trim::All).from_reader(bytes);
        let header = reader
            .byte_headers()
            .map_err(|e| CurrentsError::Csv(at(Some(1)), e.to_string()))?
            .clone();
        let find = |column: &'static str| header.iter().position(|h| h == column.as_bytes());
        let require = |column: &'static str| {
            find(column).ok_or_else(|| CurrentsError::MissingColumn(at(Some(1)), column))
        };
        let time_col = require("time")?;
        let depth_col = require("depth_m")?;
        // Either a speed column, or both velocity components.
        let speed_cols = match find("speed_m_s") {
            Some(s) => SpeedColumns::Speed(s),
            None => match (find("u_m_s"), find("v_m_s")) {
                (Some(u), Some(v)) => SpeedColumns::Components(u, v),
                (Some(_), None) => return Err(CurrentsError::MissingColumn(at(Some(1)), "v_m_s")),
                (None, Some(_)) => return Err(CurrentsError::MissingColumn(at(Some(1)), "u_m_s")),
                (None, None) => return Err(CurrentsError::MissingColumn(at(Some(1)), "speed_m_s")),
            },
        };
        let column_name = |i: usize| std::str::from_utf8(&header[i]).unwrap_or("?").to_string();
        let locate = |line: u64, i: usize| Location {
            file: name.to_string(),
            line: Some(line),
            column: Some((i + 1, column_name(i))),
        };

        let mut rows: Vec<Row> = Vec::with_capacity(bytes.len() / 24);
        let mut labels: Vec<String> = Vec::new();
        let mut last_time: Option<(Vec<u8>, f64)> = None;
        let mut format: Option<(TimeFormat, u64)> = None;
        let mut record = csv::ByteRecord::new();
        loop {
            match reader.read_byte_record(&mut record) {
                Ok(true) => {}
                Ok(false) => break,
                Err(e) => {
                    let line = e.position().map(|p| p.line());
                    return Err(CurrentsError::Csv(at(line), e.to_string()));
                }
            }
            let line = record.position().map_or(0, |p| p.line());
            if record.len() == 1 && record[0].is_empty() {
                continue; // a blank line
            }
            if record.len() < header.len() {
                return Err(CurrentsError::ShortRow {
                    at: at(Some(line)),
                    expected: header.len(),
                    got: record.len(),
                });
            }
            let number = |i: usize| -> Result<f64, CurrentsError> {
                let text = std::str::from_utf8(&record[i]).unwrap_or("");
                match text.parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(x),
                    _ => Err(CurrentsError::BadNumber(locate(line, i), text.to_string())),
                }
            };
            let depth_m = number(depth_col)?;
            if depth_m < 0.0 {
                return Err(CurrentsError::Negative(
                    locate(line, depth_col),
                    "depth_m (positive down)",
                    depth_m,
                ));
            }
            let speed_m_s = match speed_cols {
                SpeedColumns::Speed(s) => {
                    let speed = number(s)?;
                    if speed < 0.0 {
                        return Err(CurrentsError::Negative(locate(line, s), "speed", speed));
                    }
                    speed
                }
                SpeedColumns::Components(u, v) => number(u)?.hypot(number(v)?),
            };
            let time_text = &record[time_col];
            let time_h = match &last_time {
                Some((text, t)) if text.as_slice() == time_text => *t,
                _ => {
                    let text = std::str::from_utf8(time_text).unwrap_or("");
                    let (t, this_format) = parse_time(text).ok_or_else(|| {
                        CurrentsError::BadTime(locate(line, time_col), text.to_string())
                    })?;
                    match format {
                        None => format = Some((this_format, line)),
                        Some((f, _)) if f != this_format => {
                            return Err(CurrentsError::MixedTimeFormats(locate(line, time_col)));
                        }
                        Some(_) => {}
                    }
                    labels.push(text.to_string());
                    last_time = Some((time_text.to_vec(), t));
                    t
                }
            };
            rows.push(Row { time_h, depth_m, speed_m_s, line, label: (labels.len() - 1) as u32 });
        }
        if rows.is_empty() {
            return Err(CurrentsError::Empty(at(None)));
        }

        rows.sort_unstable_by(|a, b| {
            a.time_h
                .total_cmp(&b.time_h)
                .then(a.depth_m.total_cmp(&b.depth_m))
                .then(a.line.cmp(&b.line))
        });
        for pair in rows.windows(2) {
            if pair[0].time_h == pair[1].time_h && pair[0].depth_m == pair[1].depth_m {
                return Err(CurrentsError::Duplicate {
                    at: at(Some(pair[1].line)),
                    time: labels[pair[1].label as usize].clone(),
                    depth_m: pair[1].depth_m,
                    first_line: pair[0].line,
                });
            }
        }

        // Group by time; every time must have exactly the bins of the first.
        let groups: Vec<&[Row]> = rows.chunk_by(|a, b| a.time_h == b.time_h).collect();
        let first_line_of = |g: &[Row]| g.iter().map(|r| r.line).min().unwrap_or(0);
        let label_of = |g: &[Row]| labels[g[0].label as usize].clone();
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
                at: locate(first_line_of(lacking), time_col),
                time: label_of(lacking),
                depth_m,
            });
        }
        if groups.len() < 2 {
            return Err(CurrentsError::TooFewSteps(at(None), groups.len()));
        }
        if bins.len() < 2 {
            return Err(CurrentsError::TooFewBins(at(None), bins.len()));
        }
        let t0 = groups[0][0].time_h;
        let dt_h = groups[1][0].time_h - t0;
        for pair in groups.windows(2) {
            let got_h = pair[1][0].time_h - pair[0][0].time_h;
            if (got_h - dt_h).abs() > TIME_STEP_TOLERANCE_H {
                return Err(CurrentsError::NonUniformStep {
                    at: locate(first_line_of(pair[1]), time_col),
                    time: label_of(pair[0]),
                    expected_h: dt_h,
                    got_h,
                });
            }
        }
        Ok(CurrentField {
            time_labels: groups.iter().map(|g| label_of(g)).collect(),
            times_h: groups.iter().map(|g| g[0].time_h - t0).collect(),
            dt_h,
            bin_depths_m: bins,
            speed_m_s: rows.iter().map(|r| r.speed_m_s).collect(),
        })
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

#[derive(Clone, Copy)]
enum SpeedColumns {
    Speed(usize),
    Components(usize, usize),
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
