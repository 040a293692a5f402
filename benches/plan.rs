//! Exact planners on the synthetic Florida Current (README "Speed"): DP over a year and a month
//! of hourly steps, MPC with the paper's T = 2 over a month; 17 depths. Beside them, in the same
//! run, the numpy reference of the same recursion on the year (`benches/dp_numpy.py`, run by the
//! Python of `OCTCD_PYTHON`, else `.venv-test/bin/python` after `make python-deps`, else
//! `python3`; skipped with a note when none has numpy), and the ratio of the two best times.

use std::io::Write;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use octcd::cells::{Cells, SpeedGrid};
use octcd::model::Constants;
use octcd::plan::{DpPlanner, MpcPlanner, evaluate};
use octcd::synth::{SynthSettings, generate};
use std::hint::black_box;

fn grid(days: f64) -> SpeedGrid {
    let field = generate(&SynthSettings { days, ..Default::default() }).unwrap();
    SpeedGrid::new(&field, &Constants::default(), 17).unwrap()
}

/// The cells as `benches/dp_numpy.py` reads them (its docstring has the layout).
fn write_cells(cells: &Cells<'_>, path: &Path) {
    let mut out = Vec::new();
    out.extend((cells.steps as u64).to_le_bytes());
    out.extend((cells.depth_count() as u64).to_le_bytes());
    out.extend(cells.hold_pump_kw_per_m_s.to_le_bytes());
    out.extend(cells.fill_slew_limit.to_le_bytes());
    for array in
        [&cells.p_oct_kw, &cells.grid.speed_m_s, &cells.fill_fraction, &cells.change_pump_kw]
    {
        out.extend(array.iter().flat_map(|x| x.to_le_bytes()));
    }
    out.extend(cells.allowed.iter().map(|&a| u8::from(a)));
    out.extend(cells.slew_may_bind.iter().map(|&a| u8::from(a)));
    std::fs::File::create(path).unwrap().write_all(&out).unwrap();
}

/// The numpy reference's best time (s) and value (kW), or why there is none.
fn numpy_reference(cells: &Cells<'_>) -> Result<(f64, f64), String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let data = dir.join("target").join("bench-data");
    std::fs::create_dir_all(&data).map_err(|e| e.to_string())?;
    let file = data.join("dp_cells.bin");
    write_cells(cells, &file);
    let venv = dir.join(".venv-test/bin/python");
    let python = std::env::var("OCTCD_PYTHON").unwrap_or_else(|_| match venv.exists() {
        true => venv.display().to_string(),
        false => "python3".into(),
    });
    let output = Command::new(&python)
        .arg(dir.join("benches/dp_numpy.py"))
        .arg(&file)
        .output()
        .map_err(|e| format!("{python}: {e}"))?;
    if !output.status.success() {
        return Err(format!("{python}: {}", String::from_utf8_lossy(&output.stderr).trim()));
    }
    let answer: serde_json::Value =
        serde_json::from_slice(&output.stdout).map_err(|e| e.to_string())?;
    let number = |key: &str| answer[key].as_f64().ok_or(format!("no {key} in {answer}"));
    Ok((number("seconds")?, number("mean_net_power_kw")?))
}

fn planners(c: &mut Criterion) {
    let constants = Constants::default();
    let design = constants.base_design();
    let year = grid(365.0);
    let month = grid(30.0);
    let mut dp = DpPlanner::default();
    for (name, g) in [("dp/8760x17", &year), ("dp/720x17", &month)] {
        let cells = Cells::new(g, &constants, &design);
        c.bench_function(name, |b| b.iter(|| black_box(dp.solve(black_box(&cells)))));
    }

    // The numpy reference against the best of 200 DPs on the same cells, in this run.
    let cells = Cells::new(&year, &constants, &design);
    let rust_s = (0..200)
        .map(|_| {
            let t = Instant::now();
            black_box(dp.solve(black_box(&cells)));
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min);
    match numpy_reference(&cells) {
        Ok((numpy_s, numpy_kw)) => {
            let rust_kw = evaluate(&cells, &dp.solve(&cells)).mean_net_power_kw;
            assert!((numpy_kw - rust_kw).abs() <= 1e-9 * rust_kw.abs(), "{numpy_kw} vs {rust_kw}");
            eprintln!(
                "dp/8760x17 against numpy (best of each): {:.3} ms against {:.1} ms, {:.0}x \
                 (the same path value, {rust_kw:.6} kW)",
                1e3 * rust_s,
                1e3 * numpy_s,
                numpy_s / rust_s
            );
        }
        Err(why) => eprintln!("dp/8760x17 against numpy: skipped ({why})"),
    }

    let cells = Cells::new(&month, &constants, &design);
    let mut mpc = MpcPlanner::new(2);
    c.bench_function("mpc_t2/720x17", |b| b.iter(|| black_box(mpc.solve(black_box(&cells)))));
    // What `timing_s.plan` covers: cells, recursion and the exact evaluation of the path.
    c.bench_function("cells+dp+evaluate/720x17", |b| {
        b.iter(|| {
            let cells = Cells::new(&month, &constants, &design);
            let path = dp.solve(&cells);
            black_box(evaluate(&cells, &path))
        })
    });
    // The same with the cells rebuilt in place, as the searches' exact evaluations do.
    let mut reused = Cells::new(&month, &constants, &design);
    c.bench_function("rebuilt_cells+dp+evaluate/720x17", |b| {
        b.iter(|| {
            reused.rebuild(&constants, &design);
            let path = dp.solve(&reused);
            black_box(evaluate(&reused, &path))
        })
    });
}

criterion_group!(benches, planners);
criterion_main!(benches);
