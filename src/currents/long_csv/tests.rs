//! Unit tests of the long CSV reader, stage by stage.

use super::*;
use crate::currents::MAX_COLUMNS;

fn options() -> ReadOptions {
    ReadOptions::default()
}

fn read_as(text: &str, options: &ReadOptions) -> Result<(Profiles, Provenance), CurrentsError> {
    read_profiles("r.csv", text.as_bytes(), options)
}

fn read(text: &str) -> Result<(Profiles, Provenance), CurrentsError> {
    read_as(text, &options())
}

/// `body` under the header `time,depth_m,speed_m_s`.
fn rows(body: &str) -> Result<(Profiles, Provenance), CurrentsError> {
    read(&format!("time,depth_m,speed_m_s\n{body}"))
}

fn error(body: &str) -> String {
    rows(body).unwrap_err().to_string()
}

/// The fields of every record of `text`, as strings, with their lines.
fn records_of(text: &str, limit: usize) -> Result<Vec<(u64, Vec<String>)>, CurrentsError> {
    let mut records = Records::new("t.csv", text.as_bytes(), limit);
    let mut out = Vec::new();
    while let Some(r) = records.next_record()? {
        let fields = r.iter().map(|f| String::from_utf8(f.to_vec()).unwrap()).collect();
        out.push((r.line, fields));
    }
    Ok(out)
}

