//! A fuzz harness on stable Rust (issue 9): byte-level mutations of valid current data and
//! valid scenarios, run against the library readers. A reader must answer `Ok` or `Err`: never
//! panic, never take long, and keep memory within a small multiple of its input. An `Ok` field
//! or scenario must pass validation again; an `Err` must be one short line without control
//! characters.
//!
//! The cases are sized to run in a few seconds in the dev profile; raise `PROPTEST_CASES` for a
//! longer hunt (`PROPTEST_CASES=20000 cargo test --release --test fuzz`).

use std::time::{Duration, Instant};

use octcd::field::CurrentField;
use octcd::input::{ECHO_MAX_CHARS, MESSAGE_MAX_CHARS};
use octcd::limits::MAX_DEPTH_COUNT;
use octcd::scenario::Scenario;
use proptest::prelude::*;
use proptest::sample::Index;

// ---------------------------------------------------------------------------------------------
// Memory: a counting allocator, per thread, so parallel tests do not blur each other's peaks.

use crate::counting::peak_bytes;

// ---------------------------------------------------------------------------------------------
// Seeds: small valid inputs of every form the readers accept.

/// Hourly hours, `speed_m_s`, 4 steps x 3 bins.
const CSV_HOURS: &str = "time,depth_m,speed_m_s\n\
0,40,1.6\n0,100,1.3\n0,160,1.0\n1,40,1.7\n1,100,1.4\n1,160,1.1\n\
2,40,1.8\n2,100,1.5\n2,160,1.2\n3,40,1.6\n3,100,1.3\n3,160,1.0\n";

/// RFC 3339 and velocity components, an extra column, rows out of order.
const CSV_RFC_UV: &str = "time,depth_m,u_m_s,v_m_s,quality\n\
2017-09-01T01:00:00Z,100,0.84,-1.12,good\n2017-09-01T00:00:00Z,40,0.96,-1.28,good\n\
2017-09-01T00:00:00Z,100,0.78,-1.04,good\n2017-09-01T01:00:00Z,40,1.02,-1.36,good\n\
2017-09-01T00:00:00Z,160,0.6,-0.8,good\n2017-09-01T01:00:00Z,160,0.66,-0.88,good\n\
2017-09-01T02:00:00Z,40,1.08,-1.44,good\n2017-09-01T02:00:00Z,100,0.9,-1.2,good\n\
2017-09-01T02:00:00Z,160,0.72,-0.96,good\n";

/// A byte order mark, CRLF line ends, quotes, spaces and a blank line; 15-minute steps.
const CSV_QUIRKS: &str = "\u{feff}\"time\", depth_m ,speed_m_s\r\n\
\"0\",50,1.2\r\n0,150,0.9\r\n\r\n0.25,50,1.25\r\n0.25,150,0.95\r\n\
0.5, 50 ,1.3\r\n0.5,150,1.0\r\n";

const TOML_FULL: &str = r#"# A scenario with every table.
[constants]
water_density_kg_m3 = 1025.0
max_fill_rate_per_s = 5e-4
power_coefficient = 0.42
min_fill_fraction = 0.05

[design]
rotor_diameter_m = 22.0
generator_rating_kw = 495.3

[planner]
kind = "dp"
horizon_steps = 4
depth_count = 9

[relaxation]
generator_smoothing_kw = 5.0
fill_smoothing = 0.05

[soft]
temperature_kw = 1.0
"#;

const TOML_INLINE: &str = "design = { tank_volume_m3 = 18.824 }\n\
planner = { kind = 'mpc', depth_count = 17 }\n\
[constants]\nnominal_depth_m = 50\nfill_per_depth_per_m = -2.6e-3\n";

// ---------------------------------------------------------------------------------------------
// Mutations.

