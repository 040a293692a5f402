//! Limits that hold (issue 15, "Limits that do not limit"): one regression test per case found,
//! each named after the bug. Time limits are checked generously (a 1 s limit must end well
//! under 30 s on a loaded machine); nothing else here depends on wall time.

use std::process::Output;
use std::time::Instant;

use octcd::cells::{Cells, SpeedGrid};
use octcd::field::CurrentField;
use octcd::model::Constants;
use octcd::plan::{Deadline, DpPlanner, MpcPlanner, Planner, PlannerKind};

use crate::common;
use common::binary::{octcd, write};

/// The run's stderr, which must be one line.
fn one_line(out: &Output) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line on stderr, got: {stderr}");
    stderr
}

/// Asserts exit status 2, nothing on stdout, one stderr line saying each of `needles`.
fn assert_refused(out: &Output, needles: &[&str]) {
    let stderr = one_line(out);
    assert_eq!(out.status.code(), Some(2), "exit status; stderr: {stderr}");
    assert!(out.stdout.is_empty(), "stdout: {}", String::from_utf8_lossy(&out.stdout));
    for needle in needles {
        assert!(stderr.contains(needle), "stderr should mention `{needle}`: {stderr}");
    }
}

/// Runs the binary with `args`, returning its output and the seconds it took.
fn timed(args: &[&str]) -> (Output, f64) {
    let started = Instant::now();
    let out = octcd(args);
    (out, started.elapsed().as_secs_f64())
}

/// Long CSV of `steps` hourly steps at two bins (40 and 160 m): two rows a step.
fn two_bin_csv(steps: usize) -> String {
    let mut s = String::with_capacity(steps * 28 + 32);
    s += "time,depth_m,speed_m_s\n";
    for k in 0..steps {
        let v = 1.0 + 0.3 * ((k * 7) % 11) as f64 / 11.0;
        s += &format!("{k},40,{v:.3}\n{k},160,{:.3}\n", 0.7 * v);
    }
    s
}

/// Runs the binary with `args` under an address-space limit of `limit_kb` KiB (`ulimit -v`).
#[cfg(target_os = "linux")]
fn octcd_under(limit_kb: u64, args: &[&str]) -> Output {
    let quoted: Vec<String> = args.iter().map(|a| format!("'{a}'")).collect();
    let binary = env!("CARGO_BIN_EXE_octcd");
    let script = format!("ulimit -v {limit_kb} && exec '{binary}' {}", quoted.join(" "));
    std::process::Command::new("sh").args(["-c", &script]).output().expect("sh runs")
}

/// Bug: `certify --time-limit-s 1 --seed-from ga` ran its seeding outside the limit (18 s), and a
/// 2 s limit once took 99.8 s while its JSON reported `wall_s` 2.01.
#[test]
fn certify_time_limit_covers_seeding() {
    // The seeding alone would take minutes: a GA of 100 x 1000.
    let args = [
        "certify",
        "--time-limit-s",
        "1",
        "--seed-from",
        "ga",
        "--population",
        "100",
        "--generations",
        "1000",
        "--json",
    ];
    let (out, elapsed_s) = timed(&args);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(elapsed_s < 30.0, "a 1 s limit took {elapsed_s:.1} s");
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["stopped_by"], "time-limit");
    assert_eq!(r["converged"], false);
    // wall_s is the command's: at least the limit, and all of the run but its start-up.
    let wall_s = r["wall_s"].as_f64().unwrap();
    assert!(wall_s >= 1.0 && wall_s <= elapsed_s, "wall_s {wall_s} of {elapsed_s:.2} s");
    assert!(wall_s >= elapsed_s - 3.0, "wall_s {wall_s} of a {elapsed_s:.2} s run");
    // The GA was cut short and still seeds the search with an exactly evaluated design.
    let seeds = r["seeds"].as_array().unwrap();
    assert_eq!(seeds.len(), 1);
    let seed = seeds[0]["best"]["power_to_weight_kw_per_kg"].as_f64().unwrap();
    assert!(seed > 0.0);
    let (best, bound) = (
        r["best"]["power_to_weight_kw_per_kg"].as_f64().unwrap(),
        r["upper_bound_kw_per_kg"].as_f64().unwrap(),
    );
    assert!(best >= seed && bound >= best, "seed {seed}, best {best}, bound {bound}");
}

