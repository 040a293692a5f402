//! The output rules of docs/cli.md ("Output files"), step by step, with faults injected at each
//! step of a set's swap ([`super::temp::fault`]).

use std::fs;
use std::path::Path;

use super::temp::fault::fail_at;
use super::*;

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// A set of `files` (name, contents) written to `target`.
fn write_set(target: &Path, files: &[(&str, &str)]) -> Result<Option<String>, Error> {
    let set =
        OutputSet::prepare(target, SetRequest { command: "test".into(), ..Default::default() })?;
    for (name, text) in files {
        set.write_with(name, |w| w.write_all(text.as_bytes()))?;
    }
    set.commit()
}

/// The files of the set at `dir` (manifest left out) with their contents.
fn contents(dir: &Path) -> Vec<(String, String)> {
    names(dir)
        .into_iter()
        .filter(|n| n != MANIFEST)
        .map(|n| {
            let text = fs::read_to_string(dir.join(&n)).unwrap();
            (n, text)
        })
        .collect()
}

fn pairs(files: &[(&str, &str)]) -> Vec<(String, String)> {
    files.iter().map(|(n, t)| (n.to_string(), t.to_string())).collect()
}

#[test]
fn a_link_is_followed_and_kept() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("target.csv");
    fs::write(&target, "old").unwrap();
    let link = dir.path().join("link.csv");
    std::os::unix::fs::symlink("target.csv", &link).unwrap();
    let mut out = OutputFile::prepare(&link).unwrap();
    out.write_with(|w| w.write_all(b"new")).unwrap();
    out.commit().unwrap();
    assert!(fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "still a link");
    assert_eq!(fs::read_to_string(&target).unwrap(), "new");
    assert_eq!(names(dir.path()), ["link.csv", "target.csv"], "no temporary left");
}

#[test]
fn a_device_is_written_not_replaced() {
    let mut out = OutputFile::prepare(Path::new("/dev/null")).unwrap();
    out.write_with(|w| w.write_all(b"anything")).unwrap();
    out.commit().unwrap();
    assert!(!fs::metadata("/dev/null").unwrap().is_file(), "/dev/null is still a device");
}

#[test]
fn a_file_dropped_before_commit_leaves_the_old_file_and_no_temporary() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("rec.csv");
    fs::write(&target, "old").unwrap();
    let mut out = OutputFile::prepare(&target).unwrap();
    out.write_with(|w| w.write_all(b"half")).unwrap();
    drop(out);
    assert_eq!(fs::read_to_string(&target).unwrap(), "old");
    assert_eq!(names(dir.path()), ["rec.csv"]);
}

#[test]
fn a_folder_is_refused_as_a_file_target() {
    let dir = tempfile::tempdir().unwrap();
    let e = OutputFile::prepare(dir.path()).unwrap_err();
    assert_eq!(e.exit_code(), 2, "{e}");
}

#[test]
fn a_set_is_replaced_whole_or_not_at_all() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results");
    let old = [("a.csv", "old a"), ("b.json", "old b")];
    write_set(&out, &old).unwrap();
    let set = OutputSet::prepare(&out, SetRequest::default()).unwrap();
    set.write_with("half.md", |w| w.write_all(b"half")).unwrap();
    drop(set); // the command failed after writing part of its set
    assert_eq!(contents(&out), pairs(&old), "left untouched");
    let new = [("c.csv", "new c")];
    write_set(&out, &new).unwrap();
    assert_eq!(contents(&out), pairs(&new), "the new set, nothing of the old");
    assert_eq!(names(dir.path()), ["results"], "nothing hidden left");
    let manifest: Manifest =
        serde_json::from_str(&fs::read_to_string(out.join(MANIFEST)).unwrap()).unwrap();
    assert_eq!(manifest.files, ["c.csv"]);
    assert_eq!(manifest.octcd_version, env!("CARGO_PKG_VERSION"));
}

/// Each step of building and swapping a set fails in turn: the target holds the old set or the
/// new one, whole, and the next run leaves nothing hidden behind.
#[test]
fn a_fault_at_any_step_leaves_one_whole_set() {
    let old = [("a.csv", "old a"), ("b.json", "old b")];
    let new = [("a.csv", "new a"), ("c.png", "new c")];
    for step in ["lock", "create", "manifest", "exchange", "rename", "remove-old"] {
        let mut failures = 0;
        for existing in [true, false] {
            let dir = tempfile::tempdir().unwrap();
            let out = dir.path().join("out");
            if existing {
                write_set(&out, &old).unwrap();
            }
            fail_at(Some(step));
            let result = write_set(&out, &new);
            fail_at(None);
            let found = if out.exists() { contents(&out) } else { Vec::new() };
            let before = if existing { pairs(&old) } else { Vec::new() };
            match &result {
                Ok(_) => assert_eq!(found, pairs(&new), "{step}, existing {existing}"),
                Err(e) => {
                    failures += 1;
                    assert_eq!(found, before, "{step}, existing {existing}: {e}");
                    assert_eq!(e.exit_code(), 1, "{step}: an I/O failure");
                }
            }
            // The next run removes whatever the failed one left and writes its set.
            write_set(&out, &new).unwrap();
            assert_eq!(contents(&out), pairs(&new), "{step}: the next run");
            assert_eq!(names(dir.path()), ["out"], "{step}, existing {existing}: leftovers");
        }
        // Only a failure to remove the old set lets the run succeed: the new set is in place.
        assert_eq!(failures > 0, step != "remove-old", "{step}: {failures} failures");
    }
}

