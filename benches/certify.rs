//! Branch and bound to a 0.1% gap (`certify --vars d,pg,nu`), on 2 threads: the embedded default
//! data (720 hourly steps) and a 240-hour synthetic record, 17 depths, with the exact DP and
//! with MPC T = 2 as the objective; and Case IV's certificate (all four variables, the cable
//! included, 0.1%, MPC T = 2, on the default data), unseeded as `octcd certify` runs it. Prints
//! each case's boxes, gap and time once before timing.

use criterion::{Criterion, criterion_group, criterion_main};
use octcd::cells::SpeedGrid;
use octcd::codesign::certify::{CertifySettings, certify};
use octcd::codesign::{DesignSpace, VarSet};
use octcd::field::CurrentField;
use octcd::model::Constants;
use octcd::plan::PlannerKind;
use octcd::synth::{SynthSettings, generate};
use std::hint::black_box;

fn branch_and_bound(c: &mut Criterion) {
    let constants = Constants::default();
    let default = SpeedGrid::new(&CurrentField::embedded_default(), &constants, 17).unwrap();
    let field = generate(&SynthSettings { days: 10.0, ..Default::default() }).unwrap();
    let record = SpeedGrid::new(&field, &constants, 17).unwrap();
    let space = DesignSpace::new(&constants, VarSet::paper());
    let settings = CertifySettings::default();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let mpc = PlannerKind::Mpc { horizon_steps: 2 };
    let mut group = c.benchmark_group("certify_d,pg,nu");
    group.sample_size(10);
    for (name, grid, planner) in [
        ("default_720h/dp", &default, PlannerKind::Dp),
        ("default_720h/mpc_t2", &default, mpc),
        ("synth_240h/dp", &record, PlannerKind::Dp),
        ("synth_240h/mpc_t2", &record, mpc),
    ] {
        let run = || {
            pool.install(|| certify(grid, &constants, &space, planner, &[], &settings, &mut |_| {}))
                .unwrap()
        };
        let r = run();
        eprintln!(
            "{name}: {} boxes, {} exact solves, gap {:.3e}, converged {}, {:.2} s; best {:?} \
             {:.5e} kW/kg, bound {:.5e} kW/kg",
            r.boxes,
            r.inner_evaluations,
            r.gap,
            r.converged,
            r.wall_s,
            r.best.design.to_array(),
            r.best.power_to_weight_kw_per_kg,
            r.upper_bound_kw_per_kg
        );
        group.bench_function(name, |b| b.iter(|| black_box(run())));
    }
    group.finish();

    // Case IV: a fourth dimension, so one run per sample is the cost of a whole certificate.
    let all = DesignSpace::new(&constants, VarSet::all());
    let mut group = c.benchmark_group("certify_d,pg,nu,cable");
    group.sample_size(10);
    let run = || {
        pool.install(|| certify(&default, &constants, &all, mpc, &[], &settings, &mut |_| {}))
            .unwrap()
    };
    let r = run();
    eprintln!(
        "default_720h/mpc_t2 (d,pg,nu,cable): {} boxes, gap {:.3e}, converged {}, {:.2} s",
        r.boxes, r.gap, r.converged, r.wall_s
    );
    group.bench_function("default_720h/mpc_t2", |b| b.iter(|| black_box(run())));
    group.finish();
}

criterion_group!(benches, branch_and_bound);
criterion_main!(benches);