/// Bug: one MPC evaluation with a long horizon was never interrupted: `certify --time-limit-s 1`
/// with `--planner mpc --horizon 3000` on a year took 13 s.
#[test]
fn certify_time_limit_interrupts_a_long_evaluation() {
    // One MPC evaluation of 720 steps x 720 x 370² = 7.1e10 transitions (under the limit of
    // 1e11): a 100-depth one (5.2e9) now finishes within the second, since the step skips the
    // predecessors that cannot win (docs/model.md §7). None finishes within the limit, so there
    // is no certificate.
    let args = [
        "certify",
        "--time-limit-s",
        "1",
        "--planner",
        "mpc",
        "--horizon",
        "720",
        "--depths",
        "370",
        "--json",
    ];
    let (out, elapsed_s) = timed(&args);
    let stderr = one_line(&out);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(out.stdout.is_empty());
    assert!(stderr.contains("time limit") && stderr.contains("no certificate"), "{stderr}");
    assert!(elapsed_s < 30.0, "a 1 s limit took {elapsed_s:.1} s");
}

/// Bug: the DP and MPC planners read no deadline, so an evaluation under certify's time limit ran
/// to its end (13 s for a 1 s limit).
#[test]
fn a_passed_deadline_stops_the_planners() {
    let constants = Constants::default();
    let grid = SpeedGrid::new(&CurrentField::embedded_default(), &constants, 17).unwrap();
    let cells = Cells::new(&grid, &constants, &constants.base_design());
    let passed = Deadline::after(Instant::now(), 0.0);
    let planners: Vec<Box<dyn Planner>> = vec![
        Box::new(DpPlanner::default().with_deadline(passed)),
        Box::new(MpcPlanner::new(2).with_deadline(passed)),
        PlannerKind::Mpc { horizon_steps: 4 }.planner_until(passed),
    ];
    for mut planner in planners {
        let e = planner.plan(&cells).unwrap_err();
        assert!(e.is_deadline_passed(), "{e}");
    }
    // A deadline far off changes nothing.
    let later = Deadline::after(Instant::now(), 3600.0);
    let path = DpPlanner::default().with_deadline(later).plan(&cells).unwrap();
    assert_eq!(path, DpPlanner::default().solve(&cells));
    // An infinite limit is no limit, but still stops on an interrupt (the Python package's
    // Ctrl-C, tested there in a process of its own: the interrupt is process-wide).
    assert_eq!(Deadline::after(Instant::now(), f64::INFINITY), Deadline::INTERRUPTIBLE);
}

/// Bug: a scenario's `horizon_steps = 9223372036854775807` was accepted while `--horizon 8761` was
/// refused: flags and scenario values had different rules.
#[test]
fn scenario_horizon_goes_through_the_flag_limit() {
    let dir = tempfile::tempdir().unwrap();
    let huge = write(dir.path(), "h.toml", b"[planner]\nhorizon_steps = 9223372036854775807\n");
    let out = octcd(&["plan", "--scenario", huge.to_str().unwrap()]);
    assert_refused(&out, &["h.toml", "line 2, column 1", "horizon_steps", "outside 1..=8760"]);
    // The flag gets the same rule, named by the flag.
    assert_refused(&octcd(&["plan", "--horizon", "8761"]), &["--horizon", "outside 1..=8760"]);
    let deep = write(dir.path(), "d.toml", b"[planner]\ndepth_count = 1001\n");
    let out = octcd(&["plan", "--scenario", deep.to_str().unwrap()]);
    assert_refused(&out, &["d.toml", "line 2", "depth_count", "outside 2..=1000"]);
    assert_refused(&octcd(&["plan", "--depths", "1001"]), &["--depths", "outside 2..=1000"]);
}

