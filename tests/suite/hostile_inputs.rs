//! Regression tests, one per hostile input the readers once let through or echoed badly (issue
//! 9): each goes through the library readers, and the ones that matter on a terminal through
//! the binary too (exit status 2, one short stderr line).

use octcd::currents::{CurrentsError, MAX_INPUT_BYTES, ReadOptions, load_csv_bytes};
use octcd::field::{CurrentField, FieldError, TIME_STEP_RELATIVE_TOLERANCE};
use octcd::input::ECHO_MAX_CHARS;
use octcd::scenario::{MAX_SCENARIO_BYTES, Scenario};
use std::path::Path;
use std::process::Output;

use crate::common;
use common::binary::{good_csv, octcd};

fn read(csv: &str) -> Result<CurrentField, CurrentsError> {
    CurrentField::from_csv_bytes("h.csv", csv.as_bytes())
}

/// Exit status 2, nothing on stdout, one stderr line of at most `max_chars` without control
/// characters; returns the line.
fn rejected_briefly(out: &Output, max_chars: usize) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert!(out.stdout.is_empty());
    let line = stderr.strip_suffix('\n').unwrap_or(&stderr);
    assert!(!line.contains('\n'), "one line: {line:?}");
    assert!(!line.chars().any(char::is_control), "no control characters: {line:?}");
    assert!(line.chars().count() <= max_chars, "{} characters: {line}", line.chars().count());
    line.to_string()
}

/// Bug: the CSV reader refused only negative speeds, so a speed of 1e6 m/s was read as data and
/// planned on.
#[test]
fn speeds_of_1e6_m_s_are_rejected() {
    let e = read(&good_csv(3).replacen("1,100,1.400", "1,100,1e6", 1)).unwrap_err().to_string();
    assert!(e.starts_with("h.csv, line 6, column 3 (speed_m_s): speed of 1000000 m/s"), "{e}");
    assert!(e.contains("limit of 10 m/s"), "{e}");
}

/// Bug: the speed of `u_m_s, v_m_s` rows was taken as `hypot(u, v)` unchecked, so components of
/// 1.5e308 gave an infinite speed and 8 and -8 m/s a speed above any limit, both accepted.
#[test]
fn velocity_components_whose_hypot_overflows_are_rejected() {
    let uv = "time,depth_m,u_m_s,v_m_s\n0,40,1,1\n0,100,1.5e308,-1.5e308\n";
    let e = read(uv).unwrap_err().to_string();
    assert!(
        e.starts_with("h.csv, line 3, column 3 (u_m_s): hypot(u_m_s, v_m_s) of inf m/s"),
        "{e}"
    );
    // Components each below the limit whose speed is above it.
    let uv = "time,depth_m,u_m_s,v_m_s\n0,40,1,1\n0,100,8,-8\n";
    let e = read(uv).unwrap_err().to_string();
    assert!(e.contains("line 3") && e.contains("11.31"), "{e}");
}

