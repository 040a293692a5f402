//! Issue 30, "Your own site": the band and the seabed as parameters (`--band`, `--seabed`, the
//! scenario's `[site]`), a rotor that does not fit the band refused with its numbers, and the
//! out-of-envelope warning. Each runs the binary.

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
