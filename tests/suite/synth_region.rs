//! `octcd synth --region` (docs/cli.md, `synth`; docs/model.md §10, "A synthetic region"): the
//! site column is the default record, the seabed shoals westward, the jet's axis meanders, the
//! file is the documented CF grid, and bad requests are refused naming the flag.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use crate::common;
use common::binary::octcd;
use netcdf_reader::{NcAttrValue, NcDimension, NcFile};
use octcd::currents::{CurrentsError, ReadOptions, SPEED_FILL, Site, load};
use octcd::field::CurrentField;
use octcd::field::{Band, RecordError, Resample};

/// The default region (30 hourly days, 11 × 11) and the default record as exact NetCDF, made
/// once by the binary for every test of this file.
fn files() -> &'static (tempfile::TempDir, PathBuf, PathBuf) {
    static FILES: OnceLock<(tempfile::TempDir, PathBuf, PathBuf)> = OnceLock::new();
    FILES.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let (region, record) = (dir.path().join("r.nc"), dir.path().join("s.nc"));
        for args in [
            vec!["synth", "--region", "--out", region.to_str().unwrap()],
            vec!["synth", "--out", record.to_str().unwrap()],
        ] {
            let out = octcd(&args);
            assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
        }
        (dir, region, record)
    })
}

fn region() -> &'static Path {
    &files().1
}

/// The column of the region at (26.09 N, `lon_deg`), with the planning band required or not.
fn column(lon_deg: f64, band: Option<Band>) -> Result<CurrentField, CurrentsError> {
    let options = ReadOptions {
        site: Some(Site { lat_deg: 26.09, lon_deg }),
        resample: Resample { band, ..Resample::default() },
        ..ReadOptions::default()
    };
    load(region(), &options).map(|loaded| loaded.field)
}

const BAND: Band = Band { min_depth_m: 50.0, max_depth_m: 150.0 };

#[test]
fn the_site_column_is_the_default_record_to_the_packing() {
    let site = column(-79.80, Some(BAND)).unwrap();
    let record = load(&files().2, &ReadOptions::default()).unwrap().field;
    assert_eq!(site.time_labels, record.time_labels);
    // The record's bins down to the site's 325 m seabed; those below it are missing.
    let kept: Vec<f64> = record.bin_depths_m.iter().copied().filter(|&z| z <= 325.0).collect();
    assert_eq!(site.bin_depths_m, kept);
    let mut worst = 0.0_f64;
    for k in 0..record.steps() {
        for (got, want) in site.speeds_at(k).iter().zip(record.speeds_at(k)) {
            worst = worst.max((got - want).abs());
        }
    }
    // Half a packing unit, and the rounding of the unpacking.
    assert!(worst <= 0.0005 + 1e-12, "largest difference {worst} m/s");
    assert!(worst > 0.0, "the packing rounds: a zero difference would mean the file is exact");
}

#[test]
fn the_seabed_shoals_westward_until_the_band_and_then_every_bin_is_lost() {
    // Two columns (0.08°) west: seabed 175 m, the band is covered, nothing below 175 m.
    let near = column(-79.88, Some(BAND)).unwrap();
    assert_eq!(near.bin_depths_m.last(), Some(&175.0));
    // Three columns west: seabed 100 m, the band is not covered.
    match column(-79.92, Some(BAND)) {
        Err(CurrentsError::Record(_, e)) => match *e {
            RecordError::BandNotCovered { deep_end: true, depth_m, .. } => {
                assert_eq!(depth_m, 100.0)
            }
            other => panic!("{other:?}"),
        },
        other => panic!("{:?}", other.map(|f| f.bin_depths_m)),
    }
    // Four columns west, 25 m of water: readable without a band, not with it.
    assert_eq!(column(-79.96, None).unwrap().bin_depths_m, [10.0, 15.0, 20.0, 25.0]);
    assert!(column(-79.96, Some(BAND)).is_err());
    // The westmost column is land.
    let text = column(-80.00, None).unwrap_err().to_string();
    assert!(text.contains("every value is missing at this grid point"), "{text}");
    // And through the binary: the planner refuses the shallow column naming the band.
    let out = octcd(&["plan", "--currents", region().to_str().unwrap(), "--site", "26.09,-79.92"]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("100 m"), "{stderr}");
}

/// The whole region as stored: packed shorts in (time, depth, lat, lon) order, and its sizes.
fn packed() -> (Vec<i16>, [usize; 4]) {
    let file = NcFile::open(region()).unwrap();
    let speed = file.variable("speed").unwrap();
    let shape: Vec<usize> = speed.dimensions().iter().map(|d| d.size as usize).collect();
    let values = file.read_variable::<i16>("speed").unwrap().into_raw_vec_and_offset().0;
    (values, [shape[0], shape[1], shape[2], shape[3]])
}

