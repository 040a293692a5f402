//! The rows, their values and their grouping into profiles.

use super::*;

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
        ("0,40,1\n1e39,40,1\n", 3, 1, "time of 1e39 h since 1970 is not a date of the years"),
        ("-17268673,40,1\n", 2, 1, "time of -17268673 h since 1970 is not a date"),
        ("70389528,40,1\n", 2, 1, "--time-units \"seconds since 1970-01-01\""),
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