/// Bug: a bad number was quoted verbatim in its error, so a 1 MB field made a 1 MB stderr line.
#[test]
fn a_1_mb_bad_number_is_echoed_in_80_characters() {
    let digits = "7".repeat(1 << 20);
    let csv = good_csv(3).replacen("1,100,1.400", &format!("1,100,{digits}x"), 1);
    match read(&csv).unwrap_err() {
        CurrentsError::BadNumber(at, echoed) => {
            assert_eq!((at.line, at.column), (Some(6), Some((3, "speed_m_s".into()))));
            assert!(echoed.chars().count() <= ECHO_MAX_CHARS, "{echoed}");
            assert!(
                echoed.starts_with("7777") && echoed.contains("1048577 characters"),
                "{echoed}"
            );
        }
        other => panic!("{other}"),
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("big_number.csv");
    std::fs::write(&path, &csv).unwrap();
    let line = rejected_briefly(&octcd(&["plan", "--currents", path.to_str().unwrap()]), 300);
    assert!(line.contains("big_number.csv, line 6, column 3"), "{line}");
}

/// Bug: errors quoted fields verbatim, so ANSI escapes, carriage returns and bidi overrides in a
/// CSV field reached the terminal.
#[test]
fn ansi_escapes_in_a_field_are_escaped() {
    for csv in [
        good_csv(3).replacen("1,100,1.400", "1,100,\x1b[2J\x1b[31mfast\r\n", 1),
        good_csv(3).replace("2,", "\x1b]0;owned\x07,"),
        good_csv(3).replacen("1,100,1.400", "1,100,\"1\n\u{202e}2\"", 1),
    ] {
        let e = read(&csv).unwrap_err().to_string();
        assert!(!e.chars().any(|c| c.is_control() || c == '\u{202e}'), "{e:?}");
        assert!(e.contains("\\u{1b}") || e.contains("\\u{202e}"), "{e}");
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ansi.csv");
    std::fs::write(&path, good_csv(3).replacen("1,100,1.400", "1,100,\x1b[31mred", 1)).unwrap();
    let line = rejected_briefly(&octcd(&["plan", "--currents", path.to_str().unwrap()]), 300);
    assert!(line.contains("`\\u{1b}[31mred`"), "{line}");
}

/// Bug: errors printed the file name as given, so a newline or an ANSI escape in it split the
/// stderr line and reached the terminal.
#[test]
fn a_file_name_with_control_characters_stays_on_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("two\nlines\x1b[31m.csv");
    let line = rejected_briefly(&octcd(&["plan", "--currents", path.to_str().unwrap()]), 400);
    assert!(line.contains("two\\nlines\\u{1b}[31m.csv") && line.contains("cannot read"), "{line}");
}

/// Bug: time steps were uniform within an absolute 1e-6 h (3.6 ms), so a stamp 2 ms late on a 1 s
/// step passed as uniform.
#[test]
fn time_tolerance_is_relative_to_the_step() {
    assert_eq!(TIME_STEP_RELATIVE_TOLERANCE, 1e-6);
    let load = |csv: &str| load_csv_bytes("h.csv", csv.as_bytes(), &ReadOptions::default());
    let stamps = |seconds: [&str; 3]| {
        let mut s = String::from("time,depth_m,speed_m_s\n");
        for sec in seconds {
            s += &format!("2017-09-01T00:00:{sec}Z,40,1\n2017-09-01T00:00:{sec}Z,100,1\n");
        }
        s
    };
    let uniform = load(&stamps(["00", "01", "02"])).unwrap();
    assert!(uniform.resampling.as_read);
    assert_eq!(uniform.field.time_labels[2], "2017-09-01T00:00:02Z", "stamps kept as written");
    // 2 ms late on a 1 s step: 0.2 % of the step, though within the former absolute 1e-6 h
    // (3.6 ms). Not uniform: it was refused, and is now resampled onto the median step.
    let late = load(&stamps(["00", "01", "02.002"])).unwrap();
    assert!(!late.resampling.as_read);
    // 1 ms late on an hourly step is well within 1e-6 of it: taken as read.
    let hourly = "time,depth_m,speed_m_s\n2017-09-01T00:00:00Z,40,1\n2017-09-01T00:00:00Z,100,1\n\
                  2017-09-01T01:00:00Z,40,1\n2017-09-01T01:00:00Z,100,1\n\
                  2017-09-01T02:00:00.001Z,40,1\n2017-09-01T02:00:00.001Z,100,1\n";
    let hourly = load(hourly).unwrap();
    assert!(hourly.resampling.as_read);
    assert_eq!(hourly.field.time_labels[2], "2017-09-01T02:00:00.001Z");
}

/// Bug: any positive uniform step was accepted, so times of 0 and 1e-9 h made a field with a
/// 3.6 µs step.
#[test]
fn steps_shorter_than_a_second_are_rejected() {
    let csv = "time,depth_m,speed_m_s\n0,40,1\n0,100,1\n1e-9,40,1\n1e-9,100,1\n";
    let e = read(csv).unwrap_err().to_string();
    assert!(e.starts_with("h.csv: time step of") && e.contains("shorter than one second"), "{e}");
}

#[test]
fn a_time_step_that_is_not_positive_is_rejected() {
    let labels = vec!["a".to_string(), "b".into(), "c".into()];
    let speeds = vec![1.0; 6];
    let e = CurrentField::new(labels, vec![2.0, 1.0, 0.0], vec![40.0, 100.0], speeds).unwrap_err();
    assert!(matches!(e, FieldError::NonPositiveStep { step: 1, .. }), "{e:?}");
    assert!(e.to_string().contains("after `a` is not positive"), "{e}");
}

/// Bug: the CSV reader refused only negative depths, so a bin at 1e300 m was accepted.
#[test]
fn depths_beyond_the_deepest_ocean_are_rejected() {
    let e = read(&good_csv(3).replace(",160,", ",1e300,")).unwrap_err().to_string();
    assert!(e.contains("line 4, column 2 (depth_m): depth_m of 1e300 m is deeper"), "{e}");
}

/// Bug: the readers read whole files (`fs::read`, `read_to_string`), so `--currents /dev/zero`
/// grew without end, and so did `--scenario /dev/zero`.
#[test]
fn dev_zero_is_cut_at_the_input_limit() {
    let zero = Path::new("/dev/zero");
    if !zero.exists() {
        return;
    }
    // The reader's own limit, small so the test stays light: the same bounded read as
    // `from_path`, which allows MAX_INPUT_BYTES.
    let file = std::fs::File::open(zero).unwrap();
    match CurrentField::from_reader("/dev/zero", file, 1 << 20).unwrap_err() {
        e @ CurrentsError::TooLarge(_, 1_048_576) => {
            assert!(e.to_string().starts_with("/dev/zero: the input is larger than the limit"))
        }
        other => panic!("{other}"),
    }
    // A scenario's limit is small enough to read /dev/zero itself.
    let e = Scenario::from_path(zero).unwrap_err();
    assert!(e.to_string().contains(&format!("limit of {MAX_SCENARIO_BYTES} bytes")), "{e}");
}

/// Bug: current files were read whole whatever their size (`fs::read`): nothing refused a file
/// over the input limit.
#[test]
fn an_oversized_file_is_refused_before_it_is_read() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("huge.csv");
    // Sparse: no disk space is used, and nothing of it is read.
    std::fs::File::create(&path).unwrap().set_len(MAX_INPUT_BYTES + 1).unwrap();
    let e = CurrentField::from_path(&path).unwrap_err();
    assert!(matches!(e, CurrentsError::TooLarge(_, MAX_INPUT_BYTES)), "{e}");
    let line = rejected_briefly(&octcd(&["plan", "--currents", path.to_str().unwrap()]), 300);
    assert!(line.contains("huge.csv") && line.contains("268435456 bytes (256 MiB)"), "{line}");
    // At the limit exactly, the file is read (and here found to be NUL bytes).
    std::fs::File::create(&path).unwrap().set_len(1000).unwrap();
    assert!(matches!(
        CurrentField::from_reader("huge.csv", std::fs::File::open(&path).unwrap(), 1000),
        Err(CurrentsError::Binary(_))
    ));
}

