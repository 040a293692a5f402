//! Current data as pandas and spreadsheets write it (docs/cli.md "Current data"): read through
//! the public loader into the planning field, with what was done to it.

use octcd::currents::{Columns, CurrentsError, DepthPositive, Loaded, ReadOptions, load_csv_bytes};
use octcd::field::CurrentField;

fn load(csv: &str, options: &ReadOptions) -> Result<Loaded, CurrentsError> {
    load_csv_bytes("in.csv", csv.as_bytes(), options)
}

fn load_default(csv: &str) -> Result<Loaded, CurrentsError> {
    load(csv, &ReadOptions::default())
}

/// `df.to_csv()` of a long frame, pandas 3.1.2, as it wrote it: the default index as an unnamed
/// first column, stamps `YYYY-MM-DD HH:MM:SS` without a zone, floats in shortest round-trip
/// form, and NaN (2017-09-01 02:00 at 70 m) as an empty cell. Made by
///
/// ```python
/// times = pd.date_range("2017-09-01", periods=6, freq="h")
/// depths = [10.0, 40.0, 70.0, 100.0, 130.0, 160.0]
/// rows = [{"time": t, "depth_m": z, "speed_m_s": round(1.6 - 0.005 * z + 0.02 * k, 4) + 1e-16 * j}
///         for k, t in enumerate(times) for j, z in enumerate(depths)]
/// df = pd.DataFrame(rows)
/// df.loc[(df.time == times[2]) & (df.depth_m == 70.0), "speed_m_s"] = np.nan
/// df.to_csv(path)
/// ```
const PANDAS: &str = ",time,depth_m,speed_m_s\n\
0,2017-09-01 00:00:00,10.0,1.55\n\
1,2017-09-01 00:00:00,40.0,1.4\n\
2,2017-09-01 00:00:00,70.0,1.2500000000000002\n\
3,2017-09-01 00:00:00,100.0,1.1000000000000003\n\
4,2017-09-01 00:00:00,130.0,0.9500000000000004\n\
5,2017-09-01 00:00:00,160.0,0.8000000000000006\n\
6,2017-09-01 01:00:00,10.0,1.57\n\
7,2017-09-01 01:00:00,40.0,1.42\n\
8,2017-09-01 01:00:00,70.0,1.2700000000000002\n\
9,2017-09-01 01:00:00,100.0,1.1200000000000003\n\
10,2017-09-01 01:00:00,130.0,0.9700000000000004\n\
11,2017-09-01 01:00:00,160.0,0.8200000000000005\n\
12,2017-09-01 02:00:00,10.0,1.59\n\
13,2017-09-01 02:00:00,40.0,1.44\n\
14,2017-09-01 02:00:00,70.0,\n\
15,2017-09-01 02:00:00,100.0,1.1400000000000001\n\
16,2017-09-01 02:00:00,130.0,0.9900000000000004\n\
17,2017-09-01 02:00:00,160.0,0.8400000000000005\n\
18,2017-09-01 03:00:00,10.0,1.61\n\
19,2017-09-01 03:00:00,40.0,1.46\n\
20,2017-09-01 03:00:00,70.0,1.3100000000000003\n\
21,2017-09-01 03:00:00,100.0,1.1600000000000001\n\
22,2017-09-01 03:00:00,130.0,1.0100000000000005\n\
23,2017-09-01 03:00:00,160.0,0.8600000000000005\n\
24,2017-09-01 04:00:00,10.0,1.63\n\
25,2017-09-01 04:00:00,40.0,1.48\n\
26,2017-09-01 04:00:00,70.0,1.3300000000000003\n\
27,2017-09-01 04:00:00,100.0,1.1800000000000002\n\
28,2017-09-01 04:00:00,130.0,1.0300000000000005\n\
29,2017-09-01 04:00:00,160.0,0.8800000000000006\n\
30,2017-09-01 05:00:00,10.0,1.65\n\
31,2017-09-01 05:00:00,40.0,1.5\n\
32,2017-09-01 05:00:00,70.0,1.3500000000000003\n\
33,2017-09-01 05:00:00,100.0,1.2000000000000002\n\
34,2017-09-01 05:00:00,130.0,1.0500000000000005\n\
35,2017-09-01 05:00:00,160.0,0.9000000000000006\n";

