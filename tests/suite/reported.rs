//! Regression tests of issue 18's small bugs, one per bug and named after it: each runs the
//! binary and checks what the user sees.

use std::process::Command;

use crate::common;
use common::binary::{good_csv, octcd, write};

/// stdout as text, after checking the run succeeded.
fn stdout(out: &std::process::Output) -> String {
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout.clone()).unwrap()
}

/// The byte offsets where each whitespace-separated field of `line` starts and ends.
fn fields(line: &str) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in line.char_indices().chain([(line.len(), ' ')]) {
        match (c == ' ', start) {
            (false, None) => start = Some(i),
            (true, Some(s)) => {
                out.push((s, i));
                start = None;
            }
            _ => {}
        }
    }
    out
}

/// Bug: in `optimize --method ga --vars d` the vars column was not padded, and the "exact" and
/// "smoothed" rows sat 3 characters apart. Every row's text columns start where their header
/// does, and its number columns end where theirs do.
#[test]
fn the_optimize_table_lines_up_under_its_header() {
    let dir = tempfile::tempdir().unwrap();
    let data = write(dir.path(), "small.csv", good_csv(24).as_bytes());
    for (method, vars) in [("ga", "d"), ("lbfgs", "d"), ("lbfgs", "d,pg,nu,cable")] {
        let mut args = vec!["optimize", "--currents", data.to_str().unwrap(), "--quiet"];
        args.extend(["--method", method, "--vars", vars, "--depths", "3"]);
        if method == "ga" {
            args.extend(["--population", "4", "--generations", "2"]);
        }
        let text = stdout(&octcd(&args));
        let lines: Vec<&str> = text.lines().collect();
        let header = fields(lines[1]);
        let row = fields(lines[2]);
        // "method", "vars" and "objective" are left-aligned: they start where their header
        // does. The numbers are right-aligned: each ends where a header word ends ("inner
        // solves", "d m" are two words).
        assert_eq!(row[1].0, header[1].0, "vars column: {text}");
        assert_eq!(row[2].0, header[2].0, "objective column: {text}");
        let header_ends: Vec<usize> = header.iter().map(|f| f.1).collect();
        for &(start, end) in &row[3..] {
            assert!(
                header_ends.contains(&end),
                "`{}` ends under no header: {text}",
                &lines[2][start..end]
            );
        }
        // method, vars, objective, solves, wall time, the design, P, m_t, P/m_t in kW/kg and
        // W/kg, AEP, capacity factor, gap.
        assert_eq!(row.len(), 12 + octcd::model::DesignVar::COUNT, "{text}");
    }
}

