//! Unit tests of the long CSV reader, stage by stage.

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
    assert_eq!((h.column_name(3), h.column_name(1), h.column_name(0)), ("u_m_s", "v_m_s", "time"));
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
fn header_refuses_a_column_it_uses_given_twice() {
    for (text, column, places) in [
        ("time,depth_m,speed_m_s,speed_m_s\n", "speed_m_s", (3, 4)),
        ("time,speed_m_s,depth_m,time\n", "time", (1, 4)),
        ("u_m_s,time,depth_m,v_m_s,u_m_s\n", "u_m_s", (1, 5)),
    ] {
        match header_of(text) {
            Err(CurrentsError::DuplicateColumn { at, column: c, first, second }) => {
                assert_eq!((at.line, c, (first, second)), (Some(1), column, places))
            }
            other => panic!("{text}: {other:?}"),
        }
    }
    // Columns the reader ignores may repeat.
    assert!(header_of("time,depth_m,speed_m_s,note,note\n").is_ok());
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
    let e =
        read_rows("uv.csv", &header, &mut r, text.as_bytes(), MAX_CELLS).unwrap_err().to_string();
    assert!(e.contains("line 3, column 3 (u_m_s)") && e.contains("hypot"), "{e}");
    assert!(e.contains("inf m/s"), "an overflowing hypot is named as inf: {e}");
    let text = "time,depth_m,u_m_s,v_m_s\n0,40,3,-4\n0,100,0.5,-9.99\n";
    let mut r = reader(text);
    let header = Header::read("uv.csv", text.as_bytes(), &mut r).unwrap();
    let e =
        read_rows("uv.csv", &header, &mut r, text.as_bytes(), MAX_CELLS).unwrap_err().to_string();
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
    assert!(e.to_string().starts_with("a.csv, line 6, column 1 (time): time step of 2 h"), "{e}");
    let e = assembled("0,40,1\n0,100,1\n").unwrap_err();
    assert_eq!(e.to_string(), "a.csv: needs at least 2 time steps, found 1");
    let e = assembled("0,40,1\n1,40,1\n").unwrap_err();
    assert_eq!(e.to_string(), "a.csv: needs at least 2 depth bins to interpolate, found 1");
    let e = assembled("0,40,1\n0,100,1\n0.0001,40,1\n0.0001,100,1\n").unwrap_err();
    assert!(
        e.to_string().contains("line 4, column 1 (time)") && e.to_string().contains("one second"),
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
        e.to_string().contains("line 2, column 1 (time): time `0` has no row for depth bin 100"),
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
