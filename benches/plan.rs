//! Exact planners on the synthetic Florida Current (README "Speed"): DP over a year and a month
//! of hourly steps, MPC with the paper's T = 2 over a month; 17 depths.

use criterion::{Criterion, criterion_group, criterion_main};
use octcd::cells::{Cells, SpeedGrid};
use octcd::model::Constants;
use octcd::plan::{DpPlanner, MpcPlanner};
use octcd::synth::{SynthSettings, generate};
use std::hint::black_box;

fn grid(days: f64) -> SpeedGrid {
    let field = generate(&SynthSettings { days, ..Default::default() }).unwrap();
    SpeedGrid::new(&field, &Constants::default(), 17).unwrap()
}

fn planners(c: &mut Criterion) {
    let constants = Constants::default();
    let design = constants.base_design();
    let year = grid(365.0);
    let month = grid(30.0);
    let mut dp = DpPlanner::default();
    for (name, g) in [("dp/8760x17", &year), ("dp/720x17", &month)] {
        let cells = Cells::new(g, &constants, &design);
        c.bench_function(name, |b| b.iter(|| black_box(dp.solve(black_box(&cells)))));
    }
    let cells = Cells::new(&month, &constants, &design);
    let mut mpc = MpcPlanner::new(2);
    c.bench_function("mpc_t2/720x17", |b| b.iter(|| black_box(mpc.solve(black_box(&cells)))));
    // What `timing_s.plan` covers: cells, recursion and the exact evaluation of the path.
    c.bench_function("cells+dp+evaluate/720x17", |b| {
        b.iter(|| {
            let cells = Cells::new(&month, &constants, &design);
            let path = dp.solve(&cells);
            black_box(octcd::plan::evaluate(&cells, &path))
        })
    });
}

criterion_group!(benches, planners);
criterion_main!(benches);
