//! The soft DP (docs/model.md §7.2) against a brute-force log-sum-exp over every path, the
//! exponential-cone program it solves (Clarabel), central differences of its gradient, its
//! bounds around the exact DP and its limit as the smoothing vanishes.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use octcd::cells::{Cells, SpeedGrid};
use octcd::field::CurrentField;
use octcd::model::{Constants, Design, DesignVar};
use octcd::plan::{Deadline, Planner};
use octcd::smoothing::{fill_ramp, smooth_min};
use octcd::soft::{SoftDp, SoftPlanner, SoftSettings, SoftSolution, Wanted};
use proptest::prelude::*;

use crate::common;
use common::cell_model::CellModel;
use common::{dp_value, grid, instance};

/// The soft model of one instance on the cell model written out again ([`CellModel`], docs/model.md
/// §5–§6) with the smoothing of §7.2: per-cell g and u, and the permitted moves with the slew
/// override decided on the cells reached so far.
struct SoftModel {
    steps: usize,
    n: usize,
    /// g_kj, kW.
    g: Vec<f64>,
    /// u_kj.
    u: Vec<f64>,
    /// c_kij, kW, `[k][i][j]` (k >= 1).
    cost: Vec<Vec<Vec<f64>>>,
    /// Whether (k-1, i) -> (k, j) is permitted.
    permitted: Vec<Vec<Vec<bool>>>,
    /// Steps whose moves used the slew override.
    overrides: usize,
}

impl SoftModel {
    fn new(c: &Constants, design: &Design, grid: &SpeedGrid, s: &SoftSettings) -> SoftModel {
        let model = CellModel::new(c, design, grid);
        let (n, steps) = (model.n, model.steps);
        let (lo, hi) = model.fill_bounds();
        // The cable's reach, smoothed over the fill ramp's width as a depth (§11).
        let reach_width_m =
            (s.fill_smoothing / c.fill_per_depth_per_m.abs()).min(c.max_depth_m - c.min_depth_m);
        let mut g = vec![0.0; steps * n];
        let mut u = vec![1.0; steps * n];
        for k in (0..steps).filter(|&k| model.in_envelope(k)) {
            for j in 0..n {
                let rotor = model.rotor_kw(k, j);
                g[k * n + j] =
                    smooth_min(rotor, model.generator_rating_kw(), s.generator_smoothing_kw).0;
                let fill = model.fill(k, j);
                let lower = if fill >= lo { 1.0 } else { 0.0 };
                let reach = fill_ramp(model.depth_m(j) - model.reach_m(), reach_width_m).0;
                u[k * n + j] = fill_ramp(hi - fill, s.fill_smoothing).0 * lower * reach;
            }
        }
        let (permitted, overrides) = model.permitted_moves(|k, j| u[k * n + j] > 0.0);
        let cost = (0..steps)
            .map(|k| {
                (0..n)
                    .map(|i| {
                        (0..n)
                            .map(|j| if k == 0 { 0.0 } else { model.move_cost_kw(k, i, j) })
                            .collect()
                    })
                    .collect()
            })
            .collect();
        SoftModel { steps, n, g, u, cost, permitted, overrides }
    }

    /// S by enumerating all n^K paths (docs/model.md §7's definition of soft_kw).
    fn brute_force(&self, gamma: f64) -> f64 {
        let (n, steps) = (self.n, self.steps);
        let mut exponents = Vec::new();
        let mut path = vec![0usize; steps];
        for code in 0..n.pow(steps as u32) {
            let mut x = code;
            for slot in path.iter_mut() {
                *slot = x % n;
                x /= n;
            }
            if self.u[path[0]] <= 0.0
                || (1..steps).any(|k| !self.permitted[k][path[k - 1]][path[k]])
            {
                continue;
            }
            let mut e = 0.0;
            for (k, &j) in path.iter().enumerate() {
                e += self.g[k * n + j] / gamma + self.u[k * n + j].ln();
                if k > 0 {
                    e -= self.cost[k][path[k - 1]][j] / gamma;
                }
            }
            exponents.push(e);
        }
        let top = exponents.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        gamma * (top + exponents.iter().map(|e| (e - top).exp()).sum::<f64>().ln()) / steps as f64
    }

