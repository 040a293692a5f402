//! Regression tests of the binary, one per failure an adversarial pass found (issue 9): every
//! input ends in a documented exit (0, 1 or 2), one clean line on stderr, no panic or abort, and
//! outputs that parse. The readers' own cases are in tests/hostile_inputs.rs.

use std::io::Read;
use std::process::{Command, Output, Stdio};

use crate::common;
use common::binary::{good_csv as csv, octcd, write};

/// Exit `code`, nothing on stdout, one stderr line without control characters and without a
/// panic, naming `needles`.
#[track_caller]
fn one_line(out: &Output, code: i32, needles: &[&str]) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(code), "stderr: {stderr}");
    assert!(out.stdout.is_empty(), "stdout: {}", String::from_utf8_lossy(&out.stdout));
    let line = stderr.strip_suffix('\n').unwrap_or(&stderr);
    assert!(!line.contains('\n'), "one line: {stderr:?}");
    assert!(!line.chars().any(char::is_control), "no control characters: {line:?}");
    assert!(!line.contains("panicked"), "{line}");
    for needle in needles {
        assert!(line.contains(needle), "`{needle}` missing from: {line}");
    }
    line.to_string()
}

/// Bug: a relaxation that failed inside Nelder-Mead made argmin panic, instead of ending the run
/// with the solver's error.
#[test]
fn nelder_mead_on_a_failing_relaxation_exits_1_instead_of_panicking() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = write(dir.path(), "s.toml", b"[relaxation]\nmax_iterations = 5\n");
    let data = write(dir.path(), "d.csv", csv(24).as_bytes());
    for method in ["nelder-mead", "lbfgs"] {
        let out = octcd(&[
            "optimize",
            "--method",
            method,
            "--surrogate",
            "qp",
            "--depths",
            "5",
            "--scenario",
            scenario.to_str().unwrap(),
            "--currents",
            data.to_str().unwrap(),
        ]);
        one_line(&out, 1, &["MaxIterations"]);
    }
}

/// Bug: the CSV reader took any finite speed that was not negative, so a step at 1e308 m/s went on
/// to the planners instead of being refused as bad input.
#[test]
fn a_step_of_1e308_speeds_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let text = csv(4).replace("2,40,1.800", "2,40,1e308").replace("2,100,1.500", "2,100,1e308");
    let data = write(dir.path(), "d.csv", text.as_bytes());
    one_line(&octcd(&["plan", "--currents", data.to_str().unwrap()]), 2, &["d.csv", "line"]);
}

/// Bug: `--depths` was checked only for at least 2, so 18446744073709551615 or 100000 depths went
/// on to allocate a grid of that many depths.
#[test]
fn depths_of_u64_max_and_100000_are_refused_before_allocating() {
    for depths in ["18446744073709551615", "100000"] {
        one_line(&octcd(&["plan", "--depths", depths]), 2, &["--depths"]);
    }
}

/// Bug: `--population`, `--generations`, `--points` and `--threads` had no upper limit, so a
/// billion of them (or 100000 threads) was taken with nothing bounding its work or memory.
#[test]
fn populations_points_threads_and_boxes_beyond_their_limits_are_refused() {
    let cases: [&[&str]; 5] = [
        &["optimize", "--method", "ga", "--population", "1000000000"],
        &["optimize", "--method", "ga", "--generations", "1000000000"],
        &["sensitivity", "--points", "1000000000"],
        &["optimize", "--method", "ga", "--threads", "100000"],
        &["certify", "--max-boxes", "1000000000"],
    ];
    for args in cases {
        let named = args[args.len() - 2]; // the flag before the value
        one_line(&octcd(args), 2, &[named]);
    }
}

/// Bug: `plan --planner relaxed` on 192 000 steps grew to 7.4 GB in Clarabel's solver instead of
/// being refused.
#[test]
fn a_relaxed_plan_too_large_for_memory_is_refused_and_points_to_the_soft_planner() {
    let dir = tempfile::tempdir().unwrap();
    let data = write(dir.path(), "long.csv", csv(192_000).as_bytes());
    let out = octcd(&["plan", "--planner", "relaxed", "--currents", data.to_str().unwrap()]);
    one_line(&out, 2, &["--planner relaxed", "soft"]);
}

