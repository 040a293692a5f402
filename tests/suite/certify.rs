//! Branch and bound (docs/model.md §8.1): the box bound against the exact DP
//! on random instances and boxes, monotone under splitting, never beaten by a dense grid
//! search; the search converges, stops honestly at a limit and is the same on 1 and 2 threads.

use octcd::cells::{Cells, SpeedGrid};
use octcd::codesign::certify::{
    Anchor, BoundWork, BoxBound, Certificate, CertifyError, CertifySettings, StopReason, certify,
};
use octcd::codesign::{DesignSpace, ExactObjective, VarSet};
use octcd::model::{Constants, Design, DesignBox, DesignVar};
use octcd::plan::{PlannerKind, evaluate};
use octcd::synth::{SynthSettings, generate};
use proptest::prelude::*;

use crate::common;
use common::{dp_value, grid, instance};

/// Rounding of the two DPs' sums over a few steps: far below any gap the search reports.
const RELATIVE_SLACK: f64 = 1e-9;

/// The fill-fraction bounds (B_min, B_max) of a random case: the paper's, and B_min > 0 ones.
fn fill_bounds() -> impl Strategy<Value = (f64, f64)> {
    prop_oneof![Just((0.0, 1.0)), Just((0.1, 1.0)), Just((0.3, 0.9)), Just((0.05, 0.6))]
}

fn constants_with((min_fill_fraction, max_fill_fraction): (f64, f64)) -> Constants {
    Constants { min_fill_fraction, max_fill_fraction, ..Constants::default() }
}

/// One value per design variable drawn from `range`: the strategies follow the design table.
fn per_var(range: std::ops::Range<f64>) -> impl Strategy<Value = Vec<f64>> {
    proptest::collection::vec(range, DesignVar::COUNT)
}

/// One value per design variable: `d`, `pg`, `nu` for the paper's three, `rest` for any other.
fn paper(d: f64, pg: f64, nu: f64, rest: f64) -> Vec<f64> {
    DesignVar::ALL
        .map(|v| match v {
            DesignVar::RotorDiameter => d,
            DesignVar::GeneratorRating => pg,
            DesignVar::TankVolume => nu,
            #[allow(unreachable_patterns)]
            _ => rest,
        })
        .to_vec()
}

/// A box from two factors of base per variable (0.1–1.1, as docs/model.md §2), in either order.
fn design_box(c: &Constants, a: &[f64], b: &[f64]) -> (Design, Design) {
    let base = c.base_design();
    let lower = Design::from_fn(|v| base[v] * a[v.index()].min(b[v.index()]));
    let upper = Design::from_fn(|v| base[v] * a[v.index()].max(b[v.index()]));
    (lower, upper)
}

/// The 2ⁿ corners of the box and points at `fractions` of the way from lower to upper.
fn samples(lower: &Design, upper: &Design, fractions: &[Vec<f64>]) -> Vec<Design> {
    let corners: Vec<Design> = DesignBox { lower: *lower, upper: *upper }.corners().collect();
    assert_eq!(corners.len(), 1 << DesignVar::COUNT);
    let inside = fractions
        .iter()
        .map(|t| Design::from_fn(|v| lower[v] + t[v.index()] * (upper[v] - lower[v])));
    corners.into_iter().chain(inside).collect()
}

/// Exact DP P (kW) and P/m_t (kW/kg) of a design.
fn exact_dp(g: &SpeedGrid, c: &Constants, x: &Design) -> (f64, f64) {
    let p = dp_value(&Cells::new(g, c, x));
    (p, p / c.mass(x).total_kg)
}

