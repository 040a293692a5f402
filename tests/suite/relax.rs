//! The convex relaxation (docs/model.md §7.1) against the exact DP, its closed form
//! on a tiny instance, its smoothing limit, and its envelope-theorem gradient against central
//! differences.

use octcd::cells::{Cells, SpeedGrid};
use octcd::field::CurrentField;
use octcd::model::{Constants, Design, DesignVar, DesignVector};
use octcd::plan::{Planner, evaluate};
use octcd::relax::{
    DirectSolveMethod, MAX_CELLS, RelaxError, RelaxMode, RelaxSettings, RelaxSolution, RelaxStatus,
    Relaxation, RelaxedPlanner, SolverStatus,
};
use proptest::prelude::*;

use crate::common;
use common::{dp_value, grid, instance};

/// Clarabel stops when the duality gap is below tol_gap_abs + tol_gap_rel |objective| (both
/// 1e-8 by default) and the residuals below tol_feas = 1e-8 relative to the data's norms. The
/// reported bound is the larger of the primal and dual values, so what remains is the
/// feasibility error of the dual point times the data scale: with g up to ~850 kW, 1e-8 relative
/// is ~1e-5 kW; 1e-4 kW leaves a factor 10.
const BOUND_TOLERANCE_KW: f64 = 1e-4;

/// The first `steps` steps of the embedded default data on `depths` depths: a realistic
/// instance small enough for debug-mode Clarabel.
fn default_window(steps: usize, depths: usize) -> SpeedGrid {
    let c = Constants::default();
    let mut g = SpeedGrid::new(&CurrentField::embedded_default(), &c, depths).unwrap();
    g.speed_m_s.truncate(steps * depths);
    g
}

fn tight() -> RelaxSettings {
    RelaxSettings { gap_tolerance: 1e-10, feasibility_tolerance: 1e-10, ..RelaxSettings::default() }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// docs/model.md §7: every DP path is a feasible 0/1 point of the LP with the same value.
    #[test]
    fn bound_is_at_least_the_exact_dp((design, g) in instance(7, 5)) {
        let c = Constants::default();
        let cells = Cells::new(&g, &c, &design);
        let dp = dp_value(&cells);
        let mut relaxation = Relaxation::new(&g, &c, &RelaxSettings::default()).unwrap();
        let bound = relaxation.bound(&design).unwrap();
        prop_assert!(bound.value_kw >= dp - BOUND_TOLERANCE_KW, "bound {} < dp {dp}", bound.value_kw);
        // The rounded path is a path: it keeps to the envelope and cannot beat the DP unless it
        // used a slew override the DP could not.
        let path = bound.rounded_path(&cells);
        prop_assert!(path.iter().enumerate().all(|(k, &j)| cells.allowed[cells.at(k, j)]));
        let rounded = evaluate(&cells, &path);
        if rounded.slew_overrides == 0 {
            prop_assert!(rounded.mean_net_power_kw <= dp + 1e-9);
        }
        // The smoothed program's rounding keeps to the envelope too, although its soft masks
        // give weight to cells the envelope rule forbids.
        let smoothed = relaxation.smoothed(&design).unwrap();
        let path = smoothed.rounded_path(&cells);
        prop_assert!(path.iter().enumerate().all(|(k, &j)| cells.allowed[cells.at(k, j)]));
        prop_assert!(smoothed.gradient_kw.unwrap().iter().all(|g| g.is_finite()));
    }
}

