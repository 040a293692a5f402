//! `octcd sweep` and `octcd sweep merge` (docs/cli.md "sweep"): every water column of a region
//! co-designed, skipped columns with their reasons, the outputs parsed back, the same records
//! on any number of threads, resumed, or split into shards and merged, and bad input refused
//! in one line with exit status 2.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use crate::common;
use common::binary::octcd;
use octcd::sweep::{SiteRecord, SiteStatus, SweepInfo};

/// A region one latitude by 11 longitudes of 2 hourly days: the column five west of the site
/// is land, three and four west are too shallow for the band (docs/model.md §10), eight are
/// co-designed. Made once, with its whole sweep.
fn fixture() -> &'static (tempfile::TempDir, PathBuf, PathBuf) {
    static FILES: OnceLock<(tempfile::TempDir, PathBuf, PathBuf)> = OnceLock::new();
    FILES.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let region = dir.path().join("r.nc");
        let args = ["synth", "--region", "--grid", "1x11", "--days", "2", "--out"];
        ok(&[&args[..], &[s(&region)]].concat());
        let whole = dir.path().join("whole");
        ok(&["--quiet", "sweep", "--currents", s(&region), "--out", s(&whole)]);
        (dir, region, whole)
    })
}

fn s(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// Runs the binary, which must succeed; returns its stdout.
fn ok(args: &[&str]) -> String {
    let out = octcd(args);
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// Runs the binary, which must refuse with exit status 2 and one line on stderr; returns it.
fn refused(args: &[&str]) -> String {
    let out = octcd(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
    stderr
}

/// The rows of a set's sites.csv.
fn sites(dir: &Path) -> Vec<SiteRecord> {
    let mut reader = csv::Reader::from_path(dir.join("sites.csv")).unwrap();
    reader.deserialize().map(Result::unwrap).collect()
}

/// The records without their wall times, which alone may differ between runs.
fn timeless(mut records: Vec<SiteRecord>) -> Vec<SiteRecord> {
    records.iter_mut().for_each(|r| r.wall_s = 0.0);
    records
}

fn info(dir: &Path) -> SweepInfo {
    serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json")).unwrap()).unwrap()
}

#[test]
fn every_column_is_co_designed_or_skipped_with_its_reason() {
    let (_, region, whole) = fixture();
    let records = sites(whole);
    assert_eq!(records.len(), 11);
    let status: Vec<SiteStatus> = records.iter().map(|r| r.status).collect();
    use SiteStatus::*;
    assert_eq!(
        status,
        [
            Land, TooShallow, TooShallow, Computed, Computed, Computed, Computed, Computed,
            Computed, Computed, Computed
        ]
    );
    assert!(records[0].reason.contains("every value is missing"), "{}", records[0].reason);
    assert!(records[1].reason.contains("above the bottom of the band"), "{}", records[1].reason);
    for r in &records {
        assert_eq!((r.site, r.lat_index, r.lon_index), (r.lon_index, 0, r.site));
        let computed = r.status == Computed;
        assert_eq!(r.power_to_weight_w_per_kg.is_some(), computed);
        assert_eq!(r.design.is_some(), computed);
        assert!(r.certified_gap_percent.is_none());
        if computed {
            let (best, base) =
                (r.power_to_weight_w_per_kg.unwrap(), r.base_power_to_weight_w_per_kg.unwrap());
            assert!(best >= base, "the optimum is at least the baseline: {r:?}");
            let p = r.power_kw.unwrap() / r.total_mass_kg.unwrap() * 1000.0;
            assert!((p - best).abs() <= 1e-12 * best);
            assert!(r.inner_solves.unwrap() > 1 && r.mean_speed_z_min_m_s.unwrap() > 0.3);
        }
    }
    // The site column is the column `plan --site` plans: the baseline's power agrees.
    let site = &records[5];
    assert_eq!((site.lat_deg, site.lon_deg), (26.09, -79.8));
    let plan = ok(&["plan", "--currents", s(region), "--site", "26.09,-79.80", "--json"]);
    let plan: serde_json::Value = serde_json::from_str(&plan).unwrap();
    assert_eq!(plan["mean_net_power_kw"].as_f64(), site.base_power_kw, "{plan}");

    let info = info(whole);
    assert_eq!((info.lats_deg.len(), info.lons_deg.len(), info.sites), (1, 11, 11));
    assert_eq!(info.counts["computed"], 8);
    assert_eq!(info.counts["land"], 1);
    assert_eq!(info.counts["too_shallow"], 2);
    let summary = std::fs::read_to_string(whole.join("summary.md")).unwrap();
    assert!(summary.contains("| too shallow for the band | 2 |"), "{summary}");
    assert!(summary.contains("## The best sites"), "{summary}");
    for map in ["map_power_to_weight_w_per_kg", "map_gain_over_base_percent", "map_tank_volume_m3"]
    {
        for ext in ["png", "svg"] {
            assert!(whole.join(format!("{map}.{ext}")).is_file(), "{map}.{ext}");
        }
    }
    // The cable is not free: no map of it.
    assert!(!whole.join("map_cable_length_m.png").exists());
    assert!(!whole.with_file_name("whole.sweep-journal.jsonl").exists(), "the journal is removed");
}

#[test]
fn the_netcdf_output_holds_every_quantity_on_the_grid() {
    let (_, _, whole) = fixture();
    let file = netcdf_reader::NcFile::open(whole.join("sweep.nc")).unwrap();
    let records = sites(whole);
    let lon = file.read_variable_unpacked_masked("lon").unwrap();
    let lons: Vec<f64> = lon.iter().copied().collect();
    assert_eq!(lons, records.iter().map(|r| r.lon_deg).collect::<Vec<_>>());
    let p = file.read_variable_unpacked_masked("power_to_weight_w_per_kg").unwrap();
    for (got, r) in p.iter().zip(&records) {
        match r.power_to_weight_w_per_kg {
            Some(want) => assert_eq!(*got, want),
            None => assert!(got.is_nan(), "a skipped site is missing, not {got}"),
        }
    }
    let status = file.read_variable_as_f64("status").unwrap();
    let codes: Vec<u8> = status.iter().map(|&c| c as u8).collect();
    assert_eq!(codes, records.iter().map(|r| r.status.code()).collect::<Vec<_>>());
}

#[test]
fn the_records_do_not_depend_on_the_threads() {
    let (dir, region, whole) = fixture();
    let one = dir.path().join("one-thread");
    ok(&["--quiet", "sweep", "--currents", s(region), "--threads", "1", "--out", s(&one)]);
    assert_eq!(timeless(sites(&one)), timeless(sites(whole)));
}

#[test]
fn shards_merge_into_the_whole_sweep_and_nothing_else() {
    let (dir, region, whole) = fixture();
    let shard = |i: &str| {
        let out = dir.path().join(format!("shard{}", i.replace('/', "of")));
        ok(&["--quiet", "sweep", "--currents", s(region), "--shard", i, "--out", s(&out)]);
        out
    };
    let (a, b) = (shard("1/2"), shard("2/2"));
    assert_eq!(sites(&a).iter().map(|r| r.site).collect::<Vec<_>>(), [0, 2, 4, 6, 8, 10]);
    let merged = dir.path().join("merged");
    ok(&["sweep", "merge", s(&a), s(&b), "--out", s(&merged)]);
    assert_eq!(timeless(sites(&merged)), timeless(sites(whole)));
    assert_eq!(info(&merged).identity, info(whole).identity, "a merge is the whole sweep");

    let line = refused(&["sweep", "merge", s(&a), s(&a), "--out", s(&dir.path().join("m1"))]);
    assert!(line.contains("are the same set"), "{line}");
    let copy = dir.path().join("copy");
    std::fs::create_dir(&copy).unwrap();
    for entry in std::fs::read_dir(&a).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), copy.join(entry.file_name())).unwrap();
    }
    let line = refused(&["sweep", "merge", s(&a), s(&copy), "--out", s(&dir.path().join("m2"))]);
    assert!(line.contains("shard 1/2 is also in"), "{line}");
    let line = refused(&["sweep", "merge", s(&a), "--out", s(&dir.path().join("m3"))]);
    assert!(line.contains("1 of the 2 shards missing (2/2)"), "{line}");
    let other = dir.path().join("other");
    ok(&[
        "--quiet",
        "sweep",
        "--currents",
        s(region),
        "--shard",
        "2/2",
        "--vars",
        "d,pg",
        "--out",
        s(&other),
    ]);
    let line = refused(&["sweep", "merge", s(&a), s(&other), "--out", s(&dir.path().join("m4"))]);
    assert!(line.contains("--vars d,pg,nu against d,pg"), "{line}");
    let line = refused(&["sweep", "merge", s(&a), s(&b), "--out", s(&a)]);
    assert!(line.contains("is one of the sets merged"), "{line}");
    assert!(!dir.path().join("m1").exists() && !dir.path().join("m4").exists());
}

