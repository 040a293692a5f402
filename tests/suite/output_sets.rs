//! The binary's outputs under faults (docs/cli.md, "Output files" and "Exit status"): a stderr
//! that cannot be written, writers of one folder at once, signals and kills, and folders octcd
//! did not write. One regression test per failure of the adversarial pass, named after it.

use crate::common;

use std::fs;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::Duration;

use common::binary::{good_csv, octcd, write};

/// The binary with `args`, stderr on `/dev/full` (every write fails with ENOSPC).
fn with_full_stderr(args: &[&str]) -> Output {
    let full = fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
    Command::new(env!("CARGO_BIN_EXE_octcd")).args(args).stderr(full).output().unwrap()
}

/// The binary with `args`, stderr a pipe whose reader has left (every write fails with EPIPE).
fn with_closed_stderr(args: &[&str]) -> std::process::ExitStatus {
    let mut child = Command::new(env!("CARGO_BIN_EXE_octcd"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stderr.take());
    child.wait().unwrap()
}

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> =
        fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    names
}

/// Bug: messages went through `eprintln!`, which panics when stderr fails: `plan --depths 1` with
/// stderr on /dev/full exited 101, and `reproduce` died on a closed stderr pipe, leaving no folder.
#[test]
fn a_diagnostic_that_cannot_be_written_never_decides_the_exit_status() {
    let dir = tempfile::tempdir().unwrap();
    let data = write(dir.path(), "small.csv", good_csv(6).as_bytes());
    let data = data.to_str().unwrap();
    let out = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let (synth_out, plan_out, optimize_out) = (out("s.csv"), out("p"), out("o"));
    let (sensitivity_out, certify_out, reproduce_out) = (out("se"), out("c"), out("r"));
    let small = ["--currents", data, "--depths", "3"];
    let runs: Vec<(Vec<&str>, i32)> = vec![
        (vec!["plan", "--depths", "1"], 2),
        (vec!["plan", "--out", &plan_out], 0),
        (vec!["synth", "--days", "2", "--out", &synth_out], 0),
        (vec!["synth", "--days", "-1", "--out", &synth_out], 2),
        (vec!["optimize", "--method", "lbfgs", "--out", &optimize_out], 0),
        (vec!["optimize", "--population", "1"], 2),
        (vec!["sensitivity", "--points", "2", "--out", &sensitivity_out], 0),
        (vec!["certify", "--max-boxes", "5", "--out", &certify_out], 0),
        (vec!["certify", "--tolerance", "2"], 2),
        (vec!["mass"], 0),
        (vec!["mass", "--design", "0,0,0"], 2),
        (vec!["reproduce", "--threads", "0"], 2),
        (vec!["reproduce", "--out", &reproduce_out], 0),
        (vec!["no-such-command"], 2),
        (vec![], 2),
    ];
    for (args, status) in runs {
        let args: Vec<&str> = match args.first() {
            Some(&c) if c != "synth" && c != "mass" && !args.contains(&"--depths") => {
                [args.as_slice(), &small].concat()
            }
            _ => args,
        };
        let full = with_full_stderr(&args);
        assert_eq!(full.status.code(), Some(status), "stderr on /dev/full: {args:?}");
        let closed = with_closed_stderr(&args);
        assert_eq!(closed.code(), Some(status), "stderr a closed pipe: {args:?}");
    }
    for set in ["p", "o", "se", "c", "r"] {
        assert!(dir.path().join(set).join(".octcd-manifest.json").exists(), "{set} written");
    }
}

/// Bug: `synth` wrote a line to stderr on success, where the docs promise nothing.
#[test]
fn synth_says_nothing_on_success() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("s.csv");
    let out = octcd(&["synth", "--days", "1", "--out", file.to_str().unwrap()]);
    assert!(out.status.success());
    assert_eq!(String::from_utf8_lossy(&out.stderr), "", "nothing on stderr at exit 0");
    assert_eq!(names(dir.path()), ["s.csv"]);
}

/// Bug: `reproduce --out keep`, where `keep/` held the user's `thesis.tex`, replaced the folder
/// whole and so silently deleted the file.
#[test]
fn reproduce_never_deletes_a_users_file_and_refuses_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let keep = dir.path().join("keep");
    fs::create_dir(&keep).unwrap();
    write(&keep, "thesis.tex", b"years of work");
    let out = octcd(&["reproduce", "--out", keep.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("thesis.tex") && stderr.contains("--force"), "{stderr}");
    assert_eq!(fs::read_to_string(keep.join("thesis.tex")).unwrap(), "years of work");
    assert_eq!(names(dir.path()), ["keep"], "nothing written beside it");
}

