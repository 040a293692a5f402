//! The design vector is one table (`model::DesignVar`): every part that handles its components
//! reads them from there. Each check below runs over `DesignVar::ALL`, so a new component added
//! to the table with its physics is covered without touching this file (the table-driven
//! strategies and designs of `tests/common` serve the other tests), and a part that still
//! spelled the components out by hand would fail here.

use octcd::codesign::{DesignSpace, ExactObjective, VarSet, sensitivity};
use octcd::model::{Constants, Design, DesignBox, DesignVar, DesignVector};
use octcd::plan::PlannerKind;
use octcd::report::GradientReport;
use octcd::scenario::Scenario;

use crate::common;

fn base() -> (Constants, Design) {
    let c = Constants::default();
    let base = c.base_design();
    (c, base)
}

#[test]
fn names_fields_and_places_come_from_the_table() {
    assert_eq!(DesignVar::ALL.len(), DesignVar::COUNT);
    for (i, var) in DesignVar::ALL.into_iter().enumerate() {
        assert_eq!(var.index(), i);
        assert_eq!(DesignVar::from_name(var.name()), Some(var));
        // Exactly as written: another case or a space names none (issue 15).
        assert_eq!(DesignVar::from_name(&var.name().to_uppercase()), None);
        assert_eq!(DesignVar::from_name(&format!(" {}", var.name())), None);
        assert_eq!(DesignVar::from_field(var.field()), Some(var));
        assert_eq!(DesignVar::FIELDS[i], var.field());
        // The label ends with the symbol of tables and formulas: d, Pg, nu, ...
        assert_eq!(var.label().rsplit(' ').next(), Some(var.symbol()));
        assert!(!var.unit().is_empty());
        let parsed: VarSet = var.name().parse().unwrap();
        assert_eq!(parsed.vars(), &[var]);
    }
    let all: VarSet = DesignVar::ALL.map(DesignVar::name).join(",").parse().unwrap();
    assert_eq!(all, VarSet::all());
}

#[test]
fn a_design_is_indexed_by_the_table_and_serialized_under_its_fields() {
    let (_, base) = base();
    for var in DesignVar::ALL {
        let mut design = base;
        design[var] *= 2.0;
        for other in DesignVar::ALL {
            let expected = if other == var { 2.0 * base[other] } else { base[other] };
            assert_eq!(design[other], expected, "{} set, {} read", var.name(), other.name());
        }
        let json = serde_json::to_value(design).unwrap();
        assert_eq!(json[var.field()].as_f64(), Some(2.0 * base[var]));
        assert_eq!(Design::from_array(design.to_array()), design);
        assert_eq!(Design::from_fn(|v| design[v]), design);
    }
    let json = serde_json::to_value(base).unwrap();
    assert_eq!(json.as_object().unwrap().len(), DesignVar::COUNT);
}

#[test]
fn the_scenario_sets_each_component_by_its_field() {
    let (_, base) = base();
    for var in DesignVar::ALL {
        let text = format!("[design]\n{} = {}\n", var.field(), 1.05 * base[var]);
        let design = Scenario::from_toml("s.toml", &text).unwrap().design();
        for other in DesignVar::ALL {
            let expected = if other == var { 1.05 * base[other] } else { base[other] };
            assert_eq!(design[other], expected, "{}", var.field());
        }
        // Out of its range, the error names the component's field.
        let text = format!("[design]\n{} = {}\n", var.field(), 100.0 * base[var]);
        let e = Scenario::from_toml("s.toml", &text).unwrap_err();
        assert!(e.message.contains(&format!("design.{}", var.field())), "{e}");
    }
    let e = Scenario::from_toml("s.toml", "[design]\nwing_span_m = 3\n").unwrap_err();
    assert_eq!(e.position.map(|p| p.0), Some(2), "{e}");
    for field in DesignVar::FIELDS {
        assert!(e.message.contains(field), "the allowed fields are listed: {e}");
    }
}

