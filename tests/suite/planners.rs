//! The exact planners against an independent brute force (docs/model.md §5–§7).

use octcd::cells::{Cells, SpeedGrid};
use octcd::model::{Constants, Design, DesignVar};
use octcd::plan::{DpPlanner, MpcPlanner, Planner, PlannerKind, evaluate};
use proptest::prelude::*;

use crate::common;
use common::cell_model::CellModel;
use common::{dp_value, grid, instance};

/// The best mean P_net over all n^K paths, on the cell model of docs/model.md §5–§6 written out
/// again ([`CellModel`]), with the slew rule's override decided on the set of cells reachable so
/// far.
fn brute_force(c: &Constants, design: &Design, grid: &SpeedGrid) -> f64 {
    let model = CellModel::new(c, design, grid);
    let (n, steps) = (model.n, model.steps);
    let allowed = |k: usize, j: usize| !model.in_envelope(k) || model.feasible(k, j);
    let p_oct = |k: usize, j: usize| match model.in_envelope(k) {
        true => model.rotor_kw(k, j).min(model.generator_rating_kw()),
        false => 0.0,
    };
    let (permitted, _) = model.permitted_moves(allowed);
    let mut best = f64::NEG_INFINITY;
    let mut path = vec![0usize; steps];
    for code in 0..n.pow(steps as u32) {
        let mut x = code;
        for slot in path.iter_mut() {
            *slot = x % n;
            x /= n;
        }
        if !allowed(0, path[0]) || (1..steps).any(|k| !permitted[k][path[k - 1]][path[k]]) {
            continue;
        }
        let mut total = p_oct(0, path[0]);
        for k in 1..steps {
            let (i, j) = (path[k - 1], path[k]);
            total += p_oct(k, j) - model.move_cost_kw(k, i, j);
        }
        best = best.max(total);
    }
    best / steps as f64
}

const TOLERANCE_KW: f64 = 1e-9;

#[test]
fn hand_computed_three_steps() {
    // Two depths (50 m, 150 m), hourly; the path 50 -> 150 -> 50 m at Pg = 300 kW.
    let c = Constants::default();
    let g = grid(&c, &[vec![1.6, 1.5], vec![2.0, 1.8], vec![1.2, 1.4]], 1.0);
    let design = c.base_design().with(DesignVar::GeneratorRating, 300.0);
    let cells = Cells::new(&g, &c, &design);
    let s = evaluate(&cells, &[0, 1, 0]);
    // P_OCT = ½ 1030 π 10² 0.415 v³ / 1000 = 67.14369 v³ kW, capped at 300 kW:
    //   k=0: v=1.6 -> 275.02055;  k=1: v=1.8 -> 391.58 -> 300;  k=2: v=1.2 -> 116.02429.
    // P_HD(1) = 14.02 * 0.65 * (1.8 - 1.6) / 1 = 1.8226 kW   (speed rises by 0.2 m/s)
    // P_CD(2) = 14.02 * -0.0026 * (50 - 150) / 1 = 3.6452 kW (rising 100 m)
    assert!((s.mean_generated_kw - (275.0205501 + 300.0 + 116.0242946) / 3.0).abs() < 1e-6);
    assert!((s.mean_hold_pump_kw - 1.8226 / 3.0).abs() < 1e-12);
    assert!((s.mean_change_pump_kw - 3.6452 / 3.0).abs() < 1e-12);
    assert!((s.mean_net_power_kw - 228.5256816).abs() < 1e-6);
    assert_eq!(s.slew_overrides, 0);
}