#[test]
fn the_jet_axis_meanders_across_longitude() {
    let (values, [steps, bins, rows, cols]) = packed();
    let bin_50 = 8; // 10 m + 8 × 5 m
    let row = rows / 2;
    let mut fastest_columns = std::collections::BTreeSet::new();
    for k in 0..steps {
        let at = |c: usize| values[((k * bins + bin_50) * rows + row) * cols + c];
        let fastest = (0..cols).filter(|&c| at(c) != SPEED_FILL).max_by_key(|&c| at(c)).unwrap();
        fastest_columns.insert(fastest);
    }
    // The axis is west of the site at some times, east at others.
    let site = cols / 2;
    assert!(fastest_columns.iter().any(|&c| c < site), "{fastest_columns:?}");
    assert!(fastest_columns.iter().any(|&c| c > site), "{fastest_columns:?}");
    assert!(fastest_columns.len() >= 3, "{fastest_columns:?}");
}

/// Text of attribute `name` of `attrs`.
fn text(attrs: &[netcdf_reader::NcAttribute], name: &str) -> String {
    attrs.iter().find(|a| a.name == name).unwrap().value.as_string().unwrap()
}

#[test]
fn the_file_is_the_documented_cf_grid() {
    let file = NcFile::open(region()).unwrap();
    let dims = file.dimensions().unwrap();
    let sizes = [("time", 720), ("depth", 79), ("lat", 11), ("lon", 11)];
    let want: Vec<NcDimension> = sizes
        .iter()
        .map(|&(name, size)| NcDimension { name: name.into(), size, is_unlimited: false })
        .collect();
    assert_eq!(dims, want);
    let globals = file.global_attributes().unwrap();
    assert_eq!(text(globals, "Conventions"), "CF-1.8");
    let source = text(globals, "source");
    assert!(source.contains("seed 20170901") && source.contains("11x11"), "{source}");
    assert!(text(globals, "history").contains("--region"));
    assert!(globals.iter().all(|a| a.name != "featureType"), "a grid has no featureType");

    let speed = file.variable("speed").unwrap();
    let order: Vec<&str> = speed.dimensions().iter().map(|d| d.name.as_str()).collect();
    assert_eq!(order, ["time", "depth", "lat", "lon"]);
    assert_eq!(speed.dtype(), &netcdf_reader::NcType::Short);
    assert_eq!(text(speed.attributes(), "standard_name"), "sea_water_speed");
    assert_eq!(text(speed.attributes(), "units"), "m s-1");
    let attr = |name: &str| speed.attribute(name).unwrap().value.clone();
    assert_eq!(attr("scale_factor"), NcAttrValue::Doubles(vec![0.001]));
    assert_eq!(attr("add_offset"), NcAttrValue::Doubles(vec![0.0]));
    assert_eq!(attr("_FillValue"), NcAttrValue::Shorts(vec![SPEED_FILL]));

    for (name, units, centre) in [("lat", "degrees_north", 26.09), ("lon", "degrees_east", -79.8)] {
        let var = file.variable(name).unwrap();
        assert_eq!(var.dimensions().iter().map(|d| d.name.as_str()).collect::<Vec<_>>(), [name]);
        assert_eq!(text(var.attributes(), "units"), units);
        let values = file.read_variable::<f64>(name).unwrap().into_raw_vec_and_offset().0;
        assert_eq!(values[5], centre, "the site is the middle node");
        assert!((values[6] - values[5] - 0.04).abs() < 1e-9, "{values:?}");
    }
    let time = file.variable("time").unwrap();
    assert_eq!(text(time.attributes(), "units"), "hours since 2017-09-01 00:00:00");
    assert_eq!(text(file.variable("depth").unwrap().attributes(), "positive"), "down");
}

#[test]
fn bad_region_requests_are_refused_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let nc = dir.path().join("x.nc");
    let csv = dir.path().join("x.csv");
    let (nc, csv) = (nc.to_str().unwrap(), csv.to_str().unwrap());
    for (args, flag) in [
        (vec!["--region", "--out", csv], "--out"),
        (vec!["--grid", "3x3", "--out", nc], "--grid"),
        (vec!["--region", "--grid", "0x5", "--out", nc], "--grid"),
        (vec!["--region", "--grid", "5", "--out", nc], "--grid"),
        (vec!["--region", "--grid", "202x3", "--out", nc], "--grid"),
        (vec!["--region", "--grid", "201x201", "--out", nc], "--grid"),
    ] {
        let out = octcd(&[&["synth"], args.as_slice()].concat());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.contains(flag), "{args:?}: {stderr}");
        assert!(out.stdout.is_empty());
        assert!(!Path::new(nc).exists() && !Path::new(csv).exists(), "{args:?} wrote a file");
    }
    // The too-large grid names its sizes.
    let out = octcd(&["synth", "--region", "--grid", "201x201", "--out", nc]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("720 steps × 79 bins × 201 rows × 201 columns"), "{stderr}");
}

