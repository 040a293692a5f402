//! Reading one water column out of a gridded NetCDF-4 file (issue 16, README "Speed").
//!
//! The target: a one-year hourly, 40-level column (8760 x 40 values) read through
//! `octcd::currents::load` with `--site` from a HYCOM-like 50 x 50 (lat, lon) file takes at most
//! 1 s, with a heap peak of at most twice the column's own data, counted as f64
//! (8760 x 40 x 8 B = 2.8 MB). The file is what a user downloads from a provider: packed int16
//! `water_u` / `water_v` (scale_factor 0.001, _FillValue -30000) on (time, depth, lat, lon),
//! 876 000 000 values per variable, 1.75 GB each as int16.
//!
//! Two layouts, one file each, generated here with the pure-Rust `netcdf-writer` (its default
//! netcdf4 feature, a dev-dependency only) into `target/bench-data/` on the first run and reused
//! afterwards (written under a temporary name and renamed, so an interrupted run leaves no half
//! file):
//!
//! - `netcdf/column_chunked_by_column`: chunks (8760, 40, 1, 1), deflate level 1 + shuffle. A
//!   provider serving time-series extraction (a rechunked "timeseries" copy) chunks so that one
//!   point's whole record is one chunk: a column costs one 700 kB chunk per variable to inflate.
//!   (8760, 40, 5, 5) would inflate 25 times the column, 17.5 MB per variable, six times the
//!   memory budget on its own.
//! - `netcdf/column_contiguous`: contiguous, no chunking, no compression (the writer supports it
//!   for NetCDF-4): the column is 350 400 values 5 kB apart in each variable.
//!
//! Before the timings, a one-off read of each file prints the heap peak (a counting global
//! allocator, as in tests/fuzz_netcdf.rs), its ratio to the column's f64 bytes, and the process's
//! peak RSS over that read (VmHWM after resetting it through /proc/self/clear_refs; mapped file
//! pages count there, heap or not).
//!
//! `cargo bench --bench netcdf`

use std::fs::File;
use std::hint::black_box;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use netcdf_writer::{
    NcAttrValue, NcFileBuilder, NcSliceInfo, NcSliceInfoElem, NcWriteFormat, NcWriteOptions,
};
use octcd::currents::{ReadOptions, Site, load};

const NT: usize = 8760;
const NZ: usize = 40;
const NY: usize = 50;
const NX: usize = 50;
/// The column's own data, counted as f64.
const COLUMN_BYTES: usize = NT * NZ * 8;

// The counting allocator the fuzz harnesses use.
#[path = "../tests/suite/common/counting.rs"]
mod counting;
use counting::{Counting, peak_bytes};

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The process's peak resident set in kB (VmHWM), if /proc says.
fn vm_hwm_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Resets VmHWM to the current RSS (Linux: "5" to /proc/self/clear_refs).
fn reset_hwm() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// The two layouts.
#[derive(Clone, Copy)]
enum Storage {
    /// Chunks (8760, 40, 1, 1), deflate level 1 + shuffle.
    ChunkedByColumn,
    /// Contiguous, uncompressed.
    Contiguous,
}

impl Storage {
    fn file_name(self) -> &'static str {
        match self {
            Storage::ChunkedByColumn => "hycom_year_50x50_chunk_8760x40x1x1_deflate1.nc",
            Storage::Contiguous => "hycom_year_50x50_contiguous.nc",
        }
    }
}

fn data_dir() -> PathBuf {
    // CARGO_TARGET_TMPDIR is <target>/tmp: the data go beside it, in <target>/bench-data.
    let tmp = Path::new(env!("CARGO_TARGET_TMPDIR"));
    tmp.parent().unwrap_or(tmp).join("bench-data")
}

/// East and north velocity in m/s at step `t`, level `z`, grid point (`y`, `x`): a core that
/// slows with depth (1.5 m/s at the surface, 0.4 at 400 m), a 12.42 h tide of +-15%, a few
/// percent across the grid, flowing north-north-east like the Florida Current.
struct Field {
    profile: Vec<f64>,
    tide: Vec<f64>,
    spatial: Vec<f64>,
    heading: Vec<(f64, f64)>,
}

