//! Issue 30, "Your own site": the band and the seabed as parameters (`--band`, `--seabed`, the
//! scenario's `[site]`), a rotor that does not fit the band refused with its numbers, the
//! out-of-envelope warning, and `octcd site`, a scenario sized to the data (docs/model.md §12)
//! on which `plan` and `optimize` give a design with net power or say "no net power". Each runs
//! the binary, except the property test of the sizing rules.

use std::path::{Path, PathBuf};

use octcd::field::CurrentField;
use octcd::model::Constants;
use octcd::sizing::{SeabedSource, SiteData, size};
use proptest::prelude::*;

use crate::common::binary::{octcd, write};

/// The one stderr line of a refusal (exit 2, nothing on stdout).
fn refused(args: &[&str]) -> String {
    let out = octcd(args);
    let stderr = String::from_utf8_lossy(&out.stderr).trim_end().to_string();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(out.stdout.is_empty(), "{args:?}");
    assert!(!stderr.contains('\n'), "one line: {stderr}");
    stderr
}

/// `plan --json`'s numbers of `args`.
fn planned(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["plan", "--json", "--planner", "dp"];
    all.extend(args);
    let out = octcd(&all);
    assert!(out.status.success(), "{all:?}: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Bug (issue 30): a 22 m rotor planned and optimized in a 2–6 m band in 10 m of water.
#[test]
fn a_rotor_that_does_not_fit_the_band_is_refused_with_its_numbers() {
    let line = refused(&["plan", "--band", "10:30", "--seabed", "40"]);
    assert!(
        line.starts_with("octcd: the base design: a 20 m rotor does not fit the band 10–30 m over a seabed at 40 m"),
        "{line}"
    );
    assert!(line.contains("clearance of 2 m it flies only from 12 to 28 m"), "{line}");
    assert!(line.contains("octcd site"), "{line}");
    // Water shallower than the rotor and its two clearances: said so, not as a reversed range.
    let line = refused(&["plan", "--band", "5:20", "--seabed", "26", "--design", "22,700,31.215"]);
    assert!(line.contains("clearance of 2.2 m it needs 26.4 m of water"), "{line}");
    let line =
        refused(&["optimize", "--band", "10:30", "--seabed", "40", "--design", "4,700,31.215"]);
    assert!(line.contains("the default box: a 22 m rotor does not fit"), "{line}");
    // A small rotor fits, and plans in the band given.
    let json = planned(&["--band", "10:30", "--seabed", "40", "--design", "4,700,31.215"]);
    let depths: Vec<f64> =
        json["path"].as_array().unwrap().iter().map(|p| p["depth_m"].as_f64().unwrap()).collect();
    assert!(depths.iter().all(|z| (10.0..=30.0).contains(z)), "{depths:?}");
}

/// The band and the seabed have the same names everywhere: `--band`/`--seabed` and the
/// scenario's `[site]` give the same plan, and a flag overrides the file.
#[test]
fn band_and_seabed_flags_and_the_scenario_site_table_agree() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = write(dir.path(), "s.toml", b"[site]\nband = [40.0, 120.0]\nseabed = 200.0\n");
    let by_file = planned(&["--scenario", scenario.to_str().unwrap()]);
    let by_flags = planned(&["--band", "40:120", "--seabed", "200"]);
    assert_eq!(by_file["mean_net_power_kw"], by_flags["mean_net_power_kw"]);
    let default = planned(&[]);
    assert_ne!(by_file["mean_net_power_kw"], default["mean_net_power_kw"], "the band is used");
    let overridden = planned(&["--scenario", scenario.to_str().unwrap(), "--band", "50:150"]);
    let seabed_only = planned(&["--seabed", "200"]);
    assert_eq!(overridden["mean_net_power_kw"], seabed_only["mean_net_power_kw"]);
}

/// Bad bands and seabeds name their parameter, and a scenario that sets the band twice is
/// refused at the line of `[site]`.
#[test]
fn bad_bands_and_seabeds_are_named() {
    for (args, needle) in [
        (vec!["--band", "30:10"], "--band: 30:10 must be MIN:MAX depths in m with 0 <= MIN < MAX"),
        (vec!["--band", "a:10"], "--band"),
        (vec!["--band", "10"], "--band"),
        (vec!["--seabed", "-5"], "--seabed: -5 m must be a depth in (0, 11000] m"),
        (vec!["--seabed", "100"], "--seabed: seabed_depth_m 100 must be at least max_depth_m"),
    ] {
        let mut all = vec!["plan"];
        all.extend(&args);
        let line = refused(&all);
        assert!(line.contains(needle), "{args:?}: {line}");
    }
    let dir = tempfile::tempdir().unwrap();
    let both = write(
        dir.path(),
        "b.toml",
        b"[constants]\nmin_depth_m = 40.0\n[site]\nband = [40.0, 120.0]\n",
    );
    let line = refused(&["plan", "--scenario", both.to_str().unwrap()]);
    assert!(
        line.contains("b.toml, line 4, column 1: site.band and constants.min_depth_m both set it"),
        "{line}"
    );
    let bad = write(dir.path(), "c.toml", b"[site]\nseabed = 100.0\n");
    let line = refused(&["plan", "--scenario", bad.to_str().unwrap()]);
    assert!(line.contains("c.toml, line 2, column 1: constants.seabed_depth_m: 100"), "{line}");
}

/// Issue 30: on slow water every step was out of the envelope and nothing said why.
#[test]
fn most_steps_out_of_the_envelope_are_explained() {
    let dir = tempfile::tempdir().unwrap();
    let mut csv = String::from("time,depth_m,speed_m_s\n");
    for k in 0..24 {
        for z in [40, 100, 160] {
            csv += &format!("{k},{z},0.4\n");
        }
    }
    let data = write(dir.path(), "slow.csv", csv.as_bytes());
    let out = octcd(&["plan", "--currents", data.to_str().unwrap()]);
    assert!(out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("24 of 24 steps (100%) are out of the envelope"), "{stderr}");
    assert!(stderr.contains("nominal_speed_m_s 1.6") && stderr.contains("octcd site"), "{stderr}");
    let quiet = octcd(&["--quiet", "plan", "--currents", data.to_str().unwrap()]);
    assert!(quiet.stderr.is_empty());
    // The default record: 33 of 720 steps, under the share that is said.
    let default = octcd(&["plan"]);
    assert!(!String::from_utf8_lossy(&default.stderr).contains("envelope"));
}

/// The real Sequim Bay ADCP file (10 m of water, bins 0.4–7.9 m).
const SEQUIM: &str =
    concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/netcdf/adcp.ENU.b1.20200815.nc");

fn s(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// A shallow mooring as long CSV: bins 1–26 m (the seabed below 26 m), 30 days hourly, a mean
/// flow of 1 m/s with an M2 tide across it, slowing towards the bed.
fn shallow_mooring(dir: &Path) -> PathBuf {
    let mut csv = String::from("time,depth_m,u_m_s,v_m_s\n");
    for k in 0..720 {
        let phase = 2.0 * std::f64::consts::PI * k as f64 / 12.42;
        for z in 1..=26 {
            let shear = ((27.0 - z as f64) / 26.0).powf(1.0 / 7.0);
            let (u, v) = ((1.0 + 0.5 * phase.cos()) * shear, 0.3 * phase.sin() * shear);
            csv += &format!("{k},{z},{u:.4},{v:.4}\n");
        }
    }
    write(dir, "mooring.csv", csv.as_bytes())
}

/// HYCOM GLBy's depth levels to 1000 m.
const HYCOM_LEVELS_M: [f64; 33] = [
    0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0, 60.0,
    70.0, 80.0, 90.0, 100.0, 125.0, 150.0, 200.0, 250.0, 300.0, 350.0, 400.0, 500.0, 600.0, 700.0,
    800.0, 900.0, 1000.0,
];

/// A HYCOM-like region as CF NetCDF (time, depth, lat, lon), packed shorts: 2 × 2 columns on
/// HYCOM's levels to 1000 m, 10 days hourly, a surface jet decaying with depth and a tide; the
/// column at (26.08, −79.76) has its seabed at 800 m (fill values below).
fn hycom_column(dir: &Path) -> PathBuf {
    use octcd::currents::{NetcdfAbout, PackedSpeedGrid};
    let (steps, rows, cols) = (240, 2, 2);
    let bins = HYCOM_LEVELS_M.len();
    let mut packed = Vec::with_capacity(steps * bins * rows * cols);
    for k in 0..steps {
        let tide = 0.1 * (2.0 * std::f64::consts::PI * k as f64 / 12.42).sin();
        for z in HYCOM_LEVELS_M {
            for row in 0..rows {
                for col in 0..cols {
                    let below_seabed = row == 1 && col == 1 && z > 800.0;
                    let v = 0.25 + 1.3 * (-z / 150.0).exp() + tide;
                    packed.push(PackedSpeedGrid::pack((!below_seabed).then_some(v)));
                }
            }
        }
    }
    let grid = PackedSpeedGrid {
        time_labels: (0..steps).map(|k| format!("{k}")).collect(),
        times_h: (0..steps).map(|k| k as f64).collect(),
        bin_depths_m: HYCOM_LEVELS_M.to_vec(),
        lat_deg: vec![26.0, 26.08],
        lon_deg: vec![-79.84, -79.76],
        packed_speed: packed,
    };
    let mut bytes = Vec::new();
    grid.write_netcdf(&mut bytes, &NetcdfAbout::default()).unwrap();
    write(dir, "hycom_like.nc", &bytes)
}

/// `octcd site --json` on `args`, writing `out`: its report.
fn sized(args: &[&str], out: &Path) -> serde_json::Value {
    let mut all = vec!["site", "--json", "--out", s(out)];
    all.extend(args);
    let run = octcd(&all);
    assert!(run.status.success(), "{all:?}: {}", String::from_utf8_lossy(&run.stderr));
    serde_json::from_slice(&run.stdout).unwrap()
}

/// A value of a `site` report by its name.
fn value(report: &serde_json::Value, name: &str) -> f64 {
    let values = report["values"].as_array().unwrap();
    let found = values.iter().find(|v| v["name"] == name);
    found.and_then(|v| v["value"].as_f64()).unwrap_or_else(|| panic!("{name} in {report}"))
}

/// The rotor of the sized box's top fits the band with its clearance c = max(1 m, 0.1 d),
/// the surface above it and the seabed below.
fn assert_fits(report: &serde_json::Value) {
    let d = value(report, "bounds.rotor_diameter_m[1]");
    let (lo, hi, h) = (
        value(report, "site.band[0]"),
        value(report, "site.band[1]"),
        value(report, "site.seabed"),
    );
    let reach = d / 2.0 + (0.1 * d).max(1.0);
    assert!(lo >= reach && hi <= h - reach && lo < hi, "d {d}: band {lo}–{hi} over {h}");
    assert!(value(report, "constants.base_rotor_diameter_m") <= d.min(20.0));
}

/// `plan` and `optimize` on the sized scenario: a design with net power (returned, kW), or
/// exit 3 with "no net power" (None), never a box corner presented as an optimum.
fn plan_and_optimize(data: &[&str], scenario: &Path) -> Option<f64> {
    let mut plan = vec!["plan", "--json", "--scenario", s(scenario)];
    plan.extend(data);
    let out = octcd(&plan);
    assert!(out.status.success(), "{plan:?}: {}", String::from_utf8_lossy(&out.stderr));
    let planned: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut optimize = vec!["optimize", "--json", "--method", "lbfgs", "--scenario", s(scenario)];
    optimize.extend(data);
    let out = octcd(&optimize);
    let stderr = String::from_utf8_lossy(&out.stderr);
    match out.status.code() {
        Some(0) => {
            let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            let best = &json["runs"][0]["best"];
            let power = best["power_kw"].as_f64().unwrap();
            assert!(power > 0.0, "{best}");
            Some(power)
        }
        Some(3) => {
            assert!(stderr.contains("no net power"), "{stderr}");
            assert!(planned["mean_net_power_kw"].as_f64().unwrap() <= 0.0);
            None
        }
        other => panic!("{optimize:?}: status {other:?}: {stderr}"),
    }
}

/// Issue 30: on a 26 m mooring the seed turbine was refused (a 50–150 m band) and its 20 m
/// rotor could not fit; sized, it fits 26 m with its clearance and plans and optimizes.
#[test]
fn site_sizes_a_shallow_mooring_that_plan_and_optimize_then_use() {
    let dir = tempfile::tempdir().unwrap();
    let data = shallow_mooring(dir.path());
    let scenario = dir.path().join("mooring.toml");
    let report = sized(&["--currents", s(&data)], &scenario);
    assert_eq!(report["seabed_source"], "deepest_level");
    assert_eq!(value(&report, "site.seabed"), 26.0);
    // Levels 12 and 13 m: a 20 m rotor with 2 m of clearance flies from 12 to 14 m.
    assert_eq!(value(&report, "constants.base_rotor_diameter_m"), 20.0);
    assert_eq!((value(&report, "site.band[0]"), value(&report, "site.band[1]")), (12.0, 14.0));
    assert_eq!(value(&report, "constants.nominal_depth_m"), 13.0);
    assert_eq!(value(&report, "constants.base_cable_length_m"), 14.0);
    assert_fits(&report);
    let power = plan_and_optimize(&["--currents", s(&data)], &scenario);
    assert!(power.is_some(), "1 m/s makes net power");
    // The human report: one line a value, each with its rule.
    let human = octcd(&["site", "--currents", s(&data), "--out", s(&scenario)]);
    let text = String::from_utf8_lossy(&human.stdout);
    for v in report["values"].as_array().unwrap() {
        let (name, rule) = (v["name"].as_str().unwrap(), v["rule"].as_str().unwrap());
        let line = text.lines().find(|l| l.starts_with(&format!("{name} "))).unwrap_or_default();
        assert!(line.ends_with(rule), "{name}: {text}");
    }
    assert!(text.contains("Pg_b = 700 kW × (d_b/20)² × (v_r/v_r,FL)³"), "{text}");
}

/// The written scenario holds every value the report says it does, exactly, and nothing of
/// the defaults that was not derived.
#[test]
fn the_sized_scenario_holds_every_value_of_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let data = shallow_mooring(dir.path());
    let scenario = dir.path().join("mooring.toml");
    let report = sized(&["--currents", s(&data)], &scenario);
    let text = std::fs::read_to_string(&scenario).unwrap();
    assert!(text.starts_with("# Sized by octcd site to "), "{text}");
    let table: toml::Table = text.parse().unwrap();
    let mut written = 0;
    for v in report["values"].as_array().unwrap() {
        if v["in_scenario"] != true {
            continue;
        }
        let name = v["name"].as_str().unwrap();
        let (path, index) = match name.split_once('[') {
            Some((path, rest)) => {
                (path, Some(rest.trim_end_matches(']').parse::<usize>().unwrap()))
            }
            None => (name, None),
        };
        let (table_name, key) = path.split_once('.').unwrap();
        let mut found = &table[table_name][key];
        if let Some(i) = index {
            found = &found.as_array().unwrap()[i];
        }
        assert_eq!(found.as_float(), v["value"].as_f64(), "{name}");
        written += 1;
    }
    let count = |t: &str| table[t].as_table().unwrap().len();
    assert_eq!(written, count("constants") + 2 * count("bounds") + 2 + 1, "{text}");
    // It reads back as every command reads a scenario.
    let out = octcd(&["mass", "--json", "--scenario", s(&scenario)]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// A HYCOM-like column: the valid levels end at the seabed (fill values below it), which is
/// the deepest valid level; the band is the levels within the 22 m rotor's fit.
#[test]
fn site_sizes_a_hycom_like_column_to_its_levels_and_seabed() {
    let dir = tempfile::tempdir().unwrap();
    let data = hycom_column(dir.path());
    let scenario = dir.path().join("hycom.toml");
    let report = sized(&["--currents", s(&data), "--site", "26.08,-79.76"], &scenario);
    assert_eq!(report["seabed_source"], "deepest_level");
    assert_eq!(value(&report, "site.seabed"), 800.0);
    assert_eq!(value(&report, "constants.base_rotor_diameter_m"), 20.0);
    assert_eq!(value(&report, "bounds.rotor_diameter_m[1]"), 22.0);
    // A 22 m rotor with 2.2 m of clearance: 13.2 m from the surface and from the seabed.
    let (lo, hi) = (value(&report, "site.band[0]"), value(&report, "site.band[1]"));
    assert!((lo - 13.2).abs() < 1e-9 && (hi - 786.8).abs() < 1e-9, "{lo}–{hi}");
    assert_fits(&report);
    plan_and_optimize(&["--currents", s(&data), "--site", "26.08,-79.76"], &scenario);
    // The full column beside it: the seabed is its deepest level, 1000 m.
    let report = sized(&["--currents", s(&data), "--site", "26.0,-79.84"], &scenario);
    assert_eq!(value(&report, "site.seabed"), 1000.0);
    // --seabed overrides, and says so.
    let report =
        sized(&["--currents", s(&data), "--site", "26.0,-79.84", "--seabed", "1200"], &scenario);
    assert_eq!(report["seabed_source"], "flag");
    assert_eq!(value(&report, "site.seabed"), 1200.0);
}

/// Bug (issue 30): a 22 m rotor planned in a 2–6 m band in 10 m of water (the Sequim Bay
/// file). Sized, its rotor fits the valid levels with its clearance.
#[test]
fn site_sizes_the_sequim_bay_adcp_file() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("sequim.toml");
    // The seabed is the file's: the median water depth over the ADCP on the bed, 9.075 m.
    let report = sized(&["--currents", SEQUIM], &scenario);
    assert_eq!(value(&report, "site.seabed"), 9.075);
    assert!(report["seabed_source"]["file"].as_str().unwrap().contains("water depth"), "{report}");
    let d = value(&report, "constants.base_rotor_diameter_m");
    assert!((6.3..=6.4).contains(&d), "{d}");
    assert_fits(&report);
    let power = plan_and_optimize(&["--currents", SEQUIM], &scenario);
    assert!(power.is_some());
    // The deepest valid level (6.875 m: the bin nearest the bed keeps the values within half
    // a cell of a measured bin, docs/model.md §4) as the seabed: levels 3.375 and 3.875 m hold
    // a 4 m rotor with 1 m of clearance, 3 m from the surface and from that seabed.
    let report = sized(&["--currents", SEQUIM, "--seabed", "6.875"], &scenario);
    assert_eq!(report["seabed_source"], "flag");
    assert_eq!(value(&report, "constants.base_rotor_diameter_m"), 4.0);
    assert_eq!((value(&report, "site.band[0]"), value(&report, "site.band[1]")), (3.0, 3.875));
    assert_fits(&report);
}

/// Issue 30, "Done when": a mooring's CF file with QC flags (`u_qc`/`v_qc`, flagged values
/// masked, gaps filled) is sized as read, and `plan` and `optimize` on the scenario give a design
/// with net power, or say "no net power".
#[test]
fn site_sizes_a_mooring_with_qc_flags_that_plan_and_optimize_then_use() {
    let dir = tempfile::tempdir().unwrap();
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/netcdf/mooring_cf.nc");
    let scenario = dir.path().join("mooring_cf.toml");
    let report = sized(&["--currents", data], &scenario);
    assert_fits(&report);
    assert!(report["levels_m"].as_array().unwrap().len() >= 2, "{report}");
    assert!(plan_and_optimize(&["--currents", data], &scenario).is_some(), "{report}");
}

/// A record too shallow for any rotor with its clearance: exit 2, one line saying why with
/// the numbers, and no scenario written.
#[test]
fn a_record_too_shallow_for_any_rotor_is_refused_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let mut csv = String::from("time,depth_m,speed_m_s\n");
    for k in 0..48 {
        for z in ["0.5", "1.0", "1.5", "2.0"] {
            csv += &format!("{k},{z},1.2\n");
        }
    }
    let data = write(dir.path(), "puddle.csv", csv.as_bytes());
    let out = dir.path().join("puddle.toml");
    let line = refused(&["site", "--currents", s(&data), "--out", s(&out)]);
    assert!(line.contains("puddle.csv: no rotor of at least 1 m fits these data"), "{line}");
    assert!(line.contains("levels 0.5–2 m over a seabed at 2 m"), "{line}");
    assert!(!out.exists());
    // Still water: nothing to size to.
    let still = csv.replace(",1.2\n", ",0.01\n");
    let data = write(dir.path(), "still.csv", still.as_bytes());
    let line = refused(&["site", "--currents", s(&data), "--seabed", "30", "--out", s(&out)]);
    assert!(line.contains("the median speed at the nominal depth"), "{line}");
    assert!(line.contains("0.01 m/s"), "{line}");
    assert!(!out.exists());
}

/// `site`'s own refusals: an `--out` that is the data, a seabed above the data, a band outside
/// them; each leaves the files as they were.
#[test]
fn site_refuses_bad_outputs_seabeds_and_bands() {
    let dir = tempfile::tempdir().unwrap();
    let data = shallow_mooring(dir.path());
    let before = std::fs::read(&data).unwrap();
    let line = refused(&["site", "--currents", s(&data), "--out", s(&data)]);
    assert!(line.contains("is the --currents file itself"), "{line}");
    assert_eq!(std::fs::read(&data).unwrap(), before);
    let out = dir.path().join("s.toml");
    let line = refused(&["site", "--currents", s(&data), "--seabed", "20", "--out", s(&out)]);
    assert!(line.starts_with("octcd: --seabed: 20 m is above the deepest valid level"), "{line}");
    let line = refused(&["site", "--currents", s(&data), "--band", "20:40", "--out", s(&out)]);
    assert!(
        line.starts_with("octcd: --band: 20:40 m holds 7 of the data's valid levels"),
        "{line}"
    );
    assert!(!out.exists());
    // A band given is kept, and bounds the rotor by its fit.
    let report = sized(&["--currents", s(&data), "--band", "5:20"], &out);
    assert_eq!((value(&report, "site.band[0]"), value(&report, "site.band[1]")), (5.0, 20.0));
    assert_eq!(value(&report, "rotor_bound_m"), 8.0);
}

/// The envelope warning points to `octcd site`: on the slow record that draws it, the sized
/// scenario's turbine stays in its envelope.
#[test]
fn a_sized_scenario_answers_the_envelope_warning() {
    let dir = tempfile::tempdir().unwrap();
    let mut csv = String::from("time,depth_m,speed_m_s\n");
    for k in 0..24 {
        for z in [40, 100, 160] {
            csv += &format!("{k},{z},{:.2}\n", 0.4 + 0.05 * (k % 4) as f64);
        }
    }
    let data = write(dir.path(), "slow.csv", csv.as_bytes());
    let warned = octcd(&["plan", "--currents", s(&data)]);
    assert!(String::from_utf8_lossy(&warned.stderr).contains("out of the envelope"));
    let scenario = dir.path().join("slow.toml");
    sized(&["--currents", s(&data)], &scenario);
    let json = planned(&["--currents", s(&data), "--scenario", s(&scenario)]);
    assert_eq!(json["out_of_envelope_steps"], 0, "{json}");
    let out = octcd(&["plan", "--currents", s(&data), "--scenario", s(&scenario)]);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("envelope"));
}