#[test]
fn a_folder_octcd_did_not_write_is_refused_and_kept() {
    let dir = tempfile::tempdir().unwrap();
    let keep = dir.path().join("keep");
    fs::create_dir(&keep).unwrap();
    fs::write(keep.join("thesis.tex"), "years of work").unwrap();
    let e = write_set(&keep, &[("summary.md", "new")]).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    let message = e.to_string();
    assert!(message.contains("thesis.tex") && message.contains("--force"), "{message}");
    assert_eq!(fs::read_to_string(keep.join("thesis.tex")).unwrap(), "years of work");
    assert_eq!(names(dir.path()), ["keep"], "nothing written beside it");

    // A set octcd wrote, with a user's file added since, is not octcd's alone either.
    let results = dir.path().join("results");
    write_set(&results, &[("summary.md", "old")]).unwrap();
    fs::write(results.join("notes.txt"), "mine").unwrap();
    let e = write_set(&results, &[("summary.md", "new")]).unwrap_err();
    assert!(e.to_string().contains("notes.txt"), "{e}");
    assert_eq!(fs::read_to_string(results.join("notes.txt")).unwrap(), "mine");
}

/// Bug (issue 31, item 11): a set whose manifest was emptied read "holds plan.json and no
/// .octcd-manifest.json", and once "holds .octcd-manifest.json and no .octcd-manifest.json".
/// The message says the manifest is damaged, and how to recover; nothing is removed.
#[test]
fn a_damaged_manifest_is_named_as_damaged_with_the_way_out() {
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results");
    write_set(&results, &[("plan.json", "{}")]).unwrap();
    for damage in ["", "{\"octcd_version\": \"0.1"] {
        fs::write(results.join(MANIFEST), damage).unwrap();
        let e = write_set(&results, &[("plan.json", "new")]).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        let message = e.to_string();
        assert!(
            message.contains(
                "has a damaged manifest (.octcd-manifest.json is empty or not a manifest)"
            ),
            "{message}"
        );
        assert!(message.contains("remove the folder") && message.contains("--force"), "{message}");
        assert!(!message.contains("no .octcd-manifest.json"), "{message}");
        assert_eq!(fs::read_to_string(results.join("plan.json")).unwrap(), "{}", "kept");
    }
}

#[test]
fn force_moves_a_foreign_folder_aside_whole() {
    let dir = tempfile::tempdir().unwrap();
    let keep = dir.path().join("keep");
    fs::create_dir(&keep).unwrap();
    fs::write(keep.join("thesis.tex"), "years of work").unwrap();
    let request = SetRequest { force: true, ..Default::default() };
    let set = OutputSet::prepare(&keep, request).unwrap();
    set.write_with("summary.md", |w| w.write_all(b"new")).unwrap();
    let note = set.commit().unwrap().expect("a note says where the folder went");
    assert!(note.contains("keep.old"), "{note}");
    assert_eq!(
        fs::read_to_string(dir.path().join("keep.old/thesis.tex")).unwrap(),
        "years of work"
    );
    assert_eq!(contents(&keep), pairs(&[("summary.md", "new")]));
}

#[test]
fn the_working_folder_and_a_file_are_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("notes.txt");
    fs::write(&file, "notes").unwrap();
    assert_eq!(OutputSet::prepare(&file, SetRequest::default()).unwrap_err().exit_code(), 2);
    let e = OutputSet::prepare(Path::new("."), SetRequest::default()).unwrap_err();
    assert!(e.to_string().contains("working folder"), "{e}");
    assert_eq!(
        OutputSet::prepare(Path::new("/"), SetRequest::default()).unwrap_err().exit_code(),
        2
    );
    let empty = OutputSet::prepare(Path::new(""), SetRequest::default()).unwrap_err();
    assert_eq!(empty.exit_code(), 2);
    assert_eq!(OutputFile::prepare(Path::new("")).unwrap_err().exit_code(), 2);
    // A set never committed removes the folders it made for itself.
    let deep = dir.path().join("a/b/c");
    drop(OutputSet::prepare(&deep, SetRequest::default()).unwrap());
    assert!(!dir.path().join("a").exists(), "a/b made for the set, removed with it");
    let data = dir.path().join("data");
    fs::create_dir(&data).unwrap();
    fs::write(data.join("rec.csv"), "x").unwrap();
    let request =
        SetRequest { inputs: vec![data.join("rec.csv")], force: true, ..Default::default() };
    let e = OutputSet::prepare(&data, request).unwrap_err();
    assert!(e.to_string().contains("holds the input"), "{e}");
    assert_eq!(fs::read_to_string(&file).unwrap(), "notes");
}