    /// S as the optimum of the entropy-regularized program over move flows, one exponential
    /// cone per move (docs/model.md §7), solved by Clarabel.
    fn exponential_cone_program(&self, gamma: f64) -> f64 {
        let (n, steps) = (self.n, self.steps);
        // Variables: cell marginals m, move flows x, entropy terms t0 (step 0) and t (moves).
        let cell_var: Vec<Option<usize>> = (0..steps * n)
            .scan(0, |next, cell| {
                Some((self.u[cell] > 0.0).then(|| {
                    *next += 1;
                    *next - 1
                }))
            })
            .collect();
        let cells = cell_var.iter().flatten().count();
        let mut moves = Vec::new(); // (k, i, j)
        for k in 1..steps {
            for i in 0..n {
                for j in 0..n {
                    if self.permitted[k][i][j] {
                        moves.push((k, i, j));
                    }
                }
            }
        }
        let x0 = cells;
        let t0 = x0 + moves.len();
        let t1 = t0 + n;
        let nvar = t1 + moves.len();
        let mut q = vec![0.0; nvar];
        for (cell, var) in cell_var.iter().enumerate() {
            if let Some(m) = *var {
                q[m] = -(self.g[cell] + gamma * self.u[cell].ln());
            }
        }
        for (e, &(k, i, j)) in moves.iter().enumerate() {
            q[x0 + e] = self.cost[k][i][j];
            q[t1 + e] = -gamma;
        }
        for j in 0..n {
            q[t0 + j] = -gamma;
        }
        let (mut rows, mut cols, mut vals, mut b) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut row = 0;
        let mut push = |r: usize, c: usize, v: f64| {
            rows.push(r);
            cols.push(c);
            vals.push(v);
        };
        // Zero cone: sum of m_0 = 1; inflow and outflow of every cell match its marginal.
        for m in cell_var[..n].iter().flatten() {
            push(row, *m, 1.0);
        }
        b.push(1.0);
        row += 1;
        for k in 1..steps {
            for j in 0..n {
                let Some(m) = cell_var[k * n + j] else { continue };
                push(row, m, -1.0);
                for (e, _) in moves.iter().enumerate().filter(|(_, mv)| mv.0 == k && mv.2 == j) {
                    push(row, x0 + e, 1.0);
                }
                b.push(0.0);
                row += 1;
            }
            for i in 0..n {
                let Some(m) = cell_var[(k - 1) * n + i] else { continue };
                push(row, m, -1.0);
                for (e, _) in moves.iter().enumerate().filter(|(_, mv)| mv.0 == k && mv.1 == i) {
                    push(row, x0 + e, 1.0);
                }
                b.push(0.0);
                row += 1;
            }
        }
        let equalities = row;
        // Exponential cones: (t0_j, m_0j, 1) and (t_e, x_e, m_(k-1)i); s = b - A v.
        let mut cones = vec![SupportedConeT::ZeroConeT(equalities)];
        for (j, var) in cell_var[..n].iter().enumerate() {
            match *var {
                Some(m) => {
                    push(row, t0 + j, -1.0);
                    push(row + 1, m, -1.0);
                    b.extend([0.0, 0.0, 1.0]);
                    row += 3;
                    cones.push(SupportedConeT::ExponentialConeT());
                }
                None => {
                    // No mass there: t0_j <= 0 keeps the unused variable bounded.
                    push(row, t0 + j, 1.0);
                    b.push(0.0);
                    row += 1;
                    cones.push(SupportedConeT::NonnegativeConeT(1));
                }
            }
        }
        for (e, &(k, i, _)) in moves.iter().enumerate() {
            push(row, t1 + e, -1.0);
            push(row + 1, x0 + e, -1.0);
            push(
                row + 2,
                cell_var[(k - 1) * n + i].expect("a permitted move leaves an occupiable cell"),
                -1.0,
            );
            b.extend([0.0, 0.0, 0.0]);
            row += 3;
            cones.push(SupportedConeT::ExponentialConeT());
        }
        let a = CscMatrix::new_from_triplets(row, nvar, rows, cols, vals);
        let p = CscMatrix::zeros((nvar, nvar));
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .tol_gap_abs(1e-10)
            .tol_gap_rel(1e-10)
            .tol_feas(1e-10)
            .max_iter(500)
            .build()
            .unwrap();
        let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).unwrap();
        solver.solve();
        assert!(
            matches!(solver.solution.status, SolverStatus::Solved | SolverStatus::AlmostSolved),
            "Clarabel: {:?}",
            solver.solution.status
        );
        -solver.solution.obj_val / steps as f64
    }
}

