//! `octcd reproduce` end to end on a small synthetic dataset: every table and figure written.

use crate::common;
use common::binary::octcd;

#[test]
fn reproduce_writes_every_table_and_figure() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("small.csv");
    let out = octcd(&["synth", "--days", "3", "--seed", "5", "--out", data.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let results = dir.path().join("results");
    // An earlier run's set is replaced whole: its stale file, which its manifest lists, goes.
    std::fs::create_dir(&results).unwrap();
    std::fs::write(results.join("stale.md"), "from an earlier run").unwrap();
    let manifest =
        r#"{"octcd_version": "0.1.0", "command": "octcd reproduce", "files": ["stale.md"]}"#;
    std::fs::write(results.join(octcd::output::MANIFEST), manifest).unwrap();
    let out = octcd(&[
        "reproduce",
        "--currents",
        data.to_str().unwrap(),
        "--out",
        results.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("lbfgs") && stderr.contains("sensitivity"),
        "progress on stderr: {stderr}"
    );

    let summary = std::fs::read_to_string(results.join("summary.md")).unwrap();
    for needle in [
        "Case I",
        "Case II",
        "Case III",
        "Case IV",
        "cable length L (m)",
        "Case IV: certified global optimum",
        "total mass m_t (kg)",
        "P/m_t (kW/kg)",
        "Nelder-Mead + polish (soft)",
        "L-BFGS + polish (qp)",
        "gap to best (%)",
    ] {
        assert!(summary.contains(needle), "summary.md lacks {needle}");
    }
    assert_eq!(String::from_utf8(out.stdout).unwrap(), summary, "stdout is the summary");
    let cases = std::fs::read_to_string(results.join("cases.csv")).unwrap();
    let case_count = octcd::study::CASES.len();
    assert_eq!(cases.lines().count(), 1 + case_count, "header and one row per case");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(results.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(json["cases"].as_array().unwrap().len(), case_count);
    let compared = octcd::study::CASES.iter().filter(|c| c.compared_vars().is_some()).count();
    assert_eq!(json["all_variables"].as_array().unwrap().len(), 5 * compared);
    let certified = octcd::study::CASES.iter().filter(|c| c.certificate.is_some()).count();
    assert_eq!(json["certificates"].as_array().unwrap().len(), certified);
    let single = json["single_variable"].as_array().unwrap().len();
    assert_eq!(single, 2 * octcd::model::DesignVar::COUNT, "GA and L-BFGS for each variable");
    // Case II, III and IV are co-designs: never worse than the one before (IV frees III's
    // variables and one more).
    let ratio = |i: usize| json["cases"][i]["point"]["power_to_weight_kw_per_kg"].as_f64().unwrap();
    assert!(
        ratio(1) >= ratio(0)
            && ratio(2) >= ratio(1) * (1.0 - 1e-3)
            && ratio(3) >= ratio(2) * (1.0 - 1e-3),
        "{} {} {} {}",
        ratio(0),
        ratio(1),
        ratio(2),
        ratio(3)
    );
    for table in ["runs.csv", "sensitivity.csv", "history.csv"] {
        assert!(
            std::fs::read_to_string(results.join(table)).unwrap().lines().count() > 3,
            "{table}"
        );
    }
    // Every table parses as CSV with as many fields in each row as in its header (a `d,pg,nu`
    // value is quoted), and the Case III rows of runs.csv name their variables whole.
    for table in ["cases.csv", "runs.csv", "sensitivity.csv", "history.csv"] {
        let mut reader = csv::ReaderBuilder::new()
            .flexible(false)
            .from_path(results.join(table))
            .unwrap_or_else(|e| panic!("{table}: {e}"));
        let width = reader.headers().unwrap().len();
        let rows: Vec<csv::StringRecord> =
            reader.records().map(|r| r.unwrap_or_else(|e| panic!("{table}: {e}"))).collect();
        assert!(!rows.is_empty(), "{table} has no rows");
        assert!(rows.iter().all(|r| r.len() == width), "{table}: ragged rows");
    }
    let runs = csv::Reader::from_path(results.join("runs.csv")).unwrap().into_records();
    let vars: Vec<String> = runs.map(|r| r.unwrap()[0].to_string()).collect();
    assert_eq!(vars.iter().filter(|v| *v == "d,pg,nu").count(), 5, "{vars:?}");
    let all = octcd::codesign::VarSet::all().to_string();
    assert_eq!(vars.iter().filter(|v| **v == all).count(), 5, "Case IV frees all: {vars:?}");
    for needle in [
        "## The cases",
        "Design found by",
        "planning gain over holding 50 m (%)",
        "P/m_t over Case I (%)",
        "## Sensitivity",
        "QP solves",
        "soft solves",
        "## What was calibrated and what was found",
        "not the embedded record the synthetic site was calibrated on",
        "P/m_t (W/kg)",
        "annual energy AEP (MWh/yr)",
        "capacity factor P/Pg (%)",
    ] {
        assert!(summary.contains(needle), "summary.md lacks {needle}");
    }

    let figures = [
        ("sensitivity", "change of P/m_t from the base design"),
        ("resource", "mean profile"),
        ("power_to_weight_hourly", "current speed"),
        ("depth_path", "depth (m)"),
        ("convergence", "inner solves"),
        ("power_breakdown", "generated"),
        ("certify", "boxes bounded"),
    ];
    for (stem, axis_title) in figures {
        let png = std::fs::read(results.join(format!("{stem}.png"))).unwrap();
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "{stem}.png is a PNG");
        assert!(png.len() > 10_000, "{stem}.png is only {} bytes", png.len());
        let svg = std::fs::read_to_string(results.join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.contains("<svg") && svg.contains(axis_title),
            "{stem}.svg lacks `{axis_title}`"
        );
    }
    let leftovers: Vec<_> = std::fs::read_dir(&results)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left behind");
    assert!(!results.join("stale.md").exists(), "the folder was replaced whole");
    assert!(results.join("README.md").exists(), "the folder explains itself");
    let beside: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.starts_with('.'))
        .collect();
    assert!(beside.is_empty(), "nothing hidden beside the folder: {beside:?}");
}
