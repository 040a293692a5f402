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

/// Most transitions one planner run may make (cell pairs (k-1, i) -> (k, j) the recursion
/// scores): [`planner_transitions`]. Measured in release on a 2-core machine at 0.9–1.1 ns a
/// transition for the DP and the MPC alike (a year hourly: DP with 300 depths 0.90 s for
/// 7.9e8, MPC T = 1000 on 17 depths 2.45 s for 2.5e9, MPC T = 50 on 100 depths 3.8 s for
/// 4.4e9), so this is about 100 s of one plan, and of each exact evaluation of `optimize`,
/// `sensitivity` and `certify`. The DP stays far below it within [`MAX_GRID_CELLS`] (at most
/// 1e10); the MPC can pass it (a 10-year 15-minute record with T = 8760 would make 8.9e11).
pub const MAX_PLANNER_TRANSITIONS: u64 = 100_000_000_000;

/// The transitions one planner run makes on `steps` steps of `depths` depths: K n_z² for the
/// full-horizon DP (`window` `None`), K min(T, K) n_z² for the MPC of window T, each of its K
/// windows being a DP of up to T steps (docs/model.md §7). Saturates instead of overflowing.
pub fn planner_transitions(steps: usize, depths: usize, window: Option<usize>) -> u64 {
    let per_step = (depths as u64).saturating_mul(depths as u64);
    let window = window.map_or(1, |t| t.min(steps)) as u64;
    (steps as u64).saturating_mul(window).saturating_mul(per_step)
}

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