fn soft(cells: &Cells<'_>, c: &Constants, settings: &SoftSettings) -> SoftSolution {
    SoftDp::new(settings.clone()).unwrap().solve(cells, c, Deadline::NONE).unwrap()
}

fn settings(gamma: f64, mu: f64, tau: f64) -> SoftSettings {
    SoftSettings { temperature_kw: gamma, generator_smoothing_kw: mu, fill_smoothing: tau }
}

/// Random smoothing: temperatures over six decades, widths including 0 (the hard limit).
fn smoothing() -> impl Strategy<Value = SoftSettings> {
    (
        prop_oneof![Just(0.01), Just(0.3), 0.05..50.0f64, Just(500.0)],
        prop_oneof![Just(0.0), 0.0..40.0f64],
        prop_oneof![Just(0.0), 0.0..0.3f64],
    )
        .prop_map(|(g, m, t)| settings(g, m, t))
}

/// |a - b| relative to the larger, or to 1 mW for values near 0 (the values are O(100 kW)). A
/// floor of 1e-12 kW failed `recursion_equals_brute_force` on a case of 1.4e-11 kW off by
/// 3e-20 kW, and `equals_the_exponential_cone_program` on an all-out-of-envelope case where the
/// soft value is 0 and Clarabel's 8.6e-12 kW.
fn relative_gap(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-3)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(160))]

    /// The recursion equals the brute-force log-sum-exp over every path, with masked cells,
    /// out-of-envelope steps and, at 15-minute steps, a slew limit that binds.
    #[test]
    fn recursion_equals_brute_force((design, g) in instance(5, 4), s in smoothing()) {
        let c = Constants::default();
        let cells = Cells::new(&g, &c, &design);
        let solution = soft(&cells, &c, &s);
        let expected = SoftModel::new(&c, &design, &g, &s).brute_force(s.temperature_kw);
        prop_assert!(
            relative_gap(solution.value_kw, expected) < 1e-9,
            "soft {} vs brute force {expected}", solution.value_kw
        );
    }

    /// With mu = tau = 0: DP <= S <= DP + gamma ln n_z.
    #[test]
    fn soft_value_brackets_the_dp((design, g) in instance(8, 6), gamma in 0.001..100.0f64) {
        let c = Constants::default();
        let cells = Cells::new(&g, &c, &design);
        let s = soft(&cells, &c, &settings(gamma, 0.0, 0.0)).value_kw;
        let dp = dp_value(&cells);
        let n = g.depths_m.len() as f64;
        let slack = 1e-9 * dp.abs().max(1.0);
        prop_assert!(s >= dp - slack, "soft {s} below DP {dp}");
        prop_assert!(s <= dp + gamma * n.ln() + slack, "soft {s} above DP {dp} + gamma ln n");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]

    /// A solve that skips what it is not asked for (the gradient of a value-only method, the
    /// cable component of a search that holds the cable) gives the same value and the same
    /// components it computes, bit for bit, and NaN for the rest, not a wrong number.
    #[test]
    fn a_solve_wanting_less_computes_the_same_numbers((design, g) in instance(8, 6), s in smoothing()) {
        let c = Constants::default();
        let cells = Cells::new(&g, &c, &design);
        let full = soft(&cells, &c, &s);
        let mut dp = SoftDp::new(s).unwrap();
        let cable = DesignVar::CableLength.index();
        let held = dp
            .solve_wanting(&cells, &c, Deadline::NONE, Wanted { gradient: true, cable: false })
            .unwrap();
        prop_assert_eq!(held.value_kw.to_bits(), full.value_kw.to_bits());
        for i in 0..DesignVar::COUNT {
            match i == cable {
                true => prop_assert!(held.gradient_kw[i].is_nan()),
                false => prop_assert_eq!(held.gradient_kw[i].to_bits(), full.gradient_kw[i].to_bits()),
            }
        }
        let value = dp
            .solve_wanting(&cells, &c, Deadline::NONE, Wanted { gradient: false, cable: false })
            .unwrap();
        prop_assert_eq!(value.value_kw.to_bits(), full.value_kw.to_bits());
        prop_assert!(value.gradient_kw.iter().all(|x| x.is_nan()));
        prop_assert_eq!(value.slew_overrides, full.slew_overrides);
    }
}

