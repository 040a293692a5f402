//! CF time coordinates: `UNIT since EPOCH` under a calendar, read exactly (an epoch to the
//! nanosecond, its time-zone offset applied).

use chrono::NaiveDate;

use super::CfError;
use crate::input::echo;

/// A CF time coordinate's `units`: raw values are `seconds_per_unit` seconds from the epoch.
///
/// The epoch is an exact instant, `epoch_unix_s + epoch_subsec_ns / 1e9` seconds since
/// 1970-01-01T00:00:00Z (its time-zone offset applied).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeUnits {
    /// Length of one unit of the raw values, s (1e-9 for nanoseconds to 86400 for days).
    pub seconds_per_unit: f64,
    /// Whole seconds of the epoch since 1970-01-01T00:00:00Z (negative before).
    pub epoch_unix_s: i64,
    /// Nanoseconds of the epoch after `epoch_unix_s`, below 1e9.
    pub epoch_subsec_ns: u32,
}

impl TimeUnits {
    /// The epoch in hours since 1970-01-01T00:00:00Z: whole hours exactly, plus the fraction of
    /// an hour, so one rounding in all.
    pub fn epoch_unix_h(&self) -> f64 {
        let hours = self.epoch_unix_s.div_euclid(3600);
        let rest_s = self.epoch_unix_s.rem_euclid(3600);
        hours as f64 + (rest_s as f64 + f64::from(self.epoch_subsec_ns) * 1e-9) / 3600.0
    }

    /// The raw time `value` in hours since 1970-01-01T00:00:00Z. A value that is not finite
    /// gives a value that is not finite (the field's validation refuses it).
    pub fn unix_hours(&self, value: f64) -> f64 {
        self.epoch_unix_h() + value * self.seconds_per_unit / 3600.0
    }
}

/// The times a file octcd writes can hold, in hours since 1970-01-01T00:00:00Z: the dates of
/// years 0 to 9999, from 0000-01-01T00:00:00Z up to 10000-01-01T00:00:00Z (excluded), the years
/// an RFC 3339 stamp and a CF epoch have four digits for. Every time the long CSV reader takes
/// is in it, plain hours counted from 1970 as `currents --out` writes them (docs/cli.md
/// "Current data"), so that what octcd reads it can write, and read back.
pub const WRITABLE_TIMES_H: std::ops::Range<f64> = -17_268_672.0..70_389_528.0;

/// The rule of [`WRITABLE_TIMES_H`], in words.
pub const WRITABLE_TIMES_RULE: &str = "is not a date of the years 0 to 9999 (plain hours count \
     from 1970-01-01), the times a file octcd writes holds (RFC 3339 stamps, CF epochs)";

/// `--time-units`: what a long CSV's numeric times count, in CF's spelling (`seconds since
/// 1970-01-01`), read by [`parse_time_units`] under the proleptic Gregorian calendar, the one
/// the CSV's dates are read in. Kept with its text, which the request serializes.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct NumericTimeUnits {
    /// The units as given.
    pub text: String,
    /// What they read as.
    pub units: TimeUnits,
}

impl std::str::FromStr for NumericTimeUnits {
    type Err = CfError;

    fn from_str(text: &str) -> Result<Self, CfError> {
        let units = parse_time_units(text, Some("proleptic_gregorian"))?;
        Ok(NumericTimeUnits { text: text.trim().to_string(), units })
    }
}

impl TryFrom<String> for NumericTimeUnits {
    type Error = CfError;

    fn try_from(text: String) -> Result<Self, CfError> {
        text.parse()
    }
}

impl From<NumericTimeUnits> for String {
    fn from(units: NumericTimeUnits) -> String {
        units.text
    }
}

/// The first day of the Gregorian calendar: the standard (mixed Julian/Gregorian) calendar
/// counts the days before it as Julian dates.
const GREGORIAN_START: (i32, u32, u32) = (1582, 10, 15);

