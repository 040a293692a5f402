//! Regression tests of issue 15's "Messages" and "Accepted in silence" lists, one per case and
//! named after the bug: each runs the binary and checks the one line on stderr and exit status
//! 2 (docs/cli.md, "Exit status and errors" and "Validation rules").

use std::any::TypeId;
use std::path::Path;
use std::process::Output;

use clap::CommandFactory;
use octcd::cli::Cli;
use octcd::model::DesignInput;

use crate::common;
use common::binary::{good_csv, octcd, write};

/// Exit status 2, nothing on stdout, one stderr line `octcd: ...` without control characters;
/// returns the line.
fn refused(out: &Output) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert!(out.stdout.is_empty(), "stdout: {}", String::from_utf8_lossy(&out.stdout));
    let line = stderr.strip_suffix('\n').unwrap_or(&stderr);
    assert!(!line.contains('\n'), "one line: {line:?}");
    assert!(!line.chars().any(char::is_control), "no control characters: {line:?}");
    assert!(line.starts_with("octcd: "), "{line}");
    line.to_string()
}

/// `path` as an argument.
fn arg(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// A long CSV of `steps` hourly stamps, every bin (40, 100, 160 m) at `speed_m_s`.
fn uniform_csv(steps: usize, speed_m_s: f64) -> String {
    let mut s = String::from("time,depth_m,speed_m_s\n");
    for k in 0..steps {
        for z in [40, 100, 160] {
            s += &format!("{k},{z},{speed_m_s}\n");
        }
    }
    s
}

/// Bug: `octcd` without a command printed the 17 lines of its help on stderr instead of a usage
/// line.
#[test]
fn no_arguments_print_a_short_usage_not_the_whole_help() {
    let out = octcd(&[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let stderr = String::from_utf8(out.stderr).unwrap();
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{stderr}");
    assert!(lines[0].starts_with("usage: octcd <COMMAND> [OPTIONS]"), "{stderr}");
    assert!(lines[0].contains("plan") && lines[0].ends_with("try octcd --help"), "{stderr}");
}

/// Bug: a 5000-character path gave one 1010-character line cut inside the path, and its reason
/// (`File name too long`) was lost.
#[test]
fn a_long_path_is_cut_in_the_middle_and_keeps_the_reason() {
    let path = format!("/tmp/start-{}-end/data.csv", "a".repeat(5000));
    let reason = std::fs::File::open(&path).unwrap_err().to_string();
    for flag in ["--currents", "--scenario"] {
        let line = refused(&octcd(&["plan", flag, &path]));
        assert!(line.chars().count() < 300, "{} characters: {line}", line.chars().count());
        assert!(line.starts_with("octcd: /tmp/start-aaa"), "{line}");
        assert!(line.contains("characters]…aaa") && line.contains("aaa-end/data.csv: "), "{line}");
        assert!(line.ends_with(&reason), "the reason `{reason}` is kept: {line}");
    }
}

/// Bug: clap's error display stripped every ANSI sequence, the user's own included, so
/// `--planner ESC[31mdp` was reported as `invalid value 'dp'`.
#[test]
fn clap_shows_escape_sequences_escaped_not_dropped() {
    let line = refused(&octcd(&["plan", "--planner", "\x1b[31mdp\x1b[0m"]));
    assert!(line.contains(r"invalid value '\u{1b}[31mdp\u{1b}[0m' for '--planner"), "{line}");
    // A value our own parser refuses goes through the same rendering.
    let line = refused(&octcd(&["plan", "--design", "1,2,\x1b]0;x\x07"]));
    assert!(line.contains(r"invalid value '1,2,\u{1b}]0;x\u{7}' for '--design"), "{line}");
    // Clap's own styles never reach the line, on a terminal or not.
    let line = refused(&octcd(&["plan", "--planner", "dpp"]));
    assert!(line.contains("invalid value 'dpp'") && line.contains("'dp'"), "{line}");
}

/// Every flag of every subcommand whose value is a number (or the numbers of `--design`), as
/// (subcommand, flag).
fn numeric_flags() -> Vec<(String, String)> {
    let numeric = [
        TypeId::of::<usize>(),
        TypeId::of::<u64>(),
        TypeId::of::<f64>(),
        TypeId::of::<DesignInput>(),
    ];
    let mut flags = Vec::new();
    for command in Cli::command().get_subcommands() {
        for a in command.get_arguments() {
            let Some(long) = a.get_long() else { continue };
            if numeric.iter().any(|t| a.get_value_parser().type_id() == *t) {
                flags.push((command.get_name().to_string(), format!("--{long}")));
            }
        }
    }
    flags
}

/// Bug: numeric flags took no hyphen values, so `--max-boxes -1` was refused as `unexpected
/// argument '-1'`, without naming the flag.
#[test]
fn clap_errors_name_the_flag_for_negative_numbers() {
    let flags = numeric_flags();
    let names: Vec<&str> = flags.iter().map(|(_, f)| f.as_str()).collect();
    for expected in ["--max-boxes", "--horizon", "--design", "--span", "--days", "--seed"] {
        assert!(names.contains(&expected), "{expected} is among {names:?}");
    }
    assert!(flags.len() >= 40, "{} numeric flags", flags.len());
    let dir = tempfile::tempdir().unwrap();
    for (command, flag) in &flags {
        for value in ["-1", "-x", "-inf"] {
            // synth and site need --out, and reproduce writes one: into the temporary folder.
            let out = dir.path().join(format!("{command}.out"));
            let mut args = vec![command.as_str(), flag.as_str(), value];
            if ["synth", "reproduce", "site"].contains(&command.as_str()) {
                args.extend(["--out", arg(&out)]);
            }
            let line = refused(&octcd(&args));
            assert!(line.contains(flag.as_str()), "{command} {flag} {value}: {line}");
            assert!(!out.exists(), "{command} {flag} {value} wrote {}", out.display());
        }
    }
}

/// Bug: a header with `speed_m_s` twice was read with the first column, without a word, while the
/// data may be in the second.
#[test]
fn a_duplicated_speed_column_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let body: String = good_csv(4)
        .lines()
        .enumerate()
        .map(|(i, l)| if i == 0 { format!("{l},speed_m_s\n") } else { format!("{l},0.1\n") })
        .collect();
    let data = write(dir.path(), "dup.csv", body.as_bytes());
    let line = refused(&octcd(&["plan", "--currents", arg(&data)]));
    assert!(
        line.ends_with(
            "dup.csv, line 1: column `speed_m_s` appears twice (columns 3 and 4); keep one"
        ),
        "{line}"
    );
}

/// Bug: `--vars D` and `--vars ' d'` were accepted (any case, trimmed), so a run reported
/// variables other than those written.
#[test]
fn design_variables_in_another_case_or_with_spaces_are_refused() {
    for vars in ["D", " d", "d, pg", "d,PG", "nu "] {
        let line = refused(&octcd(&["optimize", "--vars", vars, "--method", "ga"]));
        assert!(
            line.contains("'--vars <VARS>'") && line.contains("unknown design variable"),
            "{line}"
        );
    }
}

/// Bug: `sensitivity --design 0.2,7,0.31215 --span 0.999` evaluated d = 0.0002 m, far outside the
/// design range of 0.01-10x base.
#[test]
fn a_sensitivity_sweep_outside_the_design_range_is_refused() {
    let line = refused(&octcd(&["sensitivity", "--design", "0.2,7,0.31215", "--span", "0.999"]));
    assert!(line.starts_with("octcd: --span 0.999: the sweep of d around --design"), "{line}");
    assert!(line.contains("rotor_diameter_m 0.0002 at -99.9%"), "{line}");
    // The same design at the range's edge cannot be swept at all, even by the default span.
    let line = refused(&octcd(&["sensitivity", "--design", "0.2,700,31.215"]));
    assert!(line.contains("--span 0.1") && line.contains("rotor_diameter_m 0.18"), "{line}");
}

/// Bug: all-zero speeds were read, so every P/m_t comparison was 0/0: sensitivity.csv got NaN,
/// optimize a NaN gap, and reproduce failed late, at the sensitivity figure.
#[test]
fn all_zero_speeds_are_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let data = write(dir.path(), "zero.csv", uniform_csv(6, 0.0).as_bytes());
    let out = dir.path().join("r");
    for command in ["plan", "sensitivity", "optimize", "certify", "reproduce"] {
        let line = refused(&octcd(&[command, "--currents", arg(&data), "--out", arg(&out)]));
        assert!(line.contains("zero.csv, column 3 (speed_m_s): every speed is 0 m/s"), "{line}");
        assert!(!out.exists(), "{command} wrote its output");
    }
}

/// Bug: on data where the base design generates nothing, a sweep's percent changes were 0/0:
/// sensitivity.csv got NaN and reproduce failed late, at the figure. Since issue 30 it is the
/// documented "no net power" answer, exit status 3.
#[test]
fn a_sweep_against_a_base_without_power_is_refused_not_written_as_nan() {
    // Slow everywhere: every step is out of the envelope, so the base design generates 0 kW.
    let dir = tempfile::tempdir().unwrap();
    let data = write(dir.path(), "slow.csv", uniform_csv(6, 0.05).as_bytes());
    let plan = octcd(&["plan", "--currents", arg(&data)]);
    assert!(plan.status.success(), "a plan of no power is a fine answer");
    let out = dir.path().join("s");
    for command in ["sensitivity", "reproduce"] {
        let run = octcd(&[command, "--currents", arg(&data), "--out", arg(&out)]);
        assert_eq!(run.status.code(), Some(3), "{command}");
        assert!(run.stdout.is_empty(), "{command}");
        let line = String::from_utf8_lossy(&run.stderr).trim_end().to_string();
        assert!(
            line.contains(
                "slow.csv: no net power: the base design (d 20 m, Pg 700 kW, nu 31.215 m3"
            ) && line.contains(") makes 0 kW"),
            "{line}"
        );
        assert!(!out.exists(), "{command} wrote its output");
    }
}

/// Issue 30: on a record where no design of the box makes net power, `optimize` and `certify`
/// answer "no net power" with exit status 3 and the best net power found, never the box's
/// corner as an optimum; `plan` still reports, saying "no net power" instead of a negative
/// AEP and capacity factor.
#[test]
fn no_net_power_is_said_not_answered_with_the_box_corner() {
    let dir = tempfile::tempdir().unwrap();
    // 0.3 m/s everywhere: the turbine holds its depth but the pumping outweighs what it makes.
    let data = write(dir.path(), "slow.csv", uniform_csv(48, 0.3).as_bytes());
    let plan = octcd(&["plan", "--currents", arg(&data)]);
    let text = String::from_utf8_lossy(&plan.stdout);
    assert!(plan.status.success());
    assert!(text.contains("energy     no net power (mean net power 0 kW)"), "{text}");
    assert!(!text.contains("AEP"), "{text}");
    for command in [
        vec!["optimize", "--method", "lbfgs"],
        vec!["certify", "--tolerance", "0.01", "--max-boxes", "50"],
    ] {
        let mut args = command.clone();
        args.extend(["--currents", arg(&data), "--out"]);
        let out = dir.path().join(command[0]);
        args.push(arg(&out));
        let run = octcd(&args);
        let line = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(3), "{command:?}: {line}");
        assert!(line.contains("slow.csv: no net power: no design of the box"), "{line}");
        assert!(line.contains("makes 0 kW"), "{line}");
        assert!(run.stdout.is_empty() && !out.exists(), "{command:?}");
    }
}

