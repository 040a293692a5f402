//! End-to-end runs of the `octcd` binary: good runs, and every bad input of the foundation issue
//! rejected with exit status 2, nothing on stdout and one stderr line naming the file or flag.

use std::path::Path;
use std::process::Output;

use crate::common;
use common::binary::{good_csv, octcd, write};
use octcd::model::DesignVar;

/// Asserts the docs/cli.md's bad-input behaviour and that stderr says `needles`.
fn assert_rejected(out: &Output, needles: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "exit status; stderr: {stderr}");
    assert!(
        out.stdout.is_empty(),
        "stdout must be empty, got {}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line on stderr, got: {stderr}");
    for needle in needles {
        assert!(stderr.contains(needle), "stderr should mention `{needle}`: {stderr}");
    }
}

fn plan_on(dir: &Path, name: &str, contents: &str) -> Output {
    let path = write(dir, name, contents.as_bytes());
    octcd(&["plan", "--currents", path.to_str().unwrap()])
}

#[test]
fn bad_current_files_are_rejected_with_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let header = "time,depth_m,speed_m_s\n";
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "missing_column.csv",
            "time,depth_m\n0,40\n".into(),
            vec!["missing_column.csv", "line 1", "speed_m_s"],
        ),
        ("missing_v.csv", "time,depth_m,u_m_s\n0,40,1\n".into(), vec!["missing_v.csv", "v_m_s"]),
        (
            "bad_number.csv",
            good_csv(3).replacen("1,100,1.400", "1,100,fast", 1),
            vec!["bad_number.csv", "line 6", "column 3 (speed_m_s)", "fast"],
        ),
        (
            "inf.csv",
            good_csv(3).replacen("1,100,1.400", "1,100,inf", 1),
            vec!["inf.csv", "line 6", "column 3", "inf"],
        ),
        (
            "inf_depth.csv",
            good_csv(3).replacen("1,100,", "1,inf,", 1),
            vec!["inf_depth.csv", "line 6", "column 2"],
        ),
        (
            "negative.csv",
            good_csv(3).replacen("2,160,1.200", "2,160,-0.2", 1),
            vec!["negative.csv", "line 10", "column 3", "negative"],
        ),
        (
            "short_row.csv",
            good_csv(3).replacen("1,100,1.400", "1,100", 1),
            vec!["short_row.csv", "line 6", "short row"],
        ),
        (
            "duplicate.csv",
            format!("{}0,100,1.0\n", good_csv(3)),
            vec!["duplicate.csv", "line 11", "duplicate", "first at line 3"],
        ),
        (
            // One time of three lacks 160 m: the bin misses a third of its values, and the
            // band 50–150 m needs it (the nearest bin below 150 m).
            "lacks_bin.csv",
            good_csv(3).replacen("1,160,1.100\n", "", 1),
            vec!["lacks_bin.csv", "depth 160 m misses 33.3% of its values", "band 50–150 m"],
        ),
        (
            "sub_second.csv",
            good_csv(3).replace("1,", "0.0000001,").replace("2,", "0.0000002,"),
            vec!["sub_second.csv", "shorter than one second"],
        ),
        (
            "bad_time.csv",
            good_csv(3).replace("2,", "yesterday,"),
            vec!["bad_time.csv", "line 8", "yesterday"],
        ),
        (
            "mixed_time.csv",
            good_csv(2).replace("1,", "2017-09-01T01:00:00Z,"),
            vec!["mixed_time.csv", "line 5", "mix"],
        ),
        (
            "band.csv",
            good_csv(3).replace(",160,", ",120,"),
            vec!["band.csv", "depth", "do not cover"],
        ),
        ("one_step.csv", good_csv(1), vec!["one_step.csv", "at least 2 time steps"]),
        ("empty.csv", String::new(), vec!["empty.csv", "empty"]),
        ("header_only.csv", header.into(), vec!["header_only.csv", "empty"]),
    ];
    for (name, contents, needles) in cases {
        let out = plan_on(d, name, &contents);
        assert_rejected(&out, &needles);
    }
    let binary = write(d, "binary.csv", b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR");
    assert_rejected(
        &octcd(&["plan", "--currents", binary.to_str().unwrap()]),
        &["binary.csv", "binary"],
    );
    let missing = d.join("no_such_file.csv");
    assert_rejected(
        &octcd(&["plan", "--currents", missing.to_str().unwrap()]),
        &["no_such_file.csv", "cannot read"],
    );
}