/// The instances of the brute-force test exercise every rule: masked cells (u = 0 in an
/// envelope step), partial masks (0 < u < 1), out-of-envelope steps, and a binding slew limit.
#[test]
fn the_random_instances_exercise_every_rule() {
    use proptest::strategy::ValueTree;
    let c = Constants::default();
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let strategy = (instance(5, 4), smoothing());
    let mut seen = [false; 6];
    for _ in 0..400 {
        let ((design, g), s) = strategy.new_tree(&mut runner).unwrap().current();
        let cells = Cells::new(&g, &c, &design);
        let model = SoftModel::new(&c, &design, &g, &s);
        let n = model.n;
        seen[0] |= (0..model.steps)
            .any(|k| cells.in_envelope[k] && (0..n).any(|j| model.u[k * n + j] == 0.0));
        seen[1] |= model.u.iter().any(|&u| u > 0.0 && u < 1.0);
        seen[2] |= cells.out_of_envelope_steps() > 0;
        seen[3] |= (1..model.steps).any(|k| {
            (0..n).any(|i| {
                (0..n).any(|j| {
                    !model.permitted[k][i][j]
                        && model.u[k * n + j] > 0.0
                        && model.u[(k - 1) * n + i] > 0.0
                })
            })
        });
        seen[4] |= model.overrides > 0;
        // Both kernels in one record, so values pass between the scaled and the log form.
        let log_steps = soft(&cells, &c, &s).log_kernel_steps;
        seen[5] |= log_steps > 0 && log_steps + 1 < model.steps;
    }
    assert_eq!(
        seen, [true; 6],
        "masked, partial, out-of-envelope, slew mask, slew override, mixed kernels"
    );
}

/// A binding slew limit at 15-minute steps, built by hand: the fast water at 150 m is out of
/// reach from 50 m within one step, so the soft DP must mask those moves like the brute force.
#[test]
fn binding_slew_limit_matches_brute_force() {
    let c = Constants::default();
    // Fill fraction at (v, z) = 0.4677 + 0.65 (v - 1.6) - 0.0026 (z - 50); limit 0.67 per 15 min.
    // From 50 m at 1.0 m/s (B = 0.078) to 150 m at 2.6 m/s (B = 0.858) is 0.78 > 0.67.
    let g = grid(&c, &[vec![1.0, 1.0, 1.0], vec![1.0, 1.5, 2.6], vec![1.2, 1.0, 0.9]], 0.25);
    let design = c.base_design();
    let cells = Cells::new(&g, &c, &design);
    let s = settings(2.0, 5.0, 0.05);
    let model = SoftModel::new(&c, &design, &g, &s);
    let occupiable = |k: usize, j: usize| model.u[k * 3 + j] > 0.0;
    assert!(occupiable(0, 0) && occupiable(1, 2) && !model.permitted[1][0][2], "the limit binds");
    let solution = soft(&cells, &c, &s);
    assert!(solution.log_kernel_steps >= 1);
    let expected = model.brute_force(2.0);
    assert!(
        relative_gap(solution.value_kw, expected) < 1e-10,
        "{} vs {expected}",
        solution.value_kw
    );
}

