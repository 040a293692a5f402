//! The outer loop (docs/model.md §8): every method verified exactly, bounds respected, deterministic
//! for a seed on any number of threads, and L-BFGS and BFGS + polish as good as a brute-force
//! search and as each other.

use std::sync::Mutex;

use octcd::cells::SpeedGrid;
use octcd::codesign::methods::{self, Method, MethodRun, OptimizeSettings};
use octcd::codesign::smoothed::{SoftSurrogate, Surrogate, SurrogateKind};
use octcd::codesign::{DesignSpace, ExactObjective, VarSet};
use octcd::model::{Constants, DesignBox, DesignVar};
use octcd::plan::PlannerKind;
use octcd::relax::{RelaxSettings, Relaxation};
use octcd::soft::SoftSettings;
use octcd::synth::{SynthSettings, generate};

/// Three days of hourly synthetic Florida Current on 9 depths: small enough for brute force.
fn small_grid(constants: &Constants) -> SpeedGrid {
    let field = generate(&SynthSettings { days: 3.0, ..Default::default() }).unwrap();
    SpeedGrid::new(&field, constants, 9).unwrap()
}

fn run(
    method: Method,
    grid: &SpeedGrid,
    constants: &Constants,
    space: &DesignSpace,
    settings: &OptimizeSettings,
) -> MethodRun {
    run_on(SurrogateKind::Soft, method, grid, constants, space, settings)
}

fn run_on(
    surrogate: SurrogateKind,
    method: Method,
    grid: &SpeedGrid,
    constants: &Constants,
    space: &DesignSpace,
    settings: &OptimizeSettings,
) -> MethodRun {
    let objective =
        ExactObjective::new(grid, constants, space, PlannerKind::Mpc { horizon_steps: 2 });
    let surrogate: Box<dyn Surrogate + '_> = match surrogate {
        SurrogateKind::Qp => {
            Box::new(Relaxation::new(grid, constants, &RelaxSettings::default()).unwrap())
        }
        SurrogateKind::Soft => {
            Box::new(SoftSurrogate::new(grid, constants, SoftSettings::default()).unwrap())
        }
    };
    let surrogate = Mutex::new(surrogate);
    methods::run(method, &objective, Some(&surrogate), settings).unwrap()
}

fn quick() -> OptimizeSettings {
    OptimizeSettings {
        ga_population: 16,
        ga_generations: 15,
        pso_particles: 16,
        pso_iterations: 15,
        ..Default::default()
    }
}

#[test]
fn every_method_reports_a_fresh_exact_evaluation_inside_the_box() {
    let c = Constants::default();
    let grid = small_grid(&c);
    let space = DesignSpace::new(&c, VarSet::all());
    let DesignBox { lower, upper } = c.design_box();
    for method in Method::ALL {
        let r = run(method, &grid, &c, &space, &quick());
        let fresh = ExactObjective::new(&grid, &c, &space, PlannerKind::Mpc { horizon_steps: 2 })
            .point(&r.best.design)
            .unwrap();
        assert_eq!(
            r.best,
            fresh,
            "{}: the reported best is the exact value of its design",
            method.name()
        );
        let x = r.best.design;
        assert!(
            DesignVar::ALL.into_iter().all(|v| lower[v] <= x[v] && x[v] <= upper[v]),
            "{}: {x:?} outside the box",
            method.name()
        );
        assert!(r.inner_evaluations >= r.history.last().unwrap().evaluations);
        assert!(r.history.windows(2).all(|w| w[0].best_power_to_weight_kw_per_kg <= w[1].best_power_to_weight_kw_per_kg));
        assert_eq!(
            r.history.last().unwrap().best_power_to_weight_kw_per_kg,
            r.best.power_to_weight_kw_per_kg
        );
    }
}

#[test]
fn rotor_optimum_sits_exactly_on_its_upper_bound() {
    // P grows about as d² and m_t far slower, so P/m_t rises with d over the whole box.
    let c = Constants::default();
    let grid = small_grid(&c);
    let space = DesignSpace::new(&c, "d".parse().unwrap());
    for method in Method::ALL {
        let r = run(method, &grid, &c, &space, &quick());
        assert_eq!(r.best.design.rotor_diameter_m(), 22.0, "{}", method.name());
        assert_eq!(r.best.design.generator_rating_kw(), 700.0, "held at base");
    }
}