#[test]
fn gappy_and_uneven_current_files_are_resampled_and_planned() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (name, contents) in [
        ("nan.csv", good_csv(6).replacen("1,100,1.400", "1,100,NaN", 1)),
        ("empty_cell.csv", good_csv(6).replacen("1,100,1.400", "1,100,", 1)),
        ("lacks_bin.csv", good_csv(6).replacen("1,160,1.100\n", "", 1)),
        (
            "lacks_hour.csv",
            good_csv(6)
                .lines()
                .filter(|l| !l.starts_with("3,"))
                .map(|l| format!("{l}\n"))
                .collect(),
        ),
        ("uneven.csv", good_csv(6).replace("3,", "3.5,")),
    ] {
        let out = plan_on(d, name, &contents);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{name}: {stderr}");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.contains(&format!("{name} (6 steps of 1 h)")), "{name}: {stdout}");
    }
}

#[test]
fn bad_flags_are_rejected_naming_the_flag() {
    for (args, needle) in [
        (vec!["plan", "--design", "20,700"], "--design"),
        (vec!["plan", "--design", "20,-700,31"], "--design"),
        (vec!["plan", "--design", "20,700,inf"], "--design"),
        (vec!["plan", "--design", "0,700,31"], "--design"),
        (vec!["mass", "--design", "20,NaN,31"], "--design"),
        (vec!["plan", "--horizon", "0"], "--horizon"),
        (vec!["plan", "--depths", "1"], "--depths"),
        (vec!["plan", "--planner", "greedy"], "--planner"),
        (vec!["plan", "--frobnicate"], "--frobnicate"),
        (vec!["synth", "--days", "0", "--out", "x.csv"], "--days"),
    ] {
        assert_rejected(&octcd(&args), &[needle]);
    }
}

#[test]
fn bad_scenario_files_are_rejected_with_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let unknown = write(dir.path(), "unknown.toml", b"[constants]\n\nrho = 1025\n");
    assert_rejected(
        &octcd(&["plan", "--scenario", unknown.to_str().unwrap()]),
        &["unknown.toml", "line 3", "rho"],
    );
    let bad = write(dir.path(), "bad.toml", b"[constants]\npower_coefficient = -0.4\n");
    assert_rejected(
        &octcd(&["mass", "--scenario", bad.to_str().unwrap()]),
        &["bad.toml", "line 2", "power_coefficient"],
    );
    let syntax = write(dir.path(), "syntax.toml", b"[planner\n");
    assert_rejected(
        &octcd(&["plan", "--scenario", syntax.to_str().unwrap()]),
        &["syntax.toml", "line 1"],
    );
}