/// Bug: reports were printed with `println!`, which panics when stdout is a pipe whose reader
/// has gone (`plan --json | head -c 1`).
#[test]
fn a_closed_stdout_pipe_ends_quietly() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_octcd"))
        .args(["plan", "--json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 1];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap(); // then the pipe closes
    let status = child.wait().unwrap();
    let mut stderr = String::new();
    child.stderr.take().unwrap().read_to_string(&mut stderr).unwrap();
    assert_eq!(first[0], b'{');
    assert!(status.success(), "exit {status}; stderr: {stderr}");
    assert!(stderr.is_empty(), "quiet: {stderr}");
}

/// Bug: every failed write of `--out` was reported as bad input, so `synth --out /dev/full`
/// exited 2 instead of 1.
#[test]
fn a_full_disk_is_an_io_failure_not_bad_input() {
    let out = octcd(&["synth", "--days", "1", "--out", "/dev/full"]);
    one_line(&out, 1, &["--out /dev/full"]);
}

/// Bug: `kind = "relaxed"` in a scenario's `[planner]` was refused as `--planner relaxed`, naming a
/// flag the user never gave.
#[test]
fn a_planner_kind_from_the_scenario_is_named_at_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let s = write(dir.path(), "s.toml", b"# a comment\n[planner]\nkind = \"relaxed\"\n");
    let out = octcd(&["sensitivity", "--scenario", s.to_str().unwrap()]);
    let line = one_line(&out, 2, &["s.toml, line 3", "planner.kind = relaxed"]);
    assert!(!line.contains("--planner"), "{line}");
}

/// Bug: only the first line of clap's message was kept, so `synth` without `--out` said required
/// arguments were missing without naming `--out`.
#[test]
fn synth_without_out_names_out() {
    one_line(&octcd(&["synth"]), 2, &["--out"]);
}

/// Bug: the help gave `--fill-smoothing` a default of 0.02 while `RelaxSettings` used 0.05.
#[test]
fn help_shows_the_defaults_the_code_uses() {
    let help = String::from_utf8(octcd(&["plan", "--help"]).stdout).unwrap();
    let fill = octcd::relax::RelaxSettings::default().fill_smoothing;
    assert_eq!(fill, octcd::soft::SoftSettings::default().fill_smoothing);
    let mu = octcd::relax::RelaxSettings::default().generator_smoothing_kw;
    let gamma = octcd::soft::SoftSettings::default().temperature_kw;
    let compact: String = help.split_whitespace().collect::<Vec<_>>().join(" ");
    for (flag, default) in
        [("--fill-smoothing", fill), ("--generator-smoothing-kw", mu), ("--temperature-kw", gamma)]
    {
        let at = compact.find(flag).unwrap_or_else(|| panic!("{flag} in help"));
        let text = &compact[at..];
        let shown = text.split("[default: ").nth(1).and_then(|t| t.split(']').next()).unwrap();
        assert_eq!(shown.parse::<f64>().unwrap(), default, "{flag}");
    }
}

/// Bug: optimize, sensitivity, certify and reproduce shared plan's `--planner`, so their help
/// offered `relaxed` and `soft`, which they then refused.
#[test]
fn the_exact_commands_offer_only_exact_planners() {
    for command in ["optimize", "sensitivity", "certify", "reproduce"] {
        let help = String::from_utf8(octcd(&[command, "--help"]).stdout).unwrap();
        let planner =
            help.lines().skip_while(|l| !l.contains("--planner")).take(6).collect::<String>();
        assert!(planner.contains("dp") && planner.contains("mpc"), "{command}: {planner}");
        assert!(!planner.contains("relaxed") && !planner.contains("soft"), "{command}: {planner}");
    }
}