#[test]
fn out_of_envelope_step_generates_nothing_and_allows_every_depth() {
    let c = Constants::default();
    // At 0.5 m/s no depth of the band can be held (B < 0): step 1 is out of the envelope.
    let g = grid(&c, &[vec![1.6, 1.5, 1.4], vec![0.5, 0.5, 0.5], vec![1.6, 1.5, 1.4]], 1.0);
    let cells = Cells::new(&g, &c, &c.base_design());
    assert_eq!(cells.in_envelope, vec![true, false, true]);
    assert_eq!(cells.out_of_envelope_steps(), 1);
    assert!((0..3).all(|j| cells.allowed[cells.at(1, j)] && cells.p_oct_kw[cells.at(1, j)] == 0.0));
    assert!((dp_value(&cells) - brute_force(&c, &c.base_design(), &g)).abs() < TOLERANCE_KW);
}

#[test]
fn binding_slew_limit_at_15_minutes() {
    let c = Constants::default();
    // Limit per 15 min: 7.45e-4 * 900 = 0.6705. From 0.5 m/s at 150 m (B = -0.18 + ...) the jump
    // to 2.4 m/s at 50 m needs dB = 0.65 * 1.9 + 0.26 = 1.495: forbidden while another move exists.
    let speeds =
        vec![vec![1.3, 1.1, 0.9], vec![2.4, 1.9, 1.3], vec![1.0, 2.2, 1.2], vec![2.3, 1.2, 1.0]];
    let g = grid(&c, &speeds, 0.25);
    let cells = Cells::new(&g, &c, &c.base_design());
    assert!(cells.slew_may_bind.iter().any(|&b| b), "this instance must exercise the slew limit");
    let path = DpPlanner::default().solve(&cells);
    let s = evaluate(&cells, &path);
    assert_eq!(s.slew_overrides, 0);
    assert!((s.mean_net_power_kw - brute_force(&c, &c.base_design(), &g)).abs() < TOLERANCE_KW);
}

#[test]
fn slew_override_when_no_move_is_within_the_limit() {
    let c = Constants::default();
    // Step 0 allows only 1.0 m/s at 50 m (B = 0.0777); step 1 only cells with B near 1: every
    // move changes B by more than 0.6705, so the limit is ignored for step 1 (docs/model.md §6).
    let g = grid(&c, &[vec![1.0, 0.3], vec![2.4, 2.6]], 0.25);
    let cells = Cells::new(&g, &c, &c.base_design());
    let path = DpPlanner::default().solve(&cells);
    let s = evaluate(&cells, &path);
    assert_eq!(s.slew_overrides, 1);
    assert!((s.mean_net_power_kw - brute_force(&c, &c.base_design(), &g)).abs() < TOLERANCE_KW);
    let mpc = MpcPlanner::new(2).solve(&cells);
    assert_eq!(evaluate(&cells, &mpc).slew_overrides, 1);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn dp_equals_brute_force((design, g) in instance(6, 4)) {
        let c = Constants::default();
        let cells = Cells::new(&g, &c, &design);
        let dp = dp_value(&cells);
        let brute = brute_force(&c, &design, &g);
        prop_assert!((dp - brute).abs() < TOLERANCE_KW, "dp {dp} brute {brute}");
    }

    /// MPC is a feasible path of the DP's problem whenever it made no slew override, so it
    /// cannot beat the DP; with T = K its first window is the DP itself and it matches it.
    #[test]
    fn mpc_versus_dp((design, g) in instance(7, 4), horizon in 1usize..4) {
        let c = Constants::default();
        let cells = Cells::new(&g, &c, &design);
        let dp = dp_value(&cells);
        let mpc = evaluate(&cells, &MpcPlanner::new(horizon).solve(&cells));
        if mpc.slew_overrides == 0 {
            prop_assert!(mpc.mean_net_power_kw <= dp + TOLERANCE_KW, "mpc {} dp {dp}", mpc.mean_net_power_kw);
        }
        let full = evaluate(&cells, &MpcPlanner::new(cells.steps).solve(&cells));
        prop_assert!(full.mean_net_power_kw >= dp - TOLERANCE_KW);
        if full.slew_overrides == 0 {
            prop_assert!((full.mean_net_power_kw - dp).abs() < TOLERANCE_KW, "T=K {} dp {dp}", full.mean_net_power_kw);
        }
    }

    #[test]
    fn dp_beats_holding_any_feasible_depth((design, g) in instance(8, 5)) {
        let c = Constants::default();
        let cells = Cells::new(&g, &c, &design);
        let dp = dp_value(&cells);
        for j in 0..cells.depth_count() {
            let hold = vec![j; cells.steps];
            let allowed = (0..cells.steps).all(|k| cells.allowed[cells.at(k, j)]);
            if allowed && (1..cells.steps).all(|k| cells.within_slew(k, j, j)) {
                let value = evaluate(&cells, &hold).mean_net_power_kw;
                prop_assert!(value <= dp + TOLERANCE_KW, "holding depth {j}: {value} > dp {dp}");
            }
        }
    }
}