fn json(out: &Output) -> serde_json::Value {
    assert_eq!(out.status.code(), Some(0), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("one JSON object on stdout")
}

#[test]
fn plan_json_has_the_contract_fields() {
    let r = json(&octcd(&["plan", "--json"]));
    for key in [
        "design",
        "mass_kg",
        "planner",
        "horizon",
        "depths",
        "steps",
        "dt_h",
        "mean_net_power_kw",
        "mean_generated_kw",
        "mean_hold_pump_kw",
        "mean_change_pump_kw",
        "power_to_weight_kw_per_kg",
        "out_of_envelope_steps",
        "timing_s",
        "path",
    ] {
        assert!(r.get(key).is_some(), "missing {key}");
    }
    assert_eq!(r["planner"], "mpc");
    assert_eq!(r["horizon"], 2);
    assert_eq!(r["depths"], 17);
    assert_eq!(r["steps"], 720);
    assert_eq!(r["design"]["rotor_diameter_m"], 20.0);
    assert_eq!(r["mass_kg"]["total"].as_f64().unwrap().round(), 497418.0);
    let path = r["path"].as_array().unwrap();
    assert_eq!(path.len(), 720);
    for key in ["time_h", "depth_m", "speed_m_s", "fill_fraction", "p_oct_kw", "p_hd_kw", "p_cd_kw"]
    {
        assert!(path[0].get(key).is_some(), "path point lacks {key}");
    }
    let net = r["mean_net_power_kw"].as_f64().unwrap();
    let parts = r["mean_generated_kw"].as_f64().unwrap()
        - r["mean_hold_pump_kw"].as_f64().unwrap()
        - r["mean_change_pump_kw"].as_f64().unwrap();
    assert!((net - parts).abs() < 1e-9);
    let dp = json(&octcd(&["plan", "--json", "--planner", "dp"]));
    assert!(dp["mean_net_power_kw"].as_f64().unwrap() >= net - 1e-9, "DP is the optimum");
}

#[test]
fn row_order_time_format_and_components_do_not_change_the_result() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sorted = good_csv(6);
    let mut lines: Vec<&str> = sorted.lines().skip(1).collect();
    lines.reverse();
    let shuffled = format!("time,depth_m,speed_m_s\n{}\n", lines.join("\n"));
    let rfc = sorted.lines().enumerate().map(|(i, l)| {
        if i == 0 {
            return l.to_string();
        }
        let (k, rest) = l.split_once(',').unwrap();
        format!("2017-09-01T{:02}:00:00Z,{rest}", k.parse::<u32>().unwrap())
    });
    let rfc = rfc.collect::<Vec<_>>().join("\n");
    // u, v components whose hypot is the speed: 3-4-5 scaled.
    let uv = sorted.lines().enumerate().map(|(i, l)| {
        if i == 0 {
            return "time,depth_m,u_m_s,v_m_s".to_string();
        }
        let mut f = l.split(',');
        let (t, z, v) =
            (f.next().unwrap(), f.next().unwrap(), f.next().unwrap().parse::<f64>().unwrap());
        format!("{t},{z},{},{}", 0.6 * v, -0.8 * v)
    });
    let uv = uv.collect::<Vec<_>>().join("\n");
    let mut values = Vec::new();
    for (name, contents) in
        [("a.csv", sorted.clone()), ("b.csv", shuffled), ("c.csv", rfc), ("d.csv", uv)]
    {
        let path = write(d, name, contents.as_bytes());
        let r = json(&octcd(&[
            "plan",
            "--json",
            "--planner",
            "dp",
            "--currents",
            path.to_str().unwrap(),
        ]));
        values.push(r["mean_net_power_kw"].as_f64().unwrap());
    }
    for v in &values[1..] {
        assert!((v - values[0]).abs() < 1e-9, "{values:?}");
    }
}

#[test]
fn out_writes_the_path_csv() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("run");
    let out = octcd(&["plan", "--planner", "dp", "--out", out_dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0));
    let human = String::from_utf8(out.stdout).unwrap();
    assert!(human.contains("P/m_t") && human.contains("kW/kg"), "{human}");
    let csv = std::fs::read_to_string(out_dir.join("path.csv")).unwrap();
    assert_eq!(csv.lines().count(), 721);
    assert!(csv.starts_with("time_h,time,depth_m,speed_m_s,fill_fraction"));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("plan.json")).unwrap()).unwrap();
    assert_eq!(report["planner"], "dp");
    let leftovers: Vec<_> = std::fs::read_dir(&out_dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left behind");
}

#[test]
fn mass_json_reproduces_table_ii_case_iii() {
    // Table II prints Pg = 495 kW rounded; 495.3 kW gives its printed masses (see model.rs).
    let r = json(&octcd(&["mass", "--json", "--design", "22,495.3,18.824"]));
    assert_eq!(r["rotor"].as_f64().unwrap().round(), 80795.0);
    assert_eq!(r["generator"].as_f64().unwrap().round(), 1633.0);
    assert_eq!(r["tanks"].as_f64().unwrap().round(), 12372.0);
    assert_eq!(r["total"].as_f64().unwrap().round(), 508353.0);
}

#[test]
fn scenario_sets_the_planner_and_flags_override_it() {
    let dir = tempfile::tempdir().unwrap();
    let s = write(dir.path(), "s.toml", b"[planner]\nkind = \"dp\"\ndepth_count = 9\n");
    let r = json(&octcd(&["plan", "--json", "--scenario", s.to_str().unwrap()]));
    assert_eq!(r["planner"], "dp");
    assert_eq!(r["depths"], 9);
    let r = json(&octcd(&[
        "plan",
        "--json",
        "--scenario",
        s.to_str().unwrap(),
        "--planner",
        "mpc",
        "--depths",
        "5",
    ]));
    assert_eq!(r["planner"], "mpc");
    assert_eq!(r["depths"], 5);
}