impl Field {
    fn new() -> Self {
        let profile = (0..NZ).map(depth_m).map(|d| 0.4 + 1.1 * (-d / 120.0).exp()).collect();
        let tide = (0..NT)
            .map(|t| {
                let h = t as f64;
                1.0 + 0.15 * (std::f64::consts::TAU * h / 12.42).sin()
                    + 0.05 * (std::f64::consts::TAU * h / (24.0 * 30.0)).sin()
            })
            .collect();
        let spatial = (0..NY * NX)
            .map(|i| {
                let (y, x) = ((i / NX) as f64 / NY as f64, (i % NX) as f64 / NX as f64);
                1.0 + 0.06 * (std::f64::consts::PI * x).sin() - 0.03 * y
            })
            .collect();
        let heading = (0..NT)
            .map(|t| {
                let a =
                    (75.0 + 10.0 * (std::f64::consts::TAU * t as f64 / 12.42).cos()).to_radians();
                (a.cos(), a.sin())
            })
            .collect();
        Field { profile, tide, spatial, heading }
    }

    /// Packed (u, v) for one time step, [depth][lat][lon].
    fn slab(&self, t: usize, u: &mut Vec<i16>, v: &mut Vec<i16>) {
        u.clear();
        v.clear();
        let (c, s) = self.heading[t];
        for z in 0..NZ {
            let base = self.profile[z] * self.tide[t];
            for &k in &self.spatial {
                let speed = base * k;
                u.push((speed * c * 1000.0).round() as i16);
                v.push((speed * s * 1000.0).round() as i16);
            }
        }
    }
}

fn depth_m(z: usize) -> f64 {
    // 0 to 400 m, finer near the surface as HYCOM's levels are.
    let f = z as f64 / (NZ - 1) as f64;
    400.0 * f * f.sqrt()
}