/// Issue 30: a shard's map subtitle counted the other shards' sites as "skipped".
#[test]
fn a_shards_maps_count_the_other_shards_sites_apart_from_the_skipped() {
    let (dir, region, _) = fixture();
    let out = dir.path().join("map-shard");
    ok(&["--quiet", "sweep", "--currents", s(region), "--shard", "1/2", "--out", s(&out)]);
    // Sites 0 (land), 2 (too shallow), 4, 6, 8, 10 (computed); the other five are 2/2's.
    let svg = std::fs::read_to_string(out.join("map_power_to_weight_w_per_kg.svg")).unwrap();
    let notes = ": 4 with a value, 0 without, 2 skipped, 5 not in this shard.\n</text>";
    assert!(svg.contains(notes), "the map's notes lack {notes:?}");
    assert!(svg.contains(">\nnot in this shard (5)\n</text>"), "the legend counts them");
    assert!(!svg.contains("7 skipped"), "the other shards' sites are not skipped");
}

/// Issue 30: `--shard` counts from 1 and `site` from 0; shard I of N takes the sites whose
/// index is I − 1 modulo N, and `--help` says so.
#[test]
fn the_shard_counts_from_1_and_takes_the_sites_whose_index_from_0_is_i_minus_1_modulo_n() {
    let (dir, region, whole) = fixture();
    let out = dir.path().join("shard2of3");
    ok(&["--quiet", "sweep", "--currents", s(region), "--shard", "2/3", "--out", s(&out)]);
    let records = sites(&out);
    assert_eq!(records.iter().map(|r| r.site).collect::<Vec<_>>(), [1, 4, 7, 10]);
    let all = sites(whole);
    for r in &records {
        let same = &all[r.site];
        assert_eq!((r.site, r.lat_index, r.lon_index), (same.site, same.lat_index, same.lon_index));
    }
    assert_eq!(all[0].site, 0, "the first site is 0");
    let help = ok(&["sweep", "--help"]);
    let flat = help.split_whitespace().collect::<Vec<_>>().join(" ");
    for said in ["I counting from 1", "counting from 0", "is I - 1 modulo N"] {
        assert!(flat.contains(said), "sweep --help lacks {said:?}: {help}");
    }
}

