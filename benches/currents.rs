//! Reading current data (README "Speed"): the embedded 30-day default, and a year of hourly
//! 5 m bins (8760 x 79 rows).

use criterion::{Criterion, criterion_group, criterion_main};
use octcd::currents::{CurrentField, EMBEDDED_DEFAULT_CSV};
use octcd::synth::{SynthSettings, generate};
use std::hint::black_box;

fn reading(c: &mut Criterion) {
    c.bench_function("read/default_30d", |b| {
        b.iter(|| {
            CurrentField::from_csv_bytes("default", black_box(EMBEDDED_DEFAULT_CSV.as_bytes()))
                .unwrap()
        })
    });
    let mut year = Vec::new();
    generate(&SynthSettings { days: 365.0, ..Default::default() })
        .unwrap()
        .write_csv(&mut year)
        .unwrap();
    let mut group = c.benchmark_group("read");
    group.sample_size(10);
    group.bench_function("year_8760x79", |b| {
        b.iter(|| CurrentField::from_csv_bytes("year", black_box(&year)).unwrap())
    });
    group.finish();
}

criterion_group!(benches, reading);
criterion_main!(benches);