/// Bug: `optimize --vars d --design 30,700,31.215` clamped the start into the box without a word.
#[test]
fn a_start_outside_the_box_is_refused_not_dropped() {
    let line = refused(&octcd(&["optimize", "--vars", "d", "--design", "30,700,31.215"]));
    assert!(
        line.starts_with("octcd: --design: rotor_diameter_m 30 is outside the box 2-22"),
        "{line}"
    );
    let line = refused(&octcd(&["certify", "--vars", "pg", "--design", "20,7000,31.215"]));
    assert!(line.contains("generator_rating_kw 7000 is outside the box 70-770"), "{line}");
    let dir = tempfile::tempdir().unwrap();
    let scenario = write(dir.path(), "s.toml", b"[design]\nrotor_diameter_m = 30.0\n");
    let line = refused(&octcd(&["optimize", "--vars", "d", "--scenario", arg(&scenario)]));
    assert!(line.contains("s.toml: [design]: rotor_diameter_m 30 is outside"), "{line}");
    // A held variable may sit anywhere in the design range.
    let ok = octcd(&[
        "optimize",
        "--vars",
        "d",
        "--design",
        "21,7000,31.215",
        "--method",
        "ga",
        "--population",
        "4",
        "--generations",
        "1",
        "--depths",
        "3",
    ]);
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
}

