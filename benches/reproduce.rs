//! `octcd reproduce` on 2 threads, every certificate it makes (Case III to 0.01%, Case IV to
//! 0.1%), through the command line as a user runs it (README "Speed", issue 29's goal 3): the
//! whole study into a fresh folder, tables and figures included.
//!
//! With `OCTCD_BASE_BIN` set to another build of `octcd` (today's `main`, say), that binary's
//! `reproduce` runs once too, in this run, and both times are printed (one run: the old one
//! takes a minute, too long for criterion's samples).

use std::process::Command;
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};

/// One `reproduce` by `binary` into a fresh folder: its wall time, s.
fn reproduce(binary: &str) -> f64 {
    let dir = tempfile::tempdir().unwrap();
    let started = Instant::now();
    let out = Command::new(binary)
        .args(["reproduce", "--threads", "2", "--quiet", "--out"])
        .arg(dir.path().join("results"))
        .output()
        .unwrap_or_else(|e| panic!("{binary}: {e}"));
    let wall_s = started.elapsed().as_secs_f64();
    assert!(out.status.success(), "{binary}: {}", String::from_utf8_lossy(&out.stderr));
    wall_s
}

fn study(c: &mut Criterion) {
    let this = env!("CARGO_BIN_EXE_octcd");
    if let Ok(base) = std::env::var("OCTCD_BASE_BIN") {
        let old = reproduce(&base);
        let new = reproduce(this);
        eprintln!("reproduce, once each: today's main {old:.1} s, this build {new:.1} s");
    }
    let mut group = c.benchmark_group("reproduce");
    group.sample_size(10);
    group.bench_function("default_720h/2_threads", |b| b.iter(|| reproduce(this)));
    group.finish();
}

criterion_group!(benches, study);
criterion_main!(benches);