#[test]
fn a_sweep_resumes_from_its_journal() {
    let (dir, region, whole) = fixture();
    // The journal of a sweep killed after four sites, the last line cut short by the kill;
    // one site's wall time marks it as read back rather than run again.
    let out = dir.path().join("resumed");
    let journal = dir.path().join("resumed.sweep-journal.jsonl");
    let identity = serde_json::to_string(&info(whole).identity).unwrap();
    let mut text = identity + "\n";
    let mut done = sites(whole);
    done[4].wall_s = 1234.5;
    for r in &done[..4] {
        text += &(serde_json::to_string(r).unwrap() + "\n");
    }
    text += &serde_json::to_string(&done[4]).unwrap();
    text += "\n";
    text += &serde_json::to_string(&done[5]).unwrap()[..40];
    std::fs::write(&journal, text).unwrap();
    let stderr = octcd(&["sweep", "--currents", s(region), "--out", s(&out)]);
    assert!(stderr.status.success(), "{}", String::from_utf8_lossy(&stderr.stderr));
    assert!(String::from_utf8_lossy(&stderr.stderr).contains("which holds 5 already"));
    let records = sites(&out);
    assert_eq!(records[4].wall_s, 1234.5, "read back from the journal");
    assert_eq!(timeless(records), timeless(sites(whole)));
    assert!(!journal.exists());
    assert_eq!(info(&out).resumed_sites, 5);

    // A journal of another sweep is refused, naming the difference, and kept.
    let mut theirs = info(whole).identity;
    theirs.settings.insert("vars".into(), "d".into());
    let fresh_journal = dir.path().join("fresh.sweep-journal.jsonl");
    std::fs::write(&fresh_journal, serde_json::to_string(&theirs).unwrap() + "\n").unwrap();
    let line = refused(&["sweep", "--currents", s(region), "--out", s(&dir.path().join("fresh"))]);
    assert!(line.contains("the journal of another sweep (--vars d,pg,nu against d)"), "{line}");
    assert!(fresh_journal.exists());
}

