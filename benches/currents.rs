//! Reading current data (README "Speed"): the embedded 30-day default, and a year of hourly
//! 5 m bins (8760 x 79 rows) as octcd writes it, as pandas writes it (an index column, stamps
//! without a zone) and with its rows by depth, then time (the reader sorts them).

use criterion::{Criterion, criterion_group, criterion_main};
use octcd::currents::EMBEDDED_DEFAULT_CSV;
use octcd::field::CurrentField;
use octcd::synth::{SynthSettings, generate};
use std::hint::black_box;

/// The year as pandas' `df.to_csv()` writes it: `,time,depth_m,speed_m_s` and
/// `0,2017-09-01 00:00:00,10.0,1.021`.
fn as_pandas(field: &CurrentField) -> Vec<u8> {
    let mut out = String::from(",time,depth_m,speed_m_s\n");
    let mut row = 0;
    for (k, label) in field.time_labels.iter().enumerate() {
        let stamp = label.trim_end_matches('Z').replace('T', " ");
        for (z, v) in field.bin_depths_m.iter().zip(field.speeds_at(k)) {
            out += &format!("{row},{stamp},{z:.1},{v}\n");
            row += 1;
        }
    }
    out.into_bytes()
}

/// The year's rows by depth, then time.
fn by_depth(field: &CurrentField) -> Vec<u8> {
    let mut out = String::from("time,depth_m,speed_m_s\n");
    for (b, z) in field.bin_depths_m.iter().enumerate() {
        for (k, label) in field.time_labels.iter().enumerate() {
            out += &format!("{label},{z},{:.4}\n", field.speeds_at(k)[b]);
        }
    }
    out.into_bytes()
}

fn reading(c: &mut Criterion) {
    c.bench_function("read/default_30d", |b| {
        b.iter(|| {
            CurrentField::from_csv_bytes("default", black_box(EMBEDDED_DEFAULT_CSV.as_bytes()))
                .unwrap()
        })
    });
    let field = generate(&SynthSettings { days: 365.0, ..Default::default() }).unwrap();
    let mut year = Vec::new();
    field.write_csv(&mut year).unwrap();
    let mut group = c.benchmark_group("read");
    group.sample_size(10);
    for (name, text) in [
        ("year_8760x79", year),
        ("year_8760x79_pandas", as_pandas(&field)),
        ("year_8760x79_by_depth", by_depth(&field)),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| CurrentField::from_csv_bytes("year", black_box(&text)).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, reading);
criterion_main!(benches);
