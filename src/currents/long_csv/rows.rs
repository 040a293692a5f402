//! The data rows of a long CSV, each checked as it is read (long enough, finite numbers, a
//! depth and a speed in the ocean's range, or a missing speed), and their time stamps, one
//! format per file.

use super::at;
use super::header::{Header, SpeedColumns};
use super::records::{Record, Records, Role};
use super::values::{TimeFormat, finite_number, is_missing, parse_time};
use crate::currents::cf::{TimeUnits, WRITABLE_TIMES_H, WRITABLE_TIMES_RULE};
use crate::currents::{CurrentsError, DepthPositive};
use crate::field::{DEPTH_LIMIT_RULE, SPEED_LIMIT_RULE};
#[cfg(doc)]
use crate::field::{MAX_CELLS, MIN_TIME_STEP_H};
use crate::input::echo;
use crate::model::{MAX_CURRENT_SPEED_M_S, MAX_OCEAN_DEPTH_M};

/// What the rows held besides their values.
#[derive(Debug, Default, Clone)]
pub(super) struct Tally {
    /// Data rows read.
    pub(super) rows: usize,
    /// Speeds missing (empty or NaN cells).
    pub(super) missing: usize,
    /// Whether any speed is given.
    pub(super) valid: bool,
    /// Whether any speed is above 0.
    pub(super) moving: bool,
}

/// One data row's values: its time as written, depth and speed (NaN if missing), checked.
pub(super) struct RowValues<'r> {
    pub(super) line: u64,
    pub(super) time: &'r [u8],
    /// Whether `time` is known to be the previous row's, byte for byte.
    pub(super) same_time: bool,
    pub(super) depth_m: f64,
    pub(super) speed_m_s: f64,
}

/// The data rows after the header, each checked: long enough, finite numbers, a depth and a
/// speed in the ocean's range (or a missing speed); at most `max_rows` rows ([`MAX_CELLS`]),
/// refused before more are held.
pub(super) struct RowReader<'a, 'h> {
    pub(super) name: &'a str,
    pub(super) header: &'h Header,
    pub(super) records: Records<'a>,
    /// The records from the first row, never read: to look at every depth if one is negative.
    pub(super) first_row: Records<'a>,
    /// What each field of the header is, for [`Records::plain_row`]; empty for none.
    pub(super) roles: Vec<Role>,
    /// The time of the last plain row.
    pub(super) last_plain_time: &'a [u8],
    pub(super) depth_positive: DepthPositive,
    pub(super) max_rows: usize,
    pub(super) tally: Tally,
}

impl RowReader<'_, '_> {
    /// The next data row, or `None` after the last.
    #[inline(always)]
    pub(super) fn next_row(&mut self) -> Result<Option<RowValues<'_>>, CurrentsError> {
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
    pub(super) fn plain_row(&mut self) -> Option<RowValues<'a>> {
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
pub(super) fn bad_depth(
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
pub(super) fn short_row(name: &str, header: &Header, record: &Record<'_>) -> CurrentsError {
    CurrentsError::ShortRow {
        at: at(name, Some(record.line)),
        expected: header.fields,
        got: record.len(),
    }
}

/// The error of field `i`, not a finite number.
#[cold]
#[inline(never)]
pub(super) fn bad_number(
    name: &str,
    header: &Header,
    record: &Record<'_>,
    i: usize,
) -> CurrentsError {
    let text = std::str::from_utf8(record.get(i)).unwrap_or("");
    CurrentsError::BadNumber(header.locate(name, record.line, i), echo(text))
}

/// The error of a speed below 0 or above [`MAX_CURRENT_SPEED_M_S`], in `column`; `components`
/// if it is the hypot of u and v.
#[cold]
#[inline(never)]
pub(super) fn bad_speed(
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
    pub(super) fn all_heights(&self, header: &Header) -> bool {
        let mut records = self.starting_at(self.position());
        while let Ok(Some(record)) = records.next_record() {
            if finite_number(record.get(header.depth)).is_some_and(|z| z > 0.0) {
                return false;
            }
        }
        true
    }
}

/// The rule of [`WRITABLE_TIMES_H`] for plain numbers, which are most often seconds or
/// milliseconds read as hours.
const PLAIN_HOURS_RANGE_RULE: &str = "is not a date of the years 0 to 9999, the times a file \
     octcd writes holds: plain numbers are read as hours, so times in seconds or milliseconds \
     since an epoch read as millions of hours; give their units, e.g. --time-units \"seconds \
     since 1970-01-01\"";

/// The time stamps read so far: their format, one per file.
#[derive(Debug, Default)]
pub(super) struct Times {
    pub(super) format: Option<TimeFormat>,
    /// Whether a stamp had an offset other than 0.
    pub(super) offset: bool,
    /// `--time-units`: what numeric times count (else they are hours).
    pub(super) units: Option<TimeUnits>,
}

impl Times {
    /// The time of `text`, at `line`, in hours; refused if not a time or in another format
    /// than the stamps before.
    pub(super) fn parse(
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
        let (t, format) = match (self.units, format) {
            (None, _) => (t, format),
            (Some(units), TimeFormat::Hours) => (units.unix_hours(t), TimeFormat::Counted),
            (Some(_), _) => return Err(CurrentsError::DateWithTimeUnits(here(), echo(text))),
        };
        // Only times a file octcd writes can hold: what it reads, `currents --out` writes,
        // and reads back.
        if !WRITABLE_TIMES_H.contains(&t) {
            return Err(CurrentsError::Implausible {
                at: here(),
                quantity: "time".into(),
                value: t,
                unit: "h since 1970",
                rule: match format {
                    TimeFormat::Hours => PLAIN_HOURS_RANGE_RULE,
                    _ => WRITABLE_TIMES_RULE,
                },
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