/// Two hourly steps, two depths (50 m and 150 m), base rotor and tank, Pg = 70 kW (the bottom
/// of the box) so that every cell used generates exactly the cap, 70 kW, and only pumping
/// matters. Speeds, m/s (fill fraction B = 0.4677 + 0.65 (v - 1.6) - 0.0026 (z - 50)):
///
/// | | 50 m | 150 m |
/// |---|---|---|
/// | k = 0 | 0.5 (B = -0.2473: forbidden) | 1.5 (B = 0.1427) |
/// | k = 1 | 1.1 (B = 0.1427) | 1.7 (B = 0.2727) |
///
/// P_OCT = 67.14369 v³ kW is 226.6, 89.4 and 329.9 kW at 1.5, 1.1 and 1.7 m/s: all capped at 70.
///
/// Exact paths (both start at 150 m, the only allowed cell of step 0):
/// - stay at 150 m: dv = 0.2, P_HD = 14.02 0.65 0.2 = 1.8226 kW, so (140 - 1.8226)/2 = 69.0887;
/// - rise to 50 m: dv = -0.4 (free), P_CD = 14.02 0.0026 100 = 3.6452 kW: 68.1774.
///
/// LP: w_0 = (0, 1) by the mask; let b = w_(1, 50 m). Then vbar_1 = 1.7 - 0.6 b, zbar_1 =
/// 150 - 100 b, so h = 9.113 max(0, 0.2 - 0.6 b) and c = 0.036452 100 b = 3.6452 b. The pump
/// cost 1.8226 - 5.4678 b + 3.6452 b falls until b = 1/3, where the mean speed is back at 1.5
/// m/s, and rises as 3.6452 b after. So b = 1/3, h = 0, c = 3.6452/3, and
/// bound_kw = (140 - 1.215067)/2 = 69.3924667 kW, strictly above the DP: mixing depths lets the
/// mean speed stay constant, which no single path can.
#[test]
fn hand_solved_two_steps_two_depths() {
    let c = Constants::default();
    let g = grid(&c, &[vec![0.5, 1.5], vec![1.1, 1.7]], 1.0);
    let design = c.base_design().with(DesignVar::GeneratorRating, 70.0);
    let cells = Cells::new(&g, &c, &design);
    assert_eq!(cells.allowed, vec![false, true, true, true]);
    assert!(cells.p_oct_kw[1..].iter().all(|&p| p == 70.0));
    assert!((dp_value(&cells) - (140.0 - 14.02 * 0.65 * 0.2) / 2.0).abs() < 1e-9);

    let mut relaxation = Relaxation::new(&g, &c, &tight()).unwrap();
    let bound = relaxation.bound(&design).unwrap();
    let expected_kw: f64 = (140.0 - 14.02 * 0.0026 * 100.0 / 3.0) / 2.0;
    assert!((expected_kw - 69.3924667).abs() < 1e-7);
    assert!(
        (bound.value_kw - expected_kw).abs() < 1e-6,
        "bound {} vs {expected_kw}",
        bound.value_kw
    );
    for (w, expected) in bound.weights.iter().zip([0.0, 1.0, 1.0 / 3.0, 2.0 / 3.0]) {
        assert!((w - expected).abs() < 1e-6, "weights {:?}", bound.weights);
    }
    assert_eq!(bound.status, RelaxStatus::Solved);
    assert!(bound.gradient_kw.is_none());
    // Rounded: the larger weight of step 1 is at 150 m, the DP's path.
    assert_eq!(bound.rounded_path(&cells), vec![1, 1]);
}

/// Gaps smoothed - bound as (mu, tau, lambda) shrink together by 10, 100, 1000. Two facts bracket
/// the gap, so the test does not depend on how the opposing effects cancel:
/// - below: the LP's optimal weights are feasible in the smoothed program (its ramp is 1 on
///   every feasible cell) and lose at most mu/4 per unit weight to the smooth minimum and lambda
///   to the penalty, so gap >= -(mu/4 + lambda);
/// - above: the smoothed value is at most that of the LP with the ramp's looser caps, which
///   shrink monotonically to the hard mask as tau falls, so max(gap, 0) cannot grow.
#[test]
fn smoothed_value_converges_to_the_bound() {
    let c = Constants::default();
    let g = default_window(96, 9);
    // A small tank and a generator below the peak: all three smoothings act.
    let design = common::paper(&c, [22.0, 495.0, 18.824]);
    let defaults = RelaxSettings::default();
    let bound = Relaxation::new(&g, &c, &tight()).unwrap().bound(&design).unwrap().value_kw;
    let mut gaps = Vec::new();
    for scale in [1.0, 0.1, 0.01, 0.001] {
        let settings = RelaxSettings {
            generator_smoothing_kw: defaults.generator_smoothing_kw * scale,
            fill_smoothing: defaults.fill_smoothing * scale,
            weight_penalty_kw: defaults.weight_penalty_kw * scale,
            ..tight()
        };
        let smoothed = Relaxation::new(&g, &c, &settings).unwrap().smoothed(&design).unwrap();
        let gap = smoothed.value_kw - bound;
        let floor = settings.generator_smoothing_kw / 4.0 + settings.weight_penalty_kw;
        assert!(gap >= -floor - 1e-6, "scale {scale}: gap {gap} below -{floor}");
        gaps.push(gap);
    }
    eprintln!("smoothed - bound at scales 1, 0.1, 0.01, 0.001: {gaps:?} kW (bound {bound} kW)");
    for pair in gaps.windows(2) {
        assert!(pair[1].max(0.0) <= pair[0].max(0.0) + 1e-6, "the positive part grew: {gaps:?}");
    }
    assert!(gaps[0].abs() > 0.05, "the defaults must smooth visibly here: {gaps:?}");
    assert!(gaps[3].abs() < 1e-3 && gaps[3].abs() < gaps[0].abs() / 100.0, "{gaps:?}");
}