#[test]
fn plan_relaxed_reports_bound_smoothed_gradient_and_exact_dp() {
    let r = json(&octcd(&["plan", "--planner", "relaxed", "--json", "--depths", "9"]));
    assert_eq!(r["planner"], "relaxed");
    let bound = r["bound_kw"].as_f64().unwrap();
    let dp = r["exact_dp_kw"].as_f64().unwrap();
    assert!(bound >= dp - 1e-6, "bound {bound} below the exact DP {dp}");
    assert!(r["smoothed_kw"].as_f64().unwrap().is_finite());
    for key in ["d_kw_per_m", "pg_kw_per_kw", "nu_kw_per_m3"] {
        assert!(r["gradient"][key].as_f64().is_some(), "gradient.{key}");
    }
    assert!(r["gradient"]["d_kw_per_m"].as_f64().unwrap() > 0.0, "a larger rotor harvests more");
    assert!(["Solved", "AlmostSolved"].contains(&r["solver"]["status"].as_str().unwrap()));
    assert!(r["solver"]["iterations"].as_u64().unwrap() > 0);
    assert!(r["solver"]["solve_s"].as_f64().unwrap() > 0.0);
    // The rounded path is a real path, evaluated exactly: it cannot beat the DP.
    assert!(r["mean_net_power_kw"].as_f64().unwrap() <= dp + 1e-9);
    assert_eq!(r["path"].as_array().unwrap().len(), 720);
}

#[test]
fn optimize_and_sensitivity_json() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("small.csv");
    assert!(octcd(&["synth", "--days", "2", "--out", data.to_str().unwrap()]).status.success());
    let data = data.to_str().unwrap();
    let out_dir = dir.path().join("opt");
    let r = json(&octcd(&[
        "optimize",
        "--currents",
        data,
        "--method",
        "ga",
        "--vars",
        "d,nu",
        "--population",
        "8",
        "--generations",
        "3",
        "--json",
        "--out",
        out_dir.to_str().unwrap(),
    ]));
    let run = &r["runs"][0];
    assert_eq!(run["method"], "ga");
    assert_eq!(run["vars"], "d,nu");
    assert_eq!(run["objective"], "exact");
    for key in ["design", "power_kw", "total_mass_kg", "power_to_weight_kw_per_kg"] {
        assert!(run["best"].get(key).is_some(), "best.{key}");
    }
    assert_eq!(run["best"]["design"]["generator_rating_kw"], 700.0, "Pg held at base");
    assert_eq!(
        run["inner_evaluations"],
        8 + 3 * 6 + 1,
        "population, 3 generations of 6 children, verification"
    );
    assert!(run["wall_s"].as_f64().unwrap() >= 0.0);
    let history = run["history"].as_array().unwrap();
    assert!(history.len() >= 4 && history[0].get("evaluations").is_some());
    for file in ["runs.csv", "history.csv", "optimize.json"] {
        assert!(out_dir.join(file).exists(), "{file}");
    }
    let s = json(&octcd(&["sensitivity", "--currents", data, "--points", "5", "--json"]));
    let points = s["points"].as_array().unwrap();
    assert_eq!(points.len(), 5 * DesignVar::COUNT, "5 points for each variable");
    assert_eq!(points[0]["change_percent"], -10.0);
}

#[test]
fn bad_optimize_and_sensitivity_flags_are_rejected() {
    for (args, needle) in [
        (vec!["optimize", "--vars", "d,x"], "--vars"),
        (vec!["optimize", "--vars", "d,d"], "--vars"),
        (vec!["optimize", "--method", "simplex"], "--method"),
        (vec!["optimize", "--population", "2"], "--population"),
        (vec!["optimize", "--threads", "0"], "--threads"),
        (vec!["optimize", "--planner", "relaxed"], "--planner"),
        (vec!["plan", "--planner", "relaxed", "--fill-smoothing", "-1"], "--fill-smoothing"),
        (vec!["sensitivity", "--span", "0"], "--span"),
        (vec!["sensitivity", "--points", "1"], "--points"),
    ] {
        assert_rejected(&octcd(&args), &[needle]);
    }
}