/// Bug: nothing bounded the MPC's work, so `plan --planner mpc --horizon 8760` on a 10-year,
/// 15-minute record (inside every other limit) ran for minutes.
#[test]
fn mpc_work_beyond_the_limit_is_refused_before_planning() {
    // 720 steps x 720 x 500² = 1.3e11 transitions, past the limit of 1e11: refused at once.
    let (out, elapsed_s) = timed(&["plan", "--horizon", "720", "--depths", "500"]);
    assert_refused(&out, &["--horizon 720", "--depths 500", "1.30e11", "limit of 1e11"]);
    assert!(elapsed_s < 30.0, "refused after {elapsed_s:.1} s");
    // From a scenario, its lines are named.
    let dir = tempfile::tempdir().unwrap();
    let s = write(dir.path(), "w.toml", b"[planner]\nhorizon_steps = 720\ndepth_count = 500\n");
    let out = octcd(&["plan", "--scenario", s.to_str().unwrap()]);
    assert_refused(&out, &["w.toml, line 2, column 1", "w.toml, line 3, column 1", "1e11"]);
    // The DP on the same grid makes 720 x 500² = 1.8e8 transitions: within the limit.
    let out = octcd(&["plan", "--planner", "dp", "--depths", "500", "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn plan_report_rows_are_the_same_in_json_and_csv() {
    let dir = tempfile::tempdir().unwrap();
    let data = write(dir.path(), "d.csv", two_bin_csv(50).as_bytes());
    let out_dir = dir.path().join("out");
    let args = ["plan", "--currents", data.to_str().unwrap(), "--depths", "3", "--json"];
    let out = octcd(&[&args[..], &["--out", out_dir.to_str().unwrap()]].concat());
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let printed: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let written: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("plan.json")).unwrap()).unwrap();
    assert_eq!(printed["path"], written["path"]);
    let path = printed["path"].as_array().unwrap();
    assert_eq!(path.len(), 50);
    let csv = std::fs::read_to_string(out_dir.join("path.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some(
            "time_h,time,depth_m,speed_m_s,fill_fraction,in_envelope,p_oct_kw,p_hd_kw,p_cd_kw,p_net_kw"
        )
    );
    for (line, point) in lines.zip(path) {
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields[1], point["time"].as_str().unwrap());
        assert_eq!(fields[2].parse::<f64>().unwrap(), point["depth_m"].as_f64().unwrap());
        assert_eq!(fields[9].parse::<f64>().unwrap(), point["p_net_kw"].as_f64().unwrap());
    }
    assert_eq!(csv.lines().count(), 51);
}

/// Bug: `plan` on data too large for `ulimit -v` aborted with an allocation failure (status
/// 134, no message) instead of refusing the request.
#[cfg(target_os = "linux")]
#[test]
fn plan_beyond_the_address_space_limit_is_refused_not_aborted() {
    // 500 000 steps of 2 bins: reading is estimated at about 120 MB, more than a 200 MB limit
    // leaves besides the base. It used to abort with an allocation failure (status 134).
    let dir = tempfile::tempdir().unwrap();
    let data = write(dir.path(), "big.csv", two_bin_csv(500_000).as_bytes());
    let out = octcd_under(200_000, &["plan", "--currents", data.to_str().unwrap()]);
    let stderr = one_line(&out);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("big.csv") && stderr.contains("ulimit -v"), "{stderr}");
    assert!(out.stdout.is_empty());
}

/// Bug: `plan` built every path row and the whole pretty JSON even without `--json`, so 9,999,998
/// cells peaked at 2.97 GB and aborted under a 2 GB `ulimit -v`.
#[cfg(target_os = "linux")]
#[test]
fn plan_without_json_streams_its_report_within_the_address_space_limit() {
    // 300 000 steps: the whole pretty JSON would be about 100 MB, made even without --json,
    // and with the path rows beside it more than fit under 320 MB with the data. The summary
    // and a --json run piped out need no copy of the report.
    let dir = tempfile::tempdir().unwrap();
    let data = write(dir.path(), "d.csv", two_bin_csv(300_000).as_bytes());
    let out = octcd_under(320_000, &["plan", "--currents", data.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("300000 steps"));
    let out = octcd_under(320_000, &["plan", "--currents", data.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["path"].as_array().unwrap().len(), 300_000);
}

/// Bug: the memory check counted one planner only, so `optimize --threads 4` passed it and its
/// workers' cells and DP tables then exhausted the address space.
#[cfg(target_os = "linux")]
#[test]
fn optimize_threads_beyond_the_address_space_limit_are_refused_before_planning() {
    // 300 000 steps × 17 depths: one plan (about 180 MB with the data) fits 600 MiB, four
    // workers each with their own cells and DP tables (about 640 MB) do not. The check used to
    // count one planner only.
    let dir = tempfile::tempdir().unwrap();
    let data = write(dir.path(), "d.csv", two_bin_csv(300_000).as_bytes());
    let args = ["optimize", "--method", "ga", "--threads", "4", "--currents"];
    let out = octcd_under(600 * 1024, &[&args[..], &[data.to_str().unwrap()]].concat());
    let stderr = one_line(&out);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("4 threads (--threads)") && stderr.contains("ulimit -v"), "{stderr}");
}