/// The envelope-theorem gradient against central differences of smoothed_kw, per component, at
/// designs where each component acts (the cap binds on some cells, the small tanks make the
/// upper fill bound bind).
///
/// Tolerance: with Clarabel at 1e-10 (gap and feasibility), smoothed_kw (~250 kW) is accurate to
/// about eps = 1e-10 x 250 = 2.5e-8 kW, so a central difference with step h = 1e-5 x the
/// component carries a noise of about eps/h: 1.1e-4 kW/m for d (h = 2.2e-4 m), 5e-6 for Pg,
/// 1.3e-4 kW/m³ for nu (h = 1.9e-4 m³); the truncation error is O(h²) and smaller. Hence
/// |analytic - fd| <= 5e-4 + 1e-4 |analytic|: five times the noise, and far below what a missing
/// term of the gradient changes (checked by removing the fill-row duals and the cap-row duals
/// from the nu component, and the smooth-min factor from d: each breaks this test).
#[test]
fn gradient_matches_central_differences() {
    let c = Constants::default();
    let g = default_window(96, 9);
    let mut relaxation = Relaxation::new(&g, &c, &tight()).unwrap();
    let designs = common::gradient_designs(
        &c,
        &[[22.0, 495.0, 18.824], [21.0, 400.0, 16.0], [18.0, 300.0, 14.0], [22.0, 600.0, 12.0]],
        &[0.95, 0.45],
    );
    let mut acted = [false; DesignVar::COUNT];
    for design in designs {
        let d = design;
        let solution = relaxation.smoothed(&design).unwrap();
        let analytic = solution.gradient_kw.unwrap();
        let ratio_analytic = solution.power_to_weight_gradient(&c, &design).unwrap();
        for var in DesignVar::ALL {
            let i = var.index();
            let h = 1e-5 * d[var];
            let (up, down) = (d.with(var, d[var] + h), d.with(var, d[var] - h));
            let v_up = relaxation.smoothed(&up).unwrap().value_kw;
            let v_down = relaxation.smoothed(&down).unwrap().value_kw;
            let fd = (v_up - v_down) / (2.0 * h);
            let tolerance = 5.0 * 2.5e-8 / h + 1e-4 * analytic[i].abs();
            assert!(
                (analytic[i] - fd).abs() <= tolerance,
                "design {d:?}, component {i}: analytic {} vs central difference {fd}",
                analytic[i]
            );
            acted[i] |= analytic[i].abs() > 100.0 * tolerance;
            let ratio = |v: f64, x: &Design| v / c.mass(x).total_kg;
            let fd_ratio = (ratio(v_up, &up) - ratio(v_down, &down)) / (2.0 * h);
            let scale = solution.value_kw / c.mass(&design).total_kg / d[var];
            assert!(
                (ratio_analytic[i] - fd_ratio).abs() <= 1e-5 * scale + tolerance / 4e5,
                "design {d:?}, component {i}: P/m_t gradient {} vs {fd_ratio}",
                ratio_analytic[i]
            );
        }
    }
    assert_eq!(acted, [true; DesignVar::COUNT], "every component must be exercised by some design");
}

#[test]
fn power_to_weight_gradient_is_the_quotient_rule() {
    let c = Constants::default();
    let design = c.base_design();
    // With zero power gradient, the ratio falls as -P m_t' / m_t².
    let g = c.power_to_weight_gradient(200.0, &DesignVector::zeros(), &design);
    let m = c.mass(&design).total_kg;
    let dm = c.mass_gradient(&design);
    for i in 0..DesignVar::COUNT {
        assert!((g[i] + 200.0 * dm[i] / (m * m)).abs() < 1e-18);
    }
    assert!((dm[2] - c.tank_mass_per_volume_kg_m3).abs() < 1e-12);
}