fn assert_covers(g: &SpeedGrid, c: &Constants, lower: &Design, upper: &Design, xs: &[Design]) {
    let bound = BoxBound::new(g, c, &c.design_box()).unwrap();
    let mut work = BoundWork::default();
    let bound_kw = bound.power_bound_kw(lower, upper, &mut work);
    let bound_ratio = bound.power_to_weight_bound(lower, upper, &mut work);
    for x in xs {
        let (p, ratio) = exact_dp(g, c, x);
        assert!(
            bound_kw >= p - RELATIVE_SLACK * (1.0 + p.abs()),
            "U_P {bound_kw} < P_DP {p} at {x:?} in [{lower:?}, {upper:?}]"
        );
        assert!(
            bound_ratio >= ratio - RELATIVE_SLACK * ratio.abs(),
            "U {bound_ratio:e} < P/m_t {ratio:e} at {x:?}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// U_P(X) >= P_DP(x) and U(X) >= P_DP(x)/m_t(x) at the corners and inside random boxes, on
    /// random grids with low speeds (steps out of the envelope for some or all nu), 15-minute
    /// steps (slew limit binding) and B_min > 0.
    #[test]
    fn the_bound_covers_every_design_in_the_box(
        (_, g) in instance(6, 5),
        fills in fill_bounds(),
        a in per_var(0.1..1.1),
        b in per_var(0.1..1.1),
        fractions in proptest::collection::vec(per_var(0.0..1.0), 6),
    ) {
        let c = constants_with(fills);
        let (lower, upper) = design_box(&c, &a, &b);
        assert_covers(&g, &c, &lower, &upper, &samples(&lower, &upper, &fractions));
    }

    /// Both halves of a box, split anywhere along any axis, bound no higher than the box.
    #[test]
    fn splitting_never_raises_the_bound(
        (_, g) in instance(6, 5),
        fills in fill_bounds(),
        a in per_var(0.1..1.1),
        b in per_var(0.1..1.1),
        axis in 0usize..DesignVar::COUNT,
        at in 0.0..1.0f64,
    ) {
        let c = constants_with(fills);
        let (lower, upper) = design_box(&c, &a, &b);
        let bound = BoxBound::new(&g, &c, &c.design_box()).unwrap();
        let mut work = BoundWork::default();
        let axis = DesignVar::ALL[axis];
        let (mut mid_hi, mut mid_lo) = (upper, lower);
        mid_hi[axis] = lower[axis] + at * (upper[axis] - lower[axis]);
        mid_lo[axis] = mid_hi[axis];
        let parent_kw = bound.power_bound_kw(&lower, &upper, &mut work);
        let parent = bound.power_to_weight_bound(&lower, &upper, &mut work);
        for (l, h) in [(lower, mid_hi), (mid_lo, upper)] {
            let child_kw = bound.power_bound_kw(&l, &h, &mut work);
            let child = bound.power_to_weight_bound(&l, &h, &mut work);
            prop_assert!(child_kw <= parent_kw, "child {child_kw} > parent {parent_kw}");
            prop_assert!(child <= parent, "child {child:e} > parent {parent:e}");
        }
    }
}

/// A box whose cable range lies where the reach H - L cuts into the band (L below 275 m at the
/// default seabed and band), half the time, else anywhere in the paper's box.
fn reach_box() -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    let cable = DesignVar::CableLength.index();
    (per_var(0.1..1.1), per_var(0.1..1.1), any::<bool>(), 0.15..0.5f64, 0.15..0.5f64).prop_map(
        move |(mut a, mut b, reach, x, y)| {
            if reach {
                (a[cable], b[cable]) = (x, y);
            }
            (a, b)
        },
    )
}

/// The best exact DP P/m_t over `xs`, and the design that gives it.
fn best_sampled(g: &SpeedGrid, c: &Constants, xs: &[Design]) -> (f64, Design) {
    xs.iter()
        .map(|x| (exact_dp(g, c, x).1, *x))
        .fold((f64::NEG_INFINITY, xs[0]), |best, next| if next.0 > best.0 { next } else { best })
}

/// A dense grid of `per_axis` points per variable over the box, corners included.
fn dense(lower: &Design, upper: &Design, per_axis: usize) -> Vec<Design> {
    let mut points = vec![*lower];
    for var in DesignVar::ALL {
        points = points
            .into_iter()
            .flat_map(|p| {
                (0..per_axis).map(move |i| {
                    let t = i as f64 / (per_axis - 1) as f64;
                    p.with(var, lower[var] + t * (upper[var] - lower[var]))
                })
            })
            .collect();
    }
    points
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Every bound of the search (docs/model.md §8) is at least the best exact P_DP/m_t of a
    /// dense sampling of random boxes, the cable's reach active in half of them: the step
    /// bound, the bounding DP at the box's lower (d, Pg) corner (its own power bound), the
    /// anchored bound of the box's own anchor and that of the anchor of a box containing it.
    #[test]
    fn each_bound_covers_dense_sampling_of_the_box(
        (_, g) in instance(6, 5),
        fills in fill_bounds(),
        (a, b) in reach_box(),
        fractions in proptest::collection::vec(per_var(0.0..1.0), 16),
        shrink in per_var(0.0..1.0),
    ) {
        let c = constants_with(fills);
        let (lower, upper) = design_box(&c, &a, &b);
        let bound = BoxBound::new(&g, &c, &c.design_box()).unwrap();
        let mut work = BoundWork::default();
        let mut xs = dense(&lower, &upper, 3);
        xs.extend(samples(&lower, &upper, &fractions));
        let (best, at) = best_sampled(&g, &c, &xs);
        let slack = RELATIVE_SLACK * best.abs();
        let step = bound.step_bound(&lower, &upper, &mut work);
        prop_assert!(step >= best - slack, "step bound {step:e} < {best:e} at {at:?}");
        let own = bound.anchor(&lower, &upper, &mut work);
        let anchored = bound.anchored_bound(&lower, &upper, &own, &mut work);
        prop_assert!(anchored >= best - slack, "anchored {anchored:e} < {best:e} at {at:?}");

        // The anchor's own corner: the bounding DP there covers every design of the box with
        // that rotor and generator.
        let corner: Vec<Design> = xs
            .iter()
            .map(|x| {
                x.with(DesignVar::RotorDiameter, lower.rotor_diameter_m())
                    .with(DesignVar::GeneratorRating, lower.generator_rating_kw())
            })
            .collect();
        for x in &corner {
            let p = exact_dp(&g, &c, x).0;
            prop_assert!(own.power_kw >= p - RELATIVE_SLACK * (1.0 + p.abs()), "{own:?} < {p}");
        }

        // A box inside this one, on the parent's anchor.
        let inner_lower = Design::from_fn(|v| lower[v] + shrink[v.index()] * (upper[v] - lower[v]) * 0.5);
        let (inner_best, inner_at) = best_sampled(&g, &c, &dense(&inner_lower, &upper, 3));
        let inherited = bound.anchored_bound(&inner_lower, &upper, &own, &mut work);
        prop_assert!(
            inherited >= inner_best - RELATIVE_SLACK * inner_best.abs(),
            "inherited {inherited:e} < {inner_best:e} at {inner_at:?}"
        );
    }

    /// An anchor's bound needs an anchor at or below the box in (d, Pg): given one from a
    /// containing box, the anchored bound of the half is never above the half's classic bound
    /// by more than the anchor's own slack allows, and the search's bounds of a box are never
    /// above its classic bound of docs/model.md §8 (one DP at d_hi, Pg_hi over the lightest
    /// mass) by more than rounding.
    #[test]
    fn the_new_bounds_are_no_looser_than_the_classic_one_at_the_corner(
        (_, g) in instance(6, 5),
        fills in fill_bounds(),
        (a, b) in reach_box(),
    ) {
        let c = constants_with(fills);
        let (lower, upper) = design_box(&c, &a, &b);
        let bound = BoxBound::new(&g, &c, &c.design_box()).unwrap();
        let mut work = BoundWork::default();
        // At a box flat in d and Pg, the anchored bound is the bounding DP there over the
        // lightest mass: the classic bound of that flat box.
        let flat = upper
            .with(DesignVar::RotorDiameter, lower.rotor_diameter_m())
            .with(DesignVar::GeneratorRating, lower.generator_rating_kw());
        let anchor: Anchor = bound.anchor(&lower, &flat, &mut work);
        let anchored = bound.anchored_bound(&lower, &flat, &anchor, &mut work);
        let classic = bound.power_to_weight_bound(&lower, &flat, &mut work);
        prop_assert!(
            (anchored - classic).abs() <= 1e-9 * classic.abs().max(1e-12),
            "anchored {anchored:e} vs classic {classic:e}"
        );
    }
}

/// A 15-minute instance built so that the bound's special cases all occur: a step out of the
/// envelope at every nu (speed 0.3 m/s), one out of it only for small tanks (2.4 m/s at every
/// depth needs nu/nu_b >= 0.73), and jumps that the slew limit forbids.
#[test]
fn the_bound_covers_partly_out_of_envelope_steps_and_binding_slew() {
    let speeds: Vec<Vec<f64>> = [
        vec![0.9, 1.0, 1.1, 1.2, 1.3],
        vec![2.4, 2.4, 2.4, 2.4, 2.4],
        vec![0.3, 0.3, 0.3, 0.3, 0.3],
        vec![1.9, 1.2, 0.9, 2.1, 1.0],
        vec![2.3, 0.8, 1.7, 1.0, 1.5],
        vec![1.0, 2.2, 1.4, 0.9, 2.0],
    ]
    .to_vec();
    for fills in [(0.0, 1.0), (0.1, 1.0), (0.3, 0.9)] {
        let c = constants_with(fills);
        let g = grid(&c, &speeds, 0.25);
        let (lower, upper) = design_box(&c, &paper(0.5, 0.3, 0.4, 1.0), &paper(1.1, 1.1, 1.1, 1.0));
        // The cases are really there.
        let small = Cells::new(&g, &c, &lower);
        let large = Cells::new(&g, &c, &upper);
        assert!(small.out_of_envelope_steps() > large.out_of_envelope_steps(), "{fills:?}");
        assert!(large.out_of_envelope_steps() >= 1);
        assert!(large.slew_may_bind.iter().any(|&b| b), "the slew limit can bind");
        let fractions: Vec<Vec<f64>> = (0..=40)
            .flat_map(|i| {
                let t = i as f64 / 40.0;
                [(1.0, 1.0, t), (t, 1.0, t), (1.0, 0.5, t), (0.0, 0.0, t)]
                    .map(|(d, pg, nu)| paper(d, pg, nu, 1.0))
            })
            .collect();
        assert_covers(&g, &c, &lower, &upper, &samples(&lower, &upper, &fractions));
    }
}

/// Three days of hourly synthetic Florida Current on 9 depths.
fn small_grid(c: &Constants) -> SpeedGrid {
    let field = generate(&SynthSettings { days: 3.0, ..Default::default() }).unwrap();
    SpeedGrid::new(&field, c, 9).unwrap()
}

fn run(
    g: &SpeedGrid,
    c: &Constants,
    vars: &str,
    planner: PlannerKind,
    settings: &CertifySettings,
) -> Certificate {
    let space = DesignSpace::new(c, vars.parse().unwrap());
    certify(g, c, &space, planner, &[], settings, &mut |_| {}).unwrap()
}

fn exact(g: &SpeedGrid, c: &Constants, vars: &str, planner: PlannerKind, x: &Design) -> f64 {
    let space = DesignSpace::new(c, vars.parse().unwrap());
    let objective = ExactObjective::new(g, c, &space, planner);
    objective.point(x).unwrap().power_to_weight_kw_per_kg
}

/// The best exact P/m_t on a grid of `per_axis` points per free variable, corners included.
fn grid_search(
    g: &SpeedGrid,
    c: &Constants,
    vars: &str,
    planner: PlannerKind,
    per_axis: usize,
) -> f64 {
    let space = DesignSpace::new(c, vars.parse().unwrap());
    let mut points: Vec<Vec<f64>> = vec![vec![]];
    for _ in 0..space.dim() {
        points = points
            .into_iter()
            .flat_map(|p| {
                (0..per_axis)
                    .map(move |i| [p.clone(), vec![i as f64 / (per_axis - 1) as f64]].concat())
            })
            .collect();
    }
    points
        .iter()
        .map(|u| exact(g, c, vars, planner, &space.design(u)))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The leaves partition the box: their normalized volumes add up to 1.
fn leaf_volume(c: &Constants, vars: &str, result: &Certificate) -> f64 {
    let space = DesignSpace::new(c, vars.parse().unwrap());
    result
        .leaves
        .iter()
        .map(|leaf| {
            let (lo, hi) = (space.coords(&leaf.lower), space.coords(&leaf.upper));
            lo.iter().zip(&hi).map(|(l, h)| h - l).product::<f64>()
        })
        .sum()
}

fn check_consistent(c: &Constants, vars: &str, r: &Certificate) {
    let best = r.best.power_to_weight_kw_per_kg;
    assert!(r.upper_bound_kw_per_kg >= best);
    assert_eq!(r.gap, (r.upper_bound_kw_per_kg - best) / best);
    assert!((leaf_volume(c, vars, r) - 1.0).abs() < 1e-12, "the leaves cover the box");
    let leaf_max =
        r.leaves.iter().map(|l| l.upper_bound_kw_per_kg).fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(r.upper_bound_kw_per_kg, leaf_max.max(best), "the bound is the largest leaf's");
    let last = r.history.last().unwrap();
    assert_eq!(
        (last.boxes, last.upper_bound_kw_per_kg, last.best_power_to_weight_kw_per_kg),
        (r.boxes, r.upper_bound_kw_per_kg, best)
    );
    for w in r.history.windows(2) {
        assert!(w[1].upper_bound_kw_per_kg <= w[0].upper_bound_kw_per_kg, "bound never rises");
        assert!(w[1].best_power_to_weight_kw_per_kg >= w[0].best_power_to_weight_kw_per_kg);
    }
}

#[test]
fn a_dense_grid_search_never_beats_the_certified_bound() {
    let c = Constants::default();
    let g = small_grid(&c);
    for (vars, per_axis) in [("d,pg,nu", 9), ("d,nu", 41), ("pg", 201)] {
        let r = run(&g, &c, vars, PlannerKind::Dp, &CertifySettings::default());
        assert!(r.converged, "{vars}: {r:?}");
        assert!(r.gap <= 1e-3, "{vars}: gap {}", r.gap);
        check_consistent(&c, vars, &r);
        let fresh = exact(&g, &c, vars, PlannerKind::Dp, &r.best.design);
        assert_eq!(r.best.power_to_weight_kw_per_kg, fresh, "{vars}: best is an exact value");
        let searched = grid_search(&g, &c, vars, PlannerKind::Dp, per_axis);
        assert!(searched <= r.upper_bound_kw_per_kg, "{vars}: grid {searched:e} > bound");
        assert!(searched <= r.best.power_to_weight_kw_per_kg * (1.0 + 1e-3), "{vars}");
    }
}

#[test]
fn a_tiny_box_limit_stops_early_with_a_valid_bound() {
    let c = Constants::default();
    let g = small_grid(&c);
    let vars = "d,pg,nu";
    let full = run(&g, &c, vars, PlannerKind::Dp, &CertifySettings::default());
    for max_boxes in [1, 2, 9, 40] {
        let settings = CertifySettings { max_boxes, ..Default::default() };
        let r = run(&g, &c, vars, PlannerKind::Dp, &settings);
        assert!(!r.converged && r.stopped_by == StopReason::BoxLimit, "{max_boxes}");
        assert!(r.boxes <= max_boxes && r.boxes + 2 > max_boxes, "{} boxes", r.boxes);
        assert!(r.gap > 1e-3, "stopped before the gap closed: {}", r.gap);
        check_consistent(&c, vars, &r);
        assert!(r.upper_bound_kw_per_kg >= full.best.power_to_weight_kw_per_kg, "still a bound");
        assert!(r.upper_bound_kw_per_kg >= full.upper_bound_kw_per_kg);
    }
}

#[test]
fn same_result_on_one_and_two_threads() {
    let c = Constants::default();
    let g = small_grid(&c);
    for (vars, settings) in [
        ("d,pg,nu", CertifySettings::default()),
        ("d,pg,nu", CertifySettings { max_boxes: 101, batch_boxes: 3, ..Default::default() }),
        ("d,pg,nu,cable", CertifySettings { tolerance: 1e-4, ..Default::default() }),
        ("d,pg,nu,cable", CertifySettings { gradient_seed: false, ..Default::default() }),
    ] {
        let on = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let mut r = pool.install(|| run(&g, &c, vars, PlannerKind::Dp, &settings));
            r.wall_s = 0.0;
            r
        };
        let one = on(1);
        assert!(one.boxes > 1, "{vars}: the search split boxes");
        assert_eq!(one, on(2), "{vars}");
    }
}

/// `certify --threads 1` and `--threads 2` report the same certificate: the same boxes, bounds,
/// counts and best design (wall times aside).
#[test]
fn the_command_gives_the_same_certificate_on_one_and_two_threads() {
    let on = |threads: &str| {
        let args = ["certify", "--vars", "d,pg,nu,cable", "--depths", "9", "--json", "--threads"];
        let out = common::binary::octcd(&[&args[..], &[threads]].concat());
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let mut r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        r["wall_s"] = 0.into();
        r
    };
    let one = on("1");
    assert!(one["boxes"].as_u64().unwrap() > 1 && one["converged"] == true, "{one}");
    assert_eq!(one, on("2"));
}

#[test]
fn mpc_objective_reports_exact_mpc_values_and_where_the_bound_holds() {
    let c = Constants::default();
    let g = small_grid(&c);
    let mpc = PlannerKind::Mpc { horizon_steps: 2 };
    let r = run(&g, &c, "d,pg,nu", mpc, &CertifySettings::default());
    assert_eq!((r.objective.name(), r.horizon), ("mpc", 2));
    assert!(r.converged && r.gap <= 1e-3);
    check_consistent(&c, "d,pg,nu", &r);
    assert_eq!(r.best.power_to_weight_kw_per_kg, exact(&g, &c, "d,pg,nu", mpc, &r.best.design));
    // Hourly steps: the slew limit (2.68 per hour) never binds, so the bound covers MPC.
    assert!(!r.slew_limit_may_bind);
    assert_eq!(r.best_slew_overrides, 0);

    // At 15-minute steps with fast changes it can bind, and the certificate says so.
    let speeds: Vec<Vec<f64>> = (0..16)
        .map(|k| (0..5).map(|j| 0.9 + 1.4 * ((3 * k + 2 * j) % 5) as f64 / 4.0).collect())
        .collect();
    let quarter = grid(&c, &speeds, 0.25);
    let cells = Cells::new(&quarter, &c, &c.base_design());
    assert!(cells.slew_may_bind.iter().any(|&b| b), "the data make the slew limit bind");
    let r = run(&quarter, &c, "d", mpc, &CertifySettings::default());
    assert!(r.slew_limit_may_bind);
    let best_cells = Cells::new(&quarter, &c, &r.best.design);
    assert_eq!(
        r.best_slew_overrides,
        evaluate(&best_cells, &mpc.planner().plan(&best_cells).unwrap()).slew_overrides
    );
}

#[test]
fn seeds_join_the_incumbent() {
    // P/m_t rises with d over the whole box, so the optimum is d = 22 m.
    let c = Constants::default();
    let g = small_grid(&c);
    let space = DesignSpace::new(&c, "d".parse().unwrap());
    let seed = c.base_design().with(DesignVar::RotorDiameter, 22.0);
    let plain = CertifySettings { gradient_seed: false, ..Default::default() };
    let go = |seeds: &[Design], settings: &CertifySettings| {
        certify(&g, &c, &space, PlannerKind::Dp, seeds, settings, &mut |_| {}).unwrap()
    };
    // With the root alone, the seed is the incumbent (it comes first among equals).
    let root = go(&[seed], &CertifySettings { max_boxes: 1, ..plain });
    assert_eq!(root.best.design, seed);
    let r = go(&[seed], &plain);
    assert_eq!(r.best.design, seed);
    assert!(r.converged);
    let unseeded = go(&[], &plain);
    assert!(r.boxes <= unseeded.boxes, "a better incumbent prunes sooner");
    assert!(unseeded.best.power_to_weight_kw_per_kg <= r.best.power_to_weight_kw_per_kg);
}

/// Bug: `certify`'s progress showed "0 inner solves" for the whole run. A problem given a
/// counter counts its searches' evaluations on it as they happen, and each certificate still
/// counts its own search only.
#[test]
fn a_shared_counter_counts_the_search_as_it_runs() {
    let c = Constants::default();
    let g = small_grid(&c);
    let space = DesignSpace::new(&c, VarSet::paper());
    let counter = octcd::codesign::Counter::default();
    let problem = octcd::codesign::certify::CertifyProblem::new(&g, &c, &space, PlannerKind::Dp)
        .unwrap()
        .with_counter(counter.clone());
    let settings = CertifySettings { max_boxes: 41, ..Default::default() };
    let mut during = Vec::new();
    let first = problem.certify(&[], &settings, &mut |_| during.push(counter.get())).unwrap();
    assert!(during.last().is_some_and(|&n| n > 1), "counted while running: {during:?}");
    assert!(during.windows(2).all(|w| w[0] <= w[1]), "{during:?}");
    assert_eq!(counter.get(), first.inner_evaluations);
    let second = problem.certify(&[], &settings, &mut |_| {}).unwrap();
    assert_eq!(second.inner_evaluations, first.inner_evaluations, "its own search only");
    assert_eq!(counter.get(), first.inner_evaluations + second.inner_evaluations);
}

#[test]
fn progress_hook_sees_the_history() {
    let c = Constants::default();
    let g = small_grid(&c);
    let space = DesignSpace::new(&c, VarSet::paper());
    let mut seen = Vec::new();
    let r = certify(&g, &c, &space, PlannerKind::Dp, &[], &CertifySettings::default(), &mut |p| {
        seen.push((p.boxes, p.upper_bound_kw_per_kg, p.best_power_to_weight_kw_per_kg))
    })
    .unwrap();
    let history: Vec<_> = r
        .history
        .iter()
        .map(|h| (h.boxes, h.upper_bound_kw_per_kg, h.best_power_to_weight_kw_per_kg))
        .collect();
    assert_eq!(seen, history);
    assert!(seen.len() > 2);
}

#[test]
fn bad_settings_and_inputs_are_errors_naming_them() {
    let c = Constants::default();
    let g = small_grid(&c);
    let space = DesignSpace::new(&c, VarSet::paper());
    let go =
        |c: &Constants, space: &DesignSpace, planner, seeds: &[Design], s: &CertifySettings| {
            certify(&g, c, space, planner, seeds, s, &mut |_| {}).unwrap_err()
        };
    let dp = PlannerKind::Dp;
    let setting = |e: CertifyError| match e {
        CertifyError::Setting(s) => s.field,
        other => panic!("not a setting error: {other}"),
    };
    let d = CertifySettings::default();
    for (s, name) in [
        (CertifySettings { tolerance: 0.0, ..d }, "tolerance"),
        (CertifySettings { tolerance: f64::NAN, ..d }, "tolerance"),
        (CertifySettings { tolerance: -1e-3, ..d }, "tolerance"),
        (CertifySettings { tolerance: f64::INFINITY, ..d }, "tolerance"),
        (CertifySettings { max_boxes: 0, ..d }, "max_boxes"),
        (CertifySettings { time_limit_s: f64::NAN, ..d }, "time_limit_s"),
        (CertifySettings { time_limit_s: 0.0, ..d }, "time_limit_s"),
        (CertifySettings { batch_boxes: 0, ..d }, "batch_boxes"),
    ] {
        let e = go(&c, &space, dp, &[], &s);
        assert!(e.to_string().starts_with(&format!("certify.{name}")), "{e}");
        assert_eq!(setting(e), name);
    }
    let e = go(&c, &space, PlannerKind::Mpc { horizon_steps: 0 }, &[], &d);
    assert_eq!(setting(e), "horizon_steps");

    let negative = Constants { min_fill_fraction: -0.1, ..c.clone() };
    match go(&negative, &space, dp, &[], &d) {
        CertifyError::Setting(e) => {
            assert_eq!((e.table, e.field), ("constants", "min_fill_fraction"))
        }
        other => panic!("{other}"),
    }
    let broken = Constants { power_coefficient: f64::NAN, ..c.clone() };
    assert!(matches!(
        go(&broken, &space, dp, &[], &d),
        CertifyError::Setting(e) if e.table == "constants"
    ));

    let outside = c.base_design().with(DesignVar::RotorDiameter, 30.0);
    let nan = c.base_design().with(DesignVar::TankVolume, f64::NAN);
    for (seeds, bad_var) in [(vec![c.base_design(), outside], "d"), (vec![nan], "nu")] {
        match go(&c, &space, dp, &seeds, &d) {
            CertifyError::SeedOutsideBox { var, .. } => assert_eq!(var, bad_var),
            other => panic!("{other}"),
        }
    }
    // A held variable must stay at base.
    let d_only = DesignSpace::new(&c, "d".parse().unwrap());
    let moved = c.base_design().with(DesignVar::GeneratorRating, 600.0);
    assert!(matches!(
        go(&c, &d_only, dp, &[moved], &d),
        CertifyError::SeedOutsideBox { var: "pg", .. }
    ));

    let flat = DesignSpace {
        lower: common::paper(&c, [20.0, 70.0, 3.0]),
        upper: common::paper(&c, [20.0, 770.0, 34.0]),
        ..space.clone()
    };
    assert!(matches!(go(&c, &flat, dp, &[], &d), CertifyError::Space { var: "d", .. }));
    let zero = DesignSpace { lower: common::paper(&c, [0.0, 70.0, 3.0]), ..space.clone() };
    assert!(matches!(go(&c, &zero, dp, &[], &d), CertifyError::Space { var: "d", .. }));

    let mut holes = g.clone();
    holes.speed_m_s[5] = f64::NAN;
    let e = certify(&holes, &c, &space, dp, &[], &d, &mut |_| {}).unwrap_err();
    assert!(matches!(e, CertifyError::GridSpeed { step: 0, depth: 5, .. }), "{e}");
    let mut ragged = g.clone();
    ragged.speed_m_s.pop();
    let e = certify(&ragged, &c, &space, dp, &[], &d, &mut |_| {}).unwrap_err();
    assert!(matches!(e, CertifyError::GridShape { .. }), "{e}");
}

/// A grid of one depth `depth_m` (as `--planner hold` plans on, [`SpeedGrid::held`]) with the
/// `speeds` of its steps.
fn held_grid(depth_m: f64, speeds: Vec<f64>, dt_h: f64) -> SpeedGrid {
    SpeedGrid { depths_m: vec![depth_m], dt_h, speed_m_s: speeds }
}

/// The fixed-depth value of `x` (kW, kW/kg): the one path of a held grid, evaluated exactly.
fn held_value(g: &SpeedGrid, c: &Constants, x: &Design) -> (f64, f64) {
    let cells = Cells::new(g, c, x);
    let p = evaluate(&cells, &vec![0; cells.steps]).mean_net_power_kw;
    (p, p / c.mass(x).total_kg)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Issue 30: a turbine held at one depth is co-designed and certified on its grid of one
    /// depth. There the DP's path is the held one, and every bound of the search covers the
    /// best fixed-depth P/m_t of a dense sampling of random boxes, the cable's reach (above or
    /// below the depth held) active in half of them, on hourly and 15-minute steps.
    #[test]
    fn on_one_held_depth_each_bound_covers_dense_sampling_of_the_box(
        speeds in proptest::collection::vec(0.2..2.4f64, 1..=6),
        dt_h in prop_oneof![Just(1.0), Just(0.25)],
        depth_m in 50.0..150.0f64,
        fills in fill_bounds(),
        (a, b) in reach_box(),
        fractions in proptest::collection::vec(per_var(0.0..1.0), 16),
    ) {
        let c = constants_with(fills);
        let g = held_grid(depth_m, speeds, dt_h);
        let (lower, upper) = design_box(&c, &a, &b);
        let mut xs = dense(&lower, &upper, 3);
        xs.extend(samples(&lower, &upper, &fractions));
        for x in &xs {
            let (held, dp) = (held_value(&g, &c, x).0, dp_value(&Cells::new(&g, &c, x)));
            prop_assert!((held - dp).abs() <= RELATIVE_SLACK * (1.0 + dp.abs()), "{held} vs DP {dp}");
        }
        let (best, at) = xs
            .iter()
            .map(|x| (held_value(&g, &c, x).1, *x))
            .fold((f64::NEG_INFINITY, xs[0]), |m, n| if n.0 > m.0 { n } else { m });
        let slack = RELATIVE_SLACK * best.abs();
        let bound = BoxBound::new(&g, &c, &c.design_box()).unwrap();
        let mut work = BoundWork::default();
        let step = bound.step_bound(&lower, &upper, &mut work);
        prop_assert!(step >= best - slack, "step bound {step:e} < {best:e} at {at:?}");
        let whole = bound.power_to_weight_bound(&lower, &upper, &mut work);
        prop_assert!(whole >= best - slack, "box bound {whole:e} < {best:e} at {at:?}");
        let own = bound.anchor(&lower, &upper, &mut work);
        let anchored = bound.anchored_bound(&lower, &upper, &own, &mut work);
        prop_assert!(anchored >= best - slack, "anchored {anchored:e} < {best:e} at {at:?}");
    }
}

/// Issue 30: the certificate of a turbine held at one depth (a single-depth record) converges,
/// its best is the fixed-depth evaluation's exact value, and a dense grid search of the box by
/// that evaluation never beats its bound.
#[test]
fn the_certificate_at_a_held_depth_is_never_beaten_by_a_grid_search() {
    let c = Constants::default();
    let field = generate(&SynthSettings { days: 3.0, ..Default::default() }).unwrap();
    let g = SpeedGrid::held(&field, 80.0).unwrap();
    assert_eq!(g.depth_count(), 1);
    for (vars, per_axis) in [("d,pg,nu", 9), ("d,pg,nu,cable", 5), ("nu", 201)] {
        let r = run(&g, &c, vars, PlannerKind::Hold, &CertifySettings::default());
        assert!(r.converged && r.gap <= 1e-3, "{vars}: {r:?}");
        check_consistent(&c, vars, &r);
        let fresh = held_value(&g, &c, &r.best.design).1;
        assert_eq!(r.best.power_to_weight_kw_per_kg, fresh, "{vars}: best is the held value");
        let searched = grid_search(&g, &c, vars, PlannerKind::Hold, per_axis);
        assert!(searched <= r.upper_bound_kw_per_kg, "{vars}: grid {searched:e} > bound");
    }
}