/// Pieces worth inserting: numbers at and past the edges of f64, formats the readers parse,
/// the CSV and TOML punctuation, control and invisible characters.
const TOKENS: &[&str] = &[
    "1e308",
    "1e309",
    "-1e400",
    "4.9e-324",
    "1e-300",
    "-0",
    "NaN",
    "inf",
    "-inf",
    "+1",
    "0x10",
    "1_000",
    "99999999999999999999999999999999999999",
    "2017-09-01T00:00:00Z",
    "2017-02-30T25:61:61Z",
    "9999-12-31T23:59:59.999999999+23:59",
    "1970-01-01T00:00:00.000000001Z",
    ",",
    "\n",
    "\r",
    "\r\n",
    "\"",
    "\"\"",
    "'",
    "'''",
    "\"\"\"",
    "[",
    "]",
    "[[",
    "{",
    "}",
    "=",
    ".",
    "#",
    "\\",
    "\\u0000",
    "\\U0010FFFF",
    "time",
    "depth_m",
    "speed_m_s",
    "u_m_s",
    "v_m_s",
    "[constants]",
    "[design]",
    "[planner]",
    "kind",
    "depth_count = 1000000000",
    "horizon_steps = 18446744073709551615",
    "\0",
    "\x1b[31m",
    "\x1b]0;title\x07",
    "\x7f",
    "\u{85}",
    "\u{202e}",
    "\u{200b}",
    "\u{feff}",
    "é",
    "\u{10ffff}",
];

#[derive(Debug, Clone)]
enum Mutation {
    Flip { at: Index, bit: u8 },
    Insert { at: Index, bytes: Vec<u8> },
    Delete { at: Index, len: usize },
    Duplicate { from: Index, len: usize, to: Index },
    Splice { at: Index, len: usize, bytes: Vec<u8> },
    Digits { at: Index, digit: u8, count: usize },
    Token { at: Index, token: Index },
    Truncate { at: Index },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    // Mostly printable ASCII, so that most cases get past the text checks to the parser; some
    // of any byte, for the text checks themselves.
    let byte = || prop_oneof![4 => 0x20..0x7fu8, 1 => any::<u8>()];
    let bytes = move || proptest::collection::vec(byte(), 1..8);
    prop_oneof![
        3 => (any::<Index>(), prop_oneof![6 => 0..7u8, 1 => Just(7u8)])
            .prop_map(|(at, bit)| Mutation::Flip { at, bit }),
        2 => (any::<Index>(), bytes()).prop_map(|(at, bytes)| Mutation::Insert { at, bytes }),
        2 => (any::<Index>(), 1..12usize).prop_map(|(at, len)| Mutation::Delete { at, len }),
        2 => (any::<Index>(), 1..40usize, any::<Index>())
            .prop_map(|(from, len, to)| Mutation::Duplicate { from, len, to }),
        2 => (any::<Index>(), 0..8usize, bytes())
            .prop_map(|(at, len, bytes)| Mutation::Splice { at, len, bytes }),
        1 => (any::<Index>(), 0..10u8, 1..3000usize)
            .prop_map(|(at, digit, count)| Mutation::Digits { at, digit, count }),
        4 => (any::<Index>(), any::<Index>()).prop_map(|(at, token)| Mutation::Token { at, token }),
        1 => any::<Index>().prop_map(|at| Mutation::Truncate { at }),
    ]
}

fn apply(input: &mut Vec<u8>, m: &Mutation) {
    let pos = |at: &Index, len: usize| at.index(len + 1);
    match m {
        Mutation::Flip { at, bit } => {
            if !input.is_empty() {
                let i = at.index(input.len());
                input[i] ^= 1 << bit;
            }
        }
        Mutation::Insert { at, bytes } => {
            let i = pos(at, input.len());
            input.splice(i..i, bytes.iter().copied());
        }
        Mutation::Delete { at, len } => {
            let i = pos(at, input.len());
            let end = (i + len).min(input.len());
            input.drain(i..end);
        }
        Mutation::Duplicate { from, len, to } => {
            let i = pos(from, input.len());
            let piece: Vec<u8> = input[i..(i + len).min(input.len())].to_vec();
            let j = pos(to, input.len());
            input.splice(j..j, piece);
        }
        Mutation::Splice { at, len, bytes } => {
            let i = pos(at, input.len());
            let end = (i + len).min(input.len());
            input.splice(i..end, bytes.iter().copied());
        }
        Mutation::Digits { at, digit, count } => {
            let i = pos(at, input.len());
            input.splice(i..i, std::iter::repeat_n(b'0' + digit, *count));
        }
        Mutation::Token { at, token } => {
            let i = pos(at, input.len());
            let token = TOKENS[token.index(TOKENS.len())].as_bytes();
            input.splice(i..i, token.iter().copied());
        }
        Mutation::Truncate { at } => {
            let i = pos(at, input.len());
            input.truncate(i);
        }
    }
}