/// Clarabel's MaxIterations after one iteration is an error naming the status, never a number.
#[test]
fn an_unfinished_solve_is_an_error_naming_the_status() {
    let c = Constants::default();
    let g = default_window(48, 9);
    let settings = RelaxSettings { max_iterations: 1, ..RelaxSettings::default() };
    let mut relaxation = Relaxation::new(&g, &c, &settings).unwrap();
    for mode in [RelaxMode::Bound, RelaxMode::Smoothed] {
        let error = relaxation.solve(&c.base_design(), mode).unwrap_err();
        assert_eq!(
            error,
            RelaxError::NotSolved { status: SolverStatus::MaxIterations, iterations: 1 }
        );
        assert!(error.to_string().contains("MaxIterations"), "{error}");
    }
    let bad = RelaxSettings { weight_penalty_kw: -1.0, ..RelaxSettings::default() };
    let error = Relaxation::new(&g, &c, &bad).unwrap_err();
    assert!(error.to_string().contains("weight_penalty_kw"), "{error}");
}

/// Updating the kept solver's data gives what a fresh solver gives, design after design.
#[test]
fn reused_solver_matches_a_fresh_one() {
    let c = Constants::default();
    let g = default_window(72, 9);
    let mut reused = Relaxation::new(&g, &c, &RelaxSettings::default()).unwrap();
    let fresh_settings = RelaxSettings { reuse_solver: false, ..RelaxSettings::default() };
    for d in
        [[20.0, 700.0, 31.215], [22.0, 495.0, 18.824], [12.0, 300.0, 8.0], [20.0, 700.0, 31.215]]
    {
        let design = common::paper(&c, d);
        for mode in [RelaxMode::Bound, RelaxMode::Smoothed] {
            let a = reused.solve(&design, mode).unwrap();
            let b = Relaxation::new(&g, &c, &fresh_settings).unwrap().solve(&design, mode).unwrap();
            assert!(
                (a.value_kw - b.value_kw).abs() < 1e-5 * b.value_kw.abs().max(1.0),
                "{d:?} {mode:?}"
            );
            if let (Some(ga), Some(gb)) = (a.gradient_kw, b.gradient_kw) {
                for i in 0..DesignVar::COUNT {
                    assert!(
                        (ga[i] - gb[i]).abs() < 1e-4 * gb[i].abs().max(1.0),
                        "{d:?}: {ga:?} vs {gb:?}"
                    );
                }
            }
        }
    }
}

/// Every LDL solver octcd is built with (qdldl; faer with `--features faer`) is the one that
/// factors when named, and gives the same answers as qdldl.
#[test]
fn every_direct_solve_method_gives_the_same_answers() {
    let c = Constants::default();
    let g = default_window(72, 9);
    let methods = [
        DirectSolveMethod::Qdldl,
        #[cfg(feature = "faer")]
        DirectSolveMethod::Faer,
    ];
    let designs = [[20.0, 700.0, 31.215], [22.0, 495.0, 18.824], [12.0, 300.0, 8.0]];
    let mut reference = Vec::new();
    for method in methods {
        let settings = RelaxSettings { direct_solve_method: method, ..RelaxSettings::default() };
        let mut relaxation = Relaxation::new(&g, &c, &settings).unwrap();
        let solves =
            designs.into_iter().flat_map(|d| [(d, RelaxMode::Bound), (d, RelaxMode::Smoothed)]);
        for (i, (d, mode)) in solves.enumerate() {
            let s = relaxation.solve(&common::paper(&c, d), mode).unwrap();
            assert_eq!(s.linear_solver, method.clarabel_name(), "{method:?}");
            assert!(s.factor_nonzeros > 0);
            let Some(r) = reference.get(i) else {
                reference.push(s);
                continue;
            };
            let r: &RelaxSolution = r;
            let close = |a: f64, b: f64, tol: f64| (a - b).abs() < tol * b.abs().max(1.0);
            assert!(close(s.value_kw, r.value_kw, 1e-6), "{method:?} {d:?} {mode:?}");
            if let (Some(a), Some(b)) = (s.gradient_kw, r.gradient_kw) {
                assert!(
                    (0..DesignVar::COUNT).all(|k| close(a[k], b[k], 1e-4)),
                    "{method:?} {d:?}: {a:?} vs {b:?}"
                );
            }
        }
    }
}