#[test]
fn a_killed_sweep_loses_no_finished_site() {
    let (dir, region, whole) = fixture();
    let out = dir.path().join("killed");
    let journal = dir.path().join("killed.sweep-journal.jsonl");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_octcd"))
        .args(["--quiet", "sweep", "--currents", s(region), "--threads", "1", "--out", s(&out)])
        .spawn()
        .unwrap();
    // Killed (SIGKILL: no handler runs) once the journal holds a batch of sites.
    let started = std::time::Instant::now();
    while std::fs::read_to_string(&journal).map_or(0, |t| t.lines().count()) < 2 {
        if child.try_wait().unwrap().is_some() || started.elapsed().as_secs() > 120 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    if out.exists() {
        // The run ended before the kill: nothing to resume, and nothing lost.
        assert_eq!(timeless(sites(&out)), timeless(sites(whole)));
        return;
    }
    let kept = std::fs::read_to_string(&journal).unwrap().lines().count() - 1;
    assert!(kept >= 1);
    let stderr = octcd(&["sweep", "--currents", s(region), "--out", s(&out)]);
    assert!(stderr.status.success(), "{}", String::from_utf8_lossy(&stderr.stderr));
    assert_eq!(timeless(sites(&out)), timeless(sites(whole)));
    assert!(info(&out).resumed_sites >= kept);
}

#[test]
fn the_certificate_bounds_every_site() {
    let (dir, _, _) = fixture();
    let region = dir.path().join("small.nc");
    ok(&["synth", "--region", "--grid", "1x3", "--days", "2", "--out", s(&region)]);
    let out = dir.path().join("certified");
    ok(&[
        "--quiet",
        "sweep",
        "--currents",
        s(&region),
        "--vars",
        "d,nu",
        "--certify",
        "--certify-max-boxes",
        "41",
        "--out",
        s(&out),
    ]);
    for r in sites(&out) {
        let (bound, best) =
            (r.certified_bound_w_per_kg.unwrap(), r.power_to_weight_w_per_kg.unwrap());
        assert!(bound >= best * (1.0 - 1e-12), "{r:?}");
        let gap = r.certified_gap_percent.unwrap();
        assert!((gap - 100.0 * (bound - best) / best).abs() < 1e-9);
        assert!(r.certificate_converged.is_some());
    }
    assert!(out.join("map_certified_gap_percent.png").is_file());
}

#[test]
fn an_output_folder_of_another_sweep_is_refused() {
    let (dir, region, whole) = fixture();
    let copy = dir.path().join("finished");
    std::fs::create_dir(&copy).unwrap();
    for entry in std::fs::read_dir(whole).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), copy.join(entry.file_name())).unwrap();
    }
    let line = refused(&["sweep", "--currents", s(region), "--vars", "d", "--out", s(&copy)]);
    assert!(line.contains("the output of another sweep (--vars d against d,pg,nu)"), "{line}");
    // The same sweep into its own finished folder runs nothing again.
    let out = ok(&["sweep", "--currents", s(region), "--out", s(&copy)]);
    assert!(out.contains("11 sites"), "{out}");
    let records = sites(&copy);
    assert_eq!(records, sites(whole), "read back, wall times included");
}

