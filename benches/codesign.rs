//! The outer loop on the embedded default data, vars d,pg,nu, MPC T = 2 (README "Co-design"):
//! the GA (population 40, 60 generations) on 1 and 2 threads, PSO, and the gradient methods.

use std::sync::Mutex;

use criterion::{Criterion, criterion_group, criterion_main};
use octcd::cells::SpeedGrid;
use octcd::codesign::methods::{Method, OptimizeSettings, run_ga, run_pso, run_smoothed};
use octcd::codesign::{Counter, DesignSpace, ExactObjective, VarSet};
use octcd::currents::CurrentField;
use octcd::model::Constants;
use octcd::plan::PlannerKind;
use octcd::relax::{RelaxSettings, Relaxation};

fn outer(c: &mut Criterion) {
    let constants = Constants::default();
    let grid = SpeedGrid::new(&CurrentField::embedded_default(), &constants, 17).unwrap();
    let space = DesignSpace::new(&constants, VarSet::all());
    let settings = OptimizeSettings::default();
    let objective = || ExactObjective {
        grid: &grid,
        constants: &constants,
        space: &space,
        planner: PlannerKind::Mpc { horizon_steps: 2 },
        counter: Counter::default(),
    };
    let mut group = c.benchmark_group("optimize");
    group.sample_size(10);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        group.bench_function(format!("ga_40x60/{threads}_threads"), |b| {
            b.iter(|| pool.install(|| run_ga(&objective(), &settings).unwrap()))
        });
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    group.bench_function("pso_40x60/2_threads", |b| {
        b.iter(|| pool.install(|| run_pso(&objective(), &settings).unwrap()))
    });
    let relaxation =
        Mutex::new(Relaxation::new(&grid, &constants, &RelaxSettings::default()).unwrap());
    for method in [Method::Lbfgs, Method::NelderMead] {
        group.bench_function(format!("{}+polish", method.name()), |b| {
            b.iter(|| run_smoothed(method, &objective(), &relaxation, &settings).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, outer);
criterion_main!(benches);
