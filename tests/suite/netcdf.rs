//! The NetCDF reader against fixtures written by other writers (scipy, netCDF4-python, xarray;
//! tests/data/netcdf/make_fixtures.py) and one real dolfyn ADCP file: the numbers checked are
//! the ones the fixtures' script computed with netCDF4-python and wrote to expected.json.

use std::path::{Path, PathBuf};
use std::process::Command;

use octcd::currents::netcdf::{Attribute, NetcdfFile, Select, Source, Variable};
use octcd::currents::{CurrentsError, Loaded, RawRecord, ReadOptions, Site, load};
use octcd::field::{Band, CurrentField, RecordError, Resample};
use serde_json::Value;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/netcdf").join(name)
}

fn expected() -> Value {
    serde_json::from_str(&std::fs::read_to_string(fixture("expected.json")).unwrap()).unwrap()
}

const FLORIDA: Site = Site { lat_deg: 26.09, lon_deg: -79.8 };

fn read(name: &str, site: Option<Site>) -> Loaded {
    read_with(name, ReadOptions { site, ..ReadOptions::default() }).unwrap()
}

fn read_with(name: &str, options: ReadOptions) -> Result<Loaded, CurrentsError> {
    load(&fixture(name), &options)
}

/// The speed at `step` and depth `depth_m` of a field.
fn speed(field: &CurrentField, step: usize, depth_m: f64) -> f64 {
    let bin = field.bin_depths_m.iter().position(|&z| (z - depth_m).abs() < 1e-6).unwrap();
    field.speeds_at(step)[bin]
}