/// Bug: `optimize --method ga --surrogate qp` ignored the surrogate without a word, as
/// `--population` and `--generations` were ignored when the GA did not run.
#[test]
fn a_surrogate_no_method_uses_is_refused_not_ignored() {
    let line = refused(&octcd(&["optimize", "--method", "ga", "--surrogate", "qp"]));
    assert_eq!(
        line,
        "octcd: --surrogate: --method ga runs no method that uses it (only lbfgs, bfgs and nelder-mead do)"
    );
    let line = refused(&octcd(&["certify", "--surrogate", "soft"]));
    assert!(line.contains("--surrogate: certify without --seed-from runs no method"), "{line}");
    let line = refused(&octcd(&["certify", "--seed-from", "ga,pso", "--surrogate", "qp"]));
    assert!(line.contains("--surrogate: --seed-from ga,pso runs no method"), "{line}");
    // The GA's budgets likewise, when the GA does not run.
    let line = refused(&octcd(&["optimize", "--method", "lbfgs", "--population", "8"]));
    assert!(line.contains("--population: --method lbfgs runs no method that uses it"), "{line}");
    let line = refused(&octcd(&["certify", "--seed-from", "pso", "--generations", "8"]));
    assert!(line.contains("--generations: --seed-from pso runs no method"), "{line}");
}

