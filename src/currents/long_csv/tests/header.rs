//! The header: which columns, by default names or `--columns`.

use super::*;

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