/// The relaxed planner through the crate's one inner-loop interface.
#[test]
fn relaxed_planner_fits_the_planner_trait() {
    let c = Constants::default();
    let g = default_window(48, 9);
    let design = common::paper(&c, [22.0, 495.0, 18.824]);
    let cells = Cells::new(&g, &c, &design);
    let dp = dp_value(&cells);
    for mode in [RelaxMode::Bound, RelaxMode::Smoothed] {
        let mut planner: Box<dyn Planner> =
            Box::new(RelaxedPlanner::new(c.clone(), design, RelaxSettings::default(), mode));
        let path = planner.plan(&cells).unwrap();
        let value = evaluate(&cells, &path).mean_net_power_kw;
        assert!(value <= dp + 1e-9 && value > 0.95 * dp, "{mode:?}: rounded {value} vs dp {dp}");
    }
    // Cells of another design are refused, and the trait's plan falls back to the DP path with
    // the error kept.
    let mut planner =
        RelaxedPlanner::new(c.clone(), c.base_design(), RelaxSettings::default(), RelaxMode::Bound);
    assert_eq!(planner.try_plan(&cells).unwrap_err(), RelaxError::CellsMismatch);
    assert!(planner.plan(&cells).is_err(), "a failed relaxation is an error, not a silent DP path");
    assert_eq!(planner.last(), Some(&Err(RelaxError::CellsMismatch)));
    planner.set_design(design);
    let (path, solution) = planner.try_plan(&cells).unwrap();
    assert_eq!(path, solution.rounded_path(&cells));
    assert!(solution.value_kw >= dp - BOUND_TOLERANCE_KW);
}

/// `plan --planner relaxed` in one call: the same numbers as solving the two programs and the
/// exact DP separately (what the CLI did by hand), and the smoothed optimum's rounded path.
#[test]
fn relaxed_planner_summary_is_what_plan_relaxed_reports() {
    let c = Constants::default();
    let g = default_window(48, 9);
    let design = common::paper(&c, [22.0, 495.0, 18.824]);
    let cells = Cells::new(&g, &c, &design);
    let mut separate = Relaxation::new(&g, &c, &RelaxSettings::default()).unwrap();
    let bound = separate.bound(&design).unwrap();
    let smoothed = separate.smoothed(&design).unwrap();

    let mut planner =
        RelaxedPlanner::new(c.clone(), design, RelaxSettings::default(), RelaxMode::Smoothed);
    let (path, summary) = planner.plan_with_summary(&cells).unwrap();
    assert_eq!(path, smoothed.rounded_path(&cells));
    assert_eq!(path, planner.plan(&cells).unwrap(), "the same path as the Planner trait gives");
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
    assert!(close(summary.bound_kw, bound.value_kw), "{summary:?}");
    assert!(close(summary.smoothed_kw, smoothed.value_kw), "{summary:?}");
    let gradient = smoothed.gradient_kw.unwrap();
    assert!(
        (0..DesignVar::COUNT).all(|i| close(summary.gradient_kw[i], gradient[i])),
        "{summary:?}"
    );
    assert_eq!(summary.exact_dp_kw, dp_value(&cells));
    assert!(summary.bound_kw >= summary.exact_dp_kw - BOUND_TOLERANCE_KW);
    assert!(summary.smoothed_kw < summary.bound_kw, "smoothing and lambda lower the value here");
    assert_eq!(summary.bound_solve.iterations, bound.iterations);
    assert_eq!(summary.smoothed_solve.iterations, smoothed.iterations);
    assert_eq!(summary.iterations(), bound.iterations + smoothed.iterations);
    assert_eq!(summary.status(), RelaxStatus::Solved);
    let solve_s = summary.bound_solve.solve_s + summary.smoothed_solve.solve_s;
    assert!(summary.solve_s() == solve_s && solve_s > 0.0);
    assert!(summary.smoothed_solve.wall_s >= summary.smoothed_solve.solve_s);

    // A bound planner rounds the LP instead, with the same summary numbers.
    let mut planner =
        RelaxedPlanner::new(c.clone(), design, RelaxSettings::default(), RelaxMode::Bound);
    let (path, other) = planner.plan_with_summary(&cells).unwrap();
    assert_eq!(path, bound.rounded_path(&cells));
    assert!(
        close(other.bound_kw, summary.bound_kw) && close(other.smoothed_kw, summary.smoothed_kw)
    );

    // Failures are errors, kept for `last`.
    let mut planner = RelaxedPlanner::new(
        c.clone(),
        c.base_design(),
        RelaxSettings::default(),
        RelaxMode::Smoothed,
    );
    assert_eq!(planner.plan_with_summary(&cells).unwrap_err(), RelaxError::CellsMismatch);
    assert_eq!(planner.last(), Some(&Err(RelaxError::CellsMismatch)));
    let settings = RelaxSettings { max_iterations: 1, ..RelaxSettings::default() };
    let mut planner = RelaxedPlanner::new(c.clone(), design, settings, RelaxMode::Smoothed);
    assert!(matches!(
        planner.plan_with_summary(&cells).unwrap_err(),
        RelaxError::NotSolved { status: SolverStatus::MaxIterations, .. }
    ));
}

