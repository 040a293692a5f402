//! The outer loop on Case III (vars d,pg,nu, MPC T = 2, 17 depths), README "Speed": every method
//! on the embedded default record, and the GA against L-BFGS + polish (soft) on a generated year,
//! each on a pool of 2 threads (the GA on 1 thread too), so the ratios of the targets
//! come from one run.

use std::sync::Mutex;

use criterion::{Criterion, criterion_group, criterion_main};
use octcd::cells::SpeedGrid;
use octcd::codesign::methods::{Method, OptimizeSettings, run_ga, run_pso, run_smoothed};
use octcd::codesign::smoothed::{SoftSurrogate, Surrogate};
use octcd::codesign::{DesignSpace, ExactObjective, VarSet};
use octcd::field::CurrentField;
use octcd::model::Constants;
use octcd::plan::PlannerKind;
use octcd::relax::{RelaxSettings, Relaxation};
use octcd::soft::SoftSettings;
use octcd::synth::{SynthSettings, generate};

fn outer(c: &mut Criterion) {
    let constants = Constants::default();
    let default = SpeedGrid::new(&CurrentField::embedded_default(), &constants, 17).unwrap();
    let year_field = generate(&SynthSettings { days: 365.0, ..Default::default() }).unwrap();
    let year = SpeedGrid::new(&year_field, &constants, 17).unwrap();
    let space = DesignSpace::new(&constants, VarSet::paper());
    let settings = OptimizeSettings::default();
    let mpc = PlannerKind::Mpc { horizon_steps: 2 };
    let pool = |threads| rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let two = pool(2);

    let mut group = c.benchmark_group("optimize/default_720x17");
    group.sample_size(10);
    let objective = || ExactObjective::new(&default, &constants, &space, mpc);
    for threads in [1, 2] {
        let pool = pool(threads);
        group.bench_function(format!("ga_40x60/{threads}_threads"), |b| {
            b.iter(|| pool.install(|| run_ga(&objective(), &settings).unwrap()))
        });
    }
    group.bench_function("pso_40x60/2_threads", |b| {
        b.iter(|| two.install(|| run_pso(&objective(), &settings).unwrap()))
    });
    let soft = SoftSurrogate::new(&default, &constants, SoftSettings::default()).unwrap();
    let soft = Mutex::new(soft);
    let soft: &Mutex<dyn Surrogate + '_> = &soft;
    for method in [Method::Lbfgs, Method::Bfgs, Method::NelderMead] {
        group.bench_function(format!("{method}+polish_soft/2_threads"), |b| {
            b.iter(|| two.install(|| run_smoothed(method, &objective(), soft, &settings).unwrap()))
        });
    }
    let qp = Relaxation::new(&default, &constants, &RelaxSettings::default()).unwrap();
    let qp = Mutex::new(qp);
    let qp: &Mutex<dyn Surrogate + '_> = &qp;
    for method in [Method::Lbfgs, Method::Bfgs] {
        group.bench_function(format!("{method}+polish_qp/2_threads"), |b| {
            b.iter(|| two.install(|| run_smoothed(method, &objective(), qp, &settings).unwrap()))
        });
    }
    group.finish();

    let mut group = c.benchmark_group("optimize/year_8760x17");
    group.sample_size(10);
    let objective = || ExactObjective::new(&year, &constants, &space, mpc);
    group.bench_function("ga_40x60/2_threads", |b| {
        b.iter(|| two.install(|| run_ga(&objective(), &settings).unwrap()))
    });
    let soft = SoftSurrogate::new(&year, &constants, SoftSettings::default()).unwrap();
    let soft = Mutex::new(soft);
    let soft: &Mutex<dyn Surrogate + '_> = &soft;
    for method in [Method::Lbfgs, Method::Bfgs] {
        group.bench_function(format!("{method}+polish_soft/2_threads"), |b| {
            b.iter(|| two.install(|| run_smoothed(method, &objective(), soft, &settings).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, outer);
criterion_main!(benches);
