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
        Err(CurrentsError::NotUtf8(l, 0xFF)) => assert_eq!(l.line, Some(2)),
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

/// Issue 31, item 11: a Latin-1 or a UTF-16 CSV read "this is a binary file". The encoding is
/// named, with the line of the first bad byte and the iconv that converts it.
#[test]
fn latin1_and_utf16_text_are_named_with_a_way_to_convert_them() {
    let latin1 = b"time,depth_m,speed_m_s,note\n0,40,1,ok\n0,160,1,caf\xe9\n";
    let e = check_text("l.csv", latin1).unwrap_err();
    assert!(matches!(e, CurrentsError::NotUtf8(ref l, 0xE9) if l.line == Some(3)), "{e:?}");
    let text = e.to_string();
    assert!(text.starts_with("l.csv, line 3: byte 0xE9 is not UTF-8"), "{text}");
    assert!(text.contains("Latin-1") && text.contains("iconv -f LATIN1 -t UTF-8"), "{text}");
    let utf16: Vec<u8> = [0xFF, 0xFE]
        .into_iter()
        .chain("time,depth_m,speed_m_s\n".encode_utf16().flat_map(u16::to_le_bytes))
        .collect();
    let text = check_text("u.csv", &utf16).unwrap_err().to_string();
    assert!(text.starts_with("u.csv, line 1: the text is UTF-16 (little-endian"), "{text}");
    assert!(text.contains("iconv -f UTF-16 -t UTF-8"), "{text}");
    let utf16be: Vec<u8> = [0xFE, 0xFF]
        .into_iter()
        .chain("time\n".encode_utf16().flat_map(u16::to_be_bytes))
        .collect();
    assert!(matches!(check_text("u.csv", &utf16be), Err(CurrentsError::Utf16(_, "big-endian"))));
    // A NUL byte without a byte order mark is binary still.
    assert!(check_text("b.csv", b"time\n\0").unwrap_err().to_string().contains("binary"));
}

/// Issue 31, item 11: an unterminated quote read the rest of the file into one field, and the
/// message was "needs at least 2 time steps". The quote is named, by line and column; a quote
/// closed, doubled inside, or in the middle of a field (a literal one) is no error.
#[test]
fn an_unterminated_quote_is_named_by_its_line_and_column() {
    let text =
        "time,depth_m,speed_m_s,note\n0,40,1,x\n0,160,1,x\n1,40,1,\"open\n1,160,1,x\n2,40,1,x\n";
    let e = read(text).unwrap_err();
    assert!(matches!(e, CurrentsError::UnterminatedQuote { column: 4, .. }), "{e:?}");
    let message = e.to_string();
    assert!(message.starts_with("r.csv, line 4, column 4: a quote opens a field"), "{message}");
    // The same where the record passes the row limit first.
    let e = records_of("a,b\n1,\"x\nyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyy\n", 16).unwrap_err();
    assert!(matches!(e, CurrentsError::UnterminatedQuote { column: 2, .. }), "{e:?}");
    // A quote that opens on a line after the record's first.
    let e = records_of("a,b\n\"x\ny\",\"z\nw\n", 1000).unwrap_err();
    match e {
        CurrentsError::UnterminatedQuote { at, column: 2 } => assert_eq!(at.line, Some(3)),
        other => panic!("{other:?}"),
    }
    // Closed quotes, doubled quotes and literal quotes read as before.
    for fine in ["a,b\n\"x\"\"y\",2\n", "a,b\n1,\"x\ny\"\n", "a,b\n1,5\"\n", "a,b\n 1,x\"y\n"] {
        assert!(records_of(fine, 1000).is_ok(), "{fine:?}");
    }
}
