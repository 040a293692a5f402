//! Documented limits on what a command may ask for, checked before anything is allocated
//! (docs/cli.md, "Limits"). Each bounds memory or time: a request beyond one is bad input (exit
//! 2) naming the flag and the limit. The readers' own limits (bytes of a file, cells of a
//! field) are in [`crate::currents`] and [`crate::scenario`]; the relaxation's problem size in
//! [`crate::relax`].

/// Most planning depths (`--depths`): the DP's cost grows as K n_z².
pub const MAX_DEPTHS: usize = crate::scenario::MAX_DEPTH_COUNT;

/// Most depth-time cells of a plan, steps × depths: about 100 bytes each across the cells, the
/// DP and the soft DP, so 1 GB at this limit.
pub const MAX_GRID_CELLS: usize = 10_000_000;

/// Longest MPC window (`--horizon`), steps: the cost grows as K T n_z² (a year of hourly
/// steps; a window of the whole record equals the DP).
pub const MAX_HORIZON_STEPS: usize = 8760;

/// Largest GA population and PSO swarm (`--population`).
pub const MAX_POPULATION: usize = 10_000;

/// Most GA generations (`--generations`).
pub const MAX_GENERATIONS: u64 = 100_000;

/// Most points per sensitivity sweep (`--points`).
pub const MAX_SENSITIVITY_POINTS: usize = 10_001;

/// Most worker threads per core (`--threads`): more only adds switching.
pub const MAX_THREADS_PER_CORE: usize = 4;

/// Most boxes a branch and bound may bound (`certify --max-boxes`): each leaf is kept for the
/// figure, about 100 bytes.
pub const MAX_CERTIFY_BOXES: usize = 5_000_000;

/// Longest wall-time limit of a branch and bound (`certify --time-limit-s`), s: a day.
pub const MAX_CERTIFY_TIME_S: f64 = 86_400.0;

/// The threads a command may start: `requested`, or every core; an error names the limit.
pub fn threads(requested: Option<usize>) -> Result<usize, String> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let most = MAX_THREADS_PER_CORE * cores;
    match requested {
        None => Ok(cores),
        Some(0) => Err("must be at least 1".into()),
        Some(n) if n > most => Err(format!(
            "{n} is more than {most} ({MAX_THREADS_PER_CORE} per core on {cores} cores)"
        )),
        Some(n) => Ok(n),
    }
}

/// `value` within `lo..=hi`, or an error saying so.
pub fn within<T: PartialOrd + std::fmt::Display + Copy>(
    value: T,
    lo: T,
    hi: T,
) -> Result<T, String> {
    if value < lo || value > hi {
        Err(format!("{value} is outside {lo}..={hi}"))
    } else {
        Ok(value)
    }
}