/// Reads CF time `units` (`UNIT since EPOCH`, case-insensitive) under `calendar` (None is CF's
/// default, standard).
///
/// UNIT is nanoseconds to days in their UDUNITS spellings (`ns`, `us`, `µs`, `ms`, `msec`, `s`,
/// `sec`, `min`, `h`, `hr`, `d`, singular and plural names); weeks, months and years are refused.
/// EPOCH is `Y-M-D`, then optionally a time `h:m[:s[.fraction]]` after `T` or spaces (fields of
/// one or two digits; digits of the fraction past nanoseconds are dropped), then optionally a
/// time zone: `Z`, `UTC`, `GMT`, `±hh[:mm]`, `±hhmm`, or after a time an unsigned `hh[:mm]` as
/// UDUNITS writes it. The offset is applied: 00:00 at -05:00 is 05:00 UTC. The calendars
/// standard and gregorian refuse an epoch dated before 1582-10-15 (a Julian date there);
/// proleptic_gregorian accepts it.
pub fn parse_time_units(units: &str, calendar: Option<&str>) -> Result<TimeUnits, CfError> {
    let refuse = |reason: String| CfError::TimeUnits { units: echo(units), reason };
    let proleptic = match calendar.map(|c| c.trim().to_ascii_lowercase()).as_deref() {
        None | Some("standard" | "gregorian") => false,
        Some("proleptic_gregorian") => true,
        Some(_) => return Err(CfError::Calendar(echo(calendar.unwrap_or_default()))),
    };
    let form = || "expected `UNIT since EPOCH`, e.g. `hours since 1970-01-01 00:00:00`".to_string();
    let (unit, rest) =
        units.trim().split_once(char::is_whitespace).ok_or_else(|| refuse(form()))?;
    let (since, epoch) =
        rest.trim_start().split_once(char::is_whitespace).ok_or_else(|| refuse(form()))?;
    if !since.eq_ignore_ascii_case("since") {
        return Err(refuse(form()));
    }
    let seconds_per_unit = match unit.to_lowercase().as_str() {
        "nanosecond" | "nanoseconds" | "ns" => 1e-9,
        "microsecond" | "microseconds" | "us" | "µs" | "μs" => 1e-6,
        "millisecond" | "milliseconds" | "ms" | "msec" => 1e-3,
        "second" | "seconds" | "sec" | "secs" | "s" => 1.0,
        "minute" | "minutes" | "min" | "mins" => 60.0,
        "hour" | "hours" | "hr" | "hrs" | "h" => 3600.0,
        "day" | "days" | "d" => 86400.0,
        "month" | "months" => {
            return Err(refuse(
                "a month has no fixed length in CF; use days, hours, minutes or seconds".into(),
            ));
        }
        "year" | "years" | "yr" | "yrs" => {
            return Err(refuse(
                "a year has no fixed length in CF; use days, hours, minutes or seconds".into(),
            ));
        }
        "week" | "weeks" => {
            return Err(refuse(
                "octcd reads units of nanoseconds to days; write weeks as days".into(),
            ));
        }
        _ => {
            return Err(refuse(format!(
                "`{}` is not a time unit octcd reads (nanoseconds to days)",
                echo(unit)
            )));
        }
    };
    let epoch = epoch.trim();
    let parsed = parse_epoch(epoch)
        .map_err(|problem| refuse(format!("the epoch `{}` {problem}", echo(epoch))))?;
    if !proleptic && parsed.date < gregorian_start() {
        return Err(refuse(format!(
            "the epoch is before 1582-10-15, a Julian date in the {} calendar (mixed \
             Julian/Gregorian), which shifts dates before then; only proleptic_gregorian is read \
             there",
            calendar.map_or("default (standard)".to_string(), |c| format!("`{}`", echo(c)))
        )));
    }
    Ok(TimeUnits {
        seconds_per_unit,
        epoch_unix_s: parsed.unix_s,
        epoch_subsec_ns: parsed.subsec_ns,
    })
}

/// 1582-10-15 as a date.
fn gregorian_start() -> NaiveDate {
    let (y, m, d) = GREGORIAN_START;
    NaiveDate::from_ymd_opt(y, m, d).unwrap_or(NaiveDate::MIN)
}