#[test]
fn a_pandas_frame_is_read_with_its_index_zoneless_stamps_and_a_missing_cell() {
    let loaded = load_default(PANDAS).unwrap();
    let (field, resampling) = (&loaded.field, &loaded.resampling);
    assert_eq!(field.steps(), 6);
    assert_eq!(field.bin_depths_m, [10.0, 40.0, 70.0, 100.0, 130.0, 160.0]);
    assert_eq!(field.dt_h, 1.0);
    // The empty cell is filled between its neighbours in time, and counted.
    assert_eq!((resampling.filled_cells, resampling.filled_gaps), (1, 1));
    let filled = field.speeds_at(2)[2];
    let between = (field.speeds_at(1)[2] + field.speeds_at(3)[2]) / 2.0;
    assert!((filled - between).abs() < 1e-12, "{filled} {between}");
    // The other values are pandas' floats, read exactly.
    assert_eq!(field.speeds_at(0)[2], 1.2500000000000002);
    // Zoneless stamps are UTC: the resampled field is labelled in RFC 3339.
    assert_eq!(field.time_labels[0], "2017-09-01T00:00:00Z");
    let p = &loaded.provenance;
    assert_eq!(p.format, "long CSV");
    assert!(p.conventions.contains(&"times without a zone read as UTC".to_string()), "{p:?}");
    assert!(p.conventions.contains(&"1 empty or NaN cells read as missing".to_string()), "{p:?}");
    let used: Vec<(&str, &str)> =
        p.variables.iter().map(|v| (v.role.as_str(), v.name.as_str())).collect();
    assert_eq!(used, [("time", "time"), ("depth", "depth_m"), ("speed", "speed_m_s")]);
}

#[test]
fn a_complete_pandas_frame_keeps_its_stamps_as_written() {
    let complete = PANDAS.replace("2017-09-01 02:00:00,70.0,\n", "2017-09-01 02:00:00,70.0,1.29\n");
    let loaded = load_default(&complete).unwrap();
    assert!(loaded.resampling.as_read);
    assert_eq!(loaded.field.time_labels[2], "2017-09-01 02:00:00");
    assert_eq!(loaded.field.speeds_at(2)[2], 1.29);
}

#[test]
fn stamps_with_offsets_are_converted_to_utc() {
    // pandas' stamps of a frame in America/New_York, and the same times in UTC.
    let new_york = PANDAS
        .replace("2017-09-01 00:00:00,", "2017-08-31 20:00:00-04:00,")
        .replace("2017-09-01 01:00:00,", "2017-08-31T21:00:00-04:00,")
        .replace("2017-09-01 02:00:00,", "2017-09-01T02:00:00Z,")
        .replace("2017-09-01 03:00:00,", "2017-09-01 03:00:00+00:00,")
        .replace("2017-09-01 04:00:00,", "2017-09-01T06:00:00+02:00,")
        .replace("2017-09-01 05:00:00,", "2017-09-01T05:00:00.000Z,");
    let loaded = load_default(&new_york).unwrap();
    let utc = load_default(PANDAS).unwrap();
    assert_eq!(loaded.field.speed_m_s, utc.field.speed_m_s);
    assert_eq!(loaded.field.time_labels, utc.field.time_labels);
    let conventions = &loaded.provenance.conventions;
    assert!(conventions.contains(&"times with a UTC offset converted to UTC".to_string()));
}

#[test]
fn stamps_with_and_without_a_zone_are_not_mixed() {
    let mixed = PANDAS.replace("2017-09-01 03:00:00,", "2017-09-01T03:00:00Z,");
    let e = load_default(&mixed).unwrap_err();
    assert!(matches!(e, CurrentsError::MixedTimeZones(_)), "{e:?}");
    assert!(
        e.to_string()
            .starts_with("in.csv, line 20, column 2 (time): time stamps mix stamps with a zone"),
        "{e}"
    );
}

#[test]
fn columns_are_named_with_columns() {
    // Names are compared trimmed: ` Tiefe ` is `Tiefe`.
    let csv = "Zeit, Tiefe ,East,North,speed_m_s\n\
               2017-09-01T00:00:00Z,10,0.6,0.8,9\n2017-09-01T00:00:00Z,20,0.3,0.4,9\n";
    let columns = Columns {
        time: Some("Zeit".into()),
        depth: Some("Tiefe".into()),
        u: Some("East".into()),
        v: Some("North".into()),
        ..Columns::default()
    };
    let options = ReadOptions { columns: Some(columns), ..ReadOptions::default() };
    let two_steps =
        format!("{csv}2017-09-01T01:00:00Z,10,0,1,9\n2017-09-01T01:00:00Z,20,0,0.5,9\n");
    let loaded = load(&two_steps, &options).unwrap();
    assert_eq!(loaded.field.speed_m_s, [1.0, 0.5, 1.0, 0.5]);
    let names: Vec<&str> = loaded.provenance.variables.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(names, ["Zeit", "Tiefe", "East", "North"]);
    // A name the header lacks is named, with the header's columns.
    let columns = Columns { speed: Some("speed".into()), ..Columns::default() };
    let options = ReadOptions { columns: Some(columns), ..ReadOptions::default() };
    let e = load(PANDAS, &options).unwrap_err().to_string();
    assert!(
        e.starts_with(
            "in.csv, line 1: missing column `speed`; the header is `,time,depth_m,speed_m_s`"
        ),
        "{e}"
    );
}