#[test]
fn negative_numbers_reach_the_validation_that_names_the_flag() {
    for (args, needle) in [
        (vec!["sensitivity", "--span", "-0.1"], "--span"),
        (vec!["synth", "--days", "-3", "--out", "x.csv"], "--days"),
        (vec!["plan", "--weight-penalty-kw", "-2"], "--weight-penalty-kw"),
    ] {
        assert_rejected(&octcd(&args), &[needle]);
    }
}

#[test]
fn plan_soft_reports_the_soft_value_its_gradient_and_the_exact_dp_path() {
    let r = json(&octcd(&["plan", "--planner", "soft", "--json"]));
    let dp = json(&octcd(&["plan", "--planner", "dp", "--json"]));
    assert_eq!(r["planner"], "soft");
    // The path and the mean_* fields are the exact DP's.
    assert_eq!(r["path"], dp["path"]);
    assert_eq!(r["mean_net_power_kw"], dp["mean_net_power_kw"]);
    assert_eq!(r["exact_dp_kw"], dp["mean_net_power_kw"]);
    assert!(r["soft_kw"].as_f64().unwrap().is_finite());
    for key in ["d_kw_per_m", "pg_kw_per_kw", "nu_kw_per_m3"] {
        assert!(r["gradient"][key].as_f64().is_some(), "gradient.{key}");
    }
    assert!(r["gradient"]["d_kw_per_m"].as_f64().unwrap() > 0.0, "a larger rotor harvests more");
    let s = &r["smoothing"];
    let defaults = octcd::soft::SoftSettings::default();
    assert_eq!(s["temperature_kw"].as_f64(), Some(defaults.temperature_kw));
    assert_eq!(s["generator_smoothing_kw"].as_f64(), Some(defaults.generator_smoothing_kw));
    assert_eq!(s["fill_smoothing"].as_f64(), Some(defaults.fill_smoothing));
    // The flag sets the temperature, which moves the soft value and nothing exact.
    let hot = json(&octcd(&["plan", "--planner", "soft", "--json", "--temperature-kw", "100"]));
    assert_eq!(hot["smoothing"]["temperature_kw"].as_f64(), Some(100.0));
    assert!(hot["soft_kw"].as_f64() > r["soft_kw"].as_f64());
    assert_eq!(hot["exact_dp_kw"], r["exact_dp_kw"]);
}

#[test]
fn plan_soft_on_a_bad_scenario_value_names_it() {
    let dir = tempfile::tempdir().unwrap();
    let s = write(dir.path(), "s.toml", b"[soft]\ntemperature_kw = 0\n");
    let out = octcd(&["plan", "--planner", "soft", "--scenario", s.to_str().unwrap()]);
    assert_rejected(&out, &["s.toml", "line 2", "soft.temperature_kw"]);
    assert_rejected(
        &octcd(&["plan", "--planner", "soft", "--temperature-kw", "1e9"]),
        &["--temperature-kw"],
    );
}

#[test]
fn certify_json_has_the_contract_fields_and_a_limit_reports_its_gap() {
    let r = json(&octcd(&["certify", "--json", "--depths", "5", "--max-boxes", "40"]));
    for key in [
        "objective",
        "vars",
        "tolerance",
        "converged",
        "upper_bound_kw_per_kg",
        "best",
        "gap",
        "boxes",
        "wall_s",
    ] {
        assert!(r.get(key).is_some(), "missing {key}");
    }
    assert_eq!((r["objective"].as_str(), r["vars"].as_str()), (Some("mpc"), Some("d,pg,nu")));
    assert_eq!(r["tolerance"].as_f64(), Some(1e-3));
    assert_eq!(r["converged"], false, "40 boxes do not close a 0.1% gap");
    let (bound, best) = (
        r["upper_bound_kw_per_kg"].as_f64().unwrap(),
        r["best"]["power_to_weight_kw_per_kg"].as_f64().unwrap(),
    );
    assert!(bound > best && r["gap"].as_f64().unwrap() > 1e-3);
    assert!((r["gap"].as_f64().unwrap() - (bound - best) / best).abs() < 1e-12);
    assert!(r["best"]["design"]["rotor_diameter_m"].as_f64().is_some());
    // Closed on a small record, seeded by the GA.
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("small.csv");
    assert!(octcd(&["synth", "--days", "2", "--out", data.to_str().unwrap()]).status.success());
    let r = json(&octcd(&[
        "certify",
        "--json",
        "--currents",
        data.to_str().unwrap(),
        "--depths",
        "5",
        "--vars",
        "d,nu",
        "--seed-from",
        "ga",
        "--population",
        "8",
        "--generations",
        "4",
    ]));
    assert_eq!(r["converged"], true);
    assert!(r["gap"].as_f64().unwrap() <= 1e-3);
    assert_eq!(r["seeds"].as_array().unwrap().len(), 1);
    assert!(r["boxes"].as_u64().unwrap() > 1);
}