/// The soft value is the optimum of the exponential-cone program of docs/model.md §7, solved by
/// Clarabel, to 1e-6 relative.
#[test]
fn equals_the_exponential_cone_program() {
    let c = Constants::default();
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let strategy = (instance(3, 3), smoothing());
    use proptest::strategy::ValueTree;
    let mut checked = 0;
    for _ in 0..30 {
        let ((design, g), s) = strategy.new_tree(&mut runner).unwrap().current();
        if s.temperature_kw < 0.1 {
            continue; // tiny temperatures make the cone program badly scaled, not the DP wrong
        }
        let cells = Cells::new(&g, &c, &design);
        let value = soft(&cells, &c, &s).value_kw;
        let program =
            SoftModel::new(&c, &design, &g, &s).exponential_cone_program(s.temperature_kw);
        assert!(
            relative_gap(value, program) < 1e-6,
            "soft {value} vs exponential-cone program {program} ({s:?}, {design:?})"
        );
        checked += 1;
    }
    assert!(checked >= 15, "only {checked} instances checked");
}

/// The first `steps` steps of the embedded default data on `depths` depths.
fn default_window(steps: usize, depths: usize) -> SpeedGrid {
    let c = Constants::default();
    let mut g = SpeedGrid::new(&CurrentField::embedded_default(), &c, depths).unwrap();
    g.speed_m_s.truncate(steps * depths);
    g
}

/// The gradient from the marginals equals central differences of the value, for each design
/// variable, on a realistic window and designs where the cap, the fill ramp and the rotor act.
#[test]
fn gradient_equals_central_differences() {
    let c = Constants::default();
    let g = default_window(96, 9);
    let s = SoftSettings::default();
    let mut acted = [false; DesignVar::COUNT];
    let designs = common::gradient_designs(
        &c,
        &[[20.0, 700.0, 31.215], [22.0, 495.0, 18.824], [21.0, 600.0, 17.0], [15.0, 300.0, 25.0]],
        &[0.95, 0.45],
    );
    for design in designs {
        let value = |x: Design| soft(&Cells::new(&g, &c, &x), &c, &s).value_kw;
        let analytic = soft(&Cells::new(&g, &c, &design), &c, &s).gradient_kw;
        for var in DesignVar::ALL {
            let i = var.index();
            let h = 1e-5 * design[var];
            let shifted = |delta: f64| value(design.with(var, design[var] + delta));
            let fd = (shifted(h) - shifted(-h)) / (2.0 * h);
            assert!(
                (analytic[i] - fd).abs() <= 1e-5 + 1e-4 * fd.abs(),
                "component {i} at {design:?}: analytic {} vs central difference {fd}",
                analytic[i]
            );
            acted[i] |= analytic[i].abs() > 1e-3;
        }
    }
    assert_eq!(acted, [true; DesignVar::COUNT], "every component must be exercised by some design");
}