/// Bug (issue 30): `sweep --help` listed `--site`, `--columns` and `--depth-positive`, which
/// the sweep then refused; they stay refused, with the reason.
#[test]
fn sweep_help_lists_no_flag_the_sweep_refuses() {
    let help = String::from_utf8(octcd(&["sweep", "--help"]).stdout).unwrap();
    for flag in ["--site", "--columns", "--depth-positive"] {
        assert!(!help.contains(flag), "{flag} in sweep --help");
    }
    let dir = tempfile::tempdir().unwrap();
    let region = dir.path().join("r.nc");
    let region = region.to_str().unwrap();
    let made = octcd(&["synth", "--region", "--grid", "2x2", "--days", "1", "--out", region]);
    assert!(made.status.success());
    let out = dir.path().join("sweep");
    let refused =
        octcd(&["sweep", "--currents", region, "--site", "26,-80", "--out", out.to_str().unwrap()]);
    one_line(&refused, 2, &["--site"]);
    assert!(!out.exists());
}

/// Bug (issue 31): `sweep merge sh1 sh2 --out m --threads 2` printed clap's tip with raw
/// escapes (`\u{1b}[33m--threads\u{1b}[0m`): every subcommand's usage errors are unstyled.
#[test]
fn every_subcommands_usage_error_is_one_unstyled_line() {
    use clap::CommandFactory;
    let cli = octcd::cli::Cli::command();
    let mut paths: Vec<Vec<String>> = Vec::new();
    for command in cli.get_subcommands().filter(|c| c.get_name() != "help") {
        paths.push(vec![command.get_name().to_string()]);
        for inner in command.get_subcommands().filter(|c| c.get_name() != "help") {
            paths.push(vec![command.get_name().to_string(), inner.get_name().to_string()]);
        }
    }
    assert!(paths.len() >= 10, "{paths:?}");
    for path in paths {
        // An unknown flag after a positional-looking word: clap adds its `--` tip.
        let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
        args.extend(["--no-such-flag", "2"]);
        let out = octcd(&args);
        let line = one_line(&out, 2, &["--no-such-flag"]);
        assert!(!line.contains('\u{1b}') && !line.contains("\\u{1b}"), "{args:?}: {line}");
    }
    // The case reported, whose tip clap styles.
    let out = octcd(&["sweep", "merge", "sh1", "sh2", "--out", "m", "--threads", "2"]);
    let line = one_line(&out, 2, &["'--threads'", "'-- --threads'"]);
    assert!(!line.contains("\\u{1b}"), "{line}");
}

/// Bug (issue 31): `--help >/dev/full` exited 0, the help lost.
#[cfg(target_os = "linux")]
#[test]
fn help_to_a_full_stdout_fails() {
    let full = std::fs::File::create("/dev/full").unwrap();
    let out =
        Command::new(env!("CARGO_BIN_EXE_octcd")).arg("--help").stdout(full).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.starts_with("octcd: writing to stdout:"), "{stderr}");
}