/// Bug: `reproduce --out .` and `reproduce --out notes.txt` (a regular file) ran the whole study,
/// 57 s on the default record, and only then failed.
#[test]
fn reproduce_refuses_the_working_folder_a_file_and_the_datas_folder_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let notes = write(dir.path(), "notes.txt", b"mine");
    let data = write(dir.path(), "rec.csv", good_csv(6).as_bytes());
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_octcd"))
            .args(args)
            .current_dir(dir.path())
            .output()
            .unwrap()
    };
    for args in [
        vec!["reproduce", "--out", "."],
        vec!["reproduce", "--out", notes.to_str().unwrap()],
        vec!["reproduce", "--out", "..", "--force"],
        vec!["reproduce", "--out", dir.path().to_str().unwrap(), "--currents", "rec.csv"],
        vec!["plan", "--out", "notes.txt"],
        vec!["synth", "--out", "."],
    ] {
        let out = run(&args);
        // Refused by the check: no study ran (it takes seconds, and writes progress).
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.contains("--out"), "{args:?}: {stderr}");
    }
    assert_eq!(fs::read_to_string(&notes).unwrap(), "mine");
    assert!(data.exists());
    assert_eq!(names(dir.path()), ["notes.txt", "rec.csv"]);
}

/// Two `optimize --out oc` runs at once used to leave runs.csv of one and optimize.json of the
/// other: now every set in the folder is one run's.
#[test]
fn optimize_runs_at_once_on_one_folder_leave_one_runs_files() {
    let dir = tempfile::tempdir().unwrap();
    let oc = dir.path().join("oc");
    let oc = oc.to_str().unwrap();
    for _round in 0..3 {
        let children: Vec<_> = (1..=4)
            .map(|seed| {
                let seed = seed.to_string();
                Command::new(env!("CARGO_BIN_EXE_octcd"))
                    .args(["optimize", "--method", "ga", "--population", "4", "--generations"])
                    .args(["2", "--depths", "5", "--seed", &seed, "--out", oc])
                    .stdout(Stdio::null())
                    .stderr(Stdio::null())
                    .spawn()
                    .unwrap()
            })
            .collect();
        for mut child in children {
            assert!(child.wait().unwrap().success());
        }
        let json: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(dir.path().join("oc/optimize.json")).unwrap())
                .unwrap();
        let wall_s = json["runs"][0]["wall_s"].as_f64().unwrap();
        let mut runs = csv::Reader::from_path(dir.path().join("oc/runs.csv")).unwrap();
        let column = runs.headers().unwrap().iter().position(|h| h == "wall_s").unwrap();
        let row = runs.records().next().unwrap().unwrap();
        assert_eq!(row[column].parse::<f64>().unwrap(), wall_s, "runs.csv and optimize.json");
        let mut history = csv::Reader::from_path(dir.path().join("oc/history.csv")).unwrap();
        let column = history.headers().unwrap().iter().position(|h| h == "wall_s").unwrap();
        let last = history.records().last().unwrap().unwrap();
        assert!(last[column].parse::<f64>().unwrap() <= wall_s, "history.csv");
        assert_eq!(names(dir.path()), ["oc"], "nothing hidden left");
    }
}

/// An interrupted `synth` of a long record left a temporary of hundreds of MB: SIGINT,
/// SIGTERM and SIGHUP (issue 31: it left `.DIR.octcd-PID-N` behind) now remove it and exit
/// 130, 143 and 129; after a SIGKILL the next run removes it.
#[test]
fn an_interrupted_synth_leaves_no_temporary() {
    use std::os::unix::process::CommandExt;
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("rec.csv");
    fs::write(&rec, "the old record").unwrap();
    let signals = [("INT", Some(130)), ("TERM", Some(143)), ("HUP", Some(129)), ("KILL", None)];
    for (signal, status) in signals {
        let mut command = Command::new(env!("CARGO_BIN_EXE_octcd"));
        command.args(["synth", "--days", "4000", "--out", rec.to_str().unwrap()]);
        // SAFETY: signal() is async-signal-safe. A test run under nohup passes SIGHUP on
        // ignored, which octcd keeps (as it should): the child here starts with the default.
        unsafe {
            command.pre_exec(|| {
                libc::signal(libc::SIGHUP, libc::SIG_DFL);
                Ok(())
            });
        }
        let mut child = command.stderr(Stdio::null()).spawn().unwrap();
        // The temporary is made before the record is generated.
        let started = std::time::Instant::now();
        while names(dir.path()).len() < 2 && started.elapsed() < Duration::from_secs(60) {
            std::thread::sleep(Duration::from_millis(20));
        }
        assert_eq!(names(dir.path()).len(), 2, "the temporary exists");
        let pid = child.id().to_string();
        let killed = Command::new("kill").args([&format!("-{signal}"), &pid]).status().unwrap();
        assert!(killed.success());
        let code = child.wait().unwrap().code();
        assert_eq!(code, status, "SIG{signal}");
        assert_eq!(fs::read_to_string(&rec).unwrap(), "the old record", "SIG{signal}");
        if status.is_some() {
            assert_eq!(names(dir.path()), ["rec.csv"], "SIG{signal}: the temporary removed");
        }
    }
    assert_eq!(names(dir.path()).len(), 2, "a SIGKILLed run's temporary, until the next run");
    let out = octcd(&["synth", "--days", "1", "--out", rec.to_str().unwrap()]);
    assert!(out.status.success());
    assert_eq!(names(dir.path()), ["rec.csv"], "the next run removed it");
}