/// The best exact P/m_t over a grid of normalized coordinates.
fn brute_force(grid: &SpeedGrid, c: &Constants, space: &DesignSpace, per_axis: usize) -> f64 {
    let objective = ExactObjective::new(grid, c, space, PlannerKind::Mpc { horizon_steps: 2 });
    let axis: Vec<f64> = (0..per_axis).map(|i| i as f64 / (per_axis - 1) as f64).collect();
    let mut points: Vec<Vec<f64>> = vec![vec![]];
    for _ in 0..space.dim() {
        points = points
            .into_iter()
            .flat_map(|p| axis.iter().map(move |&a| [p.clone(), vec![a]].concat()))
            .collect();
    }
    points
        .iter()
        .map(|u| objective.point(&space.design(u)).unwrap().power_to_weight_kw_per_kg)
        .fold(f64::MIN, f64::max)
}

#[test]
fn lbfgs_and_bfgs_with_polish_match_brute_force_in_one_and_two_variables() {
    let c = Constants::default();
    let grid = small_grid(&c);
    for (vars, per_axis) in [("d", 401), ("pg", 401), ("d,pg", 61)] {
        let space = DesignSpace::new(&c, vars.parse().unwrap());
        let best = brute_force(&grid, &c, &space, per_axis);
        for surrogate in [SurrogateKind::Soft, SurrogateKind::Qp] {
            for method in [Method::Lbfgs, Method::Bfgs] {
                let settings = OptimizeSettings::default();
                let r = run_on(surrogate, method, &grid, &c, &space, &settings);
                let found = r.best.power_to_weight_kw_per_kg;
                assert!(
                    found >= best * (1.0 - 5e-4),
                    "{vars}: {} {found:e} vs brute force {best:e}",
                    r.label()
                );
            }
        }
    }
}

/// In three variables on the small record the two do not end at the same design: BFGS (its
/// dense inverse Hessian) found P/m_t = 5.7330e-4 kW/kg, L-BFGS 5.7256e-4 (0.13% lower), so
/// the test asks BFGS to reach at least what L-BFGS reaches, inside the box.
#[test]
fn bfgs_reaches_at_least_the_optimum_of_lbfgs_in_three_variables() {
    let c = Constants::default();
    let grid = small_grid(&c);
    let space = DesignSpace::new(&c, VarSet::all());
    let settings = OptimizeSettings::default();
    let lbfgs = run(Method::Lbfgs, &grid, &c, &space, &settings);
    let bfgs = run(Method::Bfgs, &grid, &c, &space, &settings);
    let (a, b) = (lbfgs.best.power_to_weight_kw_per_kg, bfgs.best.power_to_weight_kw_per_kg);
    assert!(b >= a * (1.0 - 1e-5), "L-BFGS {a:e} vs BFGS {b:e}");
    assert!(space.coords(&bfgs.best.design).iter().all(|u| (0.0..=1.0).contains(u)));
    assert_eq!(bfgs.label(), "BFGS + polish (soft)");
    assert!(bfgs.soft_solves > 0 && bfgs.qp_solves == 0);
}

#[test]
fn same_seed_same_result_on_one_and_two_threads() {
    let c = Constants::default();
    let grid = small_grid(&c);
    let space = DesignSpace::new(&c, VarSet::all());
    for method in [Method::Ga, Method::Pso] {
        let on = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| run(method, &grid, &c, &space, &quick()))
        };
        let (one, two) = (on(1), on(2));
        assert_eq!(one.best, two.best, "{}", method.name());
        assert_eq!(one.inner_evaluations, two.inner_evaluations);
        // The same history, wall-clock times aside.
        let steps = |r: &MethodRun| -> Vec<(usize, f64)> {
            r.history.iter().map(|h| (h.evaluations, h.best_power_to_weight_kw_per_kg)).collect()
        };
        assert_eq!(steps(&one), steps(&two));
        let other_seed = run(method, &grid, &c, &space, &OptimizeSettings { seed: 99, ..quick() });
        assert_ne!(steps(&other_seed), steps(&one), "{}: the seed matters", method.name());
    }
}