#[test]
fn bad_requests_get_one_line_and_exit_2() {
    let (dir, region, _) = fixture();
    let out = dir.path().join("never");
    let r = s(region);
    let o = s(&out);
    let column = dir.path().join("column.nc");
    ok(&["synth", "--days", "2", "--out", s(&column)]);
    let csv = dir.path().join("column.csv");
    ok(&["synth", "--days", "2", "--out", s(&csv)]);
    for (args, says) in [
        (vec!["sweep", "--out", o], "--currents"),
        (vec!["sweep", "--currents", r, "--shard", "0/4", "--out", o], "--shard"),
        (vec!["sweep", "--currents", r, "--shard", "5/4", "--out", o], "--shard"),
        (vec!["sweep", "--currents", r, "--shard", "two", "--out", o], "--shard"),
        (vec!["sweep", "--currents", r, "--site", "26.09,-79.8", "--out", o], "--site"),
        (
            vec!["sweep", "--currents", r, "--certify-tolerance", "0.1", "--out", o],
            "only --certify",
        ),
        (
            vec!["sweep", "--currents", r, "--certify", "--certify-tolerance", "2", "--out", o],
            "--certify-tolerance",
        ),
        (vec!["sweep", "--currents", s(&column), "--out", o], "one water column, not a region"),
        (vec!["sweep", "--currents", s(&csv), "--out", o], "is not NetCDF"),
        (vec!["sweep", "--currents", s(&dir.path().join("absent.nc")), "--out", o], "absent.nc"),
        (vec!["sweep", "merge", s(&dir.path().join("absent")), "--out", o], "absent"),
        (vec!["sweep", "merge", r, "--out", o], "not a folder"),
    ] {
        let line = refused(&args);
        assert!(line.to_lowercase().contains(&says.to_lowercase()), "{args:?}: {line}");
    }
    assert!(!out.exists());
    assert!(!dir.path().join("never.sweep-journal.jsonl").exists());
}

#[test]
fn a_region_with_no_usable_column_is_refused() {
    let (dir, _, _) = fixture();
    use octcd::currents::{NetcdfAbout, PackedSpeedGrid, SPEED_FILL};
    let (steps, bins, rows, cols) = (24, 3, 2, 2);
    let grid = PackedSpeedGrid {
        time_labels: (0..steps).map(|k| format!("{k}")).collect(),
        times_h: (0..steps).map(|k| k as f64).collect(),
        bin_depths_m: vec![40.0, 100.0, 160.0],
        lat_deg: vec![26.0, 26.1],
        lon_deg: vec![-80.0, -79.9],
        packed_speed: vec![SPEED_FILL; steps * bins * rows * cols],
    };
    let mut bytes = Vec::new();
    grid.write_netcdf(&mut bytes, &NetcdfAbout::default()).unwrap();
    let land = dir.path().join("land.nc");
    std::fs::write(&land, bytes).unwrap();
    let out = dir.path().join("land-sweep");
    // --quiet: the sweep's first progress line comes before the columns are read.
    let line = refused(&["--quiet", "sweep", "--currents", s(&land), "--out", s(&out)]);
    assert!(line.contains("no water column is usable"), "{line}");
    assert!(line.contains("4 land"), "{line}");
    assert!(!out.exists());
    assert!(!dir.path().join("land-sweep.sweep-journal.jsonl").exists());
}