/// As gamma, mu and tau go to 0 together, S converges to the exact DP value.
#[test]
fn converges_to_the_dp_as_the_smoothing_vanishes() {
    let c = Constants::default();
    let g = default_window(120, 17);
    let design = common::paper(&c, [22.0, 495.0, 18.824]);
    let cells = Cells::new(&g, &c, &design);
    let dp = dp_value(&cells);
    let gaps: Vec<f64> = [1.0, 0.1, 0.01, 0.001]
        .iter()
        .map(|&scale| {
            (soft(&cells, &c, &settings(5.0 * scale, 5.0 * scale, 0.05 * scale)).value_kw - dp)
                .abs()
        })
        .collect();
    for pair in gaps.windows(2) {
        assert!(pair[1] < pair[0], "gaps {gaps:?} must shrink");
    }
    assert!(gaps[3] < 0.01, "gaps {gaps:?}: the last must be within 0.01 kW of the DP {dp}");
}

/// The planner returns the exact DP's path and keeps the soft solution of the same design.
#[test]
fn planner_returns_the_dp_path() {
    let c = Constants::default();
    let g = default_window(48, 17);
    let cells = Cells::new(&g, &c, &c.base_design());
    let mut planner = SoftPlanner::new(c.clone(), SoftSettings::default()).unwrap();
    let path = planner.plan(&cells).unwrap();
    assert_eq!(path, octcd::plan::DpPlanner::default().solve(&cells));
    let last = planner.last().unwrap();
    assert_eq!(*last, soft(&cells, &c, &SoftSettings::default()));
}

/// Extreme temperatures on a long record stay finite (log space, shifted per step) and keep
/// DP <= S <= DP + gamma ln n_z.
#[test]
fn extreme_temperatures_stay_finite() {
    let c = Constants::default();
    let field =
        octcd::synth::generate(&octcd::synth::SynthSettings { days: 365.0, ..Default::default() })
            .unwrap();
    let g = SpeedGrid::new(&field, &c, 17).unwrap();
    let cells = Cells::new(&g, &c, &c.base_design());
    let dp = dp_value(&cells);
    for gamma in [1e-3, 1e3] {
        let s = soft(&cells, &c, &settings(gamma, 0.0, 0.0));
        assert!(s.value_kw.is_finite() && s.gradient_kw.iter().all(|x| x.is_finite()), "{s:?}");
        assert!(
            s.value_kw >= dp - 1e-6 && s.value_kw <= dp + gamma * 17f64.ln() + 1e-6,
            "{s:?} vs {dp}"
        );
    }
}

/// When a design component moves the hold pump coefficient zeta kappa1/dt (the cable does,
/// through kappa1), its gradient carries -(1/K) E[sum of speed rises] times the coefficient's
/// derivative: checked against central differences of the soft value in the coefficient, on
/// hourly data (factored kernel) and 15-minute data (slew mask, log kernel).
#[test]
fn the_hold_pump_term_equals_central_differences() {
    let c = Constants::default();
    for (steps, dt) in [(48, 1.0), (24, 0.25)] {
        let base = default_window(steps, 9);
        let g = SpeedGrid { dt_h: dt, ..base };
        let s = SoftSettings::default();
        let design = common::paper_design(&c, 21.0, 600.0, 20.0);
        let cells = Cells::new(&g, &c, &design);
        let at = |h: f64| {
            let mut moved = cells.clone();
            moved.hold_pump_kw_per_m_s = h;
            soft(&moved, &c, &s).value_kw
        };
        let h0 = cells.hold_pump_kw_per_m_s;
        let step = 1e-4 * h0;
        let fd = (at(h0 + step) - at(h0 - step)) / (2.0 * step);
        assert!(fd < 0.0, "pumping costs power");
        // A unit derivative of the coefficient along d: the gradient's d component moves by
        // exactly the term.
        let mut marked = cells.clone();
        marked.hold_pump_gradient[DesignVar::RotorDiameter.index()] = 1.0;
        let d = DesignVar::RotorDiameter.index();
        let term = soft(&marked, &c, &s).gradient_kw[d] - soft(&cells, &c, &s).gradient_kw[d];
        assert!((term - fd).abs() <= 1e-6 + 1e-4 * fd.abs(), "dt {dt}: term {term} vs fd {fd}");
    }
}

