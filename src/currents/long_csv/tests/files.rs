//! Whole files: as pandas writes them, with offsets, heights, duplicates, the limits, and
//! plain rows read as split ones.

use super::*;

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

/// Issue 31, item 11: stamps 1 ns apart read as one time, and the message blamed a duplicate
/// row of the first stamp, on the line of the second. Both stamps are named, and why.
#[test]
fn stamps_nanoseconds_apart_are_named_as_one_time() {
    let text = "time,depth_m,speed_m_s\n\
        2020-08-15T00:00:00.000000001Z,40,1\n2020-08-15T00:00:00.000000001Z,160,1\n\
        2020-08-15T00:00:00.000000002Z,40,1\n2020-08-15T00:00:00.000000002Z,160,1\n";
    let e = read(text).unwrap_err().to_string();
    assert_eq!(
        e,
        "r.csv, line 4: time stamps `2020-08-15T00:00:00.000000001Z` and \
         `2020-08-15T00:00:00.000000002Z` read as one time (octcd counts time in hours since \
         1970 in a double, which tells apart instants 0.21 µs apart there), so this row repeats \
         a (time, depth) of another; give times at least that far apart"
    );
    // A repeated stamp is a duplicate, as before.
    let e = read("time,depth_m,speed_m_s\n0,40,1\n0,160,1\n0,40,2\n").unwrap_err();
    assert!(matches!(e, CurrentsError::Duplicate { .. }), "{e:?}");
}