/// The gaps between the LP bound and the exact DP on the embedded default data (720 hourly steps,
/// 17 depths) at the baseline and two other designs of the paper; run with `--nocapture` to see
/// them.
#[test]
fn bound_is_at_least_the_dp_on_the_default_data() {
    let c = Constants::default();
    let g = SpeedGrid::new(&CurrentField::embedded_default(), &c, 17).unwrap();
    let mut relaxation = Relaxation::new(&g, &c, &RelaxSettings::default()).unwrap();
    for d in [[20.0, 700.0, 31.215], [22.0, 700.0, 31.215], [22.0, 495.0, 18.824]] {
        let design = common::paper(&c, d);
        let cells = Cells::new(&g, &c, &design);
        let dp = dp_value(&cells);
        let bound = relaxation.bound(&design).unwrap();
        let rounded = evaluate(&cells, &bound.rounded_path(&cells)).mean_net_power_kw;
        eprintln!(
            "design {d:?}: exact DP {dp:.4} kW, bound {:.4} kW (gap {:.4} kW, {:.5} %), rounded LP \
             path {rounded:.4} kW, {} iterations",
            bound.value_kw,
            bound.value_kw - dp,
            100.0 * (bound.value_kw - dp) / dp,
            bound.iterations,
        );
        assert!(bound.value_kw >= dp - BOUND_TOLERANCE_KW);
        assert!(rounded <= dp + 1e-9);
    }
}

/// Issue 9: `plan --planner relaxed` on 192 000 steps grew to 7.4 GB. A grid one step above
/// the limit is refused by `Relaxation::new` (before the structure is built) and by the
/// planner, naming the limit and the grid and pointing to the soft planner.
#[test]
fn a_grid_above_the_size_limit_is_refused() {
    let c = Constants::default();
    let depths_m = default_window(1, 17).depths_m;
    let steps = MAX_CELLS / 17 + 1;
    let g = SpeedGrid { depths_m, dt_h: 1.0, speed_m_s: vec![1.5; steps * 17] };
    assert!(g.steps() * g.depth_count() > MAX_CELLS);
    let expected = RelaxError::TooLarge { steps, depths: 17, cells: steps * 17, limit: MAX_CELLS };
    let error = Relaxation::new(&g, &c, &RelaxSettings::default()).unwrap_err();
    assert_eq!(error, expected);
    let message = error.to_string();
    for part in [MAX_CELLS.to_string(), format!("{steps} x 17 = {}", steps * 17)] {
        assert!(message.contains(&part), "{message} lacks {part}");
    }
    assert!(
        message.contains("--planner soft") && message.contains("--surrogate soft"),
        "{message}"
    );

    let design = c.base_design();
    let cells = Cells::new(&g, &c, &design);
    let mut planner =
        RelaxedPlanner::new(c.clone(), design, RelaxSettings::default(), RelaxMode::Smoothed);
    assert_eq!(planner.plan_with_summary(&cells).unwrap_err(), expected);
    assert!(planner.plan(&cells).is_err());

    // One step fewer fits (the structure alone: no solve).
    let g = SpeedGrid { speed_m_s: vec![1.5; (MAX_CELLS / 17) * 17], ..g };
    assert!(Relaxation::new(&g, &c, &RelaxSettings::default()).is_ok());
}

/// The outer loop may keep one relaxation per thread or behind a mutex.
#[test]
fn relaxation_can_move_between_threads() {
    fn assert_send<T: Send>() {}
    assert_send::<Relaxation>();
    assert_send::<RelaxedPlanner>();
    assert_send::<RelaxError>();
}

