//! The files field users hold (issue 30, the reader's part): moving platforms, files `currents`
//! shows whatever their bins, a missing or `none` calendar, a single-depth current meter,
//! depth from pressure, the AHRS message, the seabed from the file, and how times are
//! printed. The fixtures are written here, with the NetCDF writer the project itself uses,
//! in the shape of the files met in the issue (each test says which).

use std::path::{Path, PathBuf};

use netcdf_writer::{NcAttrValue, NcFileBuilder, NcWriteOptions};
use octcd::currents::{ReadOptions, load};
use serde_json::Value;

use crate::common::binary::octcd;

/// A NetCDF variable to write: its dimensions by name, its text and number attributes, its
/// values (f64) in C order.
struct Var {
    name: &'static str,
    dims: Vec<&'static str>,
    attrs: Vec<(&'static str, NcAttrValue)>,
    values: Vec<f64>,
}

fn text(s: &str) -> NcAttrValue {
    NcAttrValue::Chars(s.to_string())
}

/// A classic NetCDF file of `dims`, `vars` and global attributes `globals`, written to
/// `dir/name`.
fn write_nc(
    dir: &Path,
    name: &str,
    dims: &[(&'static str, u64)],
    vars: Vec<Var>,
    globals: &[(&'static str, NcAttrValue)],
) -> PathBuf {
    let mut b = NcFileBuilder::new();
    for (k, v) in globals {
        b.add_attribute(*k, v.clone()).unwrap();
    }
    let ids: Vec<_> =
        dims.iter().map(|(n, size)| (*n, b.add_dimension(*n, *size).unwrap())).collect();
    for var in vars {
        let dim_ids: Vec<_> =
            var.dims.iter().map(|d| ids.iter().find(|(n, _)| n == d).unwrap().1).collect();
        let id = b.add_variable::<f64>(var.name, &dim_ids).unwrap();
        for (k, v) in var.attrs {
            b.add_variable_attribute(id, k, v).unwrap();
        }
        b.write_variable(id, &var.values).unwrap();
    }
    let path = dir.join(name);
    let file = std::fs::File::create(&path).unwrap();
    b.write(std::io::BufWriter::new(file), NcWriteOptions::classic()).unwrap();
    path
}

/// What a mooring-like fixture holds besides its velocity: the time's attributes, the
/// global attributes, and the latitude and longitude as stored.
struct Mooring {
    times: usize,
    depths_m: Vec<f64>,
    /// The time axis's attributes (`units` first).
    time_attrs: Vec<(&'static str, NcAttrValue)>,
    globals: Vec<(&'static str, NcAttrValue)>,
    /// `lat`/`lon` over time (a ship's track), else scalars (a mooring's).
    track: Option<(Vec<f64>, Vec<f64>)>,
    /// A speed missing (NaN, written as `_FillValue`) where this says, by (step, bin).
    missing: fn(usize, usize) -> bool,
    extra: Vec<Var>,
}

impl Default for Mooring {
    fn default() -> Self {
        Mooring {
            times: 48,
            depths_m: (1..=10).map(|b| 20.0 * b as f64).collect(),
            time_attrs: vec![
                ("units", text("hours since 2020-01-01 00:00:00")),
                ("calendar", text("standard")),
                ("standard_name", text("time")),
            ],
            globals: vec![("Conventions", text("CF-1.8"))],
            track: None,
            missing: |_, _| false,
            extra: vec![],
        }
    }
}

/// The speed of the fixtures at step `k`, depth `z` m: a tide on a sheared profile.
fn fixture_speed(k: usize, z: f64) -> f64 {
    (0.9 + 0.3 * (k as f64 * std::f64::consts::TAU / 12.42).sin()) * (0.4 + (-z / 150.0).exp())
}

impl Mooring {
    fn write(self, dir: &Path, name: &str) -> PathBuf {
        let (nt, nz) = (self.times, self.depths_m.len());
        let mut speed = Vec::with_capacity(nt * nz);
        for k in 0..nt {
            for (j, &z) in self.depths_m.iter().enumerate() {
                speed.push(if (self.missing)(k, j) { -9999.0 } else { fixture_speed(k, z) });
            }
        }
        let mut vars = vec![
            Var {
                name: "time",
                dims: vec!["time"],
                attrs: self.time_attrs,
                values: (0..nt).map(|k| k as f64).collect(),
            },
            Var {
                name: "depth",
                dims: vec!["depth"],
                attrs: vec![
                    ("units", text("m")),
                    ("positive", text("down")),
                    ("standard_name", text("depth")),
                ],
                values: self.depths_m.clone(),
            },
            Var {
                name: "speed",
                dims: vec!["time", "depth"],
                attrs: vec![
                    ("units", text("m s-1")),
                    ("standard_name", text("sea_water_speed")),
                    ("_FillValue", NcAttrValue::Doubles(vec![-9999.0])),
                ],
                values: speed,
            },
        ];
        let (lat, lon, dims) = match self.track {
            Some((lat, lon)) => (lat, lon, vec!["time"]),
            None => (vec![26.0], vec![-80.0], vec![]),
        };
        for (n, values, units) in [("lat", lat, "degrees_north"), ("lon", lon, "degrees_east")] {
            vars.push(Var {
                name: n,
                dims: dims.clone(),
                attrs: vec![("units", text(units))],
                values,
            });
        }
        vars.extend(self.extra);
        write_nc(dir, name, &[("time", nt as u64), ("depth", nz as u64)], vars, &self.globals)
    }
}

fn real_fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/netcdf").join(name)
}

/// `octcd ARGS`: the exit code, stdout and stderr.
fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let out = octcd(args);
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (out.status.code(), text(&out.stdout), text(&out.stderr))
}

/// The AHRS-oriented dolfyn file without `depth` was refused with "set the global attribute
/// orientation to up or down", although its orientation (AHRS) is supported: the refusal now
/// asks only for what is missing.
#[test]
fn the_ahrs_refusal_no_longer_asks_for_up_or_down() {
    let e = load(&real_fixture("adcp_nodepth.nc"), &ReadOptions::default()).unwrap_err();
    let message = e.to_string();
    assert!(message.contains("orientation = AHRS and no `depth` variable"), "{message}");
    assert!(!message.contains("up or down"), "{message}");
    assert!(!message.contains("set the global attribute orientation"), "{message}");
}

/// A 5-minute record starting at 17:52:30.72, its bin at 100 m missing one value (so it is
/// resampled, not taken as read).
fn five_minute_csv() -> String {
    let t0 = chrono::DateTime::parse_from_rfc3339("2020-01-01T17:52:30.72Z").unwrap();
    let mut s = String::from("time,depth_m,speed_m_s\n");
    for k in 0..40 {
        let t = t0 + chrono::Duration::minutes(5 * k);
        let stamp = t.to_rfc3339_opts(chrono::SecondsFormat::Millis, true);
        for (z, v) in [(40, 1.6), (100, 1.3), (160, 1.0)] {
            if !(k == 10 && z == 100) {
                s += &format!("{stamp},{z},{:.3}\n", v + 0.1 * ((k % 3) as f64));
            }
        }
    }
    s
}

/// A 5-minute record was reported as "183 steps of 0.08333333331393078 h", its steps labelled
/// "17:52:30.720001Z": the step is now printed in minutes, the labels to the millisecond.
#[test]
fn a_five_minute_step_and_its_labels_print_without_rounding_noise() {
    let dir = tempfile::tempdir().unwrap();
    let csv = crate::common::binary::write(dir.path(), "five.csv", five_minute_csv().as_bytes());
    let csv = csv.to_str().unwrap();
    let (code, out, err) = run(&["plan", "--currents", csv, "--quiet"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("(40 steps of 5 min)"), "{out}");
    let (code, out, _) = run(&["plan", "--currents", csv, "--quiet", "--json"]);
    assert_eq!(code, Some(0));
    let report: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["dt_h"].as_f64().unwrap(), 5.0 / 60.0, "the step is exact: {report}");
    let written = dir.path().join("out.csv");
    let (code, _, err) = run(&["currents", "--currents", csv, "--out", written.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    let text = std::fs::read_to_string(&written).unwrap();
    let times: Vec<&str> = text.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(times.len(), 120);
    assert!(times.iter().all(|t| t.ends_with(":30.720Z")), "{times:?}");
    assert_eq!(times[3], "2020-01-01T17:57:30.720Z");
}

/// An hourly record planned on 3-hour steps was said to be "resampled onto 180-minute steps:
/// 0 cells interpolated, 0 filled": the line now says what was done, and only that.
#[test]
fn a_record_planned_on_a_longer_step_is_not_said_to_be_interpolated() {
    let dir = tempfile::tempdir().unwrap();
    let csv = crate::common::binary::write(
        dir.path(),
        "hourly.csv",
        crate::common::binary::good_csv(13).as_bytes(),
    );
    let (code, _, err) =
        run(&["plan", "--currents", csv.to_str().unwrap(), "--step-minutes", "180"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("planned on 180-minute steps from a record of 60-minute steps"), "{err}");
    assert!(!err.contains("0 cells interpolated") && !err.contains("0 filled"), "{err}");
    // Taken as read: nothing to say.
    let (code, _, err) = run(&["plan", "--currents", csv.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    assert!(!err.contains("octcd currents shows each bin"), "{err}");
}

fn path_str(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A ship's ADCP transit (`featureType: trajectoryProfile`, latitude −14.4 to 21.1) was read as
/// one fixed site, `site` null and no warning: it is refused naming the evidence, unless
/// `--allow-moving`, which reads it at the mean position and says so.
#[test]
fn a_ship_transit_is_refused_as_a_moving_platform_unless_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let n = 48;
    let track = (
        (0..n).map(|k| -14.4 + 35.5 * k as f64 / (n - 1) as f64).collect(),
        (0..n).map(|k| -30.0 + 10.0 * k as f64 / (n - 1) as f64).collect(),
    );
    let ship = Mooring {
        times: n,
        globals: vec![("featureType", text("trajectoryProfile"))],
        track: Some(track),
        ..Mooring::default()
    }
    .write(dir.path(), "gocd_sadcp.nc");
    for command in ["currents", "plan"] {
        let (code, out, err) = run(&[command, "--currents", path_str(&ship)]);
        assert_eq!(code, Some(2), "{command}: {err}");
        assert!(out.is_empty() && err.lines().count() == 1, "{command}: {err}");
        for part in
            ["moving", "gocd_sadcp.nc", "featureType = trajectoryProfile", "latitude -14.4 to 21.1"]
        {
            assert!(err.contains(part), "{command}: `{part}` in {err}");
        }
        assert!(err.contains("--allow-moving"), "{err}");
    }
    let (code, out, err) =
        run(&["currents", "--currents", path_str(&ship), "--allow-moving", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("mean position 3.35, -25") && err.contains("--allow-moving"), "{err}");
    let summary: Value = serde_json::from_str(&out).unwrap();
    let site = &summary["site"]["grid"];
    assert!((site["lat_deg"].as_f64().unwrap() - 3.35).abs() < 1e-9, "{summary}");
    assert!((site["lon_deg"].as_f64().unwrap() + 25.0).abs() < 1e-9, "{summary}");
    let (code, _, err) = run(&["plan", "--currents", path_str(&ship), "--allow-moving"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("mean position"), "{err}");
    // Issue 30, "Done when": `site` sizes the transit at its mean position (refused without
    // --allow-moving, as every reader is), and `plan` and `optimize` run on the scenario.
    let scenario = dir.path().join("ship.toml");
    let (code, _, err) =
        run(&["site", "--currents", path_str(&ship), "--out", path_str(&scenario)]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("moving") && !scenario.exists(), "{err}");
    let data = ["--currents", path_str(&ship), "--allow-moving"];
    let (code, _, err) = run(&[&["site", "--out", path_str(&scenario)][..], &data].concat());
    assert_eq!(code, Some(0), "{err}");
    let (code, out, err) =
        run(&[&["plan", "--json", "--scenario", path_str(&scenario)][..], &data].concat());
    assert_eq!(code, Some(0), "{err}");
    let planned: Value = serde_json::from_str(&out).unwrap();
    let (code, out, err) = run(&[
        &["optimize", "--json", "--method", "lbfgs", "--scenario", path_str(&scenario)][..],
        &data,
    ]
    .concat());
    match code {
        Some(0) => {
            let best: Value =
                serde_json::from_str::<Value>(&out).unwrap()["runs"][0]["best"].clone();
            assert!(best["power_kw"].as_f64().unwrap() > 0.0, "{best}");
        }
        Some(3) => assert!(
            err.contains("no net power") && planned["mean_net_power_kw"].as_f64().unwrap() <= 0.0,
            "{err}"
        ),
        other => panic!("optimize: {other:?}: {err}"),
    }
}

/// A latitude over time that varies is a moving platform without a `featureType`; one that
/// stays put (a mooring's recorded position) is not.
#[test]
fn a_drifting_position_without_a_feature_type_is_moving_and_a_fixed_one_is_not() {
    let dir = tempfile::tempdir().unwrap();
    let n = 48;
    let drifter = Mooring {
        track: Some(((0..n).map(|k| 26.0 + 0.5 * k as f64 / 47.0).collect(), vec![-80.0; n])),
        ..Mooring::default()
    }
    .write(dir.path(), "drifter.nc");
    let (code, _, err) = run(&["currents", "--currents", path_str(&drifter)]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("moving") && err.contains("latitude 26 to 26.5 (variable `lat`)"),
        "{err}"
    );
    let fixed = Mooring { track: Some((vec![26.0; n], vec![-80.0; n])), ..Mooring::default() }
        .write(dir.path(), "fixed.nc");
    let (code, _, err) = run(&["plan", "--currents", path_str(&fixed)]);
    assert_eq!(code, Some(0), "{err}");
}

/// A ship ADCP file whose every bin has gaps longer than --max-gap was refused by `currents`
/// ("no bin is usable ..."), naming only the first bin, although `currents` promises to show
/// any file it can parse: it now shows every bin with its reason, and the planning commands
/// refuse it naming every bin the band needs.
#[test]
fn currents_shows_a_file_whose_every_bin_is_unusable_and_plan_names_every_bin() {
    let dir = tempfile::tempdir().unwrap();
    let gappy = Mooring { missing: |k, _| (2..6).contains(&(k % 8)), ..Mooring::default() }
        .write(dir.path(), "gappy.nc");
    let (code, out, err) = run(&["currents", "--currents", path_str(&gappy)]);
    assert_eq!(code, Some(0), "{err}");
    for b in 1..=10 {
        let line = format!("dropped      bin {} m: no data from", 20 * b);
        assert!(out.contains(&line), "{line} in {out}");
    }
    assert!(out.contains("field        none: no bin is usable"), "{out}");
    assert!(out.contains("planners     refuse these data"), "{out}");
    let (code, out, _) = run(&["currents", "--currents", path_str(&gappy), "--json"]);
    assert_eq!(code, Some(0));
    let summary: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(summary["dropped_bins"].as_array().unwrap().len(), 10, "{summary}");
    assert!(summary["no_field"].as_str().unwrap().contains("and 6 more"), "{summary}");
    // Nothing to write: refused, and no file left.
    let written = dir.path().join("gappy.csv");
    let (code, _, err) =
        run(&["currents", "--currents", path_str(&gappy), "--out", path_str(&written)]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--out") && err.contains("no planning field"), "{err}");
    assert!(!written.exists());
    // The planners refuse it in one line naming every bin the band 50–150 m needs: 40 m
    // (the nearest above), 60 to 140 m, and 160 m (the nearest below).
    let (code, out, err) = run(&["plan", "--currents", path_str(&gappy)]);
    assert_eq!(code, Some(2), "{err}");
    assert!(out.is_empty() && err.lines().count() == 1, "{err}");
    assert!(err.contains("depth 40 m: no data from"), "{err}");
    assert!(err.contains("6 more bins the band needs are unusable: 60 m (no data from"), "{err}");
    assert!(err.contains("and 2 more (octcd currents lists each)"), "{err}");
}

/// GOCD current meters have `calendar = "none"`: refused with no way through. The refusal
/// names --calendar, which reads the times in the standard calendar and says so; it never
/// overrides a calendar the file names, and a CSV has none to override.
#[test]
fn a_none_calendar_is_read_with_calendar_standard_and_refused_without_it() {
    let dir = tempfile::tempdir().unwrap();
    let with_calendar = |calendar: &str, name: &str| {
        Mooring {
            time_attrs: vec![
                ("units", text("hours since 2020-01-01 00:00:00")),
                ("calendar", text(calendar)),
            ],
            ..Mooring::default()
        }
        .write(dir.path(), name)
    };
    let meter = with_calendar("none", "gocd_cm.nc");
    let (code, _, err) = run(&["currents", "--currents", path_str(&meter)]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("gocd_cm.nc") && err.contains("calendar = none"), "{err}");
    assert!(err.contains("give --calendar standard"), "{err}");
    let (code, out, err) =
        run(&["plan", "--currents", path_str(&meter), "--calendar", "standard", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains(
            "calendar = none; its times read as dates of the standard calendar (--calendar)"
        ),
        "{err}"
    );
    let report: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["path"][1]["time_h"], 1.0);
    let (code, out, _) =
        run(&["currents", "--currents", path_str(&meter), "--calendar", "standard"]);
    assert_eq!(code, Some(0));
    assert!(out.contains("time         2020-01-01T00:00:00Z to 2020-01-02T23:00:00Z"), "{out}");
    let day360 = with_calendar("360_day", "day360.nc");
    let (code, _, err) =
        run(&["currents", "--currents", path_str(&day360), "--calendar", "standard"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("`360_day`, which --calendar does not override"), "{err}");
    let csv = crate::common::binary::write(
        dir.path(),
        "a.csv",
        crate::common::binary::good_csv(4).as_bytes(),
    );
    let (code, _, err) = run(&["currents", "--currents", path_str(&csv), "--calendar", "standard"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--calendar: applies to NetCDF data only"), "{err}");
}

/// The real-shaped dolfyn file with `pressure` and no `depth` was refused outright; the refusal
/// now names --depth-from-pressure, which computes the depth as p / (rho g) in dolfyn's way
/// (the height above the bed added for an instrument on the bed).
#[test]
fn a_dolfyn_file_without_depth_reads_with_depth_from_pressure() {
    let nodepth = real_fixture("adcp_nodepth.nc");
    let e = load(&nodepth, &ReadOptions::default()).unwrap_err().to_string();
    assert!(e.contains("give --depth-from-pressure"), "{e}");
    let read = |rho: Option<f64>| {
        let options = ReadOptions {
            depth_from_pressure: true,
            water_density_kg_m3: rho,
            ..ReadOptions::default()
        };
        load(&nodepth, &options).unwrap()
    };
    // The fixture's pressure is (water depth − h_deploy) g rho / 1e4 dbar with rho = 1024.5
    // kg/m³ and a water depth of 40 m ± 0.6 m of tide.
    let exact = read(Some(1024.5));
    let seabed = exact.provenance.seabed.clone().unwrap();
    assert!((seabed.depth_m - 40.0).abs() <= 0.6, "{seabed:?}");
    assert!(seabed.source.contains("from `pressure`"), "{seabed:?}");
    // The bins hang from the median water depth (range 4.5 m: the deepest the field keeps).
    let bins = &exact.field.bin_depths_m;
    assert!(bins.iter().any(|z| (z - (seabed.depth_m - 4.5)).abs() < 1e-6), "{bins:?} {seabed:?}");
    let conventions = exact.provenance.conventions.join("\n");
    assert!(
        conventions.contains(&format!("at the median depth {} m", seabed.depth_m)),
        "{conventions}"
    );
    assert!(conventions.contains("depth from `pressure` in dbar"), "{conventions}");
    assert!(conventions.contains("h_deploy 0.5 m"), "{conventions}");
    // The default 1025 kg/m³ makes the pressure's part of the depth 1024.5 / 1025 as deep.
    let default = read(None).provenance.seabed.unwrap();
    let expected = 0.5 + (seabed.depth_m - 0.5) * 1024.5 / 1025.0;
    assert!((default.depth_m - expected).abs() < 1.5e-3, "{default:?} vs {expected}");
    let dir = tempfile::tempdir().unwrap();
    let mooring = Mooring::default().write(dir.path(), "m.nc");
    for (args, phrase) in [
        (
            vec!["--water-density", "1020"],
            "--water-density: applies only with --depth-from-pressure",
        ),
        (
            vec!["--depth-from-pressure", "--water-density", "2000"],
            "--water-density 2000: kg/m³ is not the density of water",
        ),
    ] {
        let mut all = vec!["currents", "--currents", path_str(&nodepth)];
        all.extend(args);
        let (code, _, err) = run(&all);
        assert_eq!(code, Some(2), "{err}");
        assert!(err.contains(phrase), "{phrase} in {err}");
    }
    let (code, _, err) =
        run(&["currents", "--currents", path_str(&mooring), "--depth-from-pressure"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("applies to dolfyn ADCP files"), "{err}");
}

/// A gridded column's seabed (`sea_floor_depth_below_sea_surface`) was left at the default
/// 325 m: it is now the plan's seabed when neither --seabed nor the scenario sets one, and
/// the report says which.
#[test]
fn the_seabed_of_a_gridded_column_comes_from_the_file_and_the_report_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let seabed_var = |depth_m: f64| Var {
        name: "sea_floor",
        dims: vec![],
        attrs: vec![
            ("standard_name", text("sea_floor_depth_below_sea_surface")),
            ("units", text("m")),
        ],
        values: vec![depth_m],
    };
    let column = Mooring { extra: vec![seabed_var(180.0)], ..Mooring::default() }
        .write(dir.path(), "hycom_column.nc");
    let plan = |extra: &[&str]| {
        let mut args = vec!["plan", "--currents", path_str(&column), "--json"];
        args.extend(extra);
        let (code, out, err) = run(&args);
        assert_eq!(code, Some(0), "{err}");
        serde_json::from_str::<Value>(&out).unwrap()
    };
    let report = plan(&[]);
    assert_eq!(report["seabed_depth_m"], 180.0, "{}", report["seabed_source"]);
    let source = report["seabed_source"].as_str().unwrap();
    assert!(source.contains("hycom_column.nc: variable `sea_floor`"), "{source}");
    let report = plan(&["--seabed", "300"]);
    assert_eq!(
        (report["seabed_depth_m"].as_f64(), report["seabed_source"].as_str()),
        (Some(300.0), Some("--seabed 300"))
    );
    let scenario = crate::common::binary::write(dir.path(), "s.toml", b"[site]\nseabed = 250.0\n");
    let report = plan(&["--scenario", path_str(&scenario)]);
    assert_eq!(report["seabed_depth_m"], 250.0);
    assert!(report["seabed_source"].as_str().unwrap().starts_with("the scenario"), "{report}");
    let (code, out, _) = run(&["plan", "--currents", path_str(&column)]);
    assert_eq!(code, Some(0));
    assert!(out.contains("seabed     180 m, from "), "{out}");
    let (code, out, _) = run(&["currents", "--currents", path_str(&column)]);
    assert_eq!(code, Some(0));
    assert!(out.contains("seabed       180 m (variable `sea_floor`)"), "{out}");
    // Without one, the defaults say so.
    let plain = Mooring::default().write(dir.path(), "plain.nc");
    let (code, out, _) = run(&["plan", "--currents", path_str(&plain), "--json"]);
    assert_eq!(code, Some(0));
    let report: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["seabed_depth_m"], 325.0);
    assert!(report["seabed_source"].as_str().unwrap().starts_with("the defaults"));
    // A seabed above the band's bottom is refused, naming where it came from.
    let shallow = Mooring { extra: vec![seabed_var(120.0)], ..Mooring::default() }
        .write(dir.path(), "shelf.nc");
    let (code, _, err) = run(&["plan", "--currents", path_str(&shallow)]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("shelf.nc: variable `sea_floor`") && err.contains("120 m"), "{err}");
    assert!(err.contains("--band"), "{err}");
}

/// A single-depth current meter ("needs at least 2 depth bins") could not even be looked at:
/// `currents` now shows it, the planners refuse it with the reason and where to look, and
/// `plan --planner hold` evaluates it at its depth.
#[test]
fn a_single_depth_current_meter_is_shown_and_the_planners_refuse_it_with_a_hint() {
    let dir = tempfile::tempdir().unwrap();
    let meter = Mooring { depths_m: vec![35.0], ..Mooring::default() }
        .write(dir.path(), "current_meter.nc");
    let (code, out, err) = run(&["currents", "--currents", path_str(&meter)]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("field        none: needs at least 2 depth bins"), "{out}");
    assert!(out.contains("single-depth record"), "{out}");
    let (code, _, err) = run(&["plan", "--currents", path_str(&meter)]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("current_meter.nc") && err.contains("single-depth record"), "{err}");
    assert!(err.contains("octcd currents shows the record"), "{err}");
    assert!(err.contains(octcd::field::HOLD_HINT), "{err}");
    // A GOCD current meter (`calendar = "none"`, one depth) is planned by the fixed-depth
    // evaluation, at its depth (tests/suite/planners.rs checks the value).
    let gocd = Mooring {
        depths_m: vec![35.0],
        time_attrs: vec![
            ("units", text("hours since 2020-01-01 00:00:00")),
            ("calendar", text("none")),
        ],
        ..Mooring::default()
    }
    .write(dir.path(), "gocd_cm.nc");
    let gocd = path_str(&gocd);
    let (code, out, err) =
        run(&["plan", "--currents", gocd, "--calendar", "standard", "--planner", "hold", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let report: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        (report["planner"].as_str(), report["hold_depth_m"].as_f64()),
        (Some("hold"), Some(35.0))
    );
    assert_eq!(report["steps"], 48);
    assert!(report["mean_net_power_kw"].as_f64().unwrap().is_finite());
}

/// Issue 30, "Done when": on a GOCD current meter (`calendar = "none"`, one depth at 35 m, the
/// water depth in the file) `octcd site` refused the single-depth record. It now writes a
/// scenario that holds the turbine at the meter's depth, sized to its speeds and to the 60 m of
/// water; on it `plan`, `optimize`, `certify` and `sensitivity` give the sized turbine, and
/// `optimize`'s best is a design with net power that fits the water with its clearance.
#[test]
fn site_sizes_a_single_depth_current_meter_that_plan_and_optimize_then_use() {
    let dir = tempfile::tempdir().unwrap();
    let sea_floor = Var {
        name: "sea_floor",
        dims: vec![],
        attrs: vec![
            ("standard_name", text("sea_floor_depth_below_sea_surface")),
            ("units", text("m")),
        ],
        values: vec![60.0],
    };
    let meter = Mooring {
        depths_m: vec![35.0],
        time_attrs: vec![
            ("units", text("hours since 2020-01-01 00:00:00")),
            ("calendar", text("none")),
        ],
        extra: vec![sea_floor],
        ..Mooring::default()
    }
    .write(dir.path(), "gocd_cm.nc");
    let data = ["--currents", path_str(&meter), "--calendar", "standard"];
    let scenario = dir.path().join("meter.toml");
    let with = |command: &[&str]| {
        let mut args = command.to_vec();
        args.extend(data);
        args.extend(["--scenario", path_str(&scenario), "--json"]);
        let (code, out, err) = run(&args);
        assert_eq!(code, Some(0), "{args:?}: {err}");
        serde_json::from_str::<Value>(&out).unwrap()
    };
    let mut site = vec!["site", "--json", "--out", path_str(&scenario)];
    site.extend(data);
    let (code, out, err) = run(&site);
    assert_eq!(code, Some(0), "{err}");
    let report: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["hold_depth_m"], 35.0, "{report}");
    let value = |name: &str| {
        let values = report["values"].as_array().unwrap();
        values.iter().find(|v| v["name"] == name).and_then(|v| v["value"].as_f64()).unwrap()
    };
    assert_eq!((value("site.seabed"), value("planner.hold_depth_m")), (60.0, 35.0));
    assert_eq!(value("constants.nominal_depth_m"), 35.0);
    // The cable reaches the meter's depth: L_b = H − z = 25 m, the box's shortest too.
    assert_eq!(value("constants.base_cable_length_m"), 25.0);
    assert_eq!(value("bounds.cable_length_m[0]"), 25.0);
    // The largest rotor whose fit holds 35 m under 60 m of water: d/2 + 0.1 d <= 25 m.
    assert_eq!(value("rotor_bound_m"), 41.66);
    let written: toml::Table = std::fs::read_to_string(&scenario).unwrap().parse().unwrap();
    assert_eq!(written["planner"]["kind"].as_str(), Some("hold"));

    let planned = with(&["plan"]);
    assert_eq!(
        (planned["planner"].as_str(), planned["hold_depth_m"].as_f64()),
        (Some("hold"), Some(35.0))
    );
    assert_eq!(planned["seabed_depth_m"], 60.0);
    assert_eq!(planned["out_of_envelope_steps"], 0, "sized to the meter's speeds");
    assert!(planned["mean_net_power_kw"].as_f64().unwrap() > 0.0, "{planned}");

    let optimized = with(&["optimize", "--method", "lbfgs"]);
    assert_eq!(optimized["hold_depth_m"], 35.0);
    let best = &optimized["runs"][0]["best"];
    assert!(best["power_kw"].as_f64().unwrap() > 0.0, "{best}");
    let d = best["design"]["rotor_diameter_m"].as_f64().unwrap();
    let reach = d / 2.0 + (0.1 * d).max(1.0);
    assert!(reach <= 35.0 && 35.0 + reach <= 60.0, "a {d} m rotor fits 35 m in 60 m of water");
    assert!(best["design"]["cable_length_m"].as_f64().unwrap() >= 25.0, "{best}");

    let certified = with(&["certify", "--tolerance", "1e-3"]);
    assert_eq!(certified["converged"], true, "{certified}");
    assert!(
        certified["upper_bound_kw_per_kg"].as_f64().unwrap()
            >= best["power_to_weight_kw_per_kg"].as_f64().unwrap()
    );
    let sensitivity = with(&["sensitivity", "--points", "3"]);
    assert_eq!(sensitivity["hold_depth_m"], 35.0);
    // The depth path of optimize's figures drew the band 0–60 m that hold does not use (the
    // water column): held, it shows the data's depths, as plan's does.
    let figures = dir.path().join("figures");
    with(&["optimize", "--method", "lbfgs", "--figures", path_str(&figures)]);
    let svg = std::fs::read_to_string(figures.join("depth_path.svg")).unwrap();
    assert!(!svg.contains("operating band") && svg.contains("the whole field"), "{svg:.300}");
}

/// Issue 30: the fixed-depth co-design says "no net power" (exit 3) where no design of the box
/// makes any, as the planners that move do, never presenting the box's corner; and the
/// relaxation, which relaxes the choice of depth, is refused as the surrogate of hold.
#[test]
fn the_fixed_depth_co_design_says_no_net_power_and_refuses_the_qp_surrogate() {
    let dir = tempfile::tempdir().unwrap();
    let mut csv = String::from("time,depth_m,speed_m_s\n");
    for k in 0..48 {
        csv += &format!("{k},30,{}\n", if k % 2 == 0 { 0.2 } else { 0.45 });
    }
    let slow = dir.path().join("slow_meter.csv");
    std::fs::write(&slow, csv).unwrap();
    for command in
        [&["optimize", "--method", "ga", "--generations", "2"][..], &["certify"], &["sensitivity"]]
    {
        let mut args = command.to_vec();
        args.extend(["--currents", path_str(&slow), "--planner", "hold"]);
        let (code, out, err) = run(&args);
        assert_eq!(code, Some(3), "{args:?}: {err}");
        assert!(err.contains("no net power") && out.is_empty(), "{args:?}: {err}");
        assert!(err.contains("check the depth held") && !err.contains("the band"), "{err}");
    }
    let (code, _, err) = run(&[
        "optimize",
        "--currents",
        path_str(&slow),
        "--planner",
        "hold",
        "--method",
        "lbfgs",
        "--surrogate",
        "qp",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.starts_with("octcd: --surrogate: qp relaxes the choice of depth"), "{err}");
}

/// Issue 31, item 2: `currents --out x.nc` wrote a file octcd then could not read
/// ("+10000-01-02T22:00:00Z"). A record past the year 9999 (here read from NetCDF, whose reader
/// takes ten thousand years either side of 1970) is refused by `--out` before a byte is written,
/// as CSV and as NetCDF, with exit 2; and numeric CSV times read with --time-units go through
/// `.nc` and `.csv` and back to the same stamps.
#[test]
fn currents_out_never_writes_a_time_it_cannot_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let far = Mooring {
        times: 6,
        time_attrs: vec![("units", text("hours since 9999-12-31 22:00:00"))],
        ..Mooring::default()
    }
    .write(dir.path(), "far.nc");
    let (code, out, err) = run(&["currents", "--currents", path_str(&far)]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("+10000-01-01T03:00:00Z"), "{out}");
    for name in ["far_out.nc", "far_out.csv"] {
        let target = dir.path().join(name);
        let (code, _, err) =
            run(&["currents", "--currents", path_str(&far), "--out", path_str(&target)]);
        assert_eq!(code, Some(2), "{name}: {err}");
        assert!(
            err.contains(
                "time `+10000-01-01T00:00:00Z` of step 2 is not a date of the years 0 to 9999"
            ),
            "{err}"
        );
        assert!(err.contains("would not read the file back"), "{err}");
        assert!(!target.exists(), "{name} written");
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "only far.nc");

    let mut csv = String::from("time,depth_m,speed_m_s\n");
    for k in 0..6u64 {
        for z in [40, 100, 160] {
            csv += &format!("{},{z},{}\n", 1_504_224_000 + 600 * k, 1.0 + 0.01 * k as f64);
        }
    }
    let source = dir.path().join("epoch.csv");
    std::fs::write(&source, csv).unwrap();
    let units = "seconds since 1970-01-01";
    let (code, _, err) = run(&["currents", "--currents", path_str(&source)]);
    assert_eq!(code, Some(2));
    assert!(err.contains("--time-units \"seconds since 1970-01-01\""), "{err}");
    let stamps = |path: &Path, extra: &[&str]| {
        let (code, out, err) =
            run(&[&["currents", "--json", "--currents", path_str(path)], extra].concat());
        assert_eq!(code, Some(0), "{err}");
        let v: Value = serde_json::from_str(&out).unwrap();
        (v["start"].clone(), v["end"].clone(), v["planning_step_minutes"].clone())
    };
    let read = stamps(&source, &["--time-units", units]);
    assert_eq!(read.0, "2017-09-01T00:00:00Z");
    assert_eq!(read.1, "2017-09-01T00:50:00Z");
    for name in ["epoch.nc", "epoch_out.csv"] {
        let target = dir.path().join(name);
        let args = ["currents", "--currents", path_str(&source), "--time-units", units];
        let (code, _, err) = run(&[&args[..], &["--out", path_str(&target)]].concat());
        assert_eq!(code, Some(0), "{name}: {err}");
        assert_eq!(stamps(&target, &[]), read, "{name}");
    }
}

/// Issue 31, item 11: times 1 ns apart read "times 0 and 1 are equal". They are one time as
/// octcd counts time, a double of hours since 1970: the message says so, and its resolution.
#[test]
fn nanosecond_times_are_said_to_be_below_the_resolution_not_equal() {
    let dir = tempfile::tempdir().unwrap();
    let path = Mooring {
        times: 3,
        time_attrs: vec![("units", text("nanoseconds since 2020-08-15 00:00:00"))],
        ..Mooring::default()
    }
    .write(dir.path(), "ns.nc");
    let (code, _, err) = run(&["currents", "--currents", path_str(&path)]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("times 0 and 1 are one time, 2020-08-15T00:00:00Z"), "{err}");
    assert!(err.contains("which tells apart instants 0.21 µs apart there"), "{err}");
    assert!(err.contains("nanoseconds apart"), "{err}");
}

/// A dolfyn ADCP file on the bed looking up, 4 profiles of 6 cells of 0.5 m (ranges 1–3.5 m),
/// earth coordinates, speed 1 + 0.1 r + 0.01 k east at range index r and step k, the water
/// depth `depth_m` per step, and the cells `masked` (step, range index) NaN.
fn dolfyn_up(dir: &Path, depth_m: [f64; 4], masked: &[(usize, usize)]) -> PathBuf {
    let ranges = [1.0, 1.5, 2.0, 2.5, 3.0, 3.5];
    let (nt, nr) = (depth_m.len(), ranges.len());
    let mut b = NcFileBuilder::new();
    for (k, v) in [("coord_sys", "earth"), ("orientation", "up")] {
        b.add_attribute(k, text(v)).unwrap();
    }
    b.add_attribute("cell_size", NcAttrValue::Doubles(vec![0.5])).unwrap();
    let dim =
        |b: &mut NcFileBuilder, n: &str, size: usize| b.add_dimension(n, size as u64).unwrap();
    let (d_dir, d_range, d_time, d_len) = (
        dim(&mut b, "dir", 4),
        dim(&mut b, "range", nr),
        dim(&mut b, "time", nt),
        dim(&mut b, "strlen", 2),
    );
    let dirs = b.add_char_variable("dir", &[d_dir, d_len]).unwrap();
    b.write_char_variable_strings(dirs, &["E", "N", "U1", "U2"]).unwrap();
    let var = |b: &mut NcFileBuilder, name: &str, dims: &[_], units: &str, values: &[f64]| {
        let id = b.add_variable::<f64>(name, dims).unwrap();
        b.add_variable_attribute(id, "units", text(units)).unwrap();
        b.write_variable(id, values).unwrap();
    };
    var(&mut b, "time", &[d_time], "hours since 2020-08-15 00:00:00", &[0.0, 1.0, 2.0, 3.0]);
    var(&mut b, "range", &[d_range], "m", &ranges);
    var(&mut b, "depth", &[d_time], "m", &depth_m);
    let mut vel = vec![0.0; 4 * nr * nt];
    for r in 0..nr {
        for k in 0..nt {
            let east = if masked.contains(&(k, r)) {
                f64::NAN
            } else {
                1.0 + 0.1 * r as f64 + 0.01 * k as f64
            };
            vel[r * nt + k] = east; // dir 0 (E); N, U1, U2 stay 0
        }
    }
    var(&mut b, "vel", &[d_dir, d_range, d_time], "m/s", &vel);
    let path = dir.join("dolfyn_up.nc");
    b.write(
        std::io::BufWriter::new(std::fs::File::create(&path).unwrap()),
        NcWriteOptions::classic(),
    )
    .unwrap();
    path
}

/// Issue 31, item 16: in the Sequim Bay file one cell of the bin nearest the surface (1.875 m
/// at 14:42:30) was missing, and filled in time (0.4251 m/s), where xarray reads the bin
/// measured 0.3 mm below it (0.4181). The rule of docs/model.md §4: a fixed bin past the last
/// bin with a value, toward the surface or a masked bin, takes that bin's value when it lies
/// within half a cell of its centre (inside its cell), and is missing beyond.
#[test]
fn a_fixed_bin_within_half_a_cell_of_the_last_measured_bin_takes_its_value() {
    let dir = tempfile::tempdir().unwrap();
    // The median water depth is 4.1 m: fixed bins at 0.6–3.1 m. At step 1 the water is
    // 0.3 mm deeper (the shallowest cell's centre 0.3 mm below the 0.6 m bin); at step 2 it is
    // 4.2 m with the shallowest cell masked (1.1 m lies 0.1 m above the next cell); at step
    // 3, 4 m with it masked (0.6 m lies 0.4 m, past half a cell, above the next).
    let path = dolfyn_up(dir.path(), [4.1, 4.1003, 4.2, 4.0], &[(2, 5), (3, 5)]);
    let raw = octcd::currents::RawRecord::read(&path, &ReadOptions::default()).unwrap();
    let p = &raw.profiles;
    assert_eq!(p.bin_depths_m, [0.6, 1.1, 1.6, 2.1, 2.6, 3.1]);
    let at = |k: usize, bin: usize| p.speed_m_s[k * 6 + bin];
    let speed = |k: usize, r: usize| 1.0 + 0.1 * r as f64 + 0.01 * k as f64;
    assert_eq!(at(0, 0), speed(0, 5));
    assert_eq!(at(1, 0), speed(1, 5), "0.3 mm from a measured cell");
    assert_eq!(at(2, 1), speed(2, 4), "0.1 m from a measured cell, its neighbour masked");
    assert!(at(2, 0).is_nan(), "the masked cell itself");
    assert!(at(3, 0).is_nan(), "0.4 m from the nearest measured cell");
    // Between two measured cells, linear as before: 1.1 m at step 3 lies 0.1 m below the
    // cell of range 3 (at 1 m) and 0.4 m above that of range 2.5.
    let expected = speed(3, 4) + (1.1 - 1.0) / 0.5 * (speed(3, 3) - speed(3, 4));
    assert!((at(3, 1) - expected).abs() < 1e-12, "{} vs {expected}", at(3, 1));
}

/// Issue 30: `site` printed the Sequim Bay record as "183 steps of 0.0833333 h"; it says
/// "183 steps of 5 min", as `plan` does.
#[test]
fn site_names_a_five_minute_step_in_minutes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.toml");
    let sequim = real_fixture("adcp.ENU.b1.20200815.nc");
    let (code, stdout, err) =
        run(&["site", "--currents", path_str(&sequim), "--out", path_str(&out)]);
    assert_eq!(code, Some(0), "{err}");
    assert!(stdout.contains("183 steps of 5 min (docs/model.md §12)"), "{stdout}");
}