/// Runs the binary; returns its exit status and stderr.
fn run(args: &[&str]) -> (Option<i32>, String) {
    let out = octcd(args);
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// Bug (issue 31, item 3): `plan --site -45,100` on a small grid planned the grid point
/// 17 912 km away, with exit 0 and no word of it. A grid point farther than 3 grid spacings (at
/// least 10 km) is refused, naming the distance and the flag that widens it; every planning
/// command says which point it read and how far it is, unless --quiet.
#[test]
fn a_site_far_from_the_grid_is_refused_and_the_point_read_is_said() {
    let dir = tempfile::tempdir().unwrap();
    let one = dir.path().join("one.nc");
    let args =
        ["synth", "--region", "--grid", "1x1", "--days", "2", "--out", one.to_str().unwrap()];
    assert_eq!(run(&args).0, Some(0));
    let one = one.to_str().unwrap();
    let (code, line) = run(&["plan", "--currents", one, "--site", "-45,100"]);
    assert_eq!(code, Some(2), "{line}");
    assert_eq!(line.lines().count(), 1, "{line}");
    assert!(
        line.contains("--site -45,100: the nearest grid point, 26.09, -79.8, is 17912"),
        "{line}"
    );
    assert!(
        line.contains("farther than 10 km") && line.contains("--max-site-distance-km"),
        "{line}"
    );
    // 12.2 km from the single point: past the floor, within a widened limit.
    let (code, line) = run(&["plan", "--currents", one, "--site", "26.2,-79.8"]);
    assert_eq!(code, Some(2), "{line}");
    assert!(line.contains("is 12.2 km away, farther than 10 km"), "{line}");
    for command in ["plan", "optimize", "certify", "sensitivity"] {
        let mut args = vec![command, "--currents", one, "--site", "26.2,-79.8"];
        args.extend(["--max-site-distance-km", "15", "--depths", "3"]);
        args.extend(match command {
            "optimize" => &["--method", "lbfgs"][..],
            "certify" => &["--max-boxes", "2"][..],
            "sensitivity" => &["--points", "2"][..],
            _ => &[][..],
        });
        let (code, stderr) = run(&args);
        assert!(matches!(code, Some(0) | Some(3)), "{command}: {stderr}");
        let said = "one.nc: --site 26.2,-79.8: grid point 26.09, -79.8, 12.23 km away";
        assert!(stderr.contains(said), "{command}: {stderr}");
        let (_, quiet) = run(&[&["--quiet"], &args[..]].concat());
        assert!(!quiet.contains("km away"), "{command} --quiet: {quiet}");
    }
    // On the 11 × 11 grid (0.04°, 4.0 to 4.4 km) a site past its edge is outside the grid,
    // unless the limit is given, which then alone decides.
    let region = region().to_str().unwrap();
    let (code, line) = run(&["plan", "--currents", region, "--site", "26.09,-79.5"]);
    assert_eq!(code, Some(2), "{line}");
    assert!(line.contains("outside the grid"), "{line}");
    let args = ["plan", "--currents", region, "--site", "26.09,-79.5", "--max-site-distance-km"];
    let (code, stderr) = run(&[&args[..], &["12"]].concat());
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stderr.contains("grid point 26.09, -79.6, 9.99 km away"), "{stderr}");
    let (code, line) = run(&[&args[..], &["5"]].concat());
    assert_eq!(code, Some(2), "{line}");
    assert!(line.contains("is 10 km away, farther than 5 km (--max-site-distance-km)"), "{line}");
    for (bad, said) in [("0", "must be above 0 km"), ("nan", "must be above 0 km")] {
        let (code, line) = run(&[&args[..], &[bad]].concat());
        assert_eq!(code, Some(2), "{line}");
        assert!(line.contains(said), "{bad}: {line}");
    }
    let (code, line) = run(&["plan", "--currents", region, "--max-site-distance-km", "5"]);
    assert_eq!(code, Some(2), "{line}");
    assert!(line.contains("applies only with --site"), "{line}");
}
