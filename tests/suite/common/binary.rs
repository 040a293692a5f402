//! Helpers of the tests that run the `octcd` binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the binary with `args`.
pub fn octcd(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_octcd")).args(args).output().expect("the binary runs")
}

/// Writes `contents` to `dir/name` and returns the path.
pub fn write(dir: &Path, name: &str, contents: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, contents).unwrap();
    path
}

/// A valid small dataset: `steps` hourly stamps, bins at 40, 100 and 160 m.
pub fn good_csv(steps: usize) -> String {
    let mut s = String::from("time,depth_m,speed_m_s\n");
    for k in 0..steps {
        for (z, v) in [(40, 1.6), (100, 1.3), (160, 1.0)] {
            s += &format!("{k},{z},{:.3}\n", v + 0.1 * ((k % 3) as f64));
        }
    }
    s
}