/// A seed and a few mutations of it.
fn mutated(seeds: &'static [&'static str]) -> impl Strategy<Value = Vec<u8>> {
    (any::<Index>(), proptest::collection::vec(mutation(), 1..4)).prop_map(move |(seed, ms)| {
        let mut input = seeds[seed.index(seeds.len())].as_bytes().to_vec();
        for m in &ms {
            apply(&mut input, m);
        }
        input
    })
}

// ---------------------------------------------------------------------------------------------
// What every answer must look like.

/// Longest error line a current reader may print for this harness's file name: location,
/// at most a few echoes, the rule; a CSV-level message is a foreign one.
const CSV_ERROR_MAX_CHARS: usize = 3 * ECHO_MAX_CHARS + 300;

/// No newline or other control character, no invisible formatting, at most `max_chars`.
fn assert_tidy(message: &str, max_chars: usize) -> Result<(), TestCaseError> {
    prop_assert!(
        !message.chars().any(|c| c.is_control() || matches!(c, '\u{202a}'..='\u{202e}')),
        "control characters in {message:?}"
    );
    let n = message.chars().count();
    prop_assert!(n <= max_chars, "{n} characters: {message}");
    Ok(())
}

/// Generous for the dev profile: the inputs here are a few kB and read in microseconds.
const SLOW: Duration = Duration::from_secs(2);

fn check_currents(input: &[u8]) -> Result<(), TestCaseError> {
    let started = Instant::now();
    let (result, peak) = peak_bytes(|| CurrentField::from_csv_bytes("fuzz.csv", input));
    prop_assert!(started.elapsed() < SLOW, "{:?} for {} bytes", started.elapsed(), input.len());
    // The reader and the resampling hold a small multiple of the input: every bin is checked
    // for its gaps before anything of the planning grid's size is made (docs/model.md §4).
    prop_assert!(peak <= 64 * 1024 + 48 * input.len(), "{peak} bytes held for {}", input.len());
    match result {
        Ok(field) => {
            prop_assert!(field.validate().is_ok(), "{:?}", field.validate());
            prop_assert!(field.steps() >= 2 && !field.bin_depths_m.is_empty());
        }
        Err(e) => assert_tidy(&e.to_string(), CSV_ERROR_MAX_CHARS.max(MESSAGE_MAX_CHARS + 100))?,
    }
    Ok(())
}

fn check_scenario(input: &[u8]) -> Result<(), TestCaseError> {
    let text = String::from_utf8_lossy(input);
    let started = Instant::now();
    let (result, peak) = peak_bytes(|| Scenario::from_toml("fuzz.toml", &text));
    prop_assert!(started.elapsed() < SLOW, "{:?} for {} bytes", started.elapsed(), input.len());
    prop_assert!(peak <= 256 * 1024 + 64 * input.len(), "{peak} bytes held for {}", input.len());
    match result {
        Ok(s) => {
            prop_assert!(s.constants.validate().is_ok());
            prop_assert!(s.constants.validate_design(&s.design()).is_ok());
            prop_assert!((2..=MAX_DEPTH_COUNT).contains(&s.planner.depth_count));
            prop_assert!(s.planner.horizon_steps >= 1);
        }
        Err(e) => assert_tidy(&e.to_string(), MESSAGE_MAX_CHARS + 100)?,
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|n| n.parse().ok()).unwrap_or(3000),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn mutated_current_data_is_read_or_rejected_cleanly(input in mutated(&[CSV_HOURS, CSV_RFC_UV, CSV_QUIRKS])) {
        check_currents(&input)?;
    }

    #[test]
    fn mutated_scenarios_are_read_or_rejected_cleanly(input in mutated(&[TOML_FULL, TOML_INLINE])) {
        check_scenario(&input)?;
    }
}

#[test]
fn the_seeds_are_valid() {
    for seed in [CSV_HOURS, CSV_RFC_UV, CSV_QUIRKS] {
        let field = CurrentField::from_csv_bytes("seed.csv", seed.as_bytes()).unwrap();
        assert!(field.steps() >= 3, "{seed}");
    }
    for seed in [TOML_FULL, TOML_INLINE] {
        Scenario::from_toml("seed.toml", seed).unwrap();
    }
}

// ---------------------------------------------------------------------------------------------
// Large hostile inputs, one of each, for memory and time.