fn close(a: f64, b: f64, tol: f64) {
    assert!((a - b).abs() <= tol, "{a} vs {b}");
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

#[test]
fn hycom_short_packing_on_a_0_360_grid() {
    let e = &expected()["hycom_glby.nc"];
    let loaded = read("hycom_glby.nc", Some(FLORIDA));
    let (f, p) = (&loaded.field, &loaded.provenance);
    assert_eq!(p.format, "NetCDF-4 (HDF5)");
    let site = p.site.unwrap();
    close(site.grid.lat_deg, num(&e["nearest"]["lat"]), 1e-4);
    close(site.grid.lon_deg, num(&e["nearest"]["lon_0_360"]), 1e-4);
    close(site.distance_km, num(&e["nearest"]["distance_km"]), 1e-3);
    assert_eq!(f.steps(), 48);
    assert_eq!(f.time_labels[0], e["first_time"].as_str().unwrap());
    close(speed(f, 0, 0.0), num(&e["speed_t0_depth0_nearest"]), 2e-6);
    close(speed(f, 0, 100.0), num(&e["speed_t0_depth100_nearest"]), 2e-6);
    close(speed(f, 47, 400.0), num(&e["speed_t47_depth400_nearest"]), 2e-6);
    assert!(p.variables.iter().any(|v| v.name == "water_u" && v.role == "u"));
}

#[test]
fn a_land_point_and_a_shelf_point_are_refused_with_the_reason() {
    // The land point, lat index 3 and lon index 0 (26.2 N, 280.04 E).
    let land = Site { lat_deg: 26.2, lon_deg: -79.96 };
    let e = read_with("hycom_glby.nc", ReadOptions { site: Some(land), ..ReadOptions::default() });
    let text = e.unwrap_err().to_string();
    assert!(text.contains("every value is missing at this grid point"), "{text}");
    // The shelf point (26.04 N, 280.04 E) has data to 150 m only: a band to 250 m is refused
    // naming where they end.
    let shelf = Site { lat_deg: 26.04, lon_deg: 280.04 };
    let band = Some(Band { min_depth_m: 50.0, max_depth_m: 250.0 });
    let options = ReadOptions {
        site: Some(shelf),
        resample: Resample { band, ..Resample::default() },
        ..ReadOptions::default()
    };
    match read_with("hycom_glby.nc", options) {
        Err(CurrentsError::Record(_, e)) => match *e {
            RecordError::BandNotCovered { deep_end, depth_m, .. } => {
                assert!(deep_end);
                assert_eq!(depth_m, 150.0);
            }
            other => panic!("{other:?}"),
        },
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_grid_needs_a_site_inside_it() {
    let text = read_with("hycom_glby.nc", ReadOptions::default()).unwrap_err().to_string();
    assert!(text.contains("4 × 4 water columns") && text.contains("--site"), "{text}");
    let far = ReadOptions {
        site: Some(Site { lat_deg: 30.0, lon_deg: -79.8 }),
        ..ReadOptions::default()
    };
    let text = read_with("hycom_glby.nc", far).unwrap_err().to_string();
    assert!(text.contains("outside the grid"), "{text}");
}

#[test]
fn cmems_names_on_a_180_grid() {
    let e = &expected()["cmems.nc"];
    let loaded = read("cmems.nc", Some(FLORIDA));
    let site = loaded.provenance.site.unwrap();
    close(site.grid.lon_deg, num(&e["nearest"]["lon"]), 1e-5);
    close(site.distance_km, num(&e["nearest"]["distance_km"]), 1e-3);
    let f = &loaded.field;
    assert_eq!(f.time_labels[0], e["first_time"].as_str().unwrap());
    assert_eq!(f.bin_depths_m[0], 0.494025, "single precision depths as written");
    close(f.speeds_at(0)[0], num(&e["speed_t0_depth0_nearest"]), 2e-6);
    let last = f.bin_depths_m.len() - 1;
    close(f.speeds_at(0)[last], num(&e["speed_t0_depth_last_nearest"]), 2e-6);
}

#[test]
fn a_cf_mooring_with_flags_jitter_a_gap_and_decreasing_depths() {
    let e = &expected()["mooring_cf.nc"];
    let loaded = read("mooring_cf.nc", None);
    let (f, p, r) = (&loaded.field, &loaded.provenance, &loaded.resampling);
    assert_eq!(p.format, "NetCDF-3 classic (CDF-1)");
    // Jittered hourly records plan on 60 minutes; the missing hour is filled.
    assert_eq!(f.dt_h, 1.0);
    assert_eq!(r.profiles, 72);
    assert_eq!(f.steps(), 72, "71 records span 72 hours with the gap");
    assert!(r.filled_cells > 0 && r.resampled_cells > 0);
    assert_eq!(f.bin_depths_m.first(), Some(&20.0));
    assert!(p.conventions.iter().any(|c| c.contains("reversed")));
    assert!(p.conventions.iter().any(|c| c.contains("converted to m/s")));
    // Step 0 is record 0.
    close(speed(f, 0, 20.0), num(&e["speed_m_s_record0_depth20"]), 2e-6);
    close(speed(f, 0, 380.0), num(&e["speed_m_s_record0_depth380"]), 2e-6);
    // The flagged cells are masked, then filled: no wild value survives.
    assert!(f.speed_m_s.iter().all(|&v| v < 2.5), "a flagged value was kept");
    let flagged: Vec<&str> =
        p.conventions.iter().filter(|c| c.contains("kept flags")).map(String::as_str).collect();
    assert_eq!(flagged.len(), 2, "{flagged:?}");
    // --qc all keeps the suspect and bad values.
    let all = read_with(
        "mooring_cf.nc",
        ReadOptions { qc: Some("all".into()), ..ReadOptions::default() },
    );
    let all = all.unwrap();
    assert!(all.field.speed_m_s.iter().any(|&v| v > 2.5));
}

#[test]
fn heights_positive_up_and_the_misspelt_postive() {
    for name in ["mooring_up.nc", "mooring_postive.nc"] {
        let e = &expected()[name];
        let loaded = read(name, None);
        let f = &loaded.field;
        assert_eq!(f.bin_depths_m[0], 20.0, "{name}");
        assert_eq!(*f.bin_depths_m.last().unwrap(), 380.0);
        close(speed(f, 0, 20.0), num(&e["speed_t0_depth20"]), 2e-6);
        close(speed(f, 0, 380.0), num(&e["speed_t0_depth380"]), 2e-6);
        assert_eq!(f.time_labels[0], e["first_time"].as_str().unwrap());
    }
    let p = read("mooring_postive.nc", None).provenance;
    assert!(p.conventions.iter().any(|c| c.contains("postive (sic) = up")), "{p:?}");
}

#[test]
fn cdf5_with_plain_names() {
    let e = &expected()["cdf5.nc"];
    let loaded = read("cdf5.nc", None);
    assert_eq!(loaded.provenance.format, "NetCDF-3 64-bit data (CDF-5)");
    close(speed(&loaded.field, 0, 5.0), num(&e["speed_t0_depth5"]), 2e-6);
    close(speed(&loaded.field, 47, 95.0), num(&e["speed_t47_depth95"]), 2e-6);
}

#[test]
fn a_downward_looking_adcp_places_bins_below_the_instrument() {
    let loaded = read("adcp_down.nc", None);
    let c = loaded.provenance.conventions.join("; ");
    assert!(c.contains("depth(t) + range"), "{c}");
    // Bins start near the instrument's ~10 m plus the first 2 m cell.
    let top = loaded.field.bin_depths_m[0];
    assert!((11.0..15.0).contains(&top), "{top}");
    close(loaded.field.dt_h, 10.0 / 60.0, 1e-9);
}

#[test]
fn the_real_sequim_bay_adcp_looks_up_from_the_bed() {
    let e = &expected()["adcp.ENU.b1.20200815.nc"];
    let loaded = read("adcp.ENU.b1.20200815.nc", None);
    let (f, p) = (&loaded.field, &loaded.provenance);
    let c = p.conventions.join("; ");
    assert!(c.contains("looks up") && c.contains("depth(t) − range"), "{c}");
    assert_eq!(loaded.resampling.profiles, e["n_time"].as_u64().unwrap() as usize);
    assert!(f.time_labels[0].starts_with("2020-08-15T00:22:30.00103"), "{}", f.time_labels[0]);
    close(f.dt_h, 5.0 / 60.0, 1e-9);
    // Below the water depth's low point (7.97 m at low tide) every kept bin is under water.
    assert!(f.bin_depths_m.iter().all(|&z| z >= 0.0));
    assert!(f.speed_m_s.iter().all(|&v| (0.0..3.0).contains(&v)));
}

/// One refusal: the file, the variable (if any) and a phrase of the reason.
fn refused(name: &str, site: Option<Site>, phrase: &str) {
    let e = read_with(name, ReadOptions { site, ..ReadOptions::default() }).unwrap_err();
    let text = e.to_string();
    assert!(text.contains(name), "{text}");
    assert!(text.contains(phrase), "{name}: {text}");
    assert!(!text.contains('\n') && text.chars().count() < 600, "{text}");
}

#[test]
fn bad_files_are_refused_naming_file_variable_and_reason() {
    refused("not_netcdf.nc", None, "is not NetCDF");
    refused("truncated.nc", Some(FLORIDA), "water_v");
    refused("truncated3.nc", None, "cannot be read as NetCDF");
    refused("plain_hdf5.nc", None, "no velocity variable");
    refused("adcp_beam.nc", None, "coord_sys");
    refused("adcp_allnan.nc", None, "variable `vel`: every value is missing");
    refused("adcp_nodepth.nc", None, "no `depth` variable");
    refused("no_velocity.nc", None, "temperature, salinity");
    refused("two_eastward.nc", None, "`u_total` and `u_detided`");
    refused("bad_units.nc", None, "`knots`");
    refused("bad_calendar.nc", None, "`noleap`");
    refused("wrong_dims.nc", None, "none is depth");
    refused("big_dims.nc", None, "2147483647 records");
}

#[test]
fn csv_flags_are_refused_for_netcdf_and_netcdf_flags_for_csv() {
    let columns = ReadOptions { columns: Some(Default::default()), ..ReadOptions::default() };
    let text = read_with("cdf5.nc", columns).unwrap_err().to_string();
    assert!(text.starts_with("--columns: applies to CSV data only"), "{text}");
    let bin = env!("CARGO_BIN_EXE_octcd");
    let out = Command::new(bin).args(["plan", "--site", "26,-80"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--site: applies to NetCDF data only"), "{err}");
}

#[test]
fn every_command_reads_netcdf_and_currents_writes_what_the_planners_see() {
    let bin = env!("CARGO_BIN_EXE_octcd");
    let dir = tempfile::tempdir().unwrap();
    let nc = fixture("mooring_cf.nc");
    let nc = nc.to_str().unwrap();
    let plan = Command::new(bin).args(["plan", "--currents", nc, "--json"]).output().unwrap();
    assert_eq!(plan.status.code(), Some(0), "{}", String::from_utf8_lossy(&plan.stderr));
    let report: Value = serde_json::from_slice(&plan.stdout).unwrap();
    assert_eq!(report["steps"], 72);
    // `currents --json` parses, and --out writes CSV and NetCDF that read back the same.
    let csv = dir.path().join("field.csv");
    let out_nc = dir.path().join("field.nc");
    for out in [&csv, &out_nc] {
        let run = Command::new(bin)
            .args(["currents", "--currents", nc, "--json", "--out"])
            .arg(out)
            .output()
            .unwrap();
        assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
        let summary: Value = serde_json::from_slice(&run.stdout).unwrap();
        assert_eq!(summary["format"], "NetCDF-3 classic (CDF-1)");
        assert_eq!(summary["steps"], 72);
        assert_eq!(summary["bins"].as_array().unwrap().len(), 10);
        assert!(summary["filled_cells"].as_u64().unwrap() > 0);
    }
    let original = read("mooring_cf.nc", None).field;
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(
        text.starts_with("time,depth_m,speed_m_s\n2019-03-01T00:00:00Z,20,"),
        "{}",
        &text[..80]
    );
    let back_csv = load(&csv, &ReadOptions::default()).unwrap().field;
    let back_nc = load(&out_nc, &ReadOptions::default()).unwrap().field;
    for back in [&back_csv, &back_nc] {
        assert_eq!(back.bin_depths_m, original.bin_depths_m);
        assert_eq!(back.steps(), original.steps());
        for (a, b) in back.speed_m_s.iter().zip(&original.speed_m_s) {
            close(*a, *b, 5.1e-5); // the CSV's four decimals
        }
    }
    assert_eq!(back_nc.time_labels[1], "2019-03-01T01:00:00Z");
    // --out naming the input itself is refused before anything is written.
    let copy = dir.path().join("in.nc");
    std::fs::copy(nc, &copy).unwrap();
    let run = Command::new(bin)
        .args(["currents", "--currents"])
        .arg(&copy)
        .arg("--out")
        .arg(&copy)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    assert_eq!(std::fs::read(&copy).unwrap(), std::fs::read(nc).unwrap());
}

/// Bug (the `--step-minutes 30` case): a record whose every bin had a gap too long was refused with
/// `every value is missing`, not with the first bin's gap.
#[test]
fn the_reading_flags_are_checked_and_applied() {
    let bin = env!("CARGO_BIN_EXE_octcd");
    let nc = fixture("mooring_cf.nc");
    let run = |args: &[&str]| {
        let out = Command::new(bin)
            .arg("currents")
            .arg("--currents")
            .arg(&nc)
            .args(args)
            .output()
            .unwrap();
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stdout).into_owned(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    for (args, phrase) in [
        (&["--max-gap", "169"][..], "--max-gap: 169 steps, more than the limit of 168"),
        (&["--step-minutes", "0"][..], "--step-minutes 0"),
        (&["--site", "91,0"][..], "latitude `91` must be a number from -90 to 90"),
        (&["--site", "26"][..], "expected LAT,LON"),
        (&["--qc", "good,,bad"][..], "--qc"),
        (&["--qc", "excellent"][..], "excellent"),
        (&["--columns", "time=t"][..], "--columns: applies to CSV data only"),
    ] {
        let (code, _, err) = run(args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(phrase), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    // --step-minutes 30 doubles the steps; the missing hour is then 3 steps, filled with
    // --max-gap 3. --qc keeps the suspect values it names.
    // Every bin then has a gap longer than --max-gap 2: `currents` shows the file, each bin
    // with its reason (issue 30), and says it makes no field.
    let (code, out, err) = run(&["--step-minutes", "30"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        out.contains("field        none: no bin is usable: 20 m (no data from 2019-03-02T05:59:15"),
        "{out}"
    );
    let (code, out, _) = run(&["--step-minutes", "30", "--max-gap", "3", "--json"]);
    assert_eq!(code, Some(0));
    let summary: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(summary["steps"], 144);
    assert_eq!(summary["planning_step_minutes"], 30.0);
    let (code, out, _) = run(&["--qc", "good,probably_good,suspect", "--json"]);
    assert_eq!(code, Some(0));
    let summary: Value = serde_json::from_str(&out).unwrap();
    let conventions = summary["conventions"].to_string();
    assert!(conventions.contains("kept flags good, probably_good, suspect"), "{conventions}");
}

/// A file's every variable copied into memory, raw: a [`Source`] as a host hands one over.
struct Copied {
    format: String,
    variables: Vec<Variable>,
    globals: Vec<Attribute>,
    /// Each variable's raw values whole, in C order (empty when they cannot be read).
    raw: Vec<Vec<f64>>,
    strings: Vec<Option<Vec<String>>>,
}

impl Copied {
    fn of(path: &Path) -> Copied {
        let file = NetcdfFile::open(path).unwrap();
        let variables = file.variables().unwrap().to_vec();
        let whole = |v: &Variable| -> Vec<Select> {
            v.dimensions.iter().map(|d| Select::Range(0..d.size)).collect()
        };
        let raw =
            variables.iter().map(|v| file.read_raw(v, &whole(v)).unwrap_or_default()).collect();
        let strings = variables.iter().map(|v| file.read_strings(v).ok()).collect();
        let globals = file.global_attributes().to_vec();
        Copied { format: file.format(), variables, globals, raw, strings }
    }
}

impl Source for Copied {
    fn format(&self) -> String {
        self.format.clone()
    }

    fn variables(&self) -> Result<&[Variable], String> {
        Ok(&self.variables)
    }

    fn global_attributes(&self) -> &[Attribute] {
        &self.globals
    }

    fn read_raw(&self, variable: &Variable, selection: &[Select]) -> Result<Vec<f64>, String> {
        let k = self.variables.iter().position(|v| v.name == variable.name).unwrap();
        let sizes: Vec<u64> = variable.dimensions.iter().map(|d| d.size).collect();
        // Every index the selection takes, in C order, as offsets into the whole array.
        let mut offsets = vec![0u64];
        for (select, size) in selection.iter().zip(&sizes) {
            let indices: Vec<u64> = match select {
                Select::Index(i) => vec![*i],
                Select::Range(r) => r.clone().collect(),
            };
            offsets =
                offsets.iter().flat_map(|o| indices.iter().map(move |i| o * size + i)).collect();
        }
        Ok(offsets.iter().map(|&o| self.raw[k][o as usize]).collect())
    }

    fn read_strings(&self, variable: &Variable) -> Result<Vec<String>, String> {
        let k = self.variables.iter().position(|v| v.name == variable.name).unwrap();
        self.strings[k].clone().ok_or_else(|| "not text".to_string())
    }
}

/// The reader runs on any source of variables: a file's variables copied into memory read as
/// the file itself, bit for bit, the site picked and the column sliced from the copy, and a
/// file the reader refuses is refused the same way.
#[test]
fn a_source_in_memory_reads_as_the_file_it_holds() {
    let cases = [
        ("hycom_glby.nc", Some(FLORIDA)),
        ("cmems.nc", Some(FLORIDA)),
        ("mooring_cf.nc", None),
        ("mooring_up.nc", None),
        ("mooring_postive.nc", None),
        ("cdf5.nc", None),
        ("adcp_down.nc", None),
        ("adcp.ENU.b1.20200815.nc", None),
        ("adcp_nodepth.nc", None),
        ("adcp_allnan.nc", None),
        ("bad_units.nc", None),
        ("bad_calendar.nc", None),
        ("two_eastward.nc", None),
        ("wrong_dims.nc", None),
        ("no_velocity.nc", None),
    ];
    for (name, site) in cases {
        let options = ReadOptions { site, ..ReadOptions::default() };
        let path = fixture(name);
        let by_file = RawRecord::read(&path, &options);
        let label = octcd::input::escape(&path.display().to_string());
        let by_copy = RawRecord::from_source(&label, &Copied::of(&path), &options);
        match (by_file, by_copy) {
            (Ok(file), Ok(copy)) => {
                let (a, b) = (&file.profiles, &copy.profiles);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&a.times_h), bits(&b.times_h), "{name}");
                assert_eq!(bits(&a.bin_depths_m), bits(&b.bin_depths_m), "{name}");
                assert_eq!(bits(&a.speed_m_s), bits(&b.speed_m_s), "{name}");
                assert_eq!(file.provenance, copy.provenance, "{name}");
            }
            (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{name}"),
            (a, b) => panic!("{name}: the file gave {:?}, the copy {:?}", a.err(), b.err()),
        }
    }
}

// ---- Issue 31 (items 4 and 11): reader ambiguities and messages, H1's block. ----

mod issue31_reader {
    use netcdf_writer::{NcAttrValue, NcFileBuilder, NcWriteFormat, NcWriteOptions};
    use octcd::currents::region::Region;
    use octcd::currents::{ReadOptions, load_netcdf_bytes};

    use super::fixture;

    /// A variable over (time, depth) to write: its name and attributes.
    struct Var {
        name: &'static str,
        attrs: Vec<(&'static str, NcAttrValue)>,
    }

    fn text(s: &str) -> NcAttrValue {
        NcAttrValue::Chars(s.into())
    }

    fn var(name: &'static str) -> Var {
        Var { name, attrs: vec![] }
    }

    /// `time(time)` in hours, `depth(depth)` positive down and `vars` over (time, depth), each
    /// variable's values a smooth current; `times` may be 0 (an unlimited time with no
    /// record). Dimensions and variables may be group paths (`obs/time`) in NetCDF-4.
    fn file(times: usize, prefix: &str, vars: Vec<Var>, format: NcWriteFormat) -> Vec<u8> {
        let depths = [20.0, 60.0, 100.0, 140.0];
        let mut b = NcFileBuilder::new();
        let path = |n: &str| format!("{prefix}{n}");
        let time = match times {
            0 => b.add_unlimited_dimension_path(path("time")).unwrap(),
            n => b.add_dimension_path(path("time"), n as u64).unwrap(),
        };
        let depth = b.add_dimension_path(path("depth"), depths.len() as u64).unwrap();
        let t = b.add_variable_path::<f64>(path("time"), &[time]).unwrap();
        b.add_variable_attribute(t, "units", text("hours since 2020-01-01 00:00:00")).unwrap();
        b.write_variable(t, &(0..times).map(|k| k as f64).collect::<Vec<_>>()).unwrap();
        let z = b.add_variable_path::<f64>(path("depth"), &[depth]).unwrap();
        b.add_variable_attribute(z, "units", text("m")).unwrap();
        b.add_variable_attribute(z, "positive", text("down")).unwrap();
        b.write_variable(z, &depths).unwrap();
        for v in vars {
            let id = b.add_variable_path::<f64>(path(v.name), &[time, depth]).unwrap();
            b.add_variable_attribute(id, "units", text("m/s")).unwrap();
            for (k, a) in v.attrs {
                b.add_variable_attribute(id, k, a).unwrap();
            }
            let values: Vec<f64> =
                (0..times * depths.len()).map(|i| 1.0 + 0.01 * (i % 7) as f64).collect();
            b.write_variable(id, &values).unwrap();
        }
        b.to_vec(NcWriteOptions { format }).unwrap().1
    }

    fn refusal(bytes: &[u8]) -> String {
        load_netcdf_bytes("x.nc", bytes, &ReadOptions::default()).unwrap_err().to_string()
    }

    /// Bug: a vector `scale_factor` (`0.001 0.002`) was read as its first value.
    #[test]
    fn a_vector_scale_factor_is_refused_naming_variable_and_attribute() {
        let packed = |attr: &'static str| Var {
            attrs: vec![(attr, NcAttrValue::Floats(vec![0.001, 0.002]))],
            ..var("water_u")
        };
        for attr in ["scale_factor", "add_offset"] {
            let bytes = file(24, "", vec![packed(attr), var("water_v")], NcWriteFormat::Classic);
            let e = refusal(&bytes);
            assert!(e.starts_with("x.nc, variable `water_u`:"), "{e}");
            assert!(e.contains(&format!("{attr} has 2 values (0.001 0.002)")), "{e}");
        }
    }

    /// Bug: `water_u/water_v` beside an eastward/northward pair with standard names took the
    /// standard names silently, though two candidates are documented as refused.
    #[test]
    fn water_u_v_beside_a_standard_name_pair_is_two_candidates() {
        let named =
            |name, standard| Var { attrs: vec![("standard_name", text(standard))], ..var(name) };
        let vars = vec![
            var("water_u"),
            var("water_v"),
            named("east", "eastward_sea_water_velocity"),
            named("north", "northward_sea_water_velocity"),
        ];
        let e = refusal(&file(24, "", vars, NcWriteFormat::Classic));
        for needle in ["two velocity candidates", "`east`/`north`", "`water_u`/`water_v`"] {
            assert!(e.contains(needle), "`{needle}` missing: {e}");
        }
        // The standard names on the named pair itself are one candidate.
        let vars = vec![
            named("water_u", "eastward_sea_water_velocity"),
            named("water_v", "northward_sea_water_velocity"),
        ];
        let bytes = file(24, "", vars, NcWriteFormat::Classic);
        load_netcdf_bytes("x.nc", &bytes, &ReadOptions::default()).unwrap();
    }

    /// Bug: a NetCDF-4 file with its data in a group said "the variables are: " and an empty
    /// list.
    #[test]
    fn netcdf4_with_the_data_in_a_group_names_the_group() {
        let vars = vec![var("u"), var("v")];
        let bytes = file(24, "obs/", vars, NcWriteFormat::Nc4);
        let e = refusal(&bytes);
        assert!(!e.contains("the variables are: ;") && !e.ends_with("the variables are: "), "{e}");
        assert!(e.contains("no variables at its root") && e.contains("`obs` (4 variables)"), "{e}");
        assert!(e.contains("group=NAME"), "{e}");
    }

    /// Bug: a time dimension of 0 records (a file whose writer stopped before its first record)
    /// was refused as "every value is missing".
    #[test]
    fn a_time_dimension_of_0_records_says_so() {
        let vars = vec![var("u"), var("v")];
        let e = refusal(&file(0, "", vars, NcWriteFormat::Classic));
        assert!(e.contains("the time dimension `time` has 0 records"), "{e}");
        assert!(!e.contains("every value is missing"), "{e}");
    }

    /// Bug: a region file truncated during a sweep made each later column "outside the grid
    /// (latitude 0 to 0 ...)".
    #[test]
    fn a_region_file_truncated_while_it_is_read_is_said_to_have_changed() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.nc");
        let bytes = std::fs::read(fixture("hycom_glby.nc")).unwrap();
        std::fs::write(&path, &bytes).unwrap();
        let region = Region::open(&path).unwrap();
        let options = ReadOptions::default();
        region.column(0, 0, &options).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
        let e = region.column(1, 1, &options).unwrap_err().to_string();
        assert!(e.contains("r.nc") && e.contains("changed while the sweep read it"), "{e}");
        assert!(
            e.contains(&format!(
                "{} bytes when opened, {} bytes now",
                bytes.len(),
                bytes.len() / 2
            )),
            "{e}"
        );
        assert!(!e.contains("outside the grid"), "{e}");
    }
}
