//! Documented limits on what a command may ask for, checked before anything is allocated
//! (docs/cli.md, "Limits"). Each bounds memory or time: a request beyond one is bad input (exit
//! 2) naming the flag and the limit. The readers' own limits (bytes of a file, cells of a
//! field) are in [`crate::currents`] and [`crate::scenario`]; the relaxation's problem size in
//! [`crate::relax`]. This module imports nothing of the crate: every layer may use it.

/// Most planning depths (`--depths`, `[planner] depth_count`): 1000 depths put 0.1 m between
/// depths of the paper's 100 m band, far finer than 5 m ADCP bins, and keep the grid (steps ×
/// depths) and the DP (steps × depths², whose cost grows as K n_z²) within memory and minutes
/// for a year of data.
pub const MAX_DEPTH_COUNT: usize = 1000;

/// Most depth-time cells of a plan, steps × depths: at most [`SOFT_BYTES_PER_CELL`] each, so
/// 1.35 GB at this limit besides the data ([`plan_memory_bytes`]).
pub const MAX_GRID_CELLS: usize = 10_000_000;

/// Peak memory of a DP or MPC plan per cell, bytes: the speeds on the grid (8), the cells'
/// power, fill fraction and envelope flag (17) and the DP's back pointers (4). Measured with
/// `/usr/bin/time -v` (maximum resident set) in release: `plan --planner dp` on 10 000 steps of
/// 2 bins, 148.8 MB at 500 depths and 295.3 MB at 1000, 29.3 bytes a cell; the MPC 25.
pub const PLAN_BYTES_PER_CELL: u64 = 30;

/// Peak memory of a soft-DP plan per cell, bytes (its forward, backward and weight tables, each
/// cell's six gradient coefficients and the factor cache on top of the DP's): 40 008 steps,
/// 674.6 MB at 120 depths, 1314.6 MB at 240, 133.3 bytes a cell.
pub const SOFT_BYTES_PER_CELL: u64 = 135;

/// Peak memory of reading long CSV per row, bytes, besides the file's text: the parsed row,
/// its time stamp's label, the sort of rows out of order, and the field. Measured: 10 M rows
/// of 2 bins (5 M steps, 173 MB) peak at 679 MB, 51 bytes a row past the text; a 1000-day
/// 15-minute `synth` record (7.6 M rows of 79 bins, 241 MB) at 363 MB, 16 bytes a row.
pub const READ_BYTES_PER_ROW: u64 = 100;

/// Address space a run needs besides its data: the binary, its threads' stacks and the
/// allocator's arenas (the smallest `plan` runs under `ulimit -v` 30 MB; a run's address
/// space exceeds its resident peak by 10–20 % on the largest reads).
pub const BASE_ADDRESS_SPACE_BYTES: u64 = 128 * 1024 * 1024;

/// Estimated peak memory of reading a long-CSV file of `file_bytes` bytes and `rows` lines.
pub fn read_memory_bytes(file_bytes: u64, rows: u64) -> u64 {
    file_bytes.saturating_add(rows.saturating_mul(READ_BYTES_PER_ROW))
}

/// Peak memory of the relaxation per cell, bytes: Clarabel's "about 2 KiB a cell" (docs/cli.md,
/// Limits), within its own limit of 500 000 cells ([`crate::relax`]).
pub const RELAXED_BYTES_PER_CELL: u64 = 2048;

/// Estimated peak memory of planning `cells` cells with a planner that needs `bytes_per_cell`
/// ([`PLAN_BYTES_PER_CELL`], [`SOFT_BYTES_PER_CELL`], [`RELAXED_BYTES_PER_CELL`]), a field of
/// `field_bytes` held, bytes.
pub fn plan_memory_bytes(field_bytes: u64, cells: usize, bytes_per_cell: u64) -> u64 {
    field_bytes.saturating_add((cells as u64).saturating_mul(bytes_per_cell))
}

/// The process's address-space limit (`ulimit -v`, RLIMIT_AS), bytes, if it has one.
pub fn address_space_limit() -> Option<u64> {
    #[cfg(unix)]
    {
        rustix::process::getrlimit(rustix::process::Resource::As).current
    }
    #[cfg(not(unix))]
    {
        None
    }
}

/// `Ok` if work estimated to need `bytes` (plus [`BASE_ADDRESS_SPACE_BYTES`]) fits the
/// process's address-space limit, else what it needs and the limit: the machine's limit, not
/// the request's, so the caller reports a failure (exit 1), not bad input.
pub fn fits_address_space(bytes: u64) -> Result<(), String> {
    let needed = bytes.saturating_add(BASE_ADDRESS_SPACE_BYTES);
    match address_space_limit() {
        Some(limit) if needed > limit => Err(format!(
            "needs about {} MB, more than this process's address-space limit of {} MB \
             (ulimit -v); raise it or ask for less",
            needed.div_ceil(1_000_000),
            limit / 1_000_000
        )),
        _ => Ok(()),
    }
}

/// Longest MPC window (`--horizon`), steps: the cost grows as K T n_z² (a year of hourly
/// steps; a window of the whole record equals the DP).
pub const MAX_HORIZON_STEPS: usize = 8760;

/// Most transitions one planner run may make (cell pairs (k-1, i) -> (k, j) the recursion
/// scores): [`planner_transitions`]. A transition costs about a nanosecond in release, for the
/// DP and the MPC alike (README, Speed), so this is about 100 s of one plan, and of each exact
/// evaluation of `optimize`,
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