/// Megabytes of digits, fields and rows: each rejected quickly, in memory linear in the input.
/// The factors are the measured ones rounded up: the reader reserves 32 bytes of rows per 24
/// bytes of text, and the parser holds at most one row of MAX_RECORD_BYTES (2 MiB) at 16 bytes
/// a field.
///
/// Bug: a row of two million one-byte fields made the csv parser hold 16 bytes a field (13 bytes
/// per input byte), and a header of as many twice that.
#[test]
fn megabytes_of_digits_are_read_in_bounded_memory() {
    const MB: usize = 1 << 20;
    let digits = "1".repeat(4 * MB);
    let rows = "0,4,1\n".repeat(MB / 8);
    let cases: Vec<(&str, Vec<u8>, usize)> = vec![
        // (what, input, most bytes held per input byte)
        ("digits in a field", format!("{CSV_HOURS}4,40,{digits}\n").into_bytes(), 3),
        ("digits as the header", digits.clone().into_bytes(), 2),
        ("digits as a time", format!("{CSV_HOURS}{digits},40,1\n").into_bytes(), 3),
        ("a header of two million fields", "9,".repeat(2 * MB).into_bytes(), 1),
        (
            "a row of two million fields",
            format!("{CSV_HOURS}{}", "9,".repeat(2 * MB)).into_bytes(),
            6,
        ),
        ("short duplicate rows", format!("time,depth_m,speed_m_s\n{rows}").into_bytes(), 6),
        ("a quote never closed", format!("{CSV_HOURS}\"{digits}").into_bytes(), 3),
    ];
    for (what, input, per_byte) in cases {
        let started = Instant::now();
        let (result, peak) = peak_bytes(|| CurrentField::from_csv_bytes("big.csv", &input));
        let e = result.expect_err(what).to_string();
        assert!(e.chars().count() <= CSV_ERROR_MAX_CHARS, "{what}: {e}");
        assert!(
            peak <= per_byte * input.len(),
            "{what}: {peak} bytes held for {} bytes of input",
            input.len()
        );
        assert!(started.elapsed() < SLOW, "{what}: {:?}", started.elapsed());
    }
    // A scenario just under its limit: one number, and nested arrays (the TOML parser's
    // recursion limit answers; its tokens cost it about 50 bytes per input byte, bounded by
    // MAX_SCENARIO_BYTES).
    for (what, text, per_byte) in [
        (
            "a number of a million digits",
            format!("[planner]\ndepth_count = {}\n", &digits[..MB - 100]),
            8,
        ),
        (
            "nested arrays",
            format!("[constants]\nx = {}{}\n", "[".repeat(400_000), "]".repeat(400_000)),
            64,
        ),
    ] {
        let (result, peak) = peak_bytes(|| Scenario::from_toml("big.toml", &text));
        let e = result.expect_err(what).to_string();
        assert!(e.chars().count() <= MESSAGE_MAX_CHARS + 100, "{what}: {e}");
        assert!(peak <= per_byte * text.len(), "{what}: {peak} bytes held for {}", text.len());
    }
}

/// An endless reader is cut at its limit, and the buffer does not double past it.
///
/// Bug: the readers read with `fs::read`, so an endless input such as `--currents /dev/zero` grew
/// without end.
#[test]
fn an_endless_input_is_held_to_its_limit() {
    use std::io::Read;
    let limit = 8 << 20;
    let endless = std::io::repeat(b'7').take(u64::MAX);
    let (result, peak) = peak_bytes(|| CurrentField::from_reader("endless", endless, limit));
    assert!(result.is_err());
    assert!(peak <= limit as usize + (1 << 20), "{peak} bytes held for a limit of {limit}");
}

/// A stamp a century after the others (found by this harness): every bin has a century-long gap
/// and is refused before a century of hourly steps is made.
///
/// Bug: the resampler built the planning grid before it found every bin's gap too long, so a few
/// rows a century apart held a century of hourly steps before they were refused.
#[test]
fn a_stamp_a_century_late_is_refused_without_making_its_grid() {
    let late = format!("{CSV_HOURS}876000,40,1.6\n876000,100,1.3\n876000,160,1.0\n");
    let (result, peak) = peak_bytes(|| CurrentField::from_csv_bytes("late.csv", late.as_bytes()));
    let e = result.unwrap_err().to_string();
    assert!(e.contains("no bin is usable") && e.contains("--max-gap"), "{e}");
    assert!(peak <= 64 * 1024 + 48 * late.len(), "{peak} bytes held");
}