/// Killed `reproduce` runs left `.kl.new-PID` folders for good: the next run writing the same
/// target finds their lock free and removes them.
#[test]
fn what_killed_reproduce_runs_left_is_removed_by_the_next_run() {
    let dir = tempfile::tempdir().unwrap();
    let kl = dir.path().join("kl");
    let mut left: Vec<Vec<String>> = Vec::new();
    for _ in 0..2 {
        let mut child = Command::new(env!("CARGO_BIN_EXE_octcd"))
            .args(["reproduce", "--quiet", "--out", kl.to_str().unwrap()])
            .stdout(Stdio::null())
            .spawn()
            .unwrap();
        let started = std::time::Instant::now();
        let before = left.last().cloned().unwrap_or_default();
        while [Vec::new(), before.clone()].contains(&names(dir.path()))
            && started.elapsed() < Duration::from_secs(60)
        {
            std::thread::sleep(Duration::from_millis(20));
        }
        child.kill().unwrap();
        child.wait().unwrap();
        left.push(names(dir.path()));
    }
    // The second run removed the first one's folder as it started, then was killed too.
    assert_eq!(left[0].len(), 1, "{left:?}");
    assert_eq!(left[1].len(), 1, "{left:?}");
    assert_ne!(left[0], left[1], "{left:?}");
    let out = octcd(&["plan", "--depths", "5", "--out", kl.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(names(dir.path()), ["kl"], "the next run removed them");
    assert_eq!(names(&kl), [".octcd-manifest.json", "path.csv", "plan.json"]);
}

/// Bug (issue 31): `plan --out res --figures res/figs` wrote res/figs, then refused res ("holds
/// figs and no .octcd-manifest.json"), and so did every rerun. Nested targets are refused
/// before any work, naming --figures; the same folder stays one set.
#[test]
fn figures_inside_out_are_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let (res, figs) = (dir.path().join("res"), dir.path().join("res").join("figs"));
    let (res_s, figs_s) = (res.to_str().unwrap(), figs.to_str().unwrap());
    for args in [["--out", res_s, "--figures", figs_s], ["--out", figs_s, "--figures", res_s]] {
        let out = octcd(&[&["plan"][..], &args].concat());
        assert_eq!(out.status.code(), Some(2));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.starts_with("octcd: --figures ") && stderr.contains("--out"), "{stderr}");
        assert!(names(dir.path()).is_empty(), "nothing written: {:?}", names(dir.path()));
    }
    let out = octcd(&["plan", "--out", res_s, "--figures", res_s]);
    assert!(out.status.success());
    assert!(res.join("depth_path.png").exists() && res.join("plan.json").exists());
}

/// Bug (issue 31): a `--figures` folder that could not be made was reported as `--out`.
#[test]
fn a_figures_folder_that_cannot_be_made_is_named_as_figures() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("afile");
    fs::write(&file, "mine").unwrap();
    let out = octcd(&["plan", "--figures", file.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.starts_with("octcd: --figures ") && stderr.contains("not a folder"), "{stderr}");
    assert_eq!(fs::read_to_string(&file).unwrap(), "mine");
}

/// Bug (issue 31): an `--out` that is a loop of symbolic links exited 1 (a failure), not 2 (bad
/// input), for a set and for a single file alike.
#[test]
fn an_out_that_is_a_loop_of_links_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    std::os::unix::fs::symlink(&b, &a).unwrap();
    std::os::unix::fs::symlink(&a, &b).unwrap();
    for args in [["plan", "--out"], ["synth", "--out"]] {
        let out = octcd(&[&args[..], &[a.to_str().unwrap()]].concat());
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("loop of symbolic links"), "{stderr}");
    }
    assert_eq!(names(dir.path()), ["a", "b"]);
}