#[test]
fn nan_and_empty_cells_are_missing_values_filled_across_short_gaps() {
    let mut csv = String::from("time,depth_m,speed_m_s\n");
    for k in 0..10 {
        for z in [40, 100, 160] {
            let v = match (k, z) {
                (3, 100) => "NaN".to_string(),
                (4, 100) => "".to_string(),
                (6, 40) => "N/A".to_string(),
                (7, 160) => "null".to_string(),
                _ => format!("{}", 1.0 + 0.1 * k as f64),
            };
            csv += &format!("{k},{z},{v}\n");
        }
    }
    let loaded = load_default(&csv).unwrap();
    assert_eq!(loaded.field.steps(), 10);
    // Two missing hours at 100 m are one gap; 40 m and 160 m one each.
    assert_eq!((loaded.resampling.filled_cells, loaded.resampling.filled_gaps), (4, 3));
    assert!((loaded.field.speeds_at(3)[1] - 1.3).abs() < 1e-12);
    assert!(
        loaded.provenance.conventions.contains(&"4 empty or NaN cells read as missing".to_string())
    );
    // In the time or depth column a missing value is an error.
    let e = load_default(&csv.replacen("5,100,", "5,NaN,", 1)).unwrap_err().to_string();
    assert!(e.contains("column 2 (depth_m): `NaN` is not a finite number"), "{e}");
}

#[test]
fn a_missing_hour_a_missing_bin_and_uneven_times_are_resampled() {
    let hourly = |skip: &dyn Fn(usize, usize) -> bool, time: &dyn Fn(usize) -> String| {
        let mut csv = String::from("time,depth_m,speed_m_s\n");
        for k in 0..8 {
            for z in [40, 100, 160] {
                if !skip(k, z) {
                    csv += &format!("{},{z},{}\n", time(k), 1.0 + 0.1 * k as f64);
                }
            }
        }
        csv
    };
    let hours = |k: usize| format!("{k}");
    // A missing hour: one filled cell per bin, the steps as before.
    let loaded = load_default(&hourly(&|k, _| k == 3, &hours)).unwrap();
    assert_eq!(loaded.field.steps(), 8);
    assert_eq!((loaded.resampling.filled_cells, loaded.resampling.filled_gaps), (3, 3));
    assert!((loaded.field.speeds_at(3)[0] - 1.3).abs() < 1e-12);
    // A bin missing at one time: filled there.
    let loaded = load_default(&hourly(&|k, z| k == 5 && z == 160, &hours)).unwrap();
    assert_eq!(loaded.resampling.filled_cells, 1);
    assert!(
        loaded
            .provenance
            .conventions
            .iter()
            .any(|c| c.starts_with("1 (time, depth) cells without a row"))
    );
    // Times 5 minutes off the hour: resampled onto the hourly median step.
    let uneven = |k: usize| if k == 4 { "4.0833333333".to_string() } else { format!("{k}") };
    let loaded = load_default(&hourly(&|_, _| false, &uneven)).unwrap();
    assert!(!loaded.resampling.as_read);
    assert_eq!((loaded.field.steps(), loaded.field.dt_h), (8, 1.0));
    // Rows in any order, with a missing hour: the same field.
    let in_order = hourly(&|k, _| k == 3, &hours);
    let mut lines: Vec<&str> = in_order.lines().skip(1).collect();
    lines.reverse();
    let reversed = format!("time,depth_m,speed_m_s\n{}\n", lines.join("\n"));
    let (a, b) = (load_default(&in_order).unwrap(), load_default(&reversed).unwrap());
    assert_eq!(a.field, b.field);
    assert!(b.provenance.conventions.contains(&"rows sorted by time and depth".to_string()));
}