/// Bug (issue 31): a merge folder without its sites.csv ("No such file or directory") and a
/// binary sweep journal ("stream did not contain valid UTF-8", no line) exited 1; both are bad
/// input, named (exit 2).
#[test]
fn a_set_without_its_table_and_a_binary_journal_are_bad_input() {
    let (dir, region, whole) = fixture();
    let hollow = dir.path().join("hollow");
    std::fs::create_dir(&hollow).unwrap();
    for entry in std::fs::read_dir(whole).unwrap() {
        let entry = entry.unwrap();
        if entry.file_name() != "sites.csv" {
            std::fs::copy(entry.path(), hollow.join(entry.file_name())).unwrap();
        }
    }
    let merged = dir.path().join("merged_hollow");
    let line = refused(&["sweep", "merge", s(&hollow), s(whole), "--out", s(&merged)]);
    assert!(line.contains("sites.csv") && line.contains("not a whole sweep output set"), "{line}");
    assert!(!merged.exists());

    let out = dir.path().join("binary");
    let journal = dir.path().join("binary.sweep-journal.jsonl");
    std::fs::write(&journal, b"\xff\xfe\x00binary\n").unwrap();
    let line = refused(&["--quiet", "sweep", "--currents", s(region), "--out", s(&out)]);
    assert!(line.contains("line 1") && line.contains("not UTF-8"), "{line}");
    assert_eq!(std::fs::read(&journal).unwrap(), b"\xff\xfe\x00binary\n", "the journal kept");
}

/// Bug (issue 31, item 7): a shard whose sites.csv lost a row merged with exit 0, and sweep.json
/// then recorded the shards as complete. The set knows its shards, so it knows its sites: a
/// missing one is refused, naming the shard and the site.
#[test]
fn a_shard_whose_table_lost_a_row_is_refused_at_merge() {
    let (dir, region, _) = fixture();
    let mut shards = Vec::new();
    for i in ["1/2", "2/2"] {
        let out = dir.path().join(format!("lost{}", i.replace('/', "of")));
        ok(&["--quiet", "sweep", "--currents", s(region), "--shard", i, "--out", s(&out)]);
        shards.push(out);
    }
    // Shard 2/2 holds sites 1, 3, 5, 7, 9: the row of site 5 is cut out.
    let table = std::fs::read_to_string(shards[1].join("sites.csv")).unwrap();
    let kept: Vec<&str> = table.lines().filter(|l| !l.starts_with("5,")).collect();
    assert_eq!(kept.len(), table.lines().count() - 1, "one row cut");
    std::fs::write(shards[1].join("sites.csv"), kept.join("\n") + "\n").unwrap();
    let merged = dir.path().join("merged_lost");
    let line = refused(&["sweep", "merge", s(&shards[0]), s(&shards[1]), "--out", s(&merged)]);
    assert!(line.contains("lost2of2/sites.csv: site 5"), "{line}");
    assert!(line.contains("of shard 2/2 is missing"), "{line}");
    assert!(!merged.exists());
}

/// Kills its child when dropped, so that a failing test leaves no process behind.
struct Reaped(std::process::Child);