/// Temporaries whose lock is free belong to dead runs and are removed; a live run's are kept.
#[test]
fn what_dead_runs_left_is_removed_and_live_runs_are_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let dead_dir = dir.path().join(".out.octcd-4000000-0");
    fs::create_dir(&dead_dir).unwrap();
    fs::write(dead_dir.join("half.csv"), "half").unwrap();
    let dead_file = dir.path().join(".out.octcd-4000000-1");
    fs::write(&dead_file, "half").unwrap();
    let live = OutputSet::prepare(&out, SetRequest::default()).unwrap();
    let live_dir = live.dir().to_path_buf();
    // A user's file that only looks like a temporary is not one.
    let lookalike = dir.path().join(".out.octcd-notes");
    fs::write(&lookalike, "mine").unwrap();
    let other = dir.path().join("other"); // another target's temporaries are not ours
    let others = dir.path().join(".other.octcd-4000000-2");
    fs::create_dir(&others).unwrap();
    write_set(&out, &[("a.csv", "a")]).unwrap();
    assert!(!dead_dir.exists() && !dead_file.exists(), "the dead runs' temporaries");
    assert!(live_dir.exists(), "a live run's temporary is kept");
    assert!(others.exists() && !other.exists());
    assert_eq!(fs::read_to_string(&lookalike).unwrap(), "mine");
    drop(live);
    assert!(!live_dir.exists());
}

/// N writers of one target at once: each swap is whole, so the target ends as one writer's
/// set, and nothing is left beside it.
#[test]
fn writers_at_once_leave_one_whole_set() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("oc");
    std::thread::scope(|s| {
        for i in 0..8 {
            let out = &out;
            s.spawn(move || {
                for round in 0..5 {
                    let tag = format!("writer {i} round {round}");
                    let files = [("runs.csv", tag.as_str()), ("history.csv", tag.as_str())];
                    write_set(out, &files).unwrap();
                }
            });
        }
    });
    let found = contents(&out);
    assert_eq!(found.len(), 2);
    assert_eq!(found[0].1, found[1].1, "both files from one writer: {found:?}");
    assert_eq!(names(dir.path()), ["oc"]);
}

/// A manifest that names a path outside its folder, or a folder, does not make octcd remove it.
#[test]
fn a_manifest_naming_paths_outside_its_folder_removes_nothing_there() {
    let dir = tempfile::tempdir().unwrap();
    let precious = dir.path().join("precious.txt");
    fs::write(&precious, "keep").unwrap();
    let stale = dir.path().join(".out.octcd-4000000-0");
    fs::create_dir_all(stale.join("sub")).unwrap();
    fs::write(stale.join("sub/inside.txt"), "keep too").unwrap();
    let manifest =
        r#"{"octcd_version": "0", "command": "x", "files": ["../precious.txt", "sub", ".."]}"#;
    fs::write(stale.join(MANIFEST), manifest).unwrap();
    write_set(&dir.path().join("out"), &[("a.csv", "a")]).unwrap();
    assert_eq!(fs::read_to_string(&precious).unwrap(), "keep");
    assert_eq!(fs::read_to_string(stale.join("sub/inside.txt")).unwrap(), "keep too");
}

/// Bug (issue 31, the last pass): on a full disk a figure's failed write named the temporary
/// folder (`small/.f.octcd-PID-1/resource.png`), not `--figures small/f`. A failed write inside
/// the set is named by the flag and the file.
#[test]
fn a_failed_write_in_a_set_names_the_flag_not_the_temporary_folder() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("f");
    let set = OutputSet::prepare_for("--figures", &target, SetRequest::default()).unwrap();
    let full = || std::io::Error::from_raw_os_error(28);
    let err = set
        .in_dir(|d| Err::<(), _>(Error::io(d.join("resource.png").display(), full())))
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("--figures ") && err.contains("/f/resource.png: "), "{err}");
    assert!(!err.contains(".octcd-"), "{err}");
    // What is not a write inside the set is left as it was.
    let other = set.in_dir(|_| Err::<(), _>(Error::Failed("drawing".into()))).unwrap_err();
    assert_eq!(other.to_string(), "drawing");
}
