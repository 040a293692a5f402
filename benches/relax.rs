//! The convex relaxation on the synthetic Florida Current (README "Speed"): the smoothed QP at
//! 720 x 17 (target <= 150 ms on one core) and 168 x 17 (target <= 30 ms), its growth with the
//! number of steps and of depths, the LP bound, and what reusing the structure saves when the
//! design changes, Clarabel's two sparse LDL solvers (qdldl, and faer with `--features faer`)
//! at 720 and 8760 steps. Every iteration solves at the next of a cycle of designs, so each
//! solve is a re-solve for a new design, as in the outer loop.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use octcd::cells::SpeedGrid;
use octcd::model::{Constants, Design, DesignVar};
use octcd::relax::{DirectSolveMethod, RelaxMode, RelaxSettings, Relaxation};
use octcd::synth::{SynthSettings, generate};
use std::hint::black_box;
use std::time::Duration;

fn grid(days: f64, depths: usize) -> SpeedGrid {
    let field = generate(&SynthSettings { days, ..Default::default() }).unwrap();
    SpeedGrid::new(&field, &Constants::default(), depths).unwrap()
}

/// Designs spread over the box, small tanks and generators included (so the caps and the
/// upper fill bound act); any other variable at base.
fn designs() -> Vec<Design> {
    let base = Constants::default().base_design();
    (0..8)
        .map(|i| {
            let f = 0.7 + 0.05 * i as f64;
            base.with(DesignVar::RotorDiameter, 20.0 * f)
                .with(DesignVar::GeneratorRating, 700.0 * (1.1 - 0.05 * i as f64))
                .with(DesignVar::TankVolume, 31.215 * f)
        })
        .collect()
}

/// Solves at the next design of the cycle each iteration.
fn cycle(relaxation: &mut Relaxation, mode: RelaxMode) -> impl FnMut() -> f64 + '_ {
    let designs = designs();
    let mut i = 0;
    move || {
        i = (i + 1) % designs.len();
        relaxation.solve(black_box(&designs[i]), mode).unwrap().value_kw
    }
}

fn relaxation(c: &mut Criterion) {
    let constants = Constants::default();
    let settings = RelaxSettings::default();

    let mut group = c.benchmark_group("relax");
    group.sample_size(20).measurement_time(Duration::from_secs(8));
    for (name, days, mode) in [
        ("smoothed/168x17", 7.0, RelaxMode::Smoothed),
        ("smoothed/720x17", 30.0, RelaxMode::Smoothed),
        ("bound/720x17", 30.0, RelaxMode::Bound),
    ] {
        let mut r = Relaxation::new(&grid(days, 17), &constants, &settings).unwrap();
        let mut solve = cycle(&mut r, mode);
        solve(); // build the solver once, outside the measurement
        group.bench_function(name, |b| b.iter(&mut solve));
    }
    group.finish();

    let mut group = c.benchmark_group("relax/smoothed_steps");
    group.sample_size(10).measurement_time(Duration::from_secs(10));
    for (steps, days) in [(168, 7.0), (720, 30.0), (2160, 90.0)] {
        let mut r = Relaxation::new(&grid(days, 17), &constants, &settings).unwrap();
        let mut solve = cycle(&mut r, RelaxMode::Smoothed);
        solve();
        group.bench_function(BenchmarkId::from_parameter(format!("{steps}x17")), |b| {
            b.iter(&mut solve)
        });
    }
    group.finish();

    let mut group = c.benchmark_group("relax/smoothed_depths");
    group.sample_size(10).measurement_time(Duration::from_secs(10));
    for depths in [9, 17, 33] {
        let mut r = Relaxation::new(&grid(30.0, depths), &constants, &settings).unwrap();
        let mut solve = cycle(&mut r, RelaxMode::Smoothed);
        solve();
        group.bench_function(BenchmarkId::from_parameter(format!("720x{depths}")), |b| {
            b.iter(&mut solve)
        });
    }
    group.finish();

    // A new design: update the kept solver's q and b (Clarabel's data-update API), build a new
    // solver from the cached matrices, or build everything from the speed grid.
    let month = grid(30.0, 17);
    let mut group = c.benchmark_group("relax/resolve_720x17");
    group.sample_size(10).measurement_time(Duration::from_secs(10));
    let mut reused = Relaxation::new(&month, &constants, &settings).unwrap();
    let mut solve = cycle(&mut reused, RelaxMode::Smoothed);
    solve();
    group.bench_function("update_data", |b| b.iter(&mut solve));
    let rebuild_settings = RelaxSettings { reuse_solver: false, ..settings.clone() };
    let mut rebuilt = Relaxation::new(&month, &constants, &rebuild_settings).unwrap();
    let mut solve = cycle(&mut rebuilt, RelaxMode::Smoothed);
    group.bench_function("new_solver_cached_matrices", |b| b.iter(&mut solve));
    let base = constants.base_design();
    group.bench_function("from_scratch", |b| {
        b.iter(|| {
            let mut r = Relaxation::new(black_box(&month), &constants, &settings).unwrap();
            r.smoothed(&base).unwrap().value_kw
        })
    });
    group.bench_function("structure_only", |b| {
        b.iter(|| Relaxation::new(black_box(&month), &constants, &settings).unwrap())
    });
    group.finish();
}

/// The smoothed solve for a new design with each of Clarabel's LDL solvers: qdldl, and faer
/// (octcd's `faer` feature) on rayon's threads (Clarabel's `max_threads = 0`, here the 2 cores)
/// and on one thread. docs/relaxation.md, LDL solver: qdldl or faer.
fn solve_methods(c: &mut Criterion) {
    let constants = Constants::default();
    let one_thread = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let methods = [
        ("qdldl", DirectSolveMethod::Qdldl, false),
        #[cfg(feature = "faer")]
        ("faer", DirectSolveMethod::Faer, false),
        #[cfg(feature = "faer")]
        ("faer_1thread", DirectSolveMethod::Faer, true),
    ];
    for (group_name, days, seconds) in
        [("relax/solve_method_720x17", 30.0, 10), ("relax/smoothed_8760x17", 365.0, 40)]
    {
        let month_or_year = grid(days, 17);
        let mut group = c.benchmark_group(group_name);
        group.sample_size(10).measurement_time(Duration::from_secs(seconds));
        for &(name, method, single) in &methods {
            let settings =
                RelaxSettings { direct_solve_method: method, ..RelaxSettings::default() };
            let mut r = Relaxation::new(&month_or_year, &constants, &settings).unwrap();
            let mut solve = cycle(&mut r, RelaxMode::Smoothed);
            let mut run = || if single { one_thread.install(&mut solve) } else { solve() };
            run();
            group.bench_function(name, |b| b.iter(&mut run));
        }
        group.finish();
    }
}

criterion_group!(benches, relaxation, solve_methods);
criterion_main!(benches);