#[test]
fn heights_are_read_as_depths_with_depth_positive_up() {
    let heights =
        "time,z,speed_m_s\n0,-10,1.5\n0,-40,1.2\n0,0,1.6\n1,-10,1.4\n1,-40,1.1\n1,0,1.7\n";
    let columns = Some(Columns { depth: Some("z".into()), ..Columns::default() });
    let up = ReadOptions {
        columns: columns.clone(),
        depth_positive: DepthPositive::Up,
        ..ReadOptions::default()
    };
    let loaded = load(heights, &up).unwrap();
    assert_eq!(loaded.field.bin_depths_m, [0.0, 10.0, 40.0]);
    assert_eq!(loaded.field.speeds_at(0), [1.6, 1.5, 1.2]);
    assert!(
        loaded.provenance.conventions.contains(&"depths negated: --depth-positive up".to_string())
    );
    // Without the flag the heights are refused, and the message names it.
    let down = ReadOptions { columns, ..ReadOptions::default() };
    let e = load(heights, &down).unwrap_err().to_string();
    assert!(
        e.starts_with("in.csv, line 2, column 2 (z): depth (positive down) must not be negative"),
        "{e}"
    );
    assert!(e.contains("read them with --depth-positive up"), "{e}");
}

#[test]
fn the_old_reader_s_files_read_as_before() {
    // The embedded record is uniform and complete: taken as read, its stamps as written.
    let field = CurrentField::embedded_default();
    assert_eq!(field.steps(), 720);
    assert!(field.time_labels[0].ends_with('Z'));
    let loaded = load_default(octcd::currents::EMBEDDED_DEFAULT_CSV).unwrap();
    assert!(loaded.resampling.as_read);
    assert_eq!(loaded.field, field);
}

/// The reading request of `path` (a fixture of tests/data/netcdf) with `site` and
/// `--depth-from-pressure`.
fn fixture_request(
    name: &str,
    site: Option<(f64, f64)>,
    depth_from_pressure: bool,
) -> octcd::request::CurrentsRequest {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/netcdf").join(name);
    let mut request = octcd::request::CurrentsRequest::default();
    request.read.currents = Some(path);
    request.read.site = site.map(|(lat_deg, lon_deg)| octcd::currents::Site { lat_deg, lon_deg });
    request.read.depth_from_pressure = depth_from_pressure;
    request
}