/// An epoch read by [`parse_epoch`].
struct Epoch {
    /// The date as written (before the time-zone offset).
    date: NaiveDate,
    /// Whole seconds since 1970-01-01T00:00:00Z, offset applied.
    unix_s: i64,
    /// Nanoseconds after `unix_s`.
    subsec_ns: u32,
}

/// A cursor over the bytes of an epoch, lowercased.
struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Cursor<'_> {
    fn peek(&self) -> Option<u8> {
        self.bytes.get(self.at).copied()
    }

    fn done(&self) -> bool {
        self.at >= self.bytes.len()
    }

    fn eat(&mut self, byte: u8) -> bool {
        let hit = self.peek() == Some(byte);
        if hit {
            self.at += 1;
        }
        hit
    }

    fn eat_word(&mut self, word: &str) -> bool {
        let hit = self.bytes.get(self.at..).is_some_and(|rest| rest.starts_with(word.as_bytes()));
        if hit {
            self.at += word.len();
        }
        hit
    }

    /// Skips whitespace; whether there was any.
    fn spaces(&mut self) -> bool {
        let start = self.at;
        while self.peek().is_some_and(|b| b.is_ascii_whitespace()) {
            self.at += 1;
        }
        self.at > start
    }

    /// One to `max` digits: their value and count, None if there is no digit.
    fn digits(&mut self, max: usize) -> Option<(u32, usize)> {
        let mut value = 0u32;
        let mut count = 0;
        while count < max
            && let Some(b) = self.peek().filter(u8::is_ascii_digit)
        {
            value = value * 10 + u32::from(b - b'0');
            count += 1;
            self.at += 1;
        }
        (count > 0).then_some((value, count))
    }

    /// The digits of a decimal fraction as nanoseconds (digits past the ninth dropped), None if
    /// there is no digit.
    fn fraction_ns(&mut self) -> Option<u32> {
        let (mut ns, mut places) = (0u32, 0);
        let start = self.at;
        while let Some(b) = self.peek().filter(u8::is_ascii_digit) {
            if places < 9 {
                ns = ns * 10 + u32::from(b - b'0');
                places += 1;
            }
            self.at += 1;
        }
        (self.at > start).then(|| ns * 10u32.pow(9 - places))
    }
}

/// What an epoch that is not a date looks like, in words.
const EPOCH_FORM: &str =
    "is not a date `YYYY-MM-DD[ hh:mm[:ss[.f]]][ zone]` (zone Z, UTC, GMT, +hh:mm, +hhmm)";

/// Reads a CF epoch (see [`parse_time_units`]); the error says what is wrong with it.
fn parse_epoch(text: &str) -> Result<Epoch, &'static str> {
    let lower = text.to_ascii_lowercase();
    let mut c = Cursor { bytes: lower.as_bytes(), at: 0 };
    let (year, _) = c.digits(4).ok_or(EPOCH_FORM)?;
    let (month, day) = match (c.eat(b'-'), c.digits(2), c.eat(b'-'), c.digits(2)) {
        (true, Some((month, _)), true, Some((day, _))) => (month, day),
        _ => return Err(EPOCH_FORM),
    };
    let date = i32::try_from(year)
        .ok()
        .and_then(|y| NaiveDate::from_ymd_opt(y, month, day))
        .ok_or("names a day that does not exist")?;
    let t = c.eat(b't');
    let spaced = c.spaces();
    let (mut second_of_day, mut subsec_ns) = (0, 0);
    let mut timed = false;
    if (t || spaced) && c.peek().is_some_and(|b| b.is_ascii_digit()) {
        let (h, m) = match (c.digits(2), c.eat(b':'), c.digits(2)) {
            (Some((h, _)), true, Some((m, _))) => (h, m),
            _ => return Err(EPOCH_FORM),
        };
        let mut s = 0;
        if c.eat(b':') {
            s = c.digits(2).ok_or(EPOCH_FORM)?.0;
            if c.eat(b'.') {
                subsec_ns = c.fraction_ns().ok_or(EPOCH_FORM)?;
            }
        }
        if h > 23 || m > 59 || s > 59 {
            return Err("has an hour, minute or second out of range");
        }
        second_of_day = i64::from(h * 3600 + m * 60 + s);
        timed = true;
    } else if t {
        return Err(EPOCH_FORM);
    }
    let offset_s = parse_zone(&mut c, timed)?;
    c.spaces();
    if !c.done() {
        return Err(EPOCH_FORM);
    }
    // NaiveDate's default is 1970-01-01.
    let days = date.signed_duration_since(NaiveDate::default()).num_days();
    Ok(Epoch { date, unix_s: days * 86_400 + second_of_day - offset_s, subsec_ns })
}

