//! The fuzz harness of the NetCDF reader (issue 16), on stable Rust like tests/fuzz.rs: byte
//! mutations of small NetCDF-3 and NetCDF-4 fixtures (tests/data/netcdf), most of them in the
//! header where the sizes and names are, read through the path every command takes. The
//! reader must answer `Ok` or one tidy `Err` line: never panic, never take long, never hold
//! more than a bounded amount of memory whatever sizes a header declares.
//!
//! `PROPTEST_CASES=20000 cargo test --release --test fuzz_netcdf` hunts longer.

use std::time::{Duration, Instant};

use octcd::currents::{ReadOptions, Site, load_netcdf_bytes};
use proptest::prelude::*;

use crate::counting::peak_bytes;

/// The seeds: a CF mooring (CDF-1), a height axis (CDF-2), CDF-5, HYCOM's packed shorts and a
/// dolfyn ADCP (NetCDF-4).
fn seeds() -> Vec<(&'static str, Vec<u8>, Option<Site>)> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/netcdf/");
    let site = Some(Site { lat_deg: 26.09, lon_deg: -79.8 });
    [
        ("mooring_cf.nc", None),
        ("mooring_up.nc", None),
        ("cdf5.nc", None),
        ("hycom_glby.nc", site),
        ("adcp_down.nc", None),
    ]
    .into_iter()
    .map(|(name, site)| (name, std::fs::read(format!("{dir}{name}")).unwrap(), site))
    .collect()
}

/// One change to the bytes.
#[derive(Debug, Clone)]
enum Mutation {
    /// Set the byte at a fraction of the header region (the first 4 kB) to a value.
    Header(f64, u8),
    /// Set a byte anywhere.
    Anywhere(f64, u8),
    /// Cut the file at a fraction of its length.
    Truncate(f64),
    /// Write a 32-bit big-endian value (a size, a count, an offset) into the header.
    Word(f64, u32),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let interesting = prop_oneof![
        Just(0u32),
        Just(1),
        Just(0x7fff_ffff),
        Just(0xffff_ffff),
        Just(0x8000_0000),
        any::<u32>()
    ];
    prop_oneof![
        4 => (0.0..1.0f64, any::<u8>()).prop_map(|(f, b)| Mutation::Header(f, b)),
        2 => (0.0..1.0f64, any::<u8>()).prop_map(|(f, b)| Mutation::Anywhere(f, b)),
        1 => (0.0..1.0f64).prop_map(Mutation::Truncate),
        3 => (0.0..1.0f64, interesting).prop_map(|(f, w)| Mutation::Word(f, w)),
    ]
}

fn apply(mut bytes: Vec<u8>, mutations: &[Mutation]) -> Vec<u8> {
    for m in mutations {
        let n = bytes.len();
        if n == 0 {
            break;
        }
        let header = n.min(4096);
        match *m {
            Mutation::Header(f, b) => bytes[((f * header as f64) as usize).min(header - 1)] = b,
            Mutation::Anywhere(f, b) => bytes[((f * n as f64) as usize).min(n - 1)] = b,
            Mutation::Truncate(f) => bytes.truncate((f * n as f64) as usize),
            Mutation::Word(f, w) => {
                let at = ((f * header as f64) as usize).min(header.saturating_sub(4));
                if at + 4 <= n {
                    bytes[at..at + 4].copy_from_slice(&w.to_be_bytes());
                }
            }
        }
    }
    bytes
}

/// Generous for the dev profile: the seeds are read in milliseconds.
const SLOW: Duration = Duration::from_secs(5);

/// Most bytes a read may hold: the reader's 4 MiB chunk cache, the copy of the input, the
/// column, and the slack of a decompressor.
fn memory_bound(input: usize) -> usize {
    32 * 1024 * 1024 + 16 * input
}

fn check(name: &str, bytes: &[u8], site: Option<Site>) -> Result<(), TestCaseError> {
    let options = ReadOptions { site, ..ReadOptions::default() };
    let started = Instant::now();
    let (result, peak) = peak_bytes(|| load_netcdf_bytes(name, bytes, &options));
    prop_assert!(started.elapsed() < SLOW, "{:?} for {} bytes", started.elapsed(), bytes.len());
    prop_assert!(peak <= memory_bound(bytes.len()), "{peak} bytes held for {}", bytes.len());
    match result {
        Ok(loaded) => prop_assert!(loaded.field.validate().is_ok()),
        Err(e) => {
            let text = e.to_string();
            prop_assert!(!text.chars().any(char::is_control), "control characters in {text:?}");
            prop_assert!(text.chars().count() <= 600, "{} characters: {text}", text.len());
        }
    }
    Ok(())
}

#[test]
fn the_seeds_are_read() {
    for (name, bytes, site) in seeds() {
        let options = ReadOptions { site, ..ReadOptions::default() };
        let loaded = load_netcdf_bytes(name, &bytes, &options).unwrap();
        assert!(loaded.field.steps() >= 40, "{name}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|n| n.parse().ok()).unwrap_or(400),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn mutated_netcdf_is_read_or_rejected_cleanly(
        which in 0usize..5,
        mutations in proptest::collection::vec(mutation(), 1..6),
    ) {
        let seeds = seeds();
        let (name, bytes, site) = &seeds[which % seeds.len()];
        check(name, &apply(bytes.clone(), &mutations), *site)?;
    }
}