#[test]
fn box_mass_gradient_and_gradient_report_follow_the_table() {
    let (c, base) = base();
    let DesignBox { lower, upper } = c.design_box();
    let design = Design::from_fn(|var| 0.9 * base[var]);
    let gradient = c.mass_gradient(&design);
    for var in DesignVar::ALL {
        assert_eq!(lower[var], var.box_factors().0 * base[var]);
        assert_eq!(upper[var], var.box_factors().1 * base[var]);
        let h = 1e-5 * design[var];
        let at = |delta: f64| {
            let mut x = design;
            x[var] += delta;
            c.mass(&x).total_kg
        };
        let fd = (at(h) - at(-h)) / (2.0 * h);
        let g = gradient[var.index()];
        assert!((g - fd).abs() <= 1e-6 * g.abs().max(1.0), "{}: {g} vs {fd}", var.name());
        assert!(g > 0.0, "the mass grows with {}", var.name());
    }
    let report =
        serde_json::to_value(GradientReport::from(DesignVector::from_fn(|i, _| i as f64))).unwrap();
    assert_eq!(report.as_object().unwrap().len(), DesignVar::COUNT);
}

#[test]
fn the_design_space_and_the_sweep_cover_each_component_alone() {
    let (c, base) = base();
    let field =
        octcd::synth::generate(&octcd::synth::SynthSettings { days: 1.0, ..Default::default() })
            .unwrap();
    let grid = octcd::cells::SpeedGrid::new(&field, &c, 5).unwrap();
    for var in DesignVar::ALL {
        let space = DesignSpace::new(&c, VarSet::single(var));
        assert_eq!(space.dim(), 1);
        let top = space.design(&[1.0]);
        for other in DesignVar::ALL {
            let expected = if other == var { space.upper[var] } else { base[other] };
            // lo + 1 (hi - lo) may round off hi by an ulp (1.1 x 12 m is 13.200000000000001).
            assert!((top[other] - expected).abs() <= 1e-15 * expected, "{}", other.name());
        }
        assert!((space.coords(&top)[0] - 1.0).abs() <= 1e-12);
    }
    let space = DesignSpace::new(&c, VarSet::all());
    let objective = ExactObjective::new(&grid, &c, &space, PlannerKind::Dp);
    let sweep = sensitivity(&objective, 0.1, 3).unwrap();
    for var in DesignVar::ALL {
        let points: Vec<_> = sweep.iter().filter(|p| p.var == var).collect();
        assert_eq!(points.len(), 3, "{}", var.name());
        for p in points {
            let expected = base[var] * (1.0 + p.change_percent / 100.0);
            assert!((p.point.design[var] - expected).abs() < 1e-9 * expected);
        }
    }
}

