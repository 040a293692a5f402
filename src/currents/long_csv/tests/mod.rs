//! Unit tests of the long CSV reader, stage by stage: the text and its records here, then the
//! header, the rows and their values, and whole files.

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

fn header_of(text: &str, columns: Option<Columns>) -> Result<Header, CurrentsError> {
    let mut records = Records::new("h.csv", text.as_bytes(), MAX_RECORD_BYTES);
    Header::read("h.csv", &mut records, columns.as_ref())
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

mod files;
mod header;
mod rows;