/// Issue 31, item 13: `certify --time-limit-s 1e-320` printed a 445-character message of
/// zeros; a value given is now printed in its shortest form.
#[test]
fn a_tiny_time_limit_is_printed_short() {
    let out = octcd(&["certify", "--time-limit-s", "1e-320", "--max-boxes", "2"]);
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    let line =
        stderr.lines().find(|l| l.contains("time limit of")).unwrap_or_else(|| panic!("{stderr}"));
    assert!(line.contains("the time limit of 1e-320 s passed"), "{line}");
    assert!(line.len() < 200, "{} characters: {line}", line.len());
}

/// Issue 31, item 13: `--generator-smoothing-kw 1e-320` printed about 300 digits in the soft
/// DP's line of `plan`; every line is short now.
#[test]
fn a_tiny_smoothing_width_is_printed_short() {
    let out = octcd(&["plan", "--planner", "soft", "--generator-smoothing-kw", "1e-320"]);
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("mu 1e-320 kW"), "{stdout}");
    assert!(stdout.lines().all(|l| l.len() < 200), "{stdout}");
    let line = refused(&octcd(&["plan", "--generator-smoothing-kw", "-1e-320"]));
    assert!(line.contains("--generator-smoothing-kw: -1e-320 must be"), "{line}");
    assert!(line.len() < 200, "{line}");
}

/// Issue 31, item 13: a speed read from data (a short times a single-precision scale factor
/// 1e-4) was printed "speed -1.0000000474974513 m/s"; values read from data are printed to
/// six significant digits.
#[test]
fn a_speed_from_data_is_printed_with_a_few_digits() {
    let e = octcd::field::CurrentField::new(
        vec!["0".into(), "1".into()],
        vec![0.0, 1.0],
        vec![40.0, 160.0],
        vec![1.0, 1.0, -10000.0 * f64::from(1e-4f32), 1.0],
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "speed -1 m/s at step 1, bin 0 is negative");
    let e = octcd::codesign::certify::CertifyError::GridSpeed {
        step: 3,
        depth: 1,
        speed_m_s: -0.006598761583607907,
    };
    assert!(e.to_string().starts_with("speed -0.00659876 m/s at step 3"), "{e}");
}

/// Issue 31, item 11: `cable_mass_per_length_kg_m = 0` (a massless line, in its range) made
/// every search refuse `bounds.cable_length_m: 60.7`, a bound the user never wrote. The
/// scenario is taken, and no message blames the box.
#[test]
fn a_massless_cable_is_searched_and_never_blames_a_bound_not_written() {
    let dir = tempfile::tempdir().unwrap();
    let scenario =
        write(dir.path(), "massless.toml", b"[constants]\ncable_mass_per_length_kg_m = 0\n");
    for args in [
        &["optimize", "--method", "ga", "--generations", "1", "--vars", "d,pg,nu,cable"][..],
        &["certify", "--max-boxes", "2"][..],
    ] {
        let mut args = args.to_vec();
        args.extend(["--scenario", arg(&scenario)]);
        let out = octcd(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
        assert!(!stderr.contains("bounds.cable_length_m"), "{stderr}");
    }
}