/// Reads the time zone after the date or time, as seconds east of UTC (0 if there is none). An
/// unsigned offset (UDUNITS writes `1990-1-1 0:0:0 5:30` as well as `-6:00`) is read only after
/// a space that follows a time.
fn parse_zone(c: &mut Cursor<'_>, after_time: bool) -> Result<i64, &'static str> {
    let spaced = c.spaces();
    if c.done() || c.eat(b'z') || c.eat_word("utc") || c.eat_word("gmt") {
        return Ok(0);
    }
    let sign = if c.eat(b'+') {
        1
    } else if c.eat(b'-') {
        -1
    } else if spaced && after_time && c.peek().is_some_and(|b| b.is_ascii_digit()) {
        1
    } else {
        return Err(EPOCH_FORM);
    };
    let (h, h_digits) = c.digits(2).ok_or(EPOCH_FORM)?;
    let m = if c.eat(b':') || (h_digits == 2 && c.peek().is_some_and(|b| b.is_ascii_digit())) {
        match c.digits(2) {
            Some((m, 2)) => m,
            _ => return Err(EPOCH_FORM),
        }
    } else {
        0
    };
    if h > 23 || m > 59 {
        return Err("has a time-zone offset out of range (at most 23:59)");
    }
    Ok(sign * i64::from(h * 3600 + m * 60))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn units(text: &str) -> TimeUnits {
        parse_time_units(text, None).unwrap_or_else(|e| panic!("{text}: {e}"))
    }

    fn epoch_s(text: &str) -> i64 {
        units(&format!("seconds since {text}")).epoch_unix_s
    }

    fn refusal(text: &str, calendar: Option<&str>) -> String {
        match parse_time_units(text, calendar) {
            Ok(t) => panic!("{text} accepted as {t:?}"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn every_time_unit_spelling() {
        let families: [(&[&str], f64); 7] = [
            (&["nanosecond", "nanoseconds", "ns", "NS"], 1e-9),
            (&["microsecond", "microseconds", "us", "µs", "μs"], 1e-6),
            (&["millisecond", "milliseconds", "ms", "msec"], 1e-3),
            (&["second", "seconds", "sec", "secs", "s", "Seconds"], 1.0),
            (&["minute", "minutes", "min", "mins"], 60.0),
            (&["hour", "hours", "hr", "hrs", "h", "HOURS"], 3600.0),
            (&["day", "days", "d", "Days"], 86400.0),
        ];
        for (names, seconds) in families {
            for name in names {
                let t = units(&format!("  {name}   SINCE  1970-01-01  "));
                assert_eq!(t.seconds_per_unit, seconds, "{name}");
                assert_eq!((t.epoch_unix_s, t.epoch_subsec_ns), (0, 0), "{name}");
            }
        }
    }

    #[test]
    fn refused_time_units_name_the_unit_and_why() {
        assert_eq!(
            refusal("months since 2000-01-01", None),
            "time units `months since 2000-01-01`: a month has no fixed length in CF; use days, \
             hours, minutes or seconds"
        );
        assert!(refusal("years since 2000-01-01", None).contains("a year has no fixed length"));
        assert!(refusal("weeks since 2000-01-01", None).contains("write weeks as days"));
        assert!(
            refusal("fortnights since 2000-01-01", None)
                .contains("`fortnights` is not a time unit")
        );
        for form in ["hours", "hours since", "hours after 2000-01-01", "", "since 2000-01-01"] {
            assert!(refusal(form, None).contains("expected `UNIT since EPOCH`"), "{form}");
        }
    }

    #[test]
    fn epoch_forms() {
        assert_eq!(epoch_s("1970-01-01"), 0);
        assert_eq!(epoch_s("1970-01-01 00:00:00"), 0);
        assert_eq!(epoch_s("1970-01-01T00:00:00Z"), 0);
        assert_eq!(epoch_s("1970-01-01t00:00:00z"), 0);
        assert_eq!(epoch_s("2000-01-01 00:00:00 UTC"), 946_684_800);
        assert_eq!(epoch_s("2000-01-01 00:00:00 GMT"), 946_684_800);
        assert_eq!(epoch_s("2000-01-01 UTC"), 946_684_800);
        assert_eq!(epoch_s("2000-01-01T00:00:00+00:00"), 946_684_800);
        assert_eq!(epoch_s("1900-01-01 00:00:00Z"), -2_208_988_800);
        assert_eq!(epoch_s("1990-1-1 0:0:0"), 631_152_000);
        assert_eq!(epoch_s("1990-1-1 0:0"), 631_152_000);
        assert_eq!(epoch_s("1970-01-01 01:02"), 3720);
        assert_eq!(epoch_s("1970-01-01    01:02:03"), 3723);
        assert_eq!(epoch_s("1582-10-15"), -12_219_292_800);
        let t = units("seconds since 2020-08-15 00:22:30.001030206");
        assert_eq!((t.epoch_unix_s, t.epoch_subsec_ns), (1_597_450_950, 1_030_206));
        let t = units("seconds since 1970-01-01 00:00:00.5");
        assert_eq!((t.epoch_unix_s, t.epoch_subsec_ns), (0, 500_000_000));
        let t = units("seconds since 1970-01-01 00:00:00.1234567891234");
        assert_eq!((t.epoch_unix_s, t.epoch_subsec_ns), (0, 123_456_789));
    }

    #[test]
    fn time_zone_offsets_are_applied() {
        assert_eq!(epoch_s("2000-01-01 00:00:00 -05:00"), 946_702_800);
        assert_eq!(epoch_s("2000-01-01 00:00:00-05:00"), 946_702_800);
        assert_eq!(epoch_s("2000-01-01T00:00:00-0500"), 946_702_800);
        assert_eq!(epoch_s("1970-01-01 00:00:00 +0530"), -19_800);
        assert_eq!(epoch_s("1970-01-01 00:00:00 +05:30"), -19_800);
        assert_eq!(epoch_s("1970-01-01 00:00:00 0:00"), 0);
        assert_eq!(epoch_s("1970-01-01 00:00:00 -6:00"), 21_600);
        assert_eq!(epoch_s("1970-01-01 00:00:00 +1"), -3600);
        assert_eq!(epoch_s("1970-01-01 00:00:00 5:30"), -19_800);
        assert_eq!(epoch_s("1970-01-01 -05:00"), 18_000);
        let t = units("hours since 2000-01-01 00:00:00 -05:00");
        assert_eq!(t.epoch_unix_s, 946_702_800);
        assert_eq!(t.unix_hours(0.0), 946_702_800.0 / 3600.0);
        // The negative side: a whole hour below zero.
        assert_eq!(units("seconds since 1970-01-01 00:00:00 +01:00").epoch_unix_h(), -1.0);
    }

    #[test]
    fn bad_epochs_are_refused() {
        for epoch in [
            "1970-13-01",
            "1970-02-30",
            "1970-01-01 24:00:00",
            "1970-01-01 00:60",
            "1970-01-01 00:00:60",
            "1970-01-01 00:00:00 +24:00",
            "1970-01-01 00:00:00 +530",
            "1970-01-01 00:00:00.",
            "1970-01-01T",
            "1970-01-01 noon",
            "1970-01-01 00",
            "1970/01/01",
            "19700101",
            "10000-01-01",
            "1970-01-01 00:00:00 EST",
            "1970-01-01 00:00:00Z junk",
            "٣-01-01",
        ] {
            let message = refusal(&format!("days since {epoch}"), None);
            assert!(message.contains("the epoch `"), "{epoch}: {message}");
        }
        // An unsigned offset follows a time, never a date alone (there it would be the time).
        assert!(refusal("days since 1970-01-01 5:30 x", None).contains("the epoch"));
    }

    #[test]
    fn precision_of_nanoseconds() {
        let t = units("nanoseconds since 2020-08-15 00:22:30.001030206");
        assert_eq!(t.seconds_per_unit, 1e-9);
        // Decimal arithmetic: (1597450950 + 0.001030206 + 300) / 3600.
        let expected = 443_736.458_333_619_5;
        assert!((t.unix_hours(3e11) - expected).abs() < 1e-9, "{}", t.unix_hours(3e11));
    }

    #[test]
    fn days_since_1900_with_z() {
        // netcdf-reader's CF parser failed on this one.
        let t = units("days since 1900-01-01 00:00:00Z");
        assert_eq!(t.seconds_per_unit, 86400.0);
        assert_eq!(t.epoch_unix_s, -2_208_988_800);
        // 25567 days from 1900-01-01 is 1970-01-01.
        assert_eq!(t.unix_hours(25567.0), 0.0);
        assert_eq!(t.unix_hours(25567.5), 12.0);
    }

    #[test]
    fn calendars() {
        for calendar in ["standard", "gregorian", "proleptic_gregorian", "Standard", " GREGORIAN "]
        {
            assert!(
                parse_time_units("days since 2000-01-01", Some(calendar)).is_ok(),
                "{calendar}"
            );
        }
        for calendar in
            ["noleap", "365_day", "360_day", "julian", "all_leap", "366_day", "none", "utc", ""]
        {
            assert_eq!(
                refusal("days since 2000-01-01", Some(calendar)),
                format!(
                    "calendar `{calendar}` is not supported (only standard, gregorian and \
                     proleptic_gregorian)"
                )
            );
        }
    }

    #[test]
    fn mixed_calendar_refuses_epochs_before_1582_10_15() {
        for calendar in [None, Some("standard"), Some("gregorian")] {
            let message = refusal("days since 1582-10-14", calendar);
            assert!(message.contains("before 1582-10-15"), "{message}");
            assert!(message.contains("mixed Julian/Gregorian"), "{message}");
            assert!(
                refusal("days since 1000-01-01 00:00:00", calendar).contains("before 1582-10-15")
            );
            assert!(parse_time_units("days since 1582-10-15", calendar).is_ok());
        }
        let t = parse_time_units("days since 1000-01-01", Some("proleptic_gregorian"));
        assert_eq!(t.map(|t| t.epoch_unix_s), Ok(-30_610_224_000));
        let t = parse_time_units("days since 0000-01-01", Some("proleptic_gregorian"));
        assert!(t.is_ok());
    }

    #[test]
    fn writable_times_are_the_years_0_to_9999() {
        let proleptic = |text: &str| {
            parse_time_units(text, Some("proleptic_gregorian")).unwrap().epoch_unix_h()
        };
        let start = proleptic("hours since 0000-01-01T00:00:00Z");
        let end = proleptic("hours since 9999-12-31T23:00:00Z") + 1.0;
        assert_eq!(WRITABLE_TIMES_H, start..end);
    }

    #[test]
    fn numeric_time_units_keep_their_text_and_read_proleptic() {
        let t: NumericTimeUnits = " seconds since 1970-01-01 ".parse().unwrap();
        assert_eq!(t.text, "seconds since 1970-01-01");
        assert_eq!(t.units.seconds_per_unit, 1.0);
        assert_eq!(t.units.unix_hours(1_504_224_000.0), 417_840.0);
        let t: NumericTimeUnits = "days since 1000-01-01".parse().unwrap();
        assert_eq!(t.units.epoch_unix_s, -30_610_224_000);
        let e = "fortnights since 1970-01-01".parse::<NumericTimeUnits>().unwrap_err();
        assert!(e.to_string().contains("`fortnights` is not a time unit"), "{e}");
        let json = serde_json::to_string(&t).unwrap();
        assert_eq!(json, "\"days since 1000-01-01\"");
        assert_eq!(serde_json::from_str::<NumericTimeUnits>(&json).unwrap(), t);
    }
}