/// Runs the binary, which must succeed; returns its stdout.
fn stdout(args: &[&str]) -> String {
    let out = common::binary::octcd(args);
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

fn json(args: &[&str]) -> serde_json::Value {
    serde_json::from_str(&stdout(args)).unwrap()
}

/// The header of a CSV table the project wrote.
fn header(path: &std::path::Path) -> Vec<String> {
    let mut reader = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    reader.headers().unwrap().iter().map(str::to_string).collect()
}

/// The rows of a CSV table, each field by its header's name.
fn rows(path: &std::path::Path) -> Vec<std::collections::BTreeMap<String, String>> {
    csv::Reader::from_path(path).unwrap().deserialize().map(Result::unwrap).collect()
}

/// A temp folder with 12 hourly steps of current data, and the data's path.
fn small_data() -> (tempfile::TempDir, String) {
    use common::binary::{good_csv, write};
    let dir = tempfile::tempdir().unwrap();
    let data = write(dir.path(), "d.csv", good_csv(12).as_bytes());
    let data = data.to_str().unwrap().to_string();
    (dir, data)
}

/// Every variable's command-line names, joined: `--vars` of all of them.
fn all_names() -> String {
    DesignVar::names(",")
}

/// The consumers outside the library's types: the binary's JSON reports (plan, mass, optimize,
/// certify, sensitivity), its human tables and help all carry every variable of the table, with
/// no code written per variable. A part that spelled the variables out by hand would leave a
/// new one out and fail here.
#[test]
fn every_report_carries_every_variable() {
    let (_dir, data) = small_data();
    let data = data.as_str();
    let all = all_names();

    let plan = json(&["plan", "--currents", data, "--planner", "soft", "--json"]);
    let mass = json(&["mass", "--json"]);
    let plan_human = stdout(&["plan", "--currents", data]);
    let mass_human = stdout(&["mass"]);
    let ga = [
        "optimize",
        "--currents",
        data,
        "--method",
        "ga",
        "--population",
        "4",
        "--generations",
        "1",
    ];
    let optimize = json(&[&ga[..], &["--vars", &all, "--json"]].concat());
    let optimize_human = stdout(&ga);
    let help = stdout(&["optimize", "--help"]);
    let certify_args = ["certify", "--currents", data, "--tolerance", "0.5", "--max-boxes", "31"];
    let certify_human = stdout(&[&certify_args[..], &["--vars", "d", "--quiet"]].concat());
    let certify = json(&[&certify_args[..], &["--vars", &all, "--quiet", "--json"]].concat());
    let sensitivity = json(&["sensitivity", "--currents", data, "--points", "3", "--json"]);
    assert_eq!(certify["vars"].as_str(), Some(all.as_str()));
    for var in DesignVar::ALL {
        let field = var.field();
        assert!(plan["design"][field].is_f64(), "plan --json design.{field}");
        assert!(plan["gradient"][var.gradient_key()].is_f64(), "gradient {}", var.gradient_key());
        assert!(mass[var.part()].is_f64(), "mass --json {}", var.part());
        assert!(plan["mass_kg"][var.part()].is_f64(), "plan --json mass_kg.{}", var.part());
        let best = &optimize["runs"][0]["best"];
        assert!(best["design"][field].is_f64(), "optimize --json best.design.{field}");
        assert!(certify["best"]["design"][field].is_f64(), "certify --json best.design.{field}");
        for corner in ["lower", "upper"] {
            assert!(certify["bounds"][corner][field].is_f64(), "certify --json bounds.{corner}");
        }
        let points = sensitivity["points"].as_array().unwrap();
        let moved: Vec<_> = points.iter().filter(|p| p["var"] == var.name()).collect();
        assert_eq!(moved.len(), 3, "sensitivity --json moves {}", var.name());
        assert!(moved.iter().all(|p| p["design"][field].is_f64()), "sensitivity design.{field}");
        assert!(sensitivity["centre"][field].is_f64(), "sensitivity --json centre.{field}");
        let symbol = format!("{} ", var.symbol());
        assert!(plan_human.contains(&symbol), "plan's design line names {}", var.symbol());
        assert!(plan_human.contains(var.part()), "plan's mass line names {}", var.part());
        assert!(mass_human.contains(var.part()), "mass names {}", var.part());
        let column = format!("{} {}", var.symbol(), var.unit_ascii());
        assert!(optimize_human.contains(&column), "optimize's table has `{column}`");
        assert!(help.contains(var.name()), "--vars and --design help name {}", var.name());
        assert!(certify_human.contains(&symbol), "certify's best design names {}", var.symbol());
    }
    assert_eq!(plan["design"].as_object().unwrap().len(), DesignVar::COUNT);
    assert_eq!(plan["gradient"].as_object().unwrap().len(), DesignVar::COUNT);
    assert_eq!(mass.as_object().unwrap().len(), DesignVar::COUNT + 1, "the parts and the total");
    assert!(help.contains(DesignVar::value_name()));
}

/// Every CSV table the project writes with a design in it has a column per variable (its
/// field), and the tables of free variables name each one: `optimize --out` (runs.csv,
/// history.csv), `sensitivity --out` (sensitivity.csv) and `reproduce` (cases.csv with the
/// part masses, runs.csv, history.csv, sensitivity.csv). path.csv has no design.
#[test]
fn every_table_carries_every_variable() {
    let (dir, data) = small_data();
    let data = data.as_str();
    let all = all_names();
    let (runs, sweep) = (dir.path().join("runs"), dir.path().join("sensitivity"));
    let ga = ["--method", "ga", "--population", "4", "--generations", "1", "--vars", &all];
    stdout(
        &[&["optimize", "--currents", data][..], &ga, &["--out", runs.to_str().unwrap()]].concat(),
    );
    let out = ["--points", "3", "--out", sweep.to_str().unwrap()];
    stdout(&[&["sensitivity", "--currents", data][..], &out].concat());
    let study = dir.path().join("study");
    let days = dir.path().join("day.csv");
    stdout(&["synth", "--days", "1", "--seed", "5", "--out", days.to_str().unwrap()]);
    let (days, study_out) = (days.to_str().unwrap(), study.to_str().unwrap());
    stdout(&["reproduce", "--currents", days, "--skip", "qp,certificate", "--out", study_out]);

    let designs = [
        runs.join("runs.csv"),
        sweep.join("sensitivity.csv"),
        study.join("cases.csv"),
        study.join("runs.csv"),
        study.join("sensitivity.csv"),
    ];
    for table in &designs {
        let (header, rows) = (header(table), rows(table));
        for var in DesignVar::ALL {
            assert!(header.iter().any(|h| h == var.field()), "{table:?} lacks {}", var.field());
            assert!(rows.iter().all(|r| r[var.field()].parse::<f64>().is_ok()), "{table:?}");
        }
    }
    let cases = header(&study.join("cases.csv"));
    for var in DesignVar::ALL {
        let part = var.part_mass_column();
        assert!(cases.iter().any(|h| h == part), "cases.csv lacks {part}");
        // Each variable is moved by the sensitivity sweeps and is the variable of a
        // single-variable co-design of the study.
        for table in [sweep.join("sensitivity.csv"), study.join("sensitivity.csv")] {
            assert!(rows(&table).iter().any(|r| r["var"] == var.name()), "{table:?}");
        }
        let runs = rows(&study.join("runs.csv"));
        assert!(runs.iter().any(|r| r["vars"] == var.name()), "no single co-design of it");
    }
    // history.csv has no design, but its runs name their free variables.
    for history in [runs.join("history.csv"), study.join("history.csv")] {
        let rows = rows(&history);
        assert!(rows.iter().any(|r| r["vars"] == all), "{history:?} has no run of {all}");
    }
}

/// The sweep: `sites.csv` has a column per variable, `sweep.nc` a variable per variable (with
/// its units and name), every free variable its map (with its label on the colour bar) and its
/// row in `summary.md`'s spread table.
#[test]
fn the_sweep_carries_every_variable() {
    let dir = tempfile::tempdir().unwrap();
    let region = dir.path().join("r.nc");
    let (region, out) = (region.to_str().unwrap(), dir.path().join("s"));
    stdout(&["synth", "--region", "--grid", "1x3", "--days", "2", "--out", region]);
    let all = all_names();
    stdout(&[
        "--quiet",
        "sweep",
        "--currents",
        region,
        "--vars",
        &all,
        "--out",
        out.to_str().unwrap(),
    ]);
    let sites = rows(&out.join("sites.csv"));
    let file = netcdf_reader::NcFile::open(out.join("sweep.nc")).unwrap();
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    for var in DesignVar::ALL {
        let field = var.field();
        assert!(sites.iter().all(|r| r[field].parse::<f64>().is_ok()), "sites.csv {field}");
        let variable = file.variable(field).unwrap_or_else(|e| panic!("sweep.nc {field}: {e}"));
        let text = |name: &str| variable.attribute(name).and_then(|a| a.value.as_string());
        assert_eq!(text("units").as_deref(), Some(var.unit_ascii()), "{field}");
        assert!(text("long_name").unwrap().contains(var.label()), "{field}");
        let values = file.read_variable_unpacked_masked(field).unwrap();
        let column: Vec<f64> = sites.iter().map(|r| r[field].parse().unwrap()).collect();
        assert_eq!(values.iter().copied().collect::<Vec<f64>>(), column, "sweep.nc {field}");
        let map = std::fs::read_to_string(out.join(format!("map_{field}.svg"))).unwrap();
        assert!(map.contains(&var.label_with_unit()), "map_{field} names {}", var.label());
        assert!(out.join(format!("map_{field}.png")).is_file());
        let row = format!("| {} |", var.label_with_unit());
        assert!(summary.contains(&row), "summary.md has no row `{row}`: {summary}");
    }
}

/// The certificate's figure with every variable free: an axis title per variable (the cable
/// too, which it once dropped) and a zoom per pair, as `certify --figures` writes it.
#[test]
fn the_certify_figure_draws_every_free_variable() {
    let (dir, data) = small_data();
    let figures = dir.path().join("figures");
    let all = all_names();
    let args = ["certify", "--currents", &data, "--tolerance", "0.5"];
    let more = ["--max-boxes", "31", "--vars", &all, "--quiet", "--figures"];
    stdout(&[&args[..], &more, &[figures.to_str().unwrap()]].concat());
    let svg = std::fs::read_to_string(figures.join("certify.svg")).unwrap();
    let text = |t: &str| svg.contains(&format!(">\n{t}\n</text>"));
    for (i, x) in DesignVar::ALL.iter().enumerate() {
        assert!(text(&x.label_with_unit()), "no axis titled {}", x.label_with_unit());
        for y in &DesignVar::ALL[i + 1..] {
            let zoom = format!("near the best design, on ({}, {})", x.symbol(), y.symbol());
            assert!(text(&zoom), "no zoom {zoom}");
        }
    }
}

/// `--design` takes one number per variable, `--bounds` and the scenario's `[bounds]` set each
/// variable's box, validated, and the box's 2ⁿ corners are generated.
#[test]
fn the_design_flag_and_the_box_follow_the_table() {
    use octcd::model::{BoundsInput, DesignInput};
    let (c, base) = base();
    let text = DesignVar::ALL.map(|v| (1.05 * base[v]).to_string()).join(",");
    let input: DesignInput = text.parse().unwrap();
    assert_eq!(input.resolve(&base), Design::from_fn(|v| 1.05 * base[v]));
    let too_many = format!("{text},1");
    assert!(too_many.parse::<DesignInput>().unwrap_err().contains(DesignVar::value_name()));

    let corners: Vec<Design> = c.design_box().corners().collect();
    assert_eq!(corners.len(), 1 << DesignVar::COUNT);
    for (i, a) in corners.iter().enumerate() {
        assert!(corners[i + 1..].iter().all(|b| b != a), "the corners are distinct");
    }
    for var in DesignVar::ALL {
        let (lo, hi) = (0.5 * base[var], 1.5 * base[var]);
        let flag: BoundsInput = format!("{}={lo}:{hi}", var.name()).parse().unwrap();
        assert_eq!(flag.0, vec![(var, lo, hi)]);
        let text = format!("[bounds]\n{} = [{lo}, {hi}]\n", var.field());
        let scenario = Scenario::from_toml("s.toml", &text).unwrap();
        let bounds = scenario.design_box();
        for other in DesignVar::ALL {
            let expected = if other == var {
                (lo, hi)
            } else {
                (c.design_box().lower[other], c.design_box().upper[other])
            };
            assert_eq!((bounds.lower[other], bounds.upper[other]), expected);
        }
        // Upside down, or beyond 10 x base: refused, naming the field and its line.
        for (lo, hi) in [(hi, lo), (lo, 20.0 * base[var])] {
            let text = format!("[bounds]\n{} = [{lo}, {hi}]\n", var.field());
            let e = Scenario::from_toml("s.toml", &text).unwrap_err();
            assert!(e.message.starts_with(&format!("bounds.{}: ", var.field())), "{e}");
            assert_eq!(e.position.map(|p| p.0), Some(2), "{e}");
        }
        let flag = format!("{}=1:x", var.name());
        assert!(flag.parse::<BoundsInput>().is_err());
    }
}

/// `reproduce` is the paper's study on the paper's box: a scenario's `[bounds]` would be
/// ignored there, so it is refused (exit 2, one line naming the table), before any work.
#[test]
fn reproduce_refuses_a_scenario_box() {
    use common::binary::{octcd, write};
    let dir = tempfile::tempdir().unwrap();
    let scenario = write(dir.path(), "s.toml", b"[bounds]\nrotor_diameter_m = [18, 30]\n");
    let out_dir = dir.path().join("results");
    let out = octcd(&[
        "reproduce",
        "--scenario",
        scenario.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("s.toml: [bounds]") && stderr.contains("paper's box"), "{stderr}");
    assert!(!out_dir.exists());
}