/// The soft DP reads its deadline between steps, as the exact planners do: `interrupt` stops a
/// long solve on an interruptible deadline, and a time limit stops one on any deadline. The
/// interrupt is process-wide, so that half runs in a process of its own (this test binary again,
/// on this test alone).
#[test]
fn an_interrupt_or_a_time_limit_stops_a_long_soft_dp() {
    use octcd::plan::{Deadline, interrupt};
    use octcd::soft::SoftError;
    use std::time::Instant;
    const CHILD: &str = "OCTCD_SOFT_INTERRUPT_CHILD";
    // Two years of hourly steps on 100 depths: seconds of work in this profile.
    let c = Constants::default();
    let field = octcd::synth::generate(&octcd::synth::SynthSettings {
        days: 2.0 * 365.0,
        ..Default::default()
    })
    .unwrap();
    let g = SpeedGrid::new(&field, &c, 100).unwrap();
    let cells = Cells::new(&g, &c, &c.base_design());
    let mut soft = SoftDp::new(SoftSettings::default()).unwrap();
    if std::env::var_os(CHILD).is_some() {
        let interrupter = std::thread::spawn(|| {
            std::thread::sleep(std::time::Duration::from_millis(50));
            interrupt(true);
        });
        let outcome = soft.solve(&cells, &c, Deadline::INTERRUPTIBLE);
        interrupter.join().unwrap();
        assert!(matches!(outcome, Err(SoftError::DeadlinePassed(_))), "{outcome:?}");
        // An uninterruptible solve is not stopped by it (checked on a short record).
        let short = SpeedGrid::new(&CurrentField::embedded_default(), &c, 5).unwrap();
        let cells = Cells::new(&short, &c, &c.base_design());
        assert!(soft.solve(&cells, &c, Deadline::NONE).is_ok());
        interrupt(false);
        return;
    }
    let limit = Deadline::after(Instant::now(), 0.05);
    let outcome = soft.solve(&cells, &c, limit);
    assert!(matches!(outcome, Err(SoftError::DeadlinePassed(_))), "{outcome:?}");
    let child = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "soft::an_interrupt_or_a_time_limit_stops_a_long_soft_dp",
            "--test-threads",
            "1",
        ])
        .env(CHILD, "1")
        .output()
        .unwrap();
    assert!(
        child.status.success(),
        "{}{}",
        String::from_utf8_lossy(&child.stdout),
        String::from_utf8_lossy(&child.stderr)
    );
    assert!(String::from_utf8_lossy(&child.stdout).contains("1 passed"), "the child ran the test");
}

/// Issue 28 item 5: a planner past its deadline says so by the variant every planner shares,
/// [`PlanError::DeadlinePassed`], the soft DP's as the exact DP's (not the soft DP's own error
/// boxed, which callers had to downcast).
#[test]
fn a_soft_planner_past_its_deadline_gives_the_planners_deadline_variant() {
    use octcd::plan::{DpPlanner, PlanError};
    let c = Constants::default();
    let g = SpeedGrid::new(&CurrentField::embedded_default(), &c, 17).unwrap();
    let cells = Cells::new(&g, &c, &c.base_design());
    let passed = Deadline::after(std::time::Instant::now(), 0.0);
    let mut soft =
        SoftPlanner::new(c.clone(), SoftSettings::default()).unwrap().with_deadline(passed);
    let outcome = soft.plan(&cells);
    assert!(matches!(outcome, Err(PlanError::DeadlinePassed(_))), "{outcome:?}");
    let outcome = DpPlanner::default().with_deadline(passed).plan(&cells);
    assert!(matches!(outcome, Err(PlanError::DeadlinePassed(_))), "{outcome:?}");
    // Without a deadline the same planner plans.
    let mut soft = soft.with_deadline(Deadline::NONE);
    assert_eq!(soft.plan(&cells).map(|path| path.len()), Ok(cells.steps));
}
