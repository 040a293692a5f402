//! The soft DP against the exact DP on the same cells (README "Speed"): value + gradient on a
//! year and a month of hourly steps, 17 depths, at the default smoothing.
//! The target is soft <= 4x the exact DP on 8760 x 17, both measured in this run.

use criterion::{Criterion, criterion_group, criterion_main};
use octcd::cells::{Cells, SpeedGrid};
use octcd::model::Constants;
use octcd::plan::{Deadline, DpPlanner};
use octcd::soft::{SoftDp, SoftSettings};
use octcd::synth::{SynthSettings, generate};
use std::hint::black_box;

fn grid(days: f64) -> SpeedGrid {
    let field = generate(&SynthSettings { days, ..Default::default() }).unwrap();
    SpeedGrid::new(&field, &Constants::default(), 17).unwrap()
}

fn soft(c: &mut Criterion) {
    let constants = Constants::default();
    let design = constants.base_design();
    for (name, g) in [("8760x17", grid(365.0)), ("720x17", grid(30.0))] {
        let cells = Cells::new(&g, &constants, &design);
        let mut dp = DpPlanner::default();
        c.bench_function(&format!("dp/{name}"), |b| {
            b.iter(|| black_box(dp.solve(black_box(&cells))))
        });
        let mut soft = SoftDp::new(SoftSettings::default()).unwrap();
        c.bench_function(&format!("soft/{name}"), |b| {
            b.iter(|| black_box(soft.solve(black_box(&cells), &constants, Deadline::NONE).unwrap()))
        });
        c.bench_function(&format!("cells+soft/{name}"), |b| {
            b.iter(|| {
                let cells = Cells::new(&g, &constants, &design);
                black_box(soft.solve(&cells, &constants, Deadline::NONE).unwrap())
            })
        });
    }
}

criterion_group!(benches, soft);
criterion_main!(benches);