/// Issue 31, item 15: `currents --out f.csv` rounded speeds to 0.1 mm/s, so a converted file
/// planned unlike its source (175.95268 vs 175.95234 kW). Every fixture that makes a field,
/// and the embedded record, is written as CSV and read back: the same field, bit for bit.
#[test]
fn currents_out_csv_rounded_speeds_so_every_fixture_now_reads_back_bit_for_bit() {
    let site = Some((26.09, -79.8));
    let fixtures = [
        ("adcp.ENU.b1.20200815.nc", None, false),
        ("adcp_down.nc", None, false),
        ("adcp_nodepth.nc", None, true),
        ("cdf5.nc", None, false),
        ("cmems.nc", site, false),
        ("hycom_glby.nc", site, false),
        ("mooring_cf.nc", None, false),
        ("mooring_postive.nc", None, false),
        ("mooring_up.nc", None, false),
    ];
    let mut fields: Vec<(String, CurrentField)> = fixtures
        .iter()
        .map(|&(name, site, pressure)| {
            let request = fixture_request(name, site, pressure);
            let (_, field) = octcd::commands::currents::run(&request).unwrap();
            (name.to_string(), field.unwrap_or_else(|| panic!("{name} makes a field")))
        })
        .collect();
    fields.push(("embedded".into(), CurrentField::embedded_default()));
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    for (name, field) in fields {
        let mut csv = Vec::new();
        field.write_csv(&mut csv).unwrap();
        let back = load_csv_bytes("back.csv", &csv, &ReadOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"))
            .field;
        assert_eq!(bits(&back.speed_m_s), bits(&field.speed_m_s), "{name}: speeds");
        assert_eq!(bits(&back.bin_depths_m), bits(&field.bin_depths_m), "{name}: depths");
        assert_eq!(back.time_labels, field.time_labels, "{name}: labels");
        assert_eq!(back.dt_h.to_bits(), field.dt_h.to_bits(), "{name}: step");
        // Times from the stamps, to the rounding of hours since 1970.
        for (a, b) in back.times_h.iter().zip(&field.times_h) {
            assert!((a - b).abs() <= 1e-9 * field.dt_h.max(1.0), "{name}: {a} vs {b}");
        }
    }
}

/// Issue 31, item 15, as the issue measured it: `plan` of the converted CSV is `plan` of the
/// NetCDF file it came from.
#[test]
fn a_converted_csv_plans_exactly_like_its_netcdf_source() {
    use crate::common::binary::octcd;
    let dir = tempfile::tempdir().unwrap();
    let source = fixture_request("hycom_glby.nc", None, false).read.currents.unwrap();
    let source = source.to_str().unwrap();
    let csv = dir.path().join("hycom.csv");
    let csv = csv.to_str().unwrap();
    let out = octcd(&["currents", "--currents", source, "--site", "26.09,-79.8", "--out", csv]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let plan = |args: &[&str]| {
        let out = octcd(&[&["plan", "--json", "--quiet"], args].concat());
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        (v["mean_net_power_kw"].clone(), v["steps"].clone(), v["dt_h"].clone())
    };
    let from_nc = plan(&["--currents", source, "--site", "26.09,-79.8"]);
    assert!(from_nc.0.as_f64().is_some(), "{from_nc:?}");
    assert_eq!(plan(&["--currents", csv]), from_nc);
}

/// A long CSV whose times are `times` (text), bins 40, 100 and 160 m.
fn csv_with_times(times: &[String]) -> String {
    let mut s = String::from("time,depth_m,speed_m_s\n");
    for (k, t) in times.iter().enumerate() {
        for z in [40, 100, 160] {
            s += &format!("{t},{z},{}\n", 1.0 + 0.1 * (k % 3) as f64);
        }
    }
    s
}

/// Issue 31, item 2: Unix epoch seconds read as hours planned "6 steps of 3600 h" with exit
/// 0. Now times far from any date are refused, and so is a record whose own step is past the
/// 1-day limit of a planning step, each naming --time-units; given it, they are read.
#[test]
fn epoch_seconds_read_as_hours_are_refused_and_read_with_time_units() {
    let epoch: Vec<String> = (0..7).map(|k| (1_504_224_000 + 900 * k).to_string()).collect();
    let e = load_default(&csv_with_times(&epoch)).unwrap_err().to_string();
    assert!(e.starts_with("in.csv, line 2, column 1 (time): time of 1504224000 h"), "{e}");
    assert!(e.contains("give their units, e.g. --time-units \"seconds since 1970-01-01\""), "{e}");
    // Seconds from a recent epoch are dates as hours, but their step is 900 h.
    let relative: Vec<String> = (0..7).map(|k| (900 * k).to_string()).collect();
    let e = load_default(&csv_with_times(&relative)).unwrap_err().to_string();
    assert!(e.contains("the record's median step is 54000 min (900 h), longer than"), "{e}");
    assert!(e.contains("--time-units"), "{e}");
    // Days on a daily record are fine as they are: 1440 minutes is the limit, not past it.
    let hours: Vec<String> = (0..7).map(|k| (24 * k).to_string()).collect();
    assert_eq!(load_default(&csv_with_times(&hours)).unwrap().field.dt_h, 24.0);
    let days: Vec<String> = (0..7).map(|k| (48 * k).to_string()).collect();
    let e = load_default(&csv_with_times(&days)).unwrap_err().to_string();
    assert!(e.contains("median step is 2880 min (48 h)"), "{e}");

    let with = |units: &str| ReadOptions {
        time_units: Some(units.parse().unwrap()),
        ..ReadOptions::default()
    };
    let loaded = load(&csv_with_times(&epoch), &with("seconds since 1970-01-01")).unwrap();
    assert_eq!(loaded.field.dt_h, 0.25);
    assert_eq!(loaded.field.time_labels[0], "2017-09-01T00:00:00Z");
    assert_eq!(loaded.field.time_labels[6], "2017-09-01T01:30:00Z");
    assert!(loaded.provenance.conventions.iter().any(|c| c.contains("--time-units")));
    let millis: Vec<String> =
        (0..7).map(|k| (1_504_224_000_000u64 + 900_000 * k).to_string()).collect();
    let from_ms = load(&csv_with_times(&millis), &with("ms since 1970-01-01 00:00:00Z")).unwrap();
    assert_eq!(from_ms.field, loaded.field);
    let from_relative =
        load(&csv_with_times(&relative), &with("seconds since 2017-09-01")).unwrap().field;
    assert_eq!(from_relative, loaded.field);
    // A date under --time-units is refused, naming the cell.
    let dated = csv_with_times(&["2017-09-01T00:00:00Z".into(), "2017-09-01T01:00:00Z".into()]);
    let e = load(&dated, &with("seconds since 1970-01-01")).unwrap_err().to_string();
    assert!(
        e.starts_with("in.csv, line 2, column 1 (time): `2017-09-01T00:00:00Z` is a date"),
        "{e}"
    );
    // Numbers that count to past year 9999 are refused as no file octcd writes holds them.
    let far: Vec<String> = (0..3).map(|k| (500_000 + k).to_string()).collect();
    let e = load(&csv_with_times(&far), &with("days since 9000-01-01")).unwrap_err().to_string();
    assert!(e.contains("is not a date of the years 0 to 9999"), "{e}");
}