#[test]
fn mpc_with_horizon_beyond_the_data_equals_dp_on_hourly_data() {
    let c = Constants::default();
    let speeds: Vec<Vec<f64>> = (0..40)
        .map(|k| (0..9).map(|j| 1.0 + 0.8 * ((k * 7 + j * 3) % 11) as f64 / 11.0).collect())
        .collect();
    let g = grid(&c, &speeds, 1.0);
    let cells = Cells::new(&g, &c, &c.base_design());
    let dp = dp_value(&cells);
    for horizon in [40, 100] {
        let mpc = evaluate(&cells, &MpcPlanner::new(horizon).solve(&cells)).mean_net_power_kw;
        assert!((mpc - dp).abs() < 1e-9, "T = {horizon}: {mpc} vs {dp}");
    }
    let short = evaluate(&cells, &MpcPlanner::new(2).solve(&cells)).mean_net_power_kw;
    assert!(short <= dp + 1e-9);
}

#[test]
fn the_common_trait_gives_the_exact_planners_paths() {
    let c = Constants::default();
    let speeds: Vec<Vec<f64>> =
        (0..12).map(|k| (0..5).map(|j| 0.9 + 0.1 * ((k + 2 * j) % 7) as f64).collect()).collect();
    let g = grid(&c, &speeds, 1.0);
    let cells = Cells::new(&g, &c, &c.base_design());
    let inherent = [DpPlanner::default().solve(&cells), MpcPlanner::new(3).solve(&cells)];
    for (kind, path) in
        [PlannerKind::Dp, PlannerKind::Mpc { horizon_steps: 3 }].into_iter().zip(inherent)
    {
        let mut planner: Box<dyn Planner + Send> = kind.planner();
        assert_eq!(planner.plan(&cells).unwrap(), path, "{}", kind.name());
    }
}

/// `octcd ARGS`: the exit code, stdout and stderr.
fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let out = common::binary::octcd(args);
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (out.status.code(), text(&out.stdout), text(&out.stderr))
}

/// A current meter's record: one depth, 35 m, hourly; 2.5 m/s needs a fill fraction above 1,
/// so that step is out of the envelope.
const METER_DEPTH_M: f64 = 35.0;
const METER_SPEEDS_M_S: [f64; 5] = [1.5, 1.7, 2.5, 1.6, 1.9];

fn meter_csv(dir: &std::path::Path) -> std::path::PathBuf {
    let mut s = String::from("time,depth_m,speed_m_s\n");
    for (k, v) in METER_SPEEDS_M_S.iter().enumerate() {
        s += &format!("{k},{METER_DEPTH_M},{v}\n");
    }
    common::binary::write(dir, "meter.csv", s.as_bytes())
}