#[test]
fn optimize_json_records_each_run_s_surrogate() {
    let r =
        json(&octcd(&["optimize", "--json", "--method", "lbfgs", "--vars", "d", "--depths", "5"]));
    let run = &r["runs"][0];
    assert_eq!(
        (run["objective"].as_str(), run["surrogate"].as_str()),
        (Some("smoothed"), Some("soft"))
    );
    assert!(run["soft_solves"].as_u64().unwrap() > 0);
    assert!(run["history"][0]["wall_s"].as_f64().is_some());
    let r = json(&octcd(&[
        "optimize",
        "--json",
        "--method",
        "ga",
        "--vars",
        "d",
        "--depths",
        "5",
        "--population",
        "4",
        "--generations",
        "2",
    ]));
    assert_eq!(r["runs"][0]["objective"], "exact");
    assert!(r["runs"][0].get("surrogate").is_none());
}

/// `synth --out FILE.nc` writes CF-1.8 NetCDF through the same temporary and rename as the CSV:
/// the file reads back with the generator's own field, exactly, and nothing else is left.
#[test]
fn synth_writes_netcdf_for_a_dot_nc_name() {
    use netcdf_reader::{NcAttrValue, NcFile, NcFormat};
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.nc");
    let out = octcd(&["synth", "--days", "2", "--out", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stdout.is_empty() && out.stderr.is_empty());
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names, ["x.nc"], "the temporary was renamed into place");

    let field =
        octcd::synth::generate(&octcd::synth::SynthSettings { days: 2.0, ..Default::default() })
            .unwrap();
    let file = NcFile::open(&path).unwrap();
    assert_eq!(file.format(), NcFormat::Classic);
    assert_eq!(file.dimension("time").unwrap().size, 48);
    assert_eq!(file.dimension("depth").unwrap().size, 79);
    let text = |value: &NcAttrValue| value.as_string().unwrap();
    let global = |name: &str| text(&file.global_attribute(name).unwrap().value);
    assert_eq!(global("Conventions"), "CF-1.8");
    assert_eq!(global("featureType"), "timeSeriesProfile");
    assert_eq!(global("history"), format!("octcd synth --days 2 --out {}", path.display()));
    assert!(global("source").contains("seed 20170901, 2 days of 60-minute steps"));
    let units = file.variable("time").unwrap().attribute("units").unwrap();
    assert_eq!(text(&units.value), "hours since 2017-09-01 00:00:00");
    let read = |name: &str| {
        let mut v = vec![0.0; file.variable(name).unwrap().num_elements().unwrap() as usize];
        file.read_variable_into::<f64>(name, &mut v).unwrap();
        v
    };
    assert_eq!(read("time"), field.times_h);
    assert_eq!(read("depth"), field.bin_depths_m);
    assert_eq!(read("speed"), field.speed_m_s, "exact, not rounded as the CSV's");
    assert_eq!((read("lat"), read("lon")), (vec![26.09], vec![-79.80]));

    // Any case of .nc; any other name is CSV as before.
    let upper = dir.path().join("y.NC");
    assert!(octcd(&["synth", "--days", "1", "--out", upper.to_str().unwrap()]).status.success());
    assert!(std::fs::read(&upper).unwrap().starts_with(b"CDF\x01"));
    let csv = dir.path().join("y.nc.csv");
    assert!(octcd(&["synth", "--days", "1", "--out", csv.to_str().unwrap()]).status.success());
    assert!(std::fs::read_to_string(&csv).unwrap().starts_with("time,depth_m,speed_m_s\n"));
}