fn fields(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

/// Every field of every line of `text` quoted, so that every record goes through the parser.
fn quoted(text: &str) -> String {
    text.split('\n')
        .map(|line| {
            if line.is_empty() {
                String::new()
            } else {
                line.split(',').map(|f| format!("\"{f}\"")).collect::<Vec<_>>().join(",")
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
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
fn records_are_split_as_the_csv_crate_splits_them() {
    let text =
        "a, b ,c\r\n\r\n\n  \n\"x,1\", \"y\"\"z\" ,\"a\"\"b\" ,w\n\"multi\nline\",2\rlone,cr\nlast";
    let got = records_of(text, MAX_RECORD_BYTES).unwrap();
    assert_eq!(
        got,
        vec![
            (1, fields(&["a", "b", "c"])),
            // A quote inside a field (after its white space) is a character.
            (5, fields(&["x,1", "\"y\"\"z\"", "a\"b", "w"])),
            (6, fields(&["multi\nline", "2"])),
            (7, fields(&["lone", "cr"])),
            (8, fields(&["last"])),
        ]
    );
    // The csv crate reads the same records.
    let mut reader = ::csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(::csv::Trim::All)
        .from_reader(text.as_bytes());
    let theirs: Vec<Vec<String>> = reader
        .records()
        .map(|r| r.unwrap().iter().map(str::to_string).collect::<Vec<_>>())
        .filter(|r| !(r.len() == 1 && r[0].is_empty()))
        .collect();
    let ours: Vec<Vec<String>> = got.into_iter().map(|(_, f)| f).collect();
    assert_eq!(ours, theirs);
}

#[test]
fn records_longer_than_the_limit_are_refused_unquoted_or_quoted() {
    let long = format!("0,40,{}\n0,100,1\n", "9".repeat(100));
    match records_of(&format!("h\n{long}"), 50) {
        Err(e @ CurrentsError::LongRow(..)) => {
            assert_eq!(
                e.to_string(),
                "t.csv, line 2: a row longer than 50 bytes; a row of a long CSV is tens of bytes"
            )
        }
        other => panic!("{other:?}"),
    }
    // A quoted newline does not end a row: the limit counts rows, not lines.
    let quoted_lines = format!("h\n0,40,\"{}\"\n", "1\n".repeat(40));
    assert!(matches!(records_of(&quoted_lines, 50), Err(CurrentsError::LongRow(..))));
    // At the limit exactly, with or without a line end, the row is read.
    let exact = "x".repeat(50);
    assert_eq!(records_of(&format!("{exact}\n"), 50).unwrap()[0].1, [exact.as_str()]);
    assert_eq!(records_of(&exact, 50).unwrap()[0].1, [exact.as_str()]);
    assert_eq!(records_of(&format!("\"{}\"", &exact[2..]), 50).unwrap()[0].1, [&exact[2..]]);
    assert!(matches!(records_of(&format!("{exact}x"), 50), Err(CurrentsError::LongRow(..))));
}

#[test]
fn headers_and_rows_of_too_many_fields_are_refused() {
    let wide = format!("time,depth_m,speed_m_s{}\n", ",x".repeat(MAX_COLUMNS - 3));
    assert_eq!(header_of(&wide, None).unwrap().fields, MAX_COLUMNS);
    let wider = format!("time,depth_m,speed_m_s{}\n", ",x".repeat(MAX_COLUMNS - 2));
    for text in [wider.clone(), quoted(&wider)] {
        match read(&text) {
            Err(CurrentsError::TooManyColumns(at, MAX_COLUMNS)) => assert_eq!(at.line, Some(1)),
            other => panic!("{other:?}"),
        }
    }
    let row = format!("0,40,1{}\n", ",9".repeat(MAX_COLUMNS - 2));
    for body in [format!("0,40,1\n{row}"), quoted(&format!("0,40,1\n{row}"))] {
        match rows(&body) {
            Err(CurrentsError::TooManyColumns(at, MAX_COLUMNS)) => assert_eq!(at.line, Some(3)),
            other => panic!("{other:?}"),
        }
    }
}

fn header_of(text: &str, columns: Option<Columns>) -> Result<Header, CurrentsError> {
    let mut records = Records::new("h.csv", text.as_bytes(), MAX_RECORD_BYTES);
    Header::read("h.csv", &mut records, columns.as_ref())
}

#[test]
fn header_finds_the_columns_in_any_order() {
    let h = header_of("depth_m, extra ,speed_m_s,time\n", None).unwrap();
    assert_eq!((h.fields, h.time, h.depth, h.speed), (4, 3, 0, SpeedColumns::Speed(2)));
    let h = header_of("time,v_m_s,depth_m,u_m_s\n", None).unwrap();
    assert_eq!(h.speed, SpeedColumns::Components(3, 1));
    assert_eq!(
        (h.column_name(3), h.column_name(1), h.column_name(0)),
        ("u_m_s".into(), "v_m_s".into(), "time".into())
    );
    assert_eq!(h.locate("h.csv", 7, 2).to_string(), "h.csv, line 7, column 3 (depth_m)");
    // A pandas index: a first column without a name.
    let h = header_of(",time,depth_m,speed_m_s\n", None).unwrap();
    assert_eq!((h.fields, h.time, h.depth, h.speed), (4, 1, 2, SpeedColumns::Speed(3)));
}

#[test]
fn columns_can_be_named() {
    let named = |time: &str, depth: &str, speed: Option<&str>, u: Option<&str>| Columns {
        time: Some(time.into()),
        depth: Some(depth.into()),
        speed: speed.map(Into::into),
        u: u.map(Into::into),
        v: u.map(|_| "north".into()),
    };
    let h =
        header_of("when,z,spd,speed_m_s\n", Some(named("when", " z ", Some("spd"), None))).unwrap();
    assert_eq!((h.time, h.depth, h.speed), (0, 1, SpeedColumns::Speed(2)));
    assert_eq!(h.locate("h.csv", 2, 2).to_string(), "h.csv, line 2, column 3 (spd)");
    // u and v named: the components, even with a speed column present.
    let h =
        header_of("t,z,east,north,speed_m_s\n", Some(named("t", "z", None, Some("east")))).unwrap();
    assert_eq!(h.speed, SpeedColumns::Components(2, 3));
    // An unknown name is named, with the header's columns.
    let e = header_of("t,z,east\n", Some(named("t", "z", None, Some("east")))).unwrap_err();
    match &e {
        CurrentsError::MissingColumn(at, column, header) => {
            assert_eq!((at.line, column.as_str(), header.as_str()), (Some(1), "north", "t,z,east"))
        }
        other => panic!("{other:?}"),
    }
    assert!(
        e.to_string()
            .starts_with("h.csv, line 1: missing column `north`; the header is `t,z,east`"),
        "{e}"
    );
    // Speed and components both, or one column for two roles, are refused as flags.
    let both = Columns { speed: Some("s".into()), u: Some("u".into()), ..Columns::default() };
    assert!(matches!(header_of("time,depth_m,s,u\n", Some(both)), Err(CurrentsError::Flag(_))));
    let twice = Columns { time: Some("x".into()), depth: Some("x".into()), ..Columns::default() };
    let e = header_of("x,speed_m_s\n", Some(twice)).unwrap_err();
    assert_eq!(e.to_string(), "--columns: column `x` is named for both time and depth");
    let empty = Columns { time: Some(" ".into()), ..Columns::default() };
    assert!(matches!(header_of(",depth_m,speed_m_s\n", Some(empty)), Err(CurrentsError::Flag(_))));
}

#[test]
fn header_names_the_missing_column_and_echoes_the_header() {
    for (text, column) in [
        ("depth_m,speed_m_s\n", "time"),
        ("time,speed_m_s\n", "depth_m"),
        ("time,depth_m\n", "speed_m_s"),
        ("time,depth_m,u_m_s\n", "v_m_s"),
        ("time,depth_m,v_m_s\n", "u_m_s"),
    ] {
        match header_of(text, None) {
            Err(CurrentsError::MissingColumn(l, c, h)) => {
                assert_eq!((l.line, c.as_str(), h.as_str()), (Some(1), column, text.trim_end()))
            }
            other => panic!("{text}: {other:?}"),
        }
    }
    // A hostile header is escaped and cut.
    let hostile = format!("\x1b[31m{}\n", "x,".repeat(500));
    let e = header_of(&hostile, None).unwrap_err().to_string();
    assert!(
        !e.chars().any(char::is_control) && e.contains("\\u{1b}[31m") && e.contains("characters]"),
        "{e}"
    );
    assert!(e.chars().count() < 300, "{e}");
}

#[test]
fn header_refuses_a_column_it_uses_given_twice() {
    for (text, column, places) in [
        ("time,depth_m,speed_m_s,speed_m_s\n", "speed_m_s", (3, 4)),
        ("time,speed_m_s,depth_m,time\n", "time", (1, 4)),
        ("u_m_s,time,depth_m,v_m_s,u_m_s\n", "u_m_s", (1, 5)),
    ] {
        match header_of(text, None) {
            Err(CurrentsError::DuplicateColumn { at, column: c, first, second }) => {
                assert_eq!((at.line, c.as_str(), (first, second)), (Some(1), column, places))
            }
            other => panic!("{text}: {other:?}"),
        }
    }
    // Columns the reader ignores may repeat.
    assert!(header_of("time,depth_m,speed_m_s,note,note\n", None).is_ok());
}

#[test]
fn rows_in_order_become_profiles_without_a_sort() {
    let (p, prov) = rows("0,40,1.0\n0,100,1.5\n1,40,1.25\n1.0,100,1\n").unwrap();
    assert_eq!(p.clock, Clock::Hours);
    assert_eq!((p.times_h.clone(), p.bin_depths_m.clone()), (vec![0.0, 1.0], vec![40.0, 100.0]));
    assert_eq!(p.speed_m_s, [1.0, 1.5, 1.25, 1.0]);
    assert_eq!(
        p.labels,
        Some(vec!["0".into(), "1".into()]),
        "`1.0` is the time `1`, labelled as first written"
    );
    assert_eq!(prov.format, "long CSV");
    assert!(!prov.conventions.iter().any(|c| c.contains("sorted")), "{prov:?}");
    let roles: Vec<(&str, &str)> =
        prov.variables.iter().map(|v| (v.role.as_str(), v.name.as_str())).collect();
    assert_eq!(roles, [("time", "time"), ("depth", "depth_m"), ("speed", "speed_m_s")]);
}

#[test]
fn rows_in_any_order_are_sorted_into_the_same_profiles() {
    let in_order = "0,40,1\n0,100,2\n1,40,3\n1,100,4\n2,40,5\n2,100,6\n";
    let shuffled = "1,100,4\n0,100,2\n2,40,5\n1,40,3\n0,40,1\n2,100,6\n";
    let by_depth = "0,40,1\n1,40,3\n2,40,5\n0,100,2\n1,100,4\n2,100,6\n";
    let (expected, _) = rows(in_order).unwrap();
    for body in [shuffled, by_depth] {
        let (p, prov) = rows(body).unwrap();
        assert_eq!(p, expected, "{body}");
        assert!(prov.conventions.iter().any(|c| c.contains("sorted")), "{prov:?}");
    }
    // Labels stay the first written of each time, whatever the order.
    let (p, _) = rows("1,100,4\n0,100,2\n1.0,40,3\n0,40,1\n").unwrap();
    assert_eq!(p.labels, Some(vec!["0".into(), "1".into()]));
    // "-0" and "0" are one depth.
    let e = rows("0,0,1\n0,-0,1\n").unwrap_err();
    assert!(matches!(e, CurrentsError::Duplicate { first_line: 2, .. }), "{e:?}");
}

#[test]
fn a_time_lacking_a_bin_has_nan_there() {
    // In order: the second time lacks 100 m, the third has an extra 160 m.
    let (p, prov) = rows("0,40,1\n0,100,2\n1,40,3\n2,40,4\n2,100,5\n2,160,6\n").unwrap();
    assert_eq!(p.bin_depths_m, [40.0, 100.0, 160.0]);
    let shown: Vec<String> = p.speed_m_s.iter().map(|v| format!("{v}")).collect();
    assert_eq!(shown, ["1", "2", "NaN", "3", "NaN", "NaN", "4", "5", "6"]);
    assert!(
        prov.conventions.iter().any(|c| c.starts_with("3 (time, depth) cells without a row")),
        "{prov:?}"
    );
    // The first time lacking a bin, and out of order: the same profiles.
    let (p, _) = rows("0,40,1\n1,40,3\n1,100,4\n").unwrap();
    assert_eq!(p.bin_depths_m, [40.0, 100.0]);
    assert!(p.speed_m_s[1].is_nan() && p.speed_m_s[3] == 4.0);
    let (q, _) = rows("1,100,4\n0,40,1\n1,40,3\n").unwrap();
    assert_eq!(format!("{:?}", p.speed_m_s), format!("{:?}", q.speed_m_s));
}

#[test]
fn empty_and_nan_speeds_are_missing_and_counted() {
    for missing in ["", "NaN", "nan", "NA", "n/a", "N/A", "null", "NULL", " nan "] {
        let (p, prov) = rows(&format!("0,40,1\n0,100,{missing}\n1,40,1\n1,100,1\n")).unwrap();
        assert!(p.speed_m_s[1].is_nan(), "{missing:?}");
        assert!(
            prov.conventions.contains(&"1 empty or NaN cells read as missing".to_string()),
            "{prov:?}"
        );
    }
    let uv = "time,depth_m,u_m_s,v_m_s\n0,40,1,\n0,100,NaN,1\n1,40,3,4\n1,100,0,1\n";
    let (p, prov) = read(uv).unwrap();
    assert!(p.speed_m_s[0].is_nan() && p.speed_m_s[1].is_nan() && p.speed_m_s[2] == 5.0);
    assert!(prov.conventions.contains(&"2 empty or NaN cells read as missing".to_string()));
    assert!(prov.conventions.contains(&"speed = hypot(u, v)".to_string()));
    // In time or depth a missing value is an error; so is inf anywhere.
    for (body, needle) in [
        ("0,40,1\n0,NaN,1\n", "line 3, column 2 (depth_m): `NaN` is not a finite number"),
        ("0,40,1\n0,,1\n", "line 3, column 2 (depth_m): `` is not a finite number"),
        ("0,40,1\nNA,100,1\n", "line 3, column 1 (time): `NA` is neither"),
        ("0,40,1\n,100,1\n", "line 3, column 1 (time): `` is neither"),
        ("0,40,inf\n", "line 2, column 3 (speed_m_s): `inf` is not a finite number"),
    ] {
        let e = error(body);
        assert!(e.contains(needle), "{body}: {e}");
    }
}

#[test]
fn a_row_after_blank_lines_is_named_by_its_own_line() {
    let e = error("0,40,1\n\n\r\n\n0,100,fast\n");
    assert!(e.contains("line 6, column 3"), "{e}");
    let e = error("\n\n0,40,fast\n");
    assert!(e.contains("line 4, column 3"), "{e}");
}

#[test]
fn rows_reject_bad_values_naming_line_and_column() {
    for (body, line, column, needle) in [
        ("0,40,1\n0,100,fast\n", 3, 3, "fast"),
        ("0,5,1\n0,-5,1\n", 3, 2, "depth (positive down) must not be negative, got -5"),
        ("0,20000,1\n", 2, 2, "depth_m of 20000 m is deeper than any ocean"),
        ("0,40,-0.5\n", 2, 3, "negative"),
        ("0,40,1e6\n", 2, 3, "above the limit of 10 m/s"),
        ("noon,40,1\n", 2, 1, "noon"),
        ("0,40,1\n1e39,40,1\n", 3, 1, "time of 1e39 h is beyond ±1e10 h"),
        ("-10000000001,40,1\n", 2, 1, "time of -10000000001 h is beyond"),
        ("0,40,1\n2017-09-01T00:00:00Z,40,1\n", 3, 1, "mix dates and plain hours"),
        ("2017-09-01T00:00:00Z,40,1\n2017-09-01 01:00:00,40,1\n", 3, 1, "with a zone"),
        ("2017-09-01 00:00,40,1\n2017-09-01T01:00Z,40,1\n", 3, 1, "neither"),
        ("2017-09-01 00:00,40,1\n2017-09-01T01:00:00-05:00,40,1\n", 3, 1, "with a zone"),
    ] {
        let text = error(body);
        assert!(text.contains(&format!("line {line}, column {column}")), "{body}: {text}");
        assert!(text.contains(needle), "{body}: {text}");
    }
    match rows("0,40,1\n0,100\n") {
        Err(CurrentsError::ShortRow { at, expected: 3, got: 2 }) => {
            assert_eq!(at.line, Some(3))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn every_problem_is_found_alike_in_quoted_and_unquoted_records() {
    let bodies = [
        "0,40,1\n0,100,fast\n",
        "0,40,1\n0,100\n",
        "0,40,1\n\n\n0,100,-1\n",
        "1,40,1\n0,40,1\n1,40,2\n",
        "0,40,1\n0,100,2\n1,40,3\n1,100,4\n",
        "0,40,1\n1,40,\n0,100,2\n1,100,4\n",
        "2017-09-01 00:00:00,40,1\n2017-09-01 00:00:00,100,1\n2017-09-01 01:00:00,40,1\n",
    ];
    for body in bodies {
        let plain = format!("time,depth_m,speed_m_s\n{body}");
        let all_quoted = quoted(&plain);
        let (a, b) = (read(&plain), read(&all_quoted));
        assert_eq!(format!("{a:?}"), format!("{b:?}"), "{all_quoted}");
        let crlf = plain.replace('\n', "\r\n");
        assert_eq!(format!("{a:?}"), format!("{:?}", read(&crlf)), "{crlf:?}");
    }
}

#[test]
fn velocity_components_must_have_a_plausible_hypot() {
    let e = read("time,depth_m,u_m_s,v_m_s\n0,40,3,-4\n0,100,1.5e308,1.5e308\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("line 3, column 3 (u_m_s): hypot(u_m_s, v_m_s) of inf m/s"), "{e}");
    let e = read("time,depth_m,u_m_s,v_m_s\n0,40,3,-4\n0,100,0.5,-9.99\n").unwrap_err().to_string();
    assert!(e.contains("line 3, column 4 (v_m_s)") && e.contains("of 10.002"), "{e}");
    let columns = Columns { u: Some("east".into()), v: Some("north".into()), ..Columns::default() };
    let options = ReadOptions { columns: Some(columns), ..options() };
    let e = read_as("time,depth_m,east,north\n0,40,8,8\n", &options).unwrap_err().to_string();
    assert!(e.contains("column 3 (east): hypot(east, north) of 11.31"), "{e}");
}

#[test]
fn numbers_parse_as_std_parses_them() {
    let cases = [
        "0",
        "-0",
        "+0",
        "1",
        "1.",
        ".5",
        "-.5",
        "+3.25",
        "0.0210",
        "1.0210000000000001",
        "9007199254740992",
        "9007199254740993",
        "123456789012345678",
        "1234567890123456789",
        "0.1",
        "0.2",
        "0.3",
        "2.675",
        "1e5",
        "1E-3",
        "0.0000000000000000000001",
        "00000000000000000001.5",
        "-12.5",
        "179769313486231570000000000000000000000",
        "4.9e-324",
        "1_000",
        "0x10",
        "",
        "-",
        ".",
        "+",
        "1.2.3",
        "--1",
        "1-",
        "nan",
        "inf",
        "-inf",
        "infinity",
    ];
    for text in cases {
        let std = text.parse::<f64>().ok().filter(|x| x.is_finite()).map(|x| x + 0.0);
        assert_eq!(
            finite_number(text.as_bytes()).map(f64::to_bits),
            std.map(f64::to_bits),
            "{text}"
        );
    }
    // Many decimals of the form a long CSV writes.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    for _ in 0..20_000 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let digits = (state % 17) as usize + 1;
        let mantissa = state >> 11;
        let text = format!("{mantissa}");
        let cut = &text[..digits.min(text.len())];
        let point = (state as usize >> 3) % (cut.len() + 1);
        let sign = if state & 4 == 0 { "" } else { "-" };
        let text = format!("{sign}{}.{}", &cut[..point], &cut[point..]);
        let std = text.parse::<f64>().unwrap() + 0.0;
        assert_eq!(finite_number(text.as_bytes()).map(f64::to_bits), Some(std.to_bits()), "{text}");
    }
}

#[test]
fn missing_values_are_the_listed_words_only() {
    for m in ["", "nan", "NaN", "NAN", "na", "NA", "n/a", "N/A", "null", "Null", "NULL"] {
        assert!(is_missing(m.as_bytes()), "{m}");
    }
    for m in ["none", "-", "0", "nanx", "n a", "-nan", "#N/A", "inf"] {
        assert!(!is_missing(m.as_bytes()), "{m}");
    }
}

#[test]
fn times_parse_as_hours_or_dates_with_or_without_a_zone() {
    let zoned = TimeFormat::Zoned { offset: false };
    assert_eq!(parse_time("1.5"), Some((1.5, TimeFormat::Hours)));
    assert_eq!(parse_time("1970-01-01T01:30:00Z"), Some((1.5, zoned)));
    assert_eq!(parse_time("1970-01-01 01:30:00+00:00"), Some((1.5, zoned)));
    assert_eq!(
        parse_time("1970-01-01T02:30:00+01:00"),
        Some((1.5, TimeFormat::Zoned { offset: true }))
    );
    assert_eq!(
        parse_time("1969-12-31T20:30:00-05:00"),
        Some((1.5, TimeFormat::Zoned { offset: true }))
    );
    for zoneless in [
        "1970-01-01 01:30:00",
        "1970-01-01T01:30:00",
        "1970-01-01 01:30",
        "1970-01-01T01:30",
        "1970-01-01 01:30:00.000",
    ] {
        assert_eq!(parse_time(zoneless), Some((1.5, TimeFormat::Zoneless)), "{zoneless}");
    }
    assert_eq!(parse_time("1970-01-02"), Some((24.0, TimeFormat::Zoneless)));
    assert_eq!(parse_time("1970-01-01 01:30:00.5").map(|(t, _)| t), Some(1.5 + 0.5 / 3600.0));
    for bad in [
        "inf",
        "NaN",
        "monday",
        "1970-01-01 01",
        "1970-01-01T01:30:00+01",
        "2017-02-30 00:00",
        "1970-01-01 25:00:00",
        "",
    ] {
        assert_eq!(parse_time(bad), None, "{bad}");
    }
}

/// A pandas `df.to_csv()` of a long frame with a default index: an unnamed index column, stamps
/// `YYYY-MM-DD HH:MM:SS` without a zone, floats as pandas writes them, NaN as empty cells.
const PANDAS: &str = ",time,depth_m,speed_m_s\n\
0,2017-09-01 00:00:00,10.0,1.0210000000000001\n\
1,2017-09-01 00:00:00,15.0,0.998\n\
2,2017-09-01 01:00:00,10.0,1.05\n\
3,2017-09-01 01:00:00,15.0,\n\
4,2017-09-01 02:00:00,10.0,1.07\n\
5,2017-09-01 02:00:00,15.0,1.01\n";

#[test]
fn a_pandas_frame_is_read_as_utc_with_its_gaps() {
    let (p, prov) = read(PANDAS).unwrap();
    assert_eq!(p.clock, Clock::Utc);
    let t0 = 1_504_224_000.0 / 3600.0; // 2017-09-01T00:00:00Z
    assert_eq!(p.times_h, [t0, t0 + 1.0, t0 + 2.0]);
    assert_eq!(p.bin_depths_m, [10.0, 15.0]);
    assert_eq!(p.speed_m_s[0], 1.0210000000000001);
    assert!(p.speed_m_s[3].is_nan());
    assert_eq!(p.labels.as_ref().unwrap()[1], "2017-09-01 01:00:00");
    assert!(prov.conventions.contains(&"times without a zone read as UTC".to_string()), "{prov:?}");
    assert!(prov.conventions.contains(&"1 empty or NaN cells read as missing".to_string()));
    // The same frame with the stamps pandas writes for a UTC index: the same profiles.
    let zoned = PANDAS.replace(":00:00,", ":00:00+00:00,");
    let (q, prov) = read(&zoned).unwrap();
    assert_eq!((q.times_h, q.bin_depths_m), (p.times_h, p.bin_depths_m));
    assert!(
        !prov.conventions.iter().any(|c| c.contains("zone") || c.contains("offset")),
        "{prov:?}"
    );
}

#[test]
fn offsets_are_converted_to_utc() {
    let text = "time,depth_m,speed_m_s\n2017-08-31T19:00:00-05:00,40,1\n2017-08-31T19:00:00-05:00,90,1\n\
                2017-09-01T01:00:00Z,40,1\n2017-09-01T01:00:00Z,90,1\n";
    let (p, prov) = read(text).unwrap();
    let t0 = 1_504_224_000.0 / 3600.0;
    assert_eq!(p.times_h, [t0, t0 + 1.0]);
    assert_eq!(p.labels.unwrap()[0], "2017-08-31T19:00:00-05:00");
    assert!(prov.conventions.contains(&"times with a UTC offset converted to UTC".to_string()));
}

#[test]
fn heights_are_read_with_depth_positive_up() {
    let heights = "time,z,speed_m_s\n0,-10,1\n0,-40,2\n1,-10,3\n1,-40,4\n";
    let columns = Columns { depth: Some("z".into()), ..Columns::default() };
    let up = ReadOptions {
        columns: Some(columns.clone()),
        depth_positive: DepthPositive::Up,
        ..options()
    };
    let (p, prov) = read_as(heights, &up).unwrap();
    assert_eq!(p.bin_depths_m, [10.0, 40.0]);
    assert_eq!(p.speed_m_s, [1.0, 2.0, 3.0, 4.0], "sorted by depth, deepest last");
    assert!(prov.conventions.contains(&"depths negated: --depth-positive up".to_string()));
    assert_eq!(prov.variables[1].name, "z");
    // Read as depths, they are refused, pointing at the flag.
    let down = ReadOptions { columns: Some(columns), ..options() };
    let e = read_as(heights, &down).unwrap_err();
    assert!(matches!(e, CurrentsError::DepthsAsHeights(..)), "{e:?}");
    assert!(
        e.to_string().starts_with(
            "r.csv, line 2, column 2 (z): depth (positive down) must not be negative, got -10"
        ),
        "{e}"
    );
    assert!(e.to_string().contains("--depth-positive up"), "{e}");
    // A surface bin at 0 still reads as heights; one positive depth makes it a plain error.
    let e = read_as("time,depth_m,speed_m_s\n0,0,1\n0,-5,1\n", &options()).unwrap_err();
    assert!(matches!(e, CurrentsError::DepthsAsHeights(..)), "{e:?}");
    let e = read_as("time,depth_m,speed_m_s\n0,-5,1\n0,5,1\n", &options()).unwrap_err();
    assert!(matches!(e, CurrentsError::Negative(..)), "{e:?}");
    // With the flag, a positive height is above the surface.
    let up = ReadOptions { depth_positive: DepthPositive::Up, ..options() };
    let e = read_as("time,depth_m,speed_m_s\n0,-5,1\n0,5,1\n", &up).unwrap_err().to_string();
    assert!(e.contains("line 3, column 2 (depth_m): depth (the column negated by --depth-positive up) must not be negative, got -5"), "{e}");
}

#[test]
fn duplicates_are_named_with_both_lines_in_any_order() {
    for body in ["0,40,1\n0,100,1\n1,40,1\n1,100,1\n0,40,2\n", "0,40,1\n0,40,2\n0,100,1\n"] {
        let e = error(body);
        assert!(
            e.starts_with("r.csv, line ")
                && e.contains(": duplicate row for time `0` at depth 40 m (first at line 2)"),
            "{e}"
        );
    }
    assert_eq!(
        error("0,40,1\n0,100,1\n1,40,1\n1,100,1\n0,40,2\n"),
        "r.csv, line 6: duplicate row for time `0` at depth 40 m (first at line 2)"
    );
    // A row error anywhere comes first, as the rows are read before they are grouped.
    let e = error("0,40,1\n0,40,2\n0,100,fast\n");
    assert!(e.contains("fast"), "{e}");
}

#[test]
fn a_file_without_current_names_the_speed_column() {
    let e = rows("0,40,0\n0,90,0\n1,40,\n1,90,0\n").unwrap_err();
    assert!(e.to_string().starts_with("r.csv, column 3 (speed_m_s): every speed is 0 m/s"), "{e}");
    assert!(rows("0,40,\n0,90,\n").is_ok(), "every value missing is regularize's to refuse");
    assert!(matches!(rows(""), Err(CurrentsError::Empty(_))));
    assert!(matches!(read("\n\n"), Err(CurrentsError::Empty(_))));
}

#[test]
fn too_many_rows_are_refused_before_they_are_held() {
    let text = "time,depth_m,speed_m_s\n0,40,1\n0,100,1\n\n1,40,1\n1,100,1\n";
    let at_limit =
        read_with_limits("n.csv", text.as_bytes(), &options(), Limits { rows: 4, ..LIMITS });
    assert_eq!(at_limit.unwrap().0.speed_m_s.len(), 4);
    match read_with_limits("n.csv", text.as_bytes(), &options(), Limits { rows: 3, ..LIMITS }) {
        Err(CurrentsError::TooManyRows(at, 3)) => assert_eq!(at.line, Some(6)),
        other => panic!("{other:?}"),
    }
    // Sorted too.
    let shuffled = "time,depth_m,speed_m_s\n1,40,1\n0,100,1\n\n0,40,1\n1,100,1\n";
    match read_with_limits("n.csv", shuffled.as_bytes(), &options(), Limits { rows: 3, ..LIMITS }) {
        Err(CurrentsError::TooManyRows(at, 3)) => assert_eq!(at.line, Some(6)),
        other => panic!("{other:?}"),
    }
    // A record at the limit holds 320 MB of rows, no more.
    assert_eq!(std::mem::size_of::<group::Row>(), 32);
}

#[test]
fn distinct_times_and_depths_are_bounded_by_the_cells_limit() {
    // Each row at its own time and depth: n rows make n × n cells.
    let n = 3200; // 3200² > 10 million
    let mut text = String::from("time,depth_m,speed_m_s\n");
    for k in 0..n {
        text += &format!("{k},{}.5,1\n", k % 3200);
    }
    match read(&text) {
        Err(e @ CurrentsError::TooManyCells { times: 3200, bins: 3200, .. }) => {
            assert!(e.to_string().contains("more than the limit of 10000000 cells"), "{e}")
        }
        other => panic!("{other:?}"),
    }
}

/// Seeds of the comparison of plain and split reading.
const SEEDS: [&str; 5] = [
    "time,depth_m,speed_m_s\n0,40,1.6\n0,100,1.3\n1,40,1.7\n1,100,1.4\n2,40,1.8\n2,100,1.5\n",
    "time,depth_m,u_m_s,v_m_s,quality\n2017-09-01T01:00:00Z,100,0.84,-1.12,good\n\
     2017-09-01T00:00:00Z,40,0.96,-1.28,good\n2017-09-01T00:00:00Z,100,0.78,-1.04,good\n\
     2017-09-01T01:00:00Z,40,1.02,-1.36,good\n",
    "\u{feff}\"time\", depth_m ,speed_m_s\r\n\"0\",50,1.2\r\n0,150,0.9\r\n\r\n0.25,50,1.25\r\n\
     0.25,150,0.95\r\n0.5, 50 ,1.3\r\n0.5,150,1.0\r\n",
    PANDAS,
    "time,depth_m,speed_m_s\n0,-0,1\n0,+5.,0.5\n1,0,.5\n1,5,-0\n1.0,7,1e-1\n2,0,NaN\n2,5,\n",
];

/// Pieces a mutation inserts: the bytes and forms where plain and split reading could part.
const PIECES: [&str; 26] = [
    "0.98765432109876543",
    "inf",
    ",",
    "\n",
    "\r",
    "\r\n",
    "\"",
    " ",
    "\t",
    "-",
    "+",
    ".",
    "0",
    "9",
    "1e3",
    "NaN",
    "",
    "2017-09-01 00:00:00",
    "2017-09-01T00:00:00Z",
    "00000000000000000001",
    "99999999999999999999",
    "\u{feff}",
    "é",
    ",,",
    "\n\n",
    "x",
];

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 2000, failure_persistence: None, ..Default::default() })]

    /// Rows read where they lie and rows split first read alike: the same profiles, or the
    /// same error.
    #[test]
    fn plain_rows_read_as_split_rows(
        seed in 0..SEEDS.len(),
        edits in proptest::collection::vec((proptest::prelude::any::<proptest::sample::Index>(), 0..PIECES.len(), 0..3usize), 1..5),
    ) {
        let mut text = SEEDS[seed].as_bytes().to_vec();
        for (at, piece, cut) in edits {
            let i = at.index(text.len() + 1);
            let end = (i + cut).min(text.len());
            text.splice(i..end, PIECES[piece].bytes());
        }
        for options in [options(), ReadOptions { depth_positive: DepthPositive::Up, ..options() }] {
            let plain = read_with_limits("p.csv", &text, &options, LIMITS);
            let split = read_with_limits("p.csv", &text, &options, Limits { plain_rows: false, ..LIMITS });
            proptest::prop_assert_eq!(format!("{plain:?}"), format!("{split:?}"), "{:?}", String::from_utf8_lossy(&text));
        }
    }
}