impl Drop for Reaped {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Bug (issue 31, item 8): the journal had no lock, so two sweeps on one --out both computed
/// every site and the second to end exited 1. The second is now refused at once, naming the
/// first's PID, while the first runs on (a slow one, --certify at every site, killed after).
#[test]
fn a_second_sweep_on_one_out_is_refused_naming_the_first() {
    let (dir, _, _) = fixture();
    let region = dir.path().join("busy.nc");
    ok(&["synth", "--region", "--grid", "15x15", "--days", "2", "--out", s(&region)]);
    let out = dir.path().join("busy");
    let journal = dir.path().join("busy.sweep-journal.jsonl");
    let args = ["--quiet", "sweep", "--currents", s(&region), "--threads", "1", "--certify"];
    let first = std::process::Command::new(env!("CARGO_BIN_EXE_octcd"))
        .args(args)
        .args(["--out", s(&out)])
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut first = Reaped(first);
    let pid = first.0.id();
    // The journal holds a batch: the first sweep is running and holds its lock.
    while std::fs::read_to_string(&journal).map_or(0, |t| t.lines().count()) < 2 {
        assert!(first.0.try_wait().unwrap().is_none(), "the first sweep ended early");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let line = refused(&["--quiet", "sweep", "--currents", s(&region), "--out", s(&out)]);
    assert!(
        line.contains(&format!("another sweep (PID {pid}) is running on this --out")),
        "{line}"
    );
    assert!(line.contains("busy.sweep-journal.jsonl"), "{line}");
    assert!(first.0.try_wait().unwrap().is_none(), "the first sweep runs on");
    assert!(journal.exists(), "its journal is left alone");
}

/// The region of the fixture with its longitude axis's values replaced by `lons` (the file's
/// doubles patched in place: the same data on another axis).
fn with_longitudes(dir: &Path, name: &str, lons: &[f64]) -> PathBuf {
    let (_, region, whole) = fixture();
    let bytes = std::fs::read(region).unwrap();
    let axis: Vec<u8> = info(whole).lons_deg.iter().flat_map(|x| x.to_be_bytes()).collect();
    let at = bytes.windows(axis.len()).position(|w| w == axis).expect("the axis's doubles");
    let mut patched = bytes.clone();
    let new: Vec<u8> = lons.iter().flat_map(|x| x.to_be_bytes()).collect();
    patched[at..at + new.len()].copy_from_slice(&new);
    common::binary::write(dir, name, &patched)
}

/// Bug (issue 31, item 5): a region across the antimeridian computed every site, then failed
/// writing sweep.nc ("the axis is not strictly monotonic", exit 1), and so did every rerun.
/// Its longitudes are now written unwrapped (179.8 ... 180.2), and the sites are those of the
/// same data on the original axis; an axis that repeats a value is refused before any site.
#[test]
fn a_region_across_the_antimeridian_is_swept_and_an_unordered_one_refused_at_once() {
    let (dir, _, whole) = fixture();
    let wrapped: Vec<f64> = (0..11)
        .map(|k| {
            let lon = 179.8 + 0.04 * k as f64;
            if lon > 180.0 + 1e-9 { lon - 360.0 } else { lon }
        })
        .collect();
    let region = with_longitudes(dir.path(), "across.nc", &wrapped);
    let out = dir.path().join("across");
    ok(&["--quiet", "sweep", "--currents", s(&region), "--out", s(&out)]);
    let records = sites(&out);
    for (k, r) in records.iter().enumerate() {
        assert!((r.lon_deg - (179.8 + 0.04 * k as f64)).abs() < 1e-9, "site {k}: {}", r.lon_deg);
    }
    let file = netcdf_reader::NcFile::open(out.join("sweep.nc")).unwrap();
    let lons: Vec<f64> =
        file.read_variable_unpacked_masked("lon").unwrap().iter().copied().collect();
    assert_eq!(lons, records.iter().map(|r| r.lon_deg).collect::<Vec<_>>());
    let same_data = |mut r: SiteRecord| {
        (r.lon_deg, r.wall_s, r.reason) = (0.0, 0.0, String::new());
        r
    };
    let ours: Vec<SiteRecord> = records.into_iter().map(same_data).collect();
    let theirs: Vec<SiteRecord> = sites(whole).into_iter().map(same_data).collect();
    assert_eq!(ours, theirs, "the same columns, on another axis");

    let mut repeated = info(whole).lons_deg;
    repeated[4] = repeated[3];
    let region = with_longitudes(dir.path(), "repeated.nc", &repeated);
    let out = dir.path().join("repeated");
    let line = refused(&["--quiet", "sweep", "--currents", s(&region), "--out", s(&out)]);
    assert!(line.contains("repeated.nc") && line.contains("the longitude axis: value 4"), "{line}");
    assert!(line.contains("a repeated value"), "{line}");
    assert!(!out.exists() && !dir.path().join("repeated.sweep-journal.jsonl").exists());
}