/// Bug: `certify --max-boxes 100` reported 99 boxes with no word why. The root is one box and
/// every split bounds two, so an even limit stops one below: the output says so. (At the default
/// 0.1% the search closes in fewer boxes: a 1e-6 gap needs more than 100.)
#[test]
fn an_even_box_limit_says_why_it_stops_one_below() {
    let args = ["certify", "--depths", "5", "--max-boxes", "100", "--tolerance", "1e-6", "--quiet"];
    let human = stdout(&octcd(&args));
    assert!(
        human.contains("99 boxes (the limit 100 allows 99: the root, then two per split)"),
        "{human}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&stdout(&octcd(&[&args[..], &["--json"]].concat()))).unwrap();
    assert_eq!(json["boxes"], 99);
    assert_eq!(json["max_boxes"], 100);
    assert_eq!(json["stopped_by"], "box-limit");
}

/// Bug: `mass` listed rotor, generator and tanks, then a total 413 t larger, with no line for
/// the rest of the structure. The parts and the rest add up to the total.
#[test]
fn mass_lists_the_rest_of_the_structure() {
    let human = stdout(&octcd(&["mass"]));
    let kg = |name: &str| -> f64 {
        let line = human.lines().find(|l| l.starts_with(name)).unwrap_or_else(|| panic!("{human}"));
        line.split_whitespace().nth(1).unwrap().parse().unwrap()
    };
    let names = octcd::model::DesignVar::ALL.map(|var| var.part());
    let parts: f64 = names.iter().chain(&["rest"]).map(|p| kg(p)).sum();
    assert!((parts - kg("total")).abs() <= 3.0, "rounded parts {parts} vs total: {human}");
    assert!(kg("rest") > 1e5, "{human}");
}

/// Bug: `sensitivity --design` said "others at base" while it held the others at the given
/// design.
#[test]
fn sensitivity_names_the_design_it_is_centred_on() {
    let dir = tempfile::tempdir().unwrap();
    let data = write(dir.path(), "small.csv", good_csv(24).as_bytes());
    let run = |design: Option<&str>| {
        let mut args = vec!["sensitivity", "--currents", data.to_str().unwrap(), "--quiet"];
        args.extend(["--points", "3", "--depths", "3"]);
        if let Some(d) = design {
            args.extend(["--design", d]);
        }
        stdout(&octcd(&args))
    };
    let given = run(Some("21,600,25"));
    let first = given.lines().next().unwrap();
    assert!(
        first.contains("others at d 21.000 m, Pg 600.0 kW, nu 25.000 m3, L 607.0 m"),
        "{first}"
    );
    assert!(!first.contains("base"), "{first}");
    assert!(run(None).lines().next().unwrap().contains("others at base"));
}

/// Bug: `synth --out -` wrote a file named `-` instead of writing to stdout.
#[test]
fn synth_out_dash_writes_to_stdout() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_octcd"))
        .args(["synth", "--days", "1", "--out", "-"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    let text = stdout(&out);
    assert!(text.starts_with("time,depth_m,speed_m_s\n"), "{}", &text[..text.len().min(200)]);
    let rows = csv::Reader::from_reader(text.as_bytes()).records().count();
    assert!(rows > 24, "{rows} rows");
    assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none(), "no file written");
}

/// Bug: `reproduce` had no `--certify-tolerance`, no certificate time limit and no way to skip
/// the slow QP run, so on 90 days at 15 minutes it ran to the certificate's 600 s limit.
#[test]
fn reproduce_takes_certificate_flags_and_skips_the_qp_run() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("small.csv");
    stdout(&octcd(&["synth", "--days", "2", "--seed", "5", "--out", data.to_str().unwrap()]));
    let results = dir.path().join("results");
    let (data, results) = (data.to_str().unwrap(), results.to_str().unwrap());
    let summary = stdout(&octcd(&[
        "reproduce",
        "--currents",
        data,
        "--out",
        results,
        "--quiet",
        "--skip",
        "qp",
        "--certify-tolerance",
        "0.02",
        "--certify-time-limit-s",
        "100",
    ]));
    assert!(summary.contains("the best of the four methods compared below"), "{summary}");
    assert!(summary.contains("Left out of this run at the user's request"), "{summary}");
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(std::path::Path::new(results).join("summary.json")).unwrap(),
    )
    .unwrap();
    let runs = json["all_variables"].as_array().unwrap();
    assert!(runs.iter().any(|r| r["surrogate"] == "soft"), "the field is read: {runs:?}");
    assert_eq!(runs.len(), 2 * 4, "four methods on Case III and on Case IV");
    assert!(runs.iter().all(|r| r["surrogate"] != "qp"), "no QP run");
    let certificates = json["certificates"].as_array().unwrap();
    assert_eq!(certificates.len(), 2, "Case III and Case IV");
    // The user's tolerance applies to every certificate, Case IV's own 1e-3 included.
    assert!(certificates.iter().all(|c| c["tolerance"] == 0.02), "{certificates:?}");

    for (args, flag) in [
        (&["--skip", "certificate", "--certify-tolerance", "0.01"][..], "--certify-tolerance"),
        (&["--skip", "certificate", "--certify-time-limit-s", "9"][..], "--certify-time-limit-s"),
        (&["--certify-tolerance", "1.5"][..], "--certify-tolerance"),
        (&["--certify-time-limit-s", "0"][..], "--certify-time-limit-s"),
    ] {
        let out = octcd(&[&["reproduce", "--currents", data, "--out", results][..], args].concat());
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.starts_with(&format!("octcd: {flag}: ")), "{stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
    }
}

/// The PNG and SVG of each stem, read from `dir`.
fn assert_figures(dir: &std::path::Path, stems: &[&str]) {
    for stem in stems {
        let png = std::fs::read(dir.join(format!("{stem}.png")))
            .unwrap_or_else(|e| panic!("{stem}: {e}"));
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "{stem}.png is a PNG");
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.trim_end().ends_with("</svg>"), "{stem}.svg");
    }
}

/// Bug: `plan`, `optimize`, `sensitivity` and `certify` drew no figures: a user who ran one
/// design wanted its depth path and power breakdown. `--figures DIR` draws each command's, as a
/// whole set of its own or inside the `--out` set.
#[test]
fn each_command_draws_its_figures() {
    let dir = tempfile::tempdir().unwrap();
    let data = write(dir.path(), "small.csv", good_csv(48).as_bytes());
    let data = data.to_str().unwrap();
    let folder = |name: &str| dir.path().join(name);
    let run = |args: &[&str]| {
        let mut all = args.to_vec();
        all.extend(["--currents", data, "--depths", "3", "--quiet"]);
        stdout(&octcd(&all))
    };
    run(&["plan", "--figures", folder("plan").to_str().unwrap()]);
    assert_figures(&folder("plan"), &["depth_path", "power_breakdown", "resource"]);
    // The --figures folder may be the --out folder: one set with both.
    let both = folder("optimize");
    let both = both.to_str().unwrap();
    run(&["optimize", "--method", "lbfgs", "--out", both, "--figures", both]);
    assert_figures(&folder("optimize"), &["convergence", "depth_path", "power_breakdown"]);
    assert!(
        folder("optimize").join("runs.csv").is_file()
            && folder("optimize").join("optimize.json").is_file()
    );
    run(&["sensitivity", "--points", "3", "--figures", folder("sens").to_str().unwrap()]);
    assert_figures(&folder("sens"), &["sensitivity"]);
    run(&["certify", "--max-boxes", "41", "--figures", folder("cert").to_str().unwrap()]);
    assert_figures(&folder("cert"), &["certify"]);
    // A file where the folder should be is refused before any work.
    let file = write(dir.path(), "taken", b"mine");
    let out = octcd(&["plan", "--currents", data, "--figures", file.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(std::fs::read(&file).unwrap(), b"mine", "the user's file is untouched");
}
