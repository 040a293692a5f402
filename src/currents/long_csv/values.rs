//! The values of a long CSV's cells: numbers, missing values and time stamps.

use chrono::{DateTime, FixedOffset};

/// Powers of ten that are exact in `f64`.
const EXACT_POWERS_OF_TEN: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// `text` as a plain decimal (`-12.5`, `+3`, `0.0210`), when its value is exactly the quotient
/// of two exact `f64` (at most 2^53 in its digits, at most 22 decimals), so that one division
/// rounds it correctly: the same number std's parser gives, a few times faster. `None` for
/// any other form, which std then parses.
#[inline(always)]
fn plain_decimal(text: &[u8]) -> Option<f64> {
    match plain_decimal_at(text, 0) {
        Some((x, end)) if end == text.len() => Some(x),
        _ => None,
    }
}

/// The plain decimal that starts at `text[start]` and ends before the first byte that is
/// neither a digit nor its first point, and where it ends; `None` if it has no digit or is
/// not exact as [`plain_decimal`] says. The field it ends is for the caller to check.
#[inline(always)]
pub(super) fn plain_decimal_at(text: &[u8], start: usize) -> Option<(f64, usize)> {
    let (negative, digits_start) = match text.get(start) {
        Some(b'-') => (true, start + 1),
        Some(b'+') => (false, start + 1),
        _ => (false, start),
    };
    let mut i = digits_start;
    let (mut mantissa, mut point) = (0u64, None);
    loop {
        let byte = text.get(i).copied();
        let is_digit = byte.is_some_and(|b| b.is_ascii_digit());
        if !(is_digit || byte == Some(b'.') && point.is_none()) {
            break;
        }
        // At most 19 digits (and a point) fit a u64.
        if i - digits_start == 19 {
            return None;
        }
        match byte {
            Some(b) if is_digit => mantissa = mantissa * 10 + u64::from(b - b'0'),
            _ => point = Some(i),
        }
        i += 1;
    }
    let chars = i - digits_start;
    let decimals = point.map_or(0, |p| i - p - 1);
    if chars == usize::from(point.is_some()) {
        return None; // no digit
    }
    if mantissa > 1 << 53 || decimals >= EXACT_POWERS_OF_TEN.len() {
        return None;
    }
    // A whole number needs no division.
    let x = match decimals {
        0 => mantissa as f64,
        _ => mantissa as f64 / EXACT_POWERS_OF_TEN[decimals],
    };
    Some((if negative { -x } else { x }, i))
}

/// `text` as a finite number, `-0` read as 0 (so that `-0` and `0` sort and group as one).
#[inline(always)]
pub(super) fn finite_number(text: &[u8]) -> Option<f64> {
    let x = match plain_decimal(text) {
        Some(x) => x,
        None => std_number(text)?,
    };
    // Adding 0 turns -0 into 0.
    x.is_finite().then_some(x + 0.0)
}

/// `text` as std parses a number: exponents, `inf`, long mantissas.
#[inline(never)]
fn std_number(text: &[u8]) -> Option<f64> {
    std::str::from_utf8(text).ok()?.parse::<f64>().ok()
}

/// The texts of a missing value, compared without case; and the empty cell.
const MISSING: [&[u8]; 5] = [b"nan", b"na", b"n/a", b"null", b""];

/// Whether a (trimmed) cell is a missing value: empty, `NaN`, `NA`, `N/A` or `null`, in any
/// case.
pub(super) fn is_missing(text: &[u8]) -> bool {
    text.len() <= 4 && MISSING.iter().any(|m| text.eq_ignore_ascii_case(m))
}

/// How a time stamp is written; a file keeps to one.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(super) enum TimeFormat {
    /// A plain number of hours.
    Hours,
    /// A date and time with a zone: `Z` or an offset such as `-05:00`.
    Zoned {
        /// Whether the offset is other than 0.
        offset: bool,
    },
    /// A date and time without a zone, read as UTC.
    Zoneless,
    /// A number of the units `--time-units` names, since its epoch.
    Counted,
}

impl TimeFormat {
    /// Whether the stamp is a date (with or without a zone), not hours.
    pub fn is_date(self) -> bool {
        self != TimeFormat::Hours
    }
}

/// Hours since 1970 of a parsed date.
fn hours_since_1970(t: &DateTime<FixedOffset>) -> f64 {
    t.timestamp() as f64 / 3600.0 + f64::from(t.timestamp_subsec_nanos()) / 3.6e12
}

/// A time stamp in hours: a plain number of hours (of another unit, for the caller to convert,
/// with `--time-units`); an RFC 3339 date and time with a zone (`T`
/// or a space between them) as hours since 1970 UTC; or a date and time without a zone,
/// `YYYY-MM-DD HH:MM[:SS[.f]]` (`T` or a space), or a date alone, `YYYY-MM-DD`, read as UTC.
pub(super) fn parse_time(text: &str) -> Option<(f64, TimeFormat)> {
    if let Some(hours) = finite_number(text.as_bytes()) {
        return Some((hours, TimeFormat::Hours));
    }
    if let Ok(t) = DateTime::parse_from_rfc3339(text) {
        let offset = t.offset().local_minus_utc() != 0;
        return Some((hours_since_1970(&t), TimeFormat::Zoned { offset }));
    }
    // Without a zone: completed to an RFC 3339 stamp in UTC, so that the two forms read alike.
    let completed = match text.len() {
        10 => format!("{text}T00:00:00Z"),
        16 => format!("{text}:00Z"),
        19.. => format!("{text}Z"),
        _ => return None,
    };
    let t = DateTime::parse_from_rfc3339(&completed).ok()?;
    Some((hours_since_1970(&t), TimeFormat::Zoneless))
}
