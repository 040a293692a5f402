//! The embedded default dataset is what `octcd synth` makes with its defaults, byte for byte.

use octcd::cells::{Cells, SpeedGrid};
use octcd::currents::EMBEDDED_DEFAULT_CSV;
use octcd::field::CurrentField;
use octcd::model::Constants;
use std::process::Command;

#[test]
fn regeneration_is_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("regenerated.csv");
    let status = Command::new(env!("CARGO_BIN_EXE_octcd"))
        .args(["synth", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
    let regenerated = std::fs::read_to_string(&out).unwrap();
    assert!(
        regenerated == EMBEDDED_DEFAULT_CSV,
        "data/florida_current_synthetic.csv is stale: rerun `octcd synth`"
    );
}

#[test]
fn embedded_default_is_30_days_hourly_with_a_few_steps_out_of_the_envelope() {
    let field = CurrentField::embedded_default();
    assert_eq!(field.steps(), 720);
    assert_eq!(field.dt_h, 1.0);
    assert_eq!(field.bin_depths_m.len(), 79);
    assert_eq!((field.bin_depths_m[0], field.bin_depths_m[78]), (10.0, 400.0));
    let c = Constants::default();
    let grid = SpeedGrid::new(&field, &c, 17).unwrap();
    let out = Cells::new(&grid, &c, &c.base_design()).out_of_envelope_steps();
    assert!(
        (14..=43).contains(&out),
        "{out} of 720 steps out of the baseline envelope (want 2-6%)"
    );
}