fn io(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Writes the file of `storage` at `path` (through `path`.part, renamed at the end).
fn generate(storage: Storage, path: &Path) -> Result<(), String> {
    let mut nc = NcFileBuilder::new();
    let time_d = nc.add_dimension("time", NT as u64).map_err(io)?;
    let depth_d = nc.add_dimension("depth", NZ as u64).map_err(io)?;
    let lat_d = nc.add_dimension("lat", NY as u64).map_err(io)?;
    let lon_d = nc.add_dimension("lon", NX as u64).map_err(io)?;
    let text = |s: &str| NcAttrValue::Chars(s.to_string());
    nc.add_attribute("Conventions", text("CF-1.6")).map_err(io)?;
    nc.add_attribute("title", text("octcd bench: HYCOM-like year, 50 x 50")).map_err(io)?;

    let time = nc.add_variable::<f64>("time", &[time_d]).map_err(io)?;
    nc.add_variable_attribute(time, "long_name", text("Valid Time")).map_err(io)?;
    nc.add_variable_attribute(time, "units", text("hours since 2000-01-01 00:00:00"))
        .map_err(io)?;
    nc.add_variable_attribute(time, "calendar", text("gregorian")).map_err(io)?;
    nc.add_variable_attribute(time, "axis", text("T")).map_err(io)?;
    // 2023-01-01T00:00 is 8401 days after 2000-01-01.
    let hours: Vec<f64> = (0..NT).map(|t| (8401 * 24 + t) as f64).collect();
    nc.write_variable(time, &hours).map_err(io)?;

    let depth = nc.add_variable::<f64>("depth", &[depth_d]).map_err(io)?;
    nc.add_variable_attribute(depth, "long_name", text("Depth")).map_err(io)?;
    nc.add_variable_attribute(depth, "standard_name", text("depth")).map_err(io)?;
    nc.add_variable_attribute(depth, "units", text("m")).map_err(io)?;
    nc.add_variable_attribute(depth, "positive", text("down")).map_err(io)?;
    nc.add_variable_attribute(depth, "axis", text("Z")).map_err(io)?;
    let depths: Vec<f64> = (0..NZ).map(depth_m).collect();
    nc.write_variable(depth, &depths).map_err(io)?;

    let lat = nc.add_variable::<f64>("lat", &[lat_d]).map_err(io)?;
    nc.add_variable_attribute(lat, "standard_name", text("latitude")).map_err(io)?;
    nc.add_variable_attribute(lat, "units", text("degrees_north")).map_err(io)?;
    nc.add_variable_attribute(lat, "axis", text("Y")).map_err(io)?;
    let lats: Vec<f64> = (0..NY).map(|i| 26.0 + 0.04 * i as f64).collect();
    nc.write_variable(lat, &lats).map_err(io)?;

    let lon = nc.add_variable::<f64>("lon", &[lon_d]).map_err(io)?;
    nc.add_variable_attribute(lon, "standard_name", text("longitude")).map_err(io)?;
    nc.add_variable_attribute(lon, "units", text("degrees_east")).map_err(io)?;
    nc.add_variable_attribute(lon, "axis", text("X")).map_err(io)?;
    let lons: Vec<f64> = (0..NX).map(|j| 279.0 + 0.04 * j as f64).collect();
    nc.write_variable(lon, &lons).map_err(io)?;

    let dims = [time_d, depth_d, lat_d, lon_d];
    let mut velocity = |name: &str, long: &str, standard: &str| {
        let var = nc.add_variable::<i16>(name, &dims).map_err(io)?;
        nc.add_variable_attribute(var, "long_name", text(long)).map_err(io)?;
        nc.add_variable_attribute(var, "standard_name", text(standard)).map_err(io)?;
        nc.add_variable_attribute(var, "units", text("m/s")).map_err(io)?;
        nc.set_variable_fill_value::<i16>(var, -30000).map_err(io)?;
        nc.add_variable_attribute(var, "missing_value", NcAttrValue::Shorts(vec![-30000]))
            .map_err(io)?;
        nc.add_variable_attribute(var, "scale_factor", NcAttrValue::Floats(vec![0.001]))
            .map_err(io)?;
        nc.add_variable_attribute(var, "add_offset", NcAttrValue::Floats(vec![0.0])).map_err(io)?;
        if let Storage::ChunkedByColumn = storage {
            nc.set_variable_chunking(var, vec![NT as u64, NZ as u64, 1, 1]).map_err(io)?;
            nc.set_variable_deflate(var, Some(1), true).map_err(io)?;
        }
        Ok::<_, String>(var)
    };
    let u = velocity("water_u", "Eastward Water Velocity", "eastward_sea_water_velocity")?;
    let v = velocity("water_v", "Northward Water Velocity", "northward_sea_water_velocity")?;

    // Slab by slab, one time step at a time: the builder holds the variables, we hold a step.
    let field = Field::new();
    let (mut us, mut vs) = (Vec::new(), Vec::new());
    let all = |n: usize| NcSliceInfoElem::Slice { start: 0, end: n as u64, step: 1 };
    for t in 0..NT {
        field.slab(t, &mut us, &mut vs);
        let slab = NcSliceInfo {
            selections: vec![NcSliceInfoElem::Index(t as u64), all(NZ), all(NY), all(NX)],
        };
        nc.write_variable_slice(u, &slab, &us).map_err(io)?;
        nc.write_variable_slice(v, &slab, &vs).map_err(io)?;
    }

    let part = path.with_extension("nc.part");
    let file = File::create(&part).map_err(io)?;
    nc.write(BufWriter::new(file), NcWriteOptions { format: NcWriteFormat::Nc4 }).map_err(io)?;
    drop(nc);
    std::fs::rename(&part, path).map_err(io)
}

/// The file of `storage`, generated if it is not there yet.
fn data_file(storage: Storage) -> PathBuf {
    let dir = data_dir();
    let path = dir.join(storage.file_name());
    if !path.exists() {
        std::fs::create_dir_all(&dir).expect("the bench-data folder");
        let started = Instant::now();
        let (made, peak) = peak_bytes(|| generate(storage, &path));
        made.unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        println!(
            "generated {} in {:.1} s, {:.1} MB (peak heap {:.2} GB)",
            path.display(),
            started.elapsed().as_secs_f64(),
            file_mb(&path),
            peak as f64 / 1e9,
        );
    }
    path
}

fn file_mb(path: &Path) -> f64 {
    std::fs::metadata(path).map_or(f64::NAN, |m| m.len() as f64 / 1e6)
}

fn options() -> ReadOptions {
    ReadOptions { site: Some(Site { lat_deg: 27.0, lon_deg: -80.0 }), ..ReadOptions::default() }
}

fn read(path: &Path) -> octcd::currents::Loaded {
    load(path, &options()).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The crate's own part of a read: `netcdf-reader` opening the file (with octcd's 4 MiB chunk
/// cache) and reading the column of water_u and water_v unpacked and masked, as octcd asks for
/// them; the rest of a `load` is octcd's (axes, site, speed, ordering, resampling).
fn crate_alone(path: &Path) -> Duration {
    use netcdf_reader::{NcFile, NcOpenOptions};
    let started = Instant::now();
    let options = NcOpenOptions { chunk_cache_bytes: 4 << 20, ..NcOpenOptions::default() };
    let file = NcFile::open_with_options(path, options).expect("opens");
    let all = NcSliceInfoElem::Slice { start: 0, end: u64::MAX, step: 1 };
    let column = NcSliceInfo {
        selections: vec![all.clone(), all, NcSliceInfoElem::Index(25), NcSliceInfoElem::Index(25)],
    };
    for name in ["water_u", "water_v"] {
        let values = file.read_variable_slice_unpacked_masked(name, &column).expect(name);
        assert_eq!(values.len(), NT * NZ);
        black_box(values);
    }
    started.elapsed()
}

/// The one-off run: the field's shape, then the heap peak and peak RSS of one read.
fn check_and_measure(name: &str, path: &Path) {
    let loaded = read(path);
    assert_eq!(loaded.field.times_h.len(), NT, "{name}: steps");
    assert_eq!(loaded.field.bin_depths_m.len(), NZ, "{name}: bins");
    let speeds = &loaded.field.speed_m_s;
    let (lo, hi) = speeds.iter().fold((f64::MAX, f64::MIN), |(a, b), &s| (a.min(s), b.max(s)));
    assert!(lo > 0.1 && hi < 2.0, "{name}: speeds {lo}..{hi} m/s");
    drop(loaded);

    let hwm_reset = reset_hwm();
    let rss_before = vm_hwm_kb();
    let started = Instant::now();
    let (loaded, peak) = peak_bytes(|| read(path));
    let took = started.elapsed();
    let rss_after = vm_hwm_kb();
    drop(loaded);
    println!(
        "{name}: {} ({:.1} MB), one read {:.3} s, heap peak {peak} B = {:.2} x the column's \
         8760 x 40 x 8 B = {COLUMN_BYTES} B",
        path.display(),
        file_mb(path),
        took.as_secs_f64(),
        peak as f64 / COLUMN_BYTES as f64,
    );
    println!(
        "{name}: netcdf-reader alone (open + both columns) {:.3} s",
        crate_alone(path).as_secs_f64()
    );
    match (hwm_reset, rss_before, rss_after) {
        (true, Some(b), Some(a)) => {
            println!("{name}: max RSS over the read {a} kB (RSS {b} kB before it, +{} kB)", a - b)
        }
        _ => println!("{name}: max RSS not available (/proc/self/clear_refs or VmHWM)"),
    }
}

fn netcdf(c: &mut Criterion) {
    let layouts = [
        ("netcdf/column_chunked_by_column", Storage::ChunkedByColumn),
        ("netcdf/column_contiguous", Storage::Contiguous),
    ];
    let files: Vec<(&str, PathBuf)> =
        layouts.iter().map(|&(name, storage)| (name, data_file(storage))).collect();
    for (name, path) in &files {
        check_and_measure(name, path);
    }
    let mut group = c.benchmark_group("netcdf");
    group.sample_size(10).measurement_time(Duration::from_secs(10));
    for (name, path) in &files {
        let id = name.trim_start_matches("netcdf/");
        group.bench_function(id, |b| b.iter(|| read(black_box(path))));
    }
    group.finish();
}

criterion_group!(benches, netcdf);
criterion_main!(benches);
