//! `octcd sweep` (README "Speed", docs/cli.md "sweep"): one site's whole co-design (its column
//! read from a region file, L-BFGS + polish on the soft DP, the baseline and the exact
//! verification) on one thread, for 30-day, 90-day and one-year hourly columns and for 17 and
//! 33 planning depths, so the growth with the record and the depths comes from one run; and a
//! 4 × 4 region of 30 days through the sweep's batches on 2 threads, the journal included.

use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use octcd::currents::NetcdfAbout;
use octcd::currents::region::Region;
use octcd::request::{ModelRequest, ReadRequest, SearchRequest, SweepRequest};
use octcd::sweep::{self, DataIdentity, Journal, Shard, SweepIdentity};
use octcd::synth::{GridSize, SynthSettings, generate_region};

/// A region of `rows` × `columns` columns of `days` hourly days, written to `path`.
fn region(path: &Path, days: f64, rows: usize, columns: usize) -> Region {
    let settings = SynthSettings { days, ..SynthSettings::default() };
    let grid = generate_region(&settings, GridSize { rows, columns }).unwrap();
    let mut bytes = Vec::new();
    grid.write_netcdf(&mut bytes, &NetcdfAbout::default()).unwrap();
    std::fs::write(path, bytes).unwrap();
    Region::open(path).unwrap()
}

/// The sweep's defaults at every site, on `depths` planning depths.
fn request(path: &Path, depths: usize) -> SweepRequest {
    SweepRequest {
        read: ReadRequest { currents: Some(path.to_path_buf()), ..ReadRequest::default() },
        model: ModelRequest { depths: Some(depths), ..ModelRequest::default() },
        search: SearchRequest { threads: Some(2), ..SearchRequest::default() },
        ..SweepRequest::default()
    }
}

fn sweep_bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let mut group = c.benchmark_group("sweep/site");
    group.sample_size(10);
    // Sites per second, as criterion's throughput.
    group.throughput(Throughput::Elements(1));
    for (days, depths) in [(30.0, 17), (90.0, 17), (365.0, 17), (30.0, 33)] {
        let path = dir.path().join(format!("column_{days}.nc"));
        // One row of three columns: the middle one is the site of docs/model.md §10.
        let region = region(&path, days, 1, 3);
        let request = request(&path, depths);
        group.bench_function(format!("{days}d_{depths}_depths/1_thread"), |b| {
            b.iter(|| sweep::co_design(&region, &request, 1, (0, 1)).unwrap())
        });
    }
    group.finish();

    let mut group = c.benchmark_group("sweep/region");
    group.sample_size(10);
    group.throughput(Throughput::Elements(16));
    let path = dir.path().join("region.nc");
    let region = region(&path, 30.0, 4, 4);
    let request = request(&path, 17);
    let identity = SweepIdentity {
        octcd_version: env!("CARGO_PKG_VERSION").into(),
        data: DataIdentity::of_file(&path, "region.nc", &region.velocity, (4, 4)).unwrap(),
        settings: Default::default(),
        shard: Shard::WHOLE,
    };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let journal = dir.path().join("bench.sweep-journal.jsonl");
    group.bench_function("4x4_30d_17_depths/2_threads", |b| {
        b.iter(|| {
            let _ = std::fs::remove_file(&journal);
            let (mut j, done) = Journal::open(&journal, &identity).unwrap();
            sweep::run(&request, &region, &mut j, done, &pool, &mut |_| {}).unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, sweep_bench);
criterion_main!(benches);
