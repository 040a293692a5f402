//! The design vector is one table (`model::DesignVar`): every part that handles its components
//! reads them from there. Each check below runs over `DesignVar::ALL`, so a new component added
//! to the table with its physics is covered without touching this file, and a part that still
//! spelled the components out by hand would fail here.

use octcd::codesign::{DesignSpace, ExactObjective, VarSet, sensitivity};
use octcd::model::{Constants, DESIGN_BOX_FACTORS, Design, DesignVar};
use octcd::plan::PlannerKind;
use octcd::report::GradientReport;
use octcd::scenario::Scenario;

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
        // The label ends with the symbol the command line names in lower case: d, Pg, nu.
        let symbol = var.label().rsplit(' ').next().unwrap();
        assert_eq!(symbol.to_lowercase(), var.name());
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
    let (lower, upper) = c.design_bounds();
    let design = Design::from_fn(|var| 0.9 * base[var]);
    let gradient = c.mass_gradient(&design);
    for var in DesignVar::ALL {
        assert_eq!(lower[var], DESIGN_BOX_FACTORS.0 * base[var]);
        assert_eq!(upper[var], DESIGN_BOX_FACTORS.1 * base[var]);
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
    let report = serde_json::to_value(GradientReport::from([1.0, 2.0, 3.0])).unwrap();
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
            let expected = if other == var { space.upper[var.index()] } else { base[other] };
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
