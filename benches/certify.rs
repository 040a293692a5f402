//! Branch and bound to a 0.1% gap on 2 threads (README "Speed", issue 29's goals 1 and 2), each
//! as `octcd certify` runs it (MPC T = 2 unless said, 17 depths, no `--seed-from`: the search
//! seeds itself with L-BFGS + polish): `--vars d,pg,nu` on the embedded default data (720 hourly
//! steps, DP and MPC), on a 240-hour record and on a generated year (`octcd synth --days 365`);
//! `--vars d,pg,nu,cable` on the default data and on the year. Prints each case's boxes, bounding
//! DPs, exact evaluations, gap and time once before timing.
//!
//! With `OCTCD_BASE_BIN` set to another build of `octcd` (today's `main`, say), the issue's
//! cases also run once through that binary's command line and this one's, in this run, on the
//! same data files, and both times are printed side by side (one run each: the old searches take
//! minutes, too long for criterion's samples); the year with the cable free only with
//! `OCTCD_BASE_YEAR_CABLE` set too (most of an hour on today's main).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use octcd::cells::SpeedGrid;
use octcd::codesign::certify::{Certificate, CertifySettings, certify};
use octcd::codesign::{DesignSpace, VarSet};
use octcd::field::CurrentField;
use octcd::model::Constants;
use octcd::plan::PlannerKind;
use octcd::synth::{SynthSettings, generate};
use std::hint::black_box;

/// A data file of `days` generated days for the command-line runs (written once).
fn synth_file(days: u32) -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench-data");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("synth_{days}d.csv"));
    if !path.exists() {
        let out = Command::new(env!("CARGO_BIN_EXE_octcd"))
            .args(["synth", "--days", &days.to_string(), "--out"])
            .arg(&path)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    path
}

/// One `certify --json` run of `binary` with `args`: its wall time, s, and its report.
fn command_line(binary: &str, args: &[&str]) -> (f64, serde_json::Value) {
    let started = Instant::now();
    let out =
        Command::new(binary).args(["certify", "--json", "--threads", "2"]).args(args).output();
    let wall_s = started.elapsed().as_secs_f64();
    let out = out.unwrap_or_else(|e| panic!("{binary}: {e}"));
    assert!(out.status.success(), "{binary}: {}", String::from_utf8_lossy(&out.stderr));
    (wall_s, serde_json::from_slice(&out.stdout).unwrap())
}

/// Today's binary against this one on the same command line, once each, when `OCTCD_BASE_BIN`
/// names it.
fn against_base(name: &str, args: &[&str]) {
    let Ok(base) = std::env::var("OCTCD_BASE_BIN") else { return };
    let line = |(wall_s, r): (f64, serde_json::Value)| {
        format!(
            "{wall_s:.2} s wall, {} boxes, {} exact evaluations, gap {:.3e}, bound {:.6e}",
            r["boxes"],
            r["inner_evaluations"],
            r["gap"].as_f64().unwrap_or(f64::NAN),
            r["upper_bound_kw_per_kg"].as_f64().unwrap_or(f64::NAN)
        )
    };
    let old = line(command_line(&base, args));
    let new = line(command_line(env!("CARGO_BIN_EXE_octcd"), args));
    eprintln!("{name} through the command line, octcd certify {}:", args.join(" "));
    eprintln!("  today's main: {old}\n  this build:   {new}");
}

fn describe(name: &str, r: &Certificate) {
    eprintln!(
        "{name}: {} boxes, {} bounding DPs, {} exact evaluations, pruned by {:?}, gap {:.3e}, \
         converged {}, {:.2} s; best {:?} {:.6e} kW/kg, bound {:.6e} kW/kg",
        r.boxes,
        r.bounding_dps,
        r.inner_evaluations,
        r.pruned_by,
        r.gap,
        r.converged,
        r.wall_s,
        r.best.design.to_array(),
        r.best.power_to_weight_kw_per_kg,
        r.upper_bound_kw_per_kg
    );
}

fn branch_and_bound(c: &mut Criterion) {
    let constants = Constants::default();
    let grid = |field: &CurrentField| SpeedGrid::new(field, &constants, 17).unwrap();
    let default = grid(&CurrentField::embedded_default());
    let hours_240 = grid(&generate(&SynthSettings { days: 10.0, ..Default::default() }).unwrap());
    let year_file = synth_file(365);
    let year_field = CurrentField::from_path(&year_file).unwrap();
    let year = grid(&year_field);
    let settings = CertifySettings::default();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let mpc = PlannerKind::Mpc { horizon_steps: 2 };
    let year_path = year_file.to_str().unwrap();

    against_base("year, d,pg,nu", &["--currents", year_path]);
    against_base("default, d,pg,nu,cable", &["--vars", "d,pg,nu,cable"]);
    // Today's main on the year with the cable free would take most of an hour (issue 29): run
    // it only when asked.
    if std::env::var_os("OCTCD_BASE_YEAR_CABLE").is_some() {
        against_base("year, d,pg,nu,cable", &["--currents", year_path, "--vars", "d,pg,nu,cable"]);
    }

    for (group, vars, cases) in [
        (
            "certify_d,pg,nu",
            VarSet::paper(),
            vec![
                ("default_720h/dp", &default, PlannerKind::Dp),
                ("default_720h/mpc_t2", &default, mpc),
                ("synth_240h/dp", &hours_240, PlannerKind::Dp),
                ("synth_240h/mpc_t2", &hours_240, mpc),
                ("year_8760h/mpc_t2", &year, mpc),
            ],
        ),
        (
            "certify_d,pg,nu,cable",
            VarSet::all(),
            vec![("default_720h/mpc_t2", &default, mpc), ("year_8760h/mpc_t2", &year, mpc)],
        ),
    ] {
        let space = DesignSpace::new(&constants, vars);
        let mut group = c.benchmark_group(group);
        group.sample_size(10);
        for (name, grid, planner) in cases {
            let run = || {
                pool.install(|| {
                    certify(grid, &constants, &space, planner, &[], &settings, &mut |_| {})
                })
                .unwrap()
            };
            describe(name, &run());
            group.bench_function(name, |b| b.iter(|| black_box(run())));
        }
        group.finish();
    }
}

criterion_group!(benches, branch_and_bound);
criterion_main!(benches);