fn scenario_error(text: &str) -> (Option<(usize, usize)>, String) {
    let e = Scenario::from_toml("s.toml", text).unwrap_err();
    (e.position, e.to_string())
}

/// Bug: `base_total_mass_kg` had only to be positive, so 1 kg passed and gave negative total
/// masses.
#[test]
fn base_total_mass_of_1_kg_is_rejected() {
    let (at, e) = scenario_error("[constants]\nbase_total_mass_kg = 1\n");
    assert_eq!(at, Some((2, 1)));
    assert!(e.contains("constants.base_total_mass_kg: 1 must be at least"), "{e}");
}

/// Bug: `power_coefficient` had only to be positive, so values above the Betz limit passed.
#[test]
fn cp_above_betz_is_rejected() {
    let (at, e) = scenario_error("[constants]\n\n  power_coefficient = 0.6\n");
    assert_eq!(at, Some((3, 3)));
    assert!(e.contains("power_coefficient: 0.6") && e.contains("Betz"), "{e}");
    assert!(Scenario::from_toml("s.toml", "[constants]\npower_coefficient = 0.59\n").is_ok());
}

/// Bug: the fill bounds were checked only for `max_fill_fraction > min_fill_fraction`, so -0.1
/// and 7 passed.
#[test]
fn fill_bounds_outside_0_1_are_rejected() {
    for (text, field) in [
        ("[constants]\nmin_fill_fraction = -0.1\n", "min_fill_fraction"),
        ("[constants]\nmax_fill_fraction = 7\n", "max_fill_fraction"),
        ("[constants]\nmin_fill_fraction = 0.5\nmax_fill_fraction = 0.5\n", "max_fill_fraction"),
    ] {
        let (_, e) = scenario_error(text);
        assert!(e.contains(&format!("constants.{field}")), "{text}: {e}");
    }
}

/// Bug: `fill_per_depth_per_m` (kappa2) and `fill_per_speed_s_per_m` (kappa1) had only to be
/// finite, so signs that make P_CD or P_HD negative, pumping that pays, passed.
#[test]
fn pumping_that_pays_is_rejected() {
    let (_, e) = scenario_error("[constants]\nfill_per_depth_per_m = 0.0026\n");
    assert!(e.contains("fill_per_depth_per_m") && e.contains("P_CD"), "{e}");
    let (_, e) = scenario_error("[constants]\nfill_per_speed_s_per_m = -0.65\n");
    assert!(e.contains("fill_per_speed_s_per_m") && e.contains("P_HD"), "{e}");
}

/// Bug: `[design]` values had only to be positive and finite, so tank volumes of 1e300 and 1e-300
/// m3 passed.
#[test]
fn designs_of_1e300_and_1e_300_are_rejected() {
    for value in ["1e300", "1e-300"] {
        let (at, e) = scenario_error(&format!("[design]\ntank_volume_m3 = {value}\n"));
        assert_eq!(at, Some((2, 1)));
        assert!(e.contains(&format!("design.tank_volume_m3: {value} must be between")), "{e}");
    }
}

/// Bug: TOML parse messages quote keys as written, so a megabyte key made a megabyte stderr line.
#[test]
fn a_1_mb_scenario_key_is_echoed_briefly() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("key.toml");
    let text = format!("[constants]\n{} = 1\n", "\x1b".repeat(1000) + &"k".repeat(1_000_000));
    std::fs::write(&path, text).unwrap();
    let out = octcd(&["plan", "--scenario", path.to_str().unwrap()]);
    let line = rejected_briefly(&out, 1200);
    assert!(line.contains("key.toml, line 2"), "{line}");
}