/// A field on `levels` of `steps` hourly speeds `scale × (0.6 + 0.4 sin(k) − z/10000)`.
fn rule_field(levels: &[f64], steps: usize, scale: f64) -> CurrentField {
    let times: Vec<f64> = (0..steps).map(|k| k as f64).collect();
    let labels = times.iter().map(|t| t.to_string()).collect();
    let speeds = (0..steps).flat_map(|k| {
        levels.iter().map(move |&z| scale * (0.6 + 0.4 * (k as f64).sin() - z / 1e4))
    });
    CurrentField::new(labels, times, levels.to_vec(), speeds.collect()).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// The rules of docs/model.md §12: the box's largest rotor fits the band with its
    /// clearance, the band holds 2 levels and lies within them, and the bases scale as stated
    /// (a faster record by a factor s: kappa1 by s, nu_b by s², Pg_b by s³).
    #[test]
    fn the_sizing_rules_hold(
        gaps in proptest::collection::vec(0.5f64..40.0, 2..12),
        top in 0.0f64..30.0,
        below in 0.0f64..50.0,
        scale in 1.0f64..2.0,
    ) {
        let mut levels = vec![top];
        for g in &gaps {
            levels.push(levels[levels.len() - 1] + g);
        }
        let deepest = levels[levels.len() - 1];
        let seabed = deepest + below;
        let seed = Constants::default();
        let sized = |scale: f64| {
            let field = rule_field(&levels, 48, scale);
            let data = SiteData {
                field: &field,
                seabed: Some((seabed, SeabedSource::Flag)),
                band: None,
                reference_rated_speed_m_s: 1.7,
            };
            size(&data, &seed)
        };
        let Ok(a) = sized(1.0) else { return Ok(()) };
        let c = &a.constants;
        let d = a.rotor_bounds_m.1;
        let (top_m, bottom_m) = octcd::session::rotor_fit_m(c, d);
        prop_assert!(c.min_depth_m >= top_m && c.max_depth_m <= bottom_m);
        prop_assert!(c.min_depth_m >= levels[0] && c.max_depth_m <= deepest);
        let inside = levels.iter().filter(|&&z| z >= c.min_depth_m && z <= c.max_depth_m).count();
        prop_assert!(inside >= 2, "{inside} levels in {}–{}", c.min_depth_m, c.max_depth_m);
        prop_assert!(c.base_rotor_diameter_m <= d && d <= 1.1 * c.base_rotor_diameter_m + 1e-9);
        prop_assert!(c.base_cable_length_m > 0.0 && a.cable_bounds_m.0 >= seabed - c.nominal_depth_m - 1e-9);
        let b = sized(scale).unwrap();
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * y.abs().max(1e-12);
        prop_assert_eq!(b.constants.min_depth_m, c.min_depth_m);
        prop_assert!(close(b.constants.fill_per_speed_s_per_m, scale * c.fill_per_speed_s_per_m));
        prop_assert!(close(b.constants.base_tank_volume_m3, scale.powi(2) * c.base_tank_volume_m3));
        prop_assert!(close(b.constants.base_generator_rating_kw, scale.powi(3) * c.base_generator_rating_kw));
    }
}