/// Peak memory of one relaxed plan at a size given by the environment, for the size limit and
/// the solve-method comparison (docs/relaxation.md, Size limit; the command is there). Ignored:
/// it is a measurement, run one size per process under `/usr/bin/time -v`.
///
/// - `OCTCD_PROBE_STEPS`: hourly steps of the synthetic Florida Current, on 17 depths (720);
/// - `OCTCD_PROBE_METHOD`: `direct_solve_method`, `qdldl` or `faer` (qdldl);
/// - `OCTCD_PROBE_SOLVES`: `plan` for what `plan --planner relaxed` does (both programs on one
///   structure, both solvers kept, and the exact DP), `smoothed` for one smoothed solve (plan).
#[test]
#[ignore = "a measurement: run one size per process under /usr/bin/time -v"]
fn relaxed_plan_memory_probe() {
    let var = |name: &str, default: &str| std::env::var(name).unwrap_or(default.to_string());
    let steps: usize = var("OCTCD_PROBE_STEPS", "720").parse().expect("OCTCD_PROBE_STEPS");
    let method = var("OCTCD_PROBE_METHOD", "qdldl");
    let settings: RelaxSettings = toml::from_str(&format!("direct_solve_method = \"{method}\""))
        .expect("OCTCD_PROBE_METHOD: qdldl, or faer with --features faer");
    let c = Constants::default();
    let days = steps as f64 / 24.0;
    let field = octcd::synth::generate(&octcd::synth::SynthSettings { days, ..Default::default() })
        .unwrap();
    let g = SpeedGrid::new(&field, &c, 17).unwrap();
    assert_eq!(g.steps(), steps);
    let design = c.base_design();
    let cells = Cells::new(&g, &c, &design);
    // Peak resident memory so far (Linux), to split the total between the stages.
    let peak_mb = || {
        let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
        let line = status.lines().find(|l| l.starts_with("VmHWM:")).unwrap_or("VmHWM: 0 kB");
        line.split_whitespace().nth(1).and_then(|kb| kb.parse::<f64>().ok()).unwrap_or(0.0) / 1024.0
    };
    eprintln!("probe: peak {:.1} MB with the grid and cells", peak_mb());
    let structure = Relaxation::new(&g, &c, &settings).unwrap();
    eprintln!("probe: peak {:.1} MB with the relaxation's structure", peak_mb());
    drop(structure);
    let started = std::time::Instant::now();
    match var("OCTCD_PROBE_SOLVES", "plan").as_str() {
        "plan" => {
            let mut planner = RelaxedPlanner::new(c.clone(), design, settings, RelaxMode::Smoothed);
            let (path, summary) = planner.plan_with_summary(&cells).unwrap();
            assert_eq!(path.len(), steps);
            assert!(summary.bound_kw >= summary.exact_dp_kw - BOUND_TOLERANCE_KW);
            eprintln!(
                "probe: {steps} x 17, {method}, plan: bound {:.4} kW, smoothed {:.4} kW, DP {:.4} \
                 kW, {} + {} iterations, solves {:.3} + {:.3} s, wall {:.3} s, {} with {} \
                 nonzeros in L",
                summary.bound_kw,
                summary.smoothed_kw,
                summary.exact_dp_kw,
                summary.bound_solve.iterations,
                summary.smoothed_solve.iterations,
                summary.bound_solve.solve_s,
                summary.smoothed_solve.solve_s,
                started.elapsed().as_secs_f64(),
                planner.last().unwrap().as_ref().unwrap().linear_solver,
                planner.last().unwrap().as_ref().unwrap().factor_nonzeros,
            );
        }
        "smoothed" => {
            let solution = Relaxation::new(&g, &c, &settings).unwrap().smoothed(&design).unwrap();
            assert!(solution.gradient_kw.unwrap().iter().all(|x| x.is_finite()));
            eprintln!(
                "probe: {steps} x 17, {method}, smoothed {:.4} kW, {} iterations, solve {:.3} s, \
                 wall {:.3} s, {} with {} nonzeros in L",
                solution.value_kw,
                solution.iterations,
                solution.solve_s,
                started.elapsed().as_secs_f64(),
                solution.linear_solver,
                solution.factor_nonzeros,
            );
        }
        other => panic!("OCTCD_PROBE_SOLVES: plan or smoothed, not {other}"),
    }
    eprintln!("probe: peak {:.1} MB at the end", peak_mb());
}