/// Bug (issue 30): the top-level help had no first command, no example and no pointer to the
/// docs.
#[test]
fn top_level_help_says_where_to_start() {
    let help = String::from_utf8(octcd(&["--help"]).stdout).unwrap();
    assert!(help.contains("Start here:") && help.contains("octcd plan"), "{help}");
    assert!(help.contains("docs/cli.md") && help.contains("docs/model.md"), "{help}");
    assert!(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/cli.md").exists());
}

/// Bug: `--out` was written to a temporary beside it and renamed over it, so a symbolic link was
/// replaced by a plain file (its target untouched) and `--out /dev/null` meant a rename over the
/// device.
#[test]
fn out_through_a_symlink_writes_its_target_and_a_device_directly() {
    let dir = tempfile::tempdir().unwrap();
    let target = write(dir.path(), "target.csv", b"old");
    let link = dir.path().join("link.csv");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let out = octcd(&["synth", "--days", "1", "--out", link.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "a link still");
    assert!(std::fs::read_to_string(&target).unwrap().starts_with("time,depth_m,speed_m_s"));
    let out = octcd(&["synth", "--days", "1", "--out", "/dev/null"]);
    assert!(out.status.success());
    assert!(!std::fs::metadata("/dev/null").unwrap().is_file(), "/dev/null is still a device");
    let names: Vec<_> =
        std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names.len(), 2, "nothing hidden left: {names:?}");
}

/// Bug: clap's message was printed as rendered, so a 100 kB `--vars` value made a 100 kB stderr
/// line and a BEL in `--design` reached the terminal.
#[test]
fn control_characters_and_a_long_flag_value_stay_one_short_line() {
    // 100 kB: Linux refuses a single argument longer than 128 kB.
    let long = format!("d,{}", "x".repeat(100_000));
    for value in ["\u{1b}[31md\u{1b}[0m\nnu", long.as_str()] {
        let line = one_line(&octcd(&["optimize", "--vars", value]), 2, &["--vars"]);
        assert!(line.chars().count() < 1200, "{} characters", line.chars().count());
    }
    let line = one_line(&octcd(&["plan", "--design", "\u{7}20,700,31"]), 2, &["--design"]);
    assert!(!line.contains('\u{7}'));
}

/// Bug: runs.csv and history.csv were written by hand with the variable set unquoted, so `d,pg,nu`
/// split into three fields and every row had two more than the header.
#[test]
fn optimize_tables_parse_with_the_variable_set_quoted() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("o");
    let out = octcd(&[
        "optimize",
        "--method",
        "ga",
        "--population",
        "4",
        "--generations",
        "1",
        "--depths",
        "5",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for table in ["runs.csv", "history.csv"] {
        let mut reader = csv::Reader::from_path(out_dir.join(table)).unwrap();
        let width = reader.headers().unwrap().len();
        for row in reader.records() {
            let row = row.unwrap();
            assert_eq!(row.len(), width, "{table}");
            assert_eq!(&row[0], "d,pg,nu", "{table}");
        }
    }
}

// ---- Issue 31 (items 1, 9 and 11): pipes, FIFOs, stdin, memory, H1's block. ----

/// A child's output; a child still running after a minute (the FIFO bug hung for ever) is
/// killed and the test fails, so that no process is left behind.
fn finish(mut child: std::process::Child) -> Output {
    let start = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > std::time::Duration::from_secs(60) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("octcd hangs");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

mod issue31_inputs {
    use std::io::Write;
    use std::os::unix::ffi::OsStrExt;
    use std::os::unix::fs::OpenOptionsExt;
    use std::os::unix::process::CommandExt;
    use std::path::{Path, PathBuf};
    use std::process::{Child, Command, Output, Stdio};
    use std::time::Duration;

    use super::{finish, one_line};
    use crate::common::binary::{good_csv, octcd};

    fn mooring() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/netcdf/mooring_cf.nc")
    }

    /// Makes a FIFO at `dir/name`.
    fn fifo(dir: &Path, name: &str) -> PathBuf {
        let path = dir.join(name);
        let c = std::ffi::CString::new(path.as_os_str().as_bytes()).unwrap();
        // SAFETY: a valid NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0, "mkfifo {path:?}");
        path
    }

    fn spawn(args: &[&str], stdin: Stdio) -> Child {
        Command::new(env!("CARGO_BIN_EXE_octcd"))
            .args(args)
            .stdin(stdin)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    }

    /// Writes `bytes` to `out` in two pieces, the first 3 bytes (`CDF`), then the rest after a
    /// pause: a writer still writing when the reader starts.
    fn write_slowly(mut out: impl Write, bytes: &[u8]) {
        let (a, b) = bytes.split_at(bytes.len().min(3));
        let _ = out.write_all(a).and_then(|_| out.flush());
        std::thread::sleep(Duration::from_millis(100));
        let _ = out.write_all(b);
    }

    /// Runs the binary with `args` while a thread writes `bytes` into the FIFO at `path`.
    fn run_feeding_fifo(path: &Path, bytes: Vec<u8>, args: &[&str]) -> Output {
        let writer = {
            let path = path.to_path_buf();
            std::thread::spawn(move || {
                if let Ok(f) = std::fs::OpenOptions::new().write(true).open(&path) {
                    write_slowly(f, &bytes);
                }
            })
        };
        let out = finish(spawn(args, Stdio::null()));
        // A run that never opened the FIFO leaves the writer waiting for a reader: release it.
        let _ = std::fs::OpenOptions::new().read(true).custom_flags(libc::O_NONBLOCK).open(path);
        writer.join().unwrap();
        out
    }

    /// Runs the binary with `args`, `bytes` piped to its stdin by a thread.
    fn run_with_stdin(bytes: Vec<u8>, args: &[&str]) -> Output {
        let mut child = spawn(args, Stdio::piped());
        let stdin = child.stdin.take().unwrap();
        let writer = std::thread::spawn(move || write_slowly(stdin, &bytes));
        let out = finish(child);
        writer.join().unwrap();
        out
    }

    #[track_caller]
    fn read_as(out: &Output, format: &str) {
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "stderr: {stderr}");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.contains(&format!("format       {format}")), "{stdout}");
    }

    /// Bug: a `.nc` FIFO was opened, sniffed for 8 bytes, closed and opened again, so octcd
    /// hung; one whose writer was still writing was refused as "starts with neither CDF nor
    /// HDF5"; a CSV FIFO lost its first bytes ("the header is `ed_m_s`").
    #[test]
    fn a_fifo_of_netcdf_or_csv_is_read_once_without_hanging_or_losing_bytes() {
        let dir = tempfile::tempdir().unwrap();
        let nc = fifo(dir.path(), "f.nc");
        let out = run_feeding_fifo(
            &nc,
            std::fs::read(mooring()).unwrap(),
            &["currents", "--currents", nc.to_str().unwrap()],
        );
        read_as(&out, "NetCDF-3 classic (CDF-1)");
        let csv = fifo(dir.path(), "f.csv");
        let out = run_feeding_fifo(
            &csv,
            good_csv(24).into_bytes(),
            &["plan", "--depths", "5", "--currents", csv.to_str().unwrap()],
        );
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }

    /// Bug: `cat base.csv | octcd currents --currents /dev/stdin` lost the first bytes of the
    /// data; `--currents -` (stdin) reads it, CSV and NetCDF-3 alike.
    #[test]
    fn stdin_as_dash_or_dev_stdin_reads_csv_and_netcdf_3() {
        let nc = std::fs::read(mooring()).unwrap();
        for path in ["-", "/dev/stdin"] {
            let out = run_with_stdin(nc.clone(), &["currents", "--currents", path]);
            read_as(&out, "NetCDF-3 classic (CDF-1)");
            let out = run_with_stdin(good_csv(24).into_bytes(), &["currents", "--currents", path]);
            read_as(&out, "long CSV");
        }
        let out = run_with_stdin(Vec::new(), &["currents", "--currents", "-"]);
        one_line(&out, 2, &["stdin: the file is empty"]);
        // `site` says how to plan on what it wrote: the data again on stdin, not a file `stdin`.
        let dir = tempfile::tempdir().unwrap();
        let toml = dir.path().join("site.toml");
        let args = ["site", "--currents", "-", "--out", toml.to_str().unwrap()];
        let out = run_with_stdin(good_csv(24).into_bytes(), &args);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let said = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(said.contains("--currents - (the same data on stdin) --scenario"), "{said}");
    }

    /// The scenario file read from a FIFO (its reader reads once too).
    #[test]
    fn a_scenario_fifo_is_read_once() {
        let dir = tempfile::tempdir().unwrap();
        let toml = fifo(dir.path(), "s.toml");
        let out = run_feeding_fifo(
            &toml,
            b"[planner]\ndepth_count = 5\n".to_vec(),
            &["plan", "--scenario", toml.to_str().unwrap()],
        );
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }

    /// A sweep reads its region again (its fingerprint, a rerun): a FIFO is refused at once,
    /// not read twice (which hung).
    #[test]
    fn a_sweep_refuses_a_fifo_region_at_once() {
        let dir = tempfile::tempdir().unwrap();
        let nc = fifo(dir.path(), "r.nc");
        let bytes = std::fs::read(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/netcdf/hycom_glby.nc"),
        )
        .unwrap();
        let out_dir = dir.path().join("out");
        let out = run_feeding_fifo(
            &nc,
            bytes,
            &["sweep", "--currents", nc.to_str().unwrap(), "--out", out_dir.to_str().unwrap()],
        );
        one_line(&out, 2, &["r.nc", "not a regular file"]);
    }

    /// Bug: a directory, or an empty file, named x.nc was refused as "starts with neither CDF
    /// nor the HDF5 signature".
    #[test]
    fn a_directory_or_an_empty_file_named_x_nc_says_so() {
        let dir = tempfile::tempdir().unwrap();
        let folder = dir.path().join("x.nc");
        std::fs::create_dir(&folder).unwrap();
        let line = one_line(
            &octcd(&["currents", "--currents", folder.to_str().unwrap()]),
            2,
            &["x.nc", "is a directory"],
        );
        assert!(!line.contains("starts with neither"), "{line}");
        let empty = dir.path().join("e.nc");
        std::fs::write(&empty, b"").unwrap();
        let line = one_line(
            &octcd(&["plan", "--currents", empty.to_str().unwrap()]),
            2,
            &["e.nc: the file is empty"],
        );
        assert!(!line.contains("starts with neither"), "{line}");
    }

    /// Runs `command` under an address-space limit of `bytes` (`ulimit -v`).
    fn limit_address_space(command: &mut Command, bytes: u64) {
        // SAFETY: setrlimit is async-signal-safe; nothing else runs in the child.
        unsafe {
            command.pre_exec(move || {
                let limit = libc::rlimit { rlim_cur: bytes, rlim_max: bytes };
                match libc::setrlimit(libc::RLIMIT_AS, &limit) {
                    0 => Ok(()),
                    _ => Err(std::io::Error::last_os_error()),
                }
            });
        }
    }

    /// A pipe too long to hold under `ulimit -v` is the machine's failure (exit 1) in the
    /// memory limits' words, not an unreadable file (the read grows its buffer with
    /// `try_reserve`, never aborting).
    #[test]
    fn a_pipe_that_cannot_be_held_under_ulimit_v_is_a_memory_failure() {
        let mut command = Command::new(env!("CARGO_BIN_EXE_octcd"));
        command.args(["currents", "--currents", "-"]);
        command.stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::piped());
        limit_address_space(&mut command, 200_000_000);
        let mut child = command.spawn().unwrap();
        let mut stdin = child.stdin.take().unwrap();
        // 160 MB of text, written until octcd stops reading (then the write fails).
        let writer = std::thread::spawn(move || {
            let block = vec![b'1'; 1 << 20];
            for _ in 0..160 {
                if stdin.write_all(&block).is_err() {
                    break;
                }
            }
        });
        let out = finish(child);
        writer.join().unwrap();
        one_line(&out, 1, &["stdin: holding the input in memory", "ulimit -v"]);
    }

    /// A CSV read from a pipe is checked against `ulimit -v` before it is parsed, as a regular
    /// file is: 1.2 million rows need about 272 MB, refused under 250 MB (exit 1).
    #[test]
    fn a_csv_pipe_whose_parse_would_not_fit_ulimit_v_is_refused_before_parsing() {
        let mut text = String::from("time,depth_m,speed_m_s\n");
        for k in 0..400_000 {
            text += &format!("{k},40,1.0\n{k},100,1.1\n{k},160,0.9\n");
        }
        let mut command = Command::new(env!("CARGO_BIN_EXE_octcd"));
        command.args(["currents", "--currents", "-"]);
        command.stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::piped());
        limit_address_space(&mut command, 250_000_000);
        let mut child = command.spawn().unwrap();
        let stdin = child.stdin.take().unwrap();
        let writer = std::thread::spawn(move || write_slowly(stdin, text.as_bytes()));
        let out = finish(child);
        writer.join().unwrap();
        one_line(&out, 1, &["stdin: parsing its", "1200001 lines", "ulimit -v"]);
    }

    /// Bug: under `ulimit -v` a NetCDF file that could not be mapped was "cannot be read as
    /// NetCDF (a truncated or damaged file?): I/O error: Cannot allocate memory", exit 2: the
    /// machine's limit, not the file. The file: a NetCDF-3 fixture made 1 GB long by a sparse
    /// tail (nothing written), read whole without the limit.
    #[test]
    fn a_mapping_that_fails_under_ulimit_v_is_a_memory_failure() {
        let dir = tempfile::tempdir().unwrap();
        let big = dir.path().join("big.nc");
        std::fs::copy(mooring(), &big).unwrap();
        std::fs::OpenOptions::new().write(true).open(&big).unwrap().set_len(1 << 30).unwrap();
        let path = big.to_str().unwrap();
        let run = |args: &[&str], limit: Option<u64>| {
            let mut command = Command::new(env!("CARGO_BIN_EXE_octcd"));
            command.args(args);
            if let Some(bytes) = limit {
                limit_address_space(&mut command, bytes);
            }
            command.output().unwrap()
        };
        let out = run(&["currents", "--currents", path], None);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        for command in ["currents", "plan"] {
            let out = run(&[command, "--currents", path], Some(300_000_000));
            let line = one_line(&out, 1, &["big.nc: mapping its 1074 MB", "ulimit -v"]);
            assert!(!line.contains("cannot be read as NetCDF"), "{line}");
        }
    }
}

