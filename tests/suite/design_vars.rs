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
            assert_eq!(top[other], expected);
        }
        assert_eq!(space.coords(&top), vec![1.0]);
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

/// The consumers outside the library's types: the binary's JSON, CSV tables, human tables and
/// help all carry every variable of the table, with no code written per variable. A part that
/// spelled the variables out by hand would leave a new one out and fail here.
#[test]
fn every_output_carries_every_variable() {
    use common::binary::{good_csv, octcd, write};
    let dir = tempfile::tempdir().unwrap();
    let data = write(dir.path(), "d.csv", good_csv(12).as_bytes());
    let data = data.to_str().unwrap();
    let stdout = |args: &[&str]| {
        let out = octcd(args);
        assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    let json = |args: &[&str]| serde_json::from_str::<serde_json::Value>(&stdout(args)).unwrap();

    let plan = json(&["plan", "--currents", data, "--planner", "soft", "--json"]);
    let mass = json(&["mass", "--json"]);
    let plan_human = stdout(&["plan", "--currents", data]);
    let mass_human = stdout(&["mass"]);
    let runs = dir.path().join("runs");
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
    let (names, runs_dir) = (DesignVar::names(","), runs.to_str().unwrap());
    let optimize = json(&[&ga[..], &["--vars", &names, "--json", "--out", runs_dir]].concat());
    let optimize_human = stdout(&ga);
    let runs_csv = std::fs::read_to_string(runs.join("runs.csv")).unwrap();
    let mut runs_csv = csv::Reader::from_reader(runs_csv.as_bytes());
    let header = runs_csv.headers().unwrap().clone();
    let row = runs_csv.records().next().unwrap().unwrap();
    let help = stdout(&["optimize", "--help"]);
    let certify_human =
        stdout(&["certify", "--currents", data, "--vars", "d", "--tolerance", "0.5", "--quiet"]);
    for var in DesignVar::ALL {
        assert!(plan["design"][var.field()].is_f64(), "plan --json design.{}", var.field());
        assert!(plan["gradient"][var.gradient_key()].is_f64(), "gradient {}", var.gradient_key());
        assert!(mass[var.part()].is_f64(), "mass --json {}", var.part());
        assert!(plan["mass_kg"][var.part()].is_f64(), "plan --json mass_kg.{}", var.part());
        assert!(
            optimize["runs"][0]["best"]["design"][var.field()].is_f64(),
            "optimize --json best.design.{}",
            var.field()
        );
        let column = header
            .iter()
            .position(|h| h == var.field())
            .unwrap_or_else(|| panic!("runs.csv lacks {}", var.field()));
        assert!(row[column].parse::<f64>().is_ok(), "runs.csv {}", var.field());
        let symbol = format!("{} ", var.symbol());
        assert!(plan_human.contains(&symbol), "plan's design line names {}", var.symbol());
        assert!(plan_human.contains(var.part()), "plan's mass line names {}", var.part());
        assert!(mass_human.contains(var.part()), "mass names {}", var.part());
        let header = format!("{} {}", var.symbol(), var.unit_ascii());
        assert!(optimize_human.contains(&header), "optimize's table has `{header}`");
        assert!(help.contains(var.name()), "--vars and --design help name {}", var.name());
        assert!(certify_human.contains(&symbol), "certify's best design names {}", var.symbol());
    }
    assert_eq!(plan["design"].as_object().unwrap().len(), DesignVar::COUNT);
    assert_eq!(plan["gradient"].as_object().unwrap().len(), DesignVar::COUNT);
    assert_eq!(mass.as_object().unwrap().len(), DesignVar::COUNT + 1, "the parts and the total");
    assert!(help.contains(DesignVar::value_name()));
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