/// A single-depth record ("needs at least 2 depth bins") could not be planned at all: `plan
/// --planner hold` evaluates it at its depth, by the model's formulas written out here
/// (docs/model.md §5–§7, "The fixed-depth evaluation").
#[test]
fn a_single_depth_record_is_planned_at_its_depth_by_hold() {
    let dir = tempfile::tempdir().unwrap();
    let meter = meter_csv(dir.path());
    let (code, out, err) =
        run(&["plan", "--currents", meter.to_str().unwrap(), "--planner", "hold", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    let c = Constants::default();
    let (d, pg) = (c.base_rotor_diameter_m, c.base_generator_rating_kw);
    let z = METER_DEPTH_M;
    let mut total_kw = 0.0;
    let mut out_of_envelope = 0;
    for (k, &v) in METER_SPEEDS_M_S.iter().enumerate() {
        let fill = c.nominal_fill_fraction
            + c.fill_per_speed_s_per_m * (v - c.nominal_speed_m_s)
            + c.fill_per_depth_per_m * (z - c.nominal_depth_m);
        let reach_top_m = c.seabed_depth_m - c.base_cable_length_m;
        let inside =
            (c.min_fill_fraction..=c.max_fill_fraction).contains(&fill) && z >= reach_top_m;
        let rotor_kw = 0.5
            * c.water_density_kg_m3
            * std::f64::consts::PI
            * (d / 2.0).powi(2)
            * c.power_coefficient
            * v.powi(3)
            / 1000.0;
        match inside {
            true => total_kw += rotor_kw.min(pg),
            false => out_of_envelope += 1,
        }
        if k > 0 {
            let rise = (v - METER_SPEEDS_M_S[k - 1]).max(0.0);
            total_kw -= c.pump_energy_full_change_kwh * c.fill_per_speed_s_per_m * rise / 1.0;
        }
    }
    let expected_kw = total_kw / METER_SPEEDS_M_S.len() as f64;
    assert_eq!(out_of_envelope, 1, "the fixture has one step out of the envelope");
    let got_kw = report["mean_net_power_kw"].as_f64().unwrap();
    assert!((got_kw - expected_kw).abs() <= 1e-9 * expected_kw, "{got_kw} vs {expected_kw}");
    assert_eq!(report["planner"], "hold");
    assert_eq!(report["hold_depth_m"], z);
    assert_eq!(report["depths"], 1);
    assert_eq!(report["out_of_envelope_steps"], out_of_envelope);
    assert_eq!(report["mean_change_pump_kw"], 0.0);
    let path = report["path"].as_array().unwrap();
    assert_eq!(path.len(), METER_SPEEDS_M_S.len());
    assert!(path.iter().all(|p| p["depth_m"] == z), "{path:?}");
    assert!(report["annual_energy_mwh"].as_f64().unwrap() > 0.0);
    // The human summary names the depth held.
    let (code, out, err) =
        run(&["plan", "--currents", meter.to_str().unwrap(), "--planner", "hold"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("planner    held at 35 m, without depth control"), "{out}");
}

/// Every other planner, and the outer-loop commands without `--planner hold`, refuse a
/// single-depth record with the hint that `--planner hold` holds it; none of the planners that
/// move sees a one-depth grid.
#[test]
fn the_other_planners_refuse_a_single_depth_record_naming_hold() {
    let dir = tempfile::tempdir().unwrap();
    let meter = meter_csv(dir.path());
    let meter = meter.to_str().unwrap();
    let runs: [&[&str]; 7] = [
        &["plan", "--currents", meter, "--planner", "dp"],
        &["plan", "--currents", meter, "--planner", "mpc"],
        &["plan", "--currents", meter, "--planner", "relaxed"],
        &["plan", "--currents", meter, "--planner", "soft"],
        &["optimize", "--currents", meter, "--method", "ga", "--generations", "1"],
        &["certify", "--currents", meter, "--max-boxes", "2"],
        &["sensitivity", "--currents", meter, "--points", "3"],
    ];
    for args in runs {
        let (code, _, err) = run(args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(
            err.contains("meter.csv") && err.contains("single-depth record"),
            "{args:?}: {err}"
        );
        assert!(err.contains(octcd::field::HOLD_HINT), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    // A scenario naming hold is taken by the commands that search (issue 30): sensitivity of
    // the embedded record held at 80 m.
    let scenario = common::binary::write(
        dir.path(),
        "hold.toml",
        b"[planner]\nkind = \"hold\"\nhold_depth_m = 80.0\n",
    );
    let (code, out, err) =
        run(&["sensitivity", "--scenario", scenario.to_str().unwrap(), "--points", "3", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        (report["planner"].as_str(), report["hold_depth_m"].as_f64()),
        (Some("hold"), Some(80.0))
    );
    assert_eq!(report["depths"], 1);
}

/// On a record of many depths `hold` needs the depth: without `--hold-depth` it is refused
/// naming the bins; with it the value is `plan::hold_depth` on the field at that depth. The
/// flag with another planner, `--band` with hold, and a depth outside the data are refused.
#[test]
fn hold_on_a_multi_depth_record_needs_hold_depth_and_takes_only_its_flags() {
    let (code, _, err) = run(&["plan", "--planner", "hold"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("has 79 depth bins, from 10 to 400 m") && err.contains("--hold-depth"),
        "{err}"
    );
    let (code, out, err) = run(&["plan", "--planner", "hold", "--hold-depth", "80", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    let c = Constants::default();
    let field = octcd::field::CurrentField::embedded_default();
    let held = SpeedGrid::held(&field, 80.0).unwrap();
    let cells = Cells::new(&held, &c, &c.base_design());
    let expected = octcd::plan::hold_depth(&cells, 0).mean_net_power_kw;
    assert_eq!(report["mean_net_power_kw"].as_f64().unwrap(), expected);
    // The grid's depth 80 m lies between two bins: its speeds are interpolated between them.
    let below = field.bin_depths_m.iter().position(|&b| b > 80.0).unwrap();
    let (z0, z1) = (field.bin_depths_m[below - 1], field.bin_depths_m[below]);
    let w = (z1 - 80.0) / (z1 - z0);
    let v = field.speeds_at(0);
    assert!((held.speed_m_s[0] - (w * v[below - 1] + (1.0 - w) * v[below])).abs() < 1e-12);
    for (args, needle) in [
        (&["plan", "--hold-depth", "80"][..], "--hold-depth: only --planner hold holds a depth"),
        (&["plan", "--planner", "hold", "--band", "50:150"][..], "--band: is the band"),
        (
            &["plan", "--planner", "hold", "--hold-depth", "-3"][..],
            "--hold-depth: -3 is not a depth",
        ),
        (
            &["plan", "--planner", "hold", "--seabed", "1000", "--hold-depth", "500"][..],
            "the depth 500 m to hold is outside the data, whose bins span 10–400 m",
        ),
    ] {
        let (code, _, err) = run(args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// A sweep given a scenario naming `hold` (or any planner but dp and mpc) started its journal
/// and refused it at every site: it is refused before the region is opened.
#[test]
fn a_sweep_refuses_a_scenario_planner_that_is_not_exact_before_any_site() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = common::binary::write(
        dir.path(),
        "hold.toml",
        b"[planner]\nkind = \"hold\"\nhold_depth_m = 80.0\n",
    );
    let out = dir.path().join("swept");
    let (code, stdout, err) = run(&[
        "sweep",
        "--currents",
        "no-such-region.nc",
        "--scenario",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("planner.kind = hold: not a planner of a band"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(stdout.is_empty() && !out.exists(), "{stdout}");
    assert!(std::fs::read_dir(dir.path()).unwrap().count() == 1, "nothing written beside");
}

/// A current meter at 10 m in 26 m of water could not be held at all: `--seabed 26` broke the
/// default band 50–150 m, which hold does not use, and `--band` is refused with hold. Under
/// hold the band is the water column, so `--seabed` alone sets the site; `octcd site` refuses
/// a single-depth record as the planners do, never with NaN levels.
#[test]
fn a_shallow_current_meter_is_held_with_only_its_seabed_given() {
    let dir = tempfile::tempdir().unwrap();
    let csv = b"time,depth_m,speed_m_s\n0,10,1.5\n1,10,1.7\n2,10,1.6\n";
    let meter = common::binary::write(dir.path(), "shallow.csv", csv);
    let meter = meter.to_str().unwrap();
    let (code, out, err) = run(&[
        "plan",
        "--currents",
        meter,
        "--planner",
        "hold",
        "--seabed",
        "26",
        "--design",
        "5,100,5",
        "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        (report["hold_depth_m"].as_f64(), report["seabed_depth_m"].as_f64()),
        (Some(10.0), Some(26.0))
    );
    // The base rotor (20 m) does not fit 10 m in 26 m of water: refused with the numbers.
    let (code, _, err) = run(&["plan", "--currents", meter, "--planner", "hold", "--seabed", "26"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("a 20 m rotor does not fit the depth 10 m it holds over a seabed at 26 m"),
        "{err}"
    );
    // `octcd site` sizes it (issue 30): at 10 m in 26 m of water the rotor's reach d/2 + 0.1 d
    // may be 10 m, a rotor of 16.66 m at most (to the cm), the box's largest; without --seabed the
    // deepest level, 10 m, leaves no water below and is refused, never with NaN levels.
    let out = dir.path().join("s.toml");
    let (code, _, err) = run(&["site", "--currents", meter, "--out", out.to_str().unwrap()]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("the data's one level, at 10 m, over a seabed at 10 m"), "{err}");
    assert!(!err.contains("NaN") && !out.exists(), "{err}");
    let (code, _, err) =
        run(&["site", "--currents", meter, "--seabed", "26", "--out", out.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    let scenario = std::fs::read_to_string(&out).unwrap();
    let table: toml::Table = scenario.parse().unwrap();
    assert_eq!(table["planner"]["kind"].as_str(), Some("hold"), "{scenario}");
    assert_eq!(table["planner"]["hold_depth_m"].as_float(), Some(10.0), "{scenario}");
    assert_eq!(table["site"]["seabed"].as_float(), Some(26.0), "{scenario}");
    assert!(table["site"].get("band").is_none(), "hold has no band: {scenario}");
    assert_eq!(table["bounds"]["rotor_diameter_m"][1].as_float(), Some(16.66), "{scenario}");
}

/// A scenario naming `hold` over 26 m of water was refused at its own seabed ("must be at least
/// max_depth_m"), against a band hold does not use, unless it gave a band too: under hold the
/// band is the water column, and a band written beside hold, which would be ignored, is refused
/// at its line (issue 30).
#[test]
fn a_hold_scenario_takes_its_seabed_alone_and_refuses_a_band() {
    let dir = tempfile::tempdir().unwrap();
    let csv = b"time,depth_m,speed_m_s\n0,10,1.5\n1,10,1.7\n2,10,1.6\n";
    let meter = common::binary::write(dir.path(), "shallow.csv", csv);
    let held = common::binary::write(
        dir.path(),
        "held.toml",
        b"[planner]\nkind = \"hold\"\n\n[site]\nseabed = 26.0\n\n[design]\nrotor_diameter_m = 5.0\n",
    );
    let (code, out, err) = run(&[
        "plan",
        "--currents",
        meter.to_str().unwrap(),
        "--scenario",
        held.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        (report["hold_depth_m"].as_f64(), report["seabed_depth_m"].as_f64()),
        (Some(10.0), Some(26.0))
    );
    for (text, key) in [
        ("[planner]\nkind = \"hold\"\n\n[site]\nband = [5.0, 20.0]\n", "site.band"),
        (
            "[planner]\nkind = \"hold\"\n\n[constants]\nmax_depth_m = 20.0\n",
            "constants.max_depth_m",
        ),
    ] {
        let banded = common::binary::write(dir.path(), "banded.toml", text.as_bytes());
        let (code, _, err) = run(&["plan", "--scenario", banded.to_str().unwrap()]);
        assert_eq!(code, Some(2), "{err}");
        assert!(err.contains("banded.toml, line "), "{err}");
        assert!(err.contains(&format!("{key} sets the band the planners move in")), "{err}");
    }
}