/// The last fresh pass of issue 31 (pipes, FIFOs, antimeridian regions, concurrent sweeps,
/// `ulimit -v`): one test per failure it found.
mod issue31_pass {
    use std::os::unix::ffi::OsStrExt;
    use std::os::unix::process::CommandExt;
    use std::path::{Path, PathBuf};
    use std::process::{Command, Output, Stdio};

    use super::{finish, one_line};
    use crate::common::binary::octcd;

    fn s(path: &Path) -> &str {
        path.to_str().unwrap()
    }

    /// `octcd args` under an address-space limit of `bytes` (`ulimit -v`).
    fn limited(args: &[&str], bytes: u64) -> Output {
        let mut command = Command::new(env!("CARGO_BIN_EXE_octcd"));
        command.args(args).stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped());
        // SAFETY: setrlimit is async-signal-safe; nothing else runs in the child.
        unsafe {
            command.pre_exec(move || {
                let limit = libc::rlimit { rlim_cur: bytes, rlim_max: bytes };
                match libc::setrlimit(libc::RLIMIT_AS, &limit) {
                    0 => Ok(()),
                    _ => Err(std::io::Error::last_os_error()),
                }
            });
        }
        finish(command.spawn().unwrap())
    }

    /// A 3 × 3 region of two days at `dir/r.nc`.
    fn region(dir: &Path) -> PathBuf {
        let path = dir.join("r.nc");
        let out = octcd(&[
            "--quiet",
            "synth",
            "--region",
            "--grid",
            "3x3",
            "--days",
            "2",
            "--out",
            s(&path),
        ]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        path
    }

    /// What `dir` holds besides `keep`, by name.
    fn others(dir: &Path, keep: &[&str]) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| !keep.contains(&n.as_str()))
            .collect();
        names.sort();
        names
    }

    /// Bug: `sweep --scenario FIFO` hung for ever: the sweep reads its scenario more than once,
    /// and the second open of the FIFO waited for a writer. Refused at once (status 2, naming
    /// `--scenario`), before the FIFO is opened; nothing is written.
    #[test]
    fn a_sweep_with_a_fifo_as_scenario_is_refused_at_once_instead_of_hanging() {
        let dir = tempfile::tempdir().unwrap();
        let region = region(dir.path());
        let fifo = dir.path().join("s.toml");
        let c = std::ffi::CString::new(fifo.as_os_str().as_bytes()).unwrap();
        // SAFETY: a valid NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let out_dir = dir.path().join("sw");
        let child = Command::new(env!("CARGO_BIN_EXE_octcd"))
            .args(["sweep", "--currents", s(&region), "--scenario", s(&fifo)])
            .args(["--out", s(&out_dir)])
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let line = one_line(&finish(child), 2, &["--scenario", "s.toml", "not a regular file"]);
        assert!(line.contains("copy it to a file"), "{line}");
        assert_eq!(others(dir.path(), &["r.nc", "s.toml"]), Vec::<String>::new());
    }

    /// Bug: `sweep merge` checked no memory: under `ulimit -v` 20 MB it aborted drawing its
    /// maps ("memory allocation of 4449296 bytes failed", status 134) and left its temporary
    /// set behind, and which limit it survived was luck. It is refused before the set is begun
    /// below what every command needs (128 MiB), in the memory limits' words (status 1); the
    /// test runs under 60 MB, where the debug binary still starts.
    #[test]
    fn sweep_merge_under_a_small_ulimit_v_is_a_memory_failure_not_an_abort() {
        let dir = tempfile::tempdir().unwrap();
        let region = region(dir.path());
        for k in 1..=2 {
            let shard = format!("{k}/2");
            let out = dir.path().join(format!("sh{k}"));
            let args = ["--quiet", "sweep", "--currents", s(&region), "--shard", &shard];
            let done = octcd(&[&args[..], &["--out", s(&out)]].concat());
            assert!(done.status.success(), "{}", String::from_utf8_lossy(&done.stderr));
        }
        let (sh1, sh2) = (dir.path().join("sh1"), dir.path().join("sh2"));
        let merged = dir.path().join("m");
        let args = ["--quiet", "sweep", "merge", s(&sh1), s(&sh2), "--out", s(&merged)];
        let out = limited(&args, 60_000_000);
        one_line(&out, 1, &["sweep merge: writing the merged set needs about", "ulimit -v"]);
        assert_eq!(others(dir.path(), &["r.nc", "sh1", "sh2"]), Vec::<String>::new());
    }

    /// Bug: a sweep under a `ulimit -v` too small for its first column made its journal, then
    /// failed at the first site, leaving the empty journal behind. The limit is checked before
    /// the journal is begun (status 1): nothing is left.
    #[test]
    fn a_sweep_under_too_small_a_ulimit_v_leaves_no_journal() {
        let dir = tempfile::tempdir().unwrap();
        let region = region(dir.path());
        let out_dir = dir.path().join("sw");
        let args = ["--quiet", "sweep", "--currents", s(&region), "--out", s(&out_dir)];
        let out = limited(&args, 100_000_000);
        one_line(&out, 1, &["r.nc: a sweep reading columns of 48 times", "ulimit -v"]);
        assert_eq!(others(dir.path(), &["r.nc"]), Vec::<String>::new());
    }

    /// Bug: `optimize --vars cable --method bfgs` on the default data ended with exit 1 and
    /// argmin's "Search direction must be a descent direction": BFGS's update met a curvature
    /// y·s <= 0 and its next direction climbed. The run now stops at the iterate it reached and
    /// goes on to the polish, as a converged run does.
    #[test]
    fn bfgs_meeting_a_non_descent_direction_ends_at_its_best_iterate() {
        let out = octcd(&["--quiet", "optimize", "--vars", "cable", "--method", "bfgs", "--json"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{stderr}");
        assert!(!stderr.contains("descent direction"), "{stderr}");
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let run = &report["runs"][0];
        assert_eq!(run["method"], "bfgs", "{run}");
        let best = run["best"]["power_to_weight_kw_per_kg"].as_f64();
        let before = run["before_polish"]["power_to_weight_kw_per_kg"].as_f64();
        assert!(best.is_some_and(|p| p > 0.0) && before.is_some(), "{run}");
        assert!(best >= before, "the polish keeps the better point: {run}");
    }
}
