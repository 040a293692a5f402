//! The exact inner-loop planners of docs/model.md §7: full-horizon dynamic programming and
//! receding-horizon MPC, and the exact evaluation of any depth path. They sit below the soft DP
//! and the relaxation, which use them; [`crate::plan`] puts every planner behind one trait and
//! is where these are named.
//!
//! Both planners run the same forward recursion over the depth-time grid. A cell's value is the
//! best sum of P_net over the steps so far among the paths that end in it; unreachable and
//! forbidden cells hold `-inf`, so the recursion needs no other bookkeeping.
//!
//! Rules that the paper left open and docs/model.md fixes, implemented here:
//! - **Envelope rule** (§5): built into [`Cells`] (`allowed`, and `p_oct_kw` = 0 out of it).
//! - **Slew rule** (§6): a move whose fill-fraction change exceeds Bdot_max dt is forbidden,
//!   unless no permitted move enters step k at all from the cells the recursion has reached;
//!   then the limit is ignored for that step. Under MPC "reached" means reached from the
//!   committed depth, so an MPC path can, in rare 15-minute cases, use an override that the
//!   full-horizon DP did not need; [`PathSummary::slew_overrides`] counts them.
//! - **Ties** (§7): the shallowest of the best final depths, and tracing back the shallowest of
//!   the best predecessors (depth index 0 is the shallowest).

use crate::cells::Cells;
use crate::deadline::{Deadline, DeadlinePassed, DeadlineTicker};

mod kernel;

pub(crate) use kernel::StepKernel;
use kernel::{Finish, shallowest_best};

/// Exact full-horizon DP, O(K n_z²). Keeps its back-pointer table between calls.
#[derive(Debug, Default, Clone)]
pub struct DpPlanner {
    back: Vec<u32>,
    values: Vec<f64>,
    kernel: StepKernel,
    pub(crate) deadline: Deadline,
}

impl DpPlanner {
    /// This planner, giving up in [`Planner::plan`](crate::plan::Planner::plan) once `deadline`
    /// passes.
    pub fn with_deadline(self, deadline: Deadline) -> DpPlanner {
        DpPlanner { deadline, ..self }
    }

    /// The optimal path on the grid (ties to the shallower depth), with no deadline.
    pub fn solve(&mut self, cells: &Cells<'_>) -> Vec<usize> {
        unbounded(self.solve_until(cells, Deadline::NONE))
    }

    /// [`DpPlanner::solve`], or `Err` once `deadline` passes (read every
    /// [`CHECK_TRANSITIONS`](crate::plan::CHECK_TRANSITIONS) transitions or so).
    pub fn solve_until(
        &mut self,
        cells: &Cells<'_>,
        deadline: Deadline,
    ) -> Result<Vec<usize>, DeadlinePassed> {
        let (steps, n) = (cells.steps, cells.depth_count());
        let mut ticker = DeadlineTicker::new(deadline, n * n);
        ticker.step()?;
        if steps == 0 {
            return Ok(Vec::new());
        }
        prepare(cells, steps, &mut self.back, &mut self.values, &mut self.kernel);
        let (mut prev, mut cur) = value_rows(&mut self.values, n);
        start_free(cells, prev);
        let mut k = 1;
        while k < steps {
            ticker.step()?;
            // The steps from k where the slew limit cannot bind, up to the next reading of the
            // deadline, run in one call of the kernel.
            let quiet = cells.slew_may_bind[k..].iter().take(1 + ticker.quiet_steps());
            let run = quiet.take_while(|&&may_bind| !may_bind).count();
            if run == 0 {
                let back = &mut self.back[k * n..(k + 1) * n];
                advance(cells, k, prev, cur, back, &mut self.kernel);
                std::mem::swap(&mut prev, &mut cur);
                k += 1;
                continue;
            }
            ticker.pass(run - 1);
            let rows = k * n..(k + run) * n;
            self.kernel.steps_into(
                (&mut *prev, &mut *cur),
                &cells.grid.speed_m_s[(k - 1) * n..(k + run) * n],
                (&cells.allowed[rows.clone()], &cells.p_oct_kw[rows.clone()]),
                &mut self.back[rows],
                cells.hold_pump_kw_per_m_s,
            );
            if run % 2 == 1 {
                std::mem::swap(&mut prev, &mut cur);
            }
            k += run;
        }
        let mut path: Vec<usize> =
            back_track(&self.back, n, steps, shallowest_best(prev)).collect();
        path.reverse();
        Ok(path)
    }
}

/// The path of a plan made under [`Deadline::NONE`], which never passes.
fn unbounded(plan: Result<Vec<usize>, DeadlinePassed>) -> Vec<usize> {
    plan.unwrap_or_else(|DeadlinePassed| unreachable!("Deadline::NONE never passes"))
}

/// Receding-horizon MPC (docs/model.md §7): at each step, the exact DP over the next `horizon_steps`
/// steps from the committed depth, with the measured speeds as the forecast; only the first
/// depth is committed. A horizon of K or more steps gives the full-horizon DP's value.
#[derive(Debug, Clone)]
pub struct MpcPlanner {
    horizon_steps: usize,
    back: Vec<u32>,
    values: Vec<f64>,
    kernel: StepKernel,
    pub(crate) deadline: Deadline,
}

impl MpcPlanner {
    /// An MPC planner with window length `horizon_steps` (clamped to at least 1).
    pub fn new(horizon_steps: usize) -> MpcPlanner {
        MpcPlanner {
            horizon_steps: horizon_steps.max(1),
            back: Vec::new(),
            values: Vec::new(),
            kernel: StepKernel::default(),
            deadline: Deadline::NONE,
        }
    }

    /// This planner, giving up in [`Planner::plan`](crate::plan::Planner::plan) once `deadline`
    /// passes.
    pub fn with_deadline(self, deadline: Deadline) -> MpcPlanner {
        MpcPlanner { deadline, ..self }
    }
}

impl MpcPlanner {
    /// The path the receding horizon commits to, step by step, with no deadline.
    pub fn solve(&mut self, cells: &Cells<'_>) -> Vec<usize> {
        unbounded(self.solve_until(cells, Deadline::NONE))
    }

    /// [`MpcPlanner::solve`], or `Err` once `deadline` passes: read before the first window
    /// and then every [`CHECK_TRANSITIONS`](crate::plan::CHECK_TRANSITIONS) transitions or so
    /// (every window when a window is longer).
    pub fn solve_until(
        &mut self,
        cells: &Cells<'_>,
        deadline: Deadline,
    ) -> Result<Vec<usize>, DeadlinePassed> {
        let (steps, n) = (cells.steps, cells.depth_count());
        let window = self.horizon_steps.min(steps);
        let mut ticker = DeadlineTicker::new(deadline, window * n * n);
        prepare(cells, window, &mut self.back, &mut self.values, &mut self.kernel);
        let mut path = Vec::with_capacity(steps);
        for k in 0..steps {
            ticker.step()?;
            let last = (k + window - 1).min(steps - 1);
            let (mut prev, mut cur) = value_rows(&mut self.values, n);
            match path.last() {
                None => start_free(cells, prev),
                Some(&from) => advance_from(cells, k, from, prev),
            }
            for m in k + 1..=last {
                let row = (m - k) * n;
                advance(cells, m, prev, cur, &mut self.back[row..row + n], &mut self.kernel);
                std::mem::swap(&mut prev, &mut cur);
            }
            let rows = last - k + 1;
            let first = back_track(&self.back, n, rows, shallowest_best(prev)).last();
            path.push(first.expect("a window has at least one row"));
        }
        Ok(path)
    }
}

/// Sizes the recursion's tables for `rows` steps of `cells`' depths (back-pointers for each
/// row, values for two, [`value_rows`]; kept between calls) and prepares the step kernel for
/// those depths.
fn prepare(
    cells: &Cells<'_>,
    rows: usize,
    back: &mut Vec<u32>,
    values: &mut Vec<f64>,
    kernel: &mut StepKernel,
) {
    let n = cells.depth_count();
    back.resize(rows * n, 0);
    values.resize(2 * n.div_ceil(ROW_ALIGN) * ROW_ALIGN + ROW_ALIGN - 1, 0.0);
    kernel.prepare(n, &cells.change_pump_kw);
}

/// The values a row of [`value_rows`] starts at a multiple of: 64 bytes, a cache line.
const ROW_ALIGN: usize = 8;

/// The two rows of `n` values of `values` (sized by [`prepare`]) that the recursion steps
/// from and into, each from a cache line's start, so that a whole AVX-512 vector of them is
/// loaded and stored within one line (a load across two lines is slower, and is not forwarded
/// from the step before's stores).
fn value_rows(values: &mut [f64], n: usize) -> (&mut [f64], &mut [f64]) {
    let skip = values.as_ptr().align_offset(ROW_ALIGN * size_of::<f64>()).min(ROW_ALIGN - 1);
    let (prev, cur) = values[skip..].split_at_mut(n.div_ceil(ROW_ALIGN) * ROW_ALIGN);
    (&mut prev[..n], &mut cur[..n])
}

/// The depths of the path that ends at depth `end` of row `rows - 1` of `back` (`n` depths a
/// row), from that row back to row 0: a row's back-pointer names the depth of the row before.
fn back_track(back: &[u32], n: usize, rows: usize, end: usize) -> impl Iterator<Item = usize> {
    let earlier = (1..rows).rev().scan(end, move |depth, row| {
        *depth = back[row * n + *depth] as usize;
        Some(*depth)
    });
    std::iter::once(end).chain(earlier)
}

/// Values at step 0 with a free choice of depth: g_0j where allowed.
fn start_free(cells: &Cells<'_>, values: &mut [f64]) {
    for (j, value) in values.iter_mut().enumerate() {
        let cell = cells.at(0, j);
        *value = if cells.allowed[cell] { cells.p_oct_kw[cell] } else { f64::NEG_INFINITY };
    }
}

/// Values at step k of the paths that start from depth `from` at step k-1 (value 0 there).
fn advance_from(cells: &Cells<'_>, k: usize, from: usize, values: &mut [f64]) {
    let enforce = cells.slew_may_bind[k];
    let mut reached = false;
    for pass_enforces in [enforce, false] {
        for (to, value) in values.iter_mut().enumerate() {
            let cell = cells.at(k, to);
            let permitted =
                cells.allowed[cell] && (!pass_enforces || cells.within_slew(k, from, to));
            *value = if permitted {
                reached = true;
                (0.0 - cells.hold_pump_kw(k, from, to) - cells.change_pump_kw(from, to))
                    + cells.p_oct_kw[cell]
            } else {
                f64::NEG_INFINITY
            };
        }
        if reached || !enforce {
            return;
        }
    }
}

/// One step of the forward recursion into step k: `cur[j]` is the best value of a permitted move
/// from a reached cell of step k-1 into cell (k, j), plus g_kj; `back[j]` is the shallowest
/// predecessor achieving it. Applies the slew rule, including its override.
fn advance(
    cells: &Cells<'_>,
    k: usize,
    prev: &[f64],
    cur: &mut [f64],
    back: &mut [u32],
    kernel: &mut StepKernel,
) {
    // Where no permitted move enters step k at all, the slew limit is ignored (docs/model.md §6).
    if cells.slew_may_bind[k] && advance_pass::<true>(cells, k, prev, cur, back, kernel) {
        return;
    }
    advance_pass::<false>(cells, k, prev, cur, back, kernel);
}

/// The recursion for one step, with or without the slew check ([`kernel`]); returns whether
/// any cell of step k was reached.
#[inline]
fn advance_pass<const CHECK_SLEW: bool>(
    cells: &Cells<'_>,
    k: usize,
    prev: &[f64],
    cur: &mut [f64],
    back: &mut [u32],
    kernel: &mut StepKernel,
) -> bool {
    let n = cells.depth_count();
    let (row_prev, row) = ((k - 1) * n, k * n);
    let speed = &cells.grid.speed_m_s;
    let fill = &cells.fill_fraction;
    kernel.step_into::<CHECK_SLEW>(
        prev,
        (&speed[row_prev..row], &fill[row_prev..row]),
        (&speed[row..row + n], &fill[row..row + n]),
        (cells.hold_pump_kw_per_m_s, cells.fill_slew_limit),
        Finish {
            allowed: &cells.allowed[row..row + n],
            p_oct_kw: &cells.p_oct_kw[row..row + n],
            values: &mut cur[..n],
            back: &mut back[..n],
        },
    )
}

/// What one step of a path does, in kW (docs/model.md §6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepPower {
    /// Generated power P_OCT, kW.
    pub p_oct_kw: f64,
    /// Pumping to hold depth as the speed rises, P_HD, kW.
    pub p_hd_kw: f64,
    /// Pumping to rise, P_CD, kW.
    pub p_cd_kw: f64,
}

impl StepPower {
    /// P_net = P_OCT - P_HD - P_CD, kW.
    pub fn net_kw(&self) -> f64 {
        self.p_oct_kw - self.p_hd_kw - self.p_cd_kw
    }
}

/// Power of each step of `path` (P_HD(0) = P_CD(0) = 0).
pub fn step_powers<'a>(
    cells: &'a Cells<'_>,
    path: &'a [usize],
) -> impl Iterator<Item = StepPower> + 'a {
    path.iter().enumerate().map(move |(k, &j)| {
        let p_oct_kw = cells.p_oct_kw[cells.at(k, j)];
        if k == 0 {
            return StepPower { p_oct_kw, p_hd_kw: 0.0, p_cd_kw: 0.0 };
        }
        let from = path[k - 1];
        StepPower {
            p_oct_kw,
            p_hd_kw: cells.hold_pump_kw(k, from, j),
            p_cd_kw: cells.change_pump_kw(from, j),
        }
    })
}

/// Means over the K steps of what a path harvests and spends (docs/model.md §7, P(upsilon)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathSummary {
    /// P(upsilon): mean P_net, kW.
    pub mean_net_power_kw: f64,
    /// Mean P_OCT, kW.
    pub mean_generated_kw: f64,
    /// Mean P_HD, kW.
    pub mean_hold_pump_kw: f64,
    /// Mean P_CD, kW.
    pub mean_change_pump_kw: f64,
    /// Moves that exceed the slew limit (possible only where no move within it was).
    pub slew_overrides: usize,
}

/// The exact value of `path` on `cells`.
///
/// # Panics
/// If `path` has the wrong length or names a depth the envelope rule forbids: planners never
/// produce such paths.
pub fn evaluate(cells: &Cells<'_>, path: &[usize]) -> PathSummary {
    assert_eq!(path.len(), cells.steps, "a path has one depth per step");
    let mut sums = [0.0; 3];
    for (k, p) in step_powers(cells, path).enumerate() {
        assert!(cells.allowed[cells.at(k, path[k])], "path leaves the envelope at step {k}");
        sums[0] += p.p_oct_kw;
        sums[1] += p.p_hd_kw;
        sums[2] += p.p_cd_kw;
    }
    let slew_overrides =
        (1..path.len()).filter(|&k| !cells.within_slew(k, path[k - 1], path[k])).count();
    let steps = cells.steps.max(1) as f64;
    let [generated, hold, change] = sums.map(|s| s / steps);
    PathSummary {
        mean_net_power_kw: generated - hold - change,
        mean_generated_kw: generated,
        mean_hold_pump_kw: hold,
        mean_change_pump_kw: change,
        slew_overrides,
    }
}

/// The turbine without depth control: it holds depth `depth` (an index into the grid's depths;
/// 0 is z_min, the paper's 50 m) all along (choice: the project's docs, model "Holding a depth").
///
/// Where the envelope rule forbids that cell (docs/model.md §5: in an envelope step only feasible cells
/// may be occupied) the turbine cannot hold the depth and generates nothing there, while its
/// pumping P_HD still follows the speed changes at that depth; P_CD is 0 (it never rises). This
/// is the baseline of the planning gain, (P_planned - P_hold) / P_hold (TCST paper: +17%).
pub fn hold_depth(cells: &Cells<'_>, depth: usize) -> PathSummary {
    let mut sums = [0.0; 2];
    for k in 0..cells.steps {
        let cell = cells.at(k, depth);
        if cells.allowed[cell] {
            sums[0] += cells.p_oct_kw[cell];
        }
        if k > 0 {
            sums[1] += cells.hold_pump_kw(k, depth, depth);
        }
    }
    let steps = cells.steps.max(1) as f64;
    let [generated, hold] = sums.map(|s| s / steps);
    PathSummary {
        mean_net_power_kw: generated - hold,
        mean_generated_kw: generated,
        mean_hold_pump_kw: hold,
        mean_change_pump_kw: 0.0,
        slew_overrides: 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cells::SpeedGrid;
    use crate::model::Constants;
    use crate::synth::{SynthSettings, generate};

    /// Bug guard for the runs of steps in one call of the kernel (where the slew limit cannot
    /// bind, up to each reading of the deadline): the DP's path and back-pointers are those of
    /// the recursion taken one step at a time, with steps where the slew check runs (and, with
    /// the limit lowered, binds) between runs of every length, odd and even, over more steps
    /// than one reading of the deadline covers.
    #[test]
    fn the_dp_in_runs_of_steps_equals_the_dp_step_by_step() {
        let field = generate(&SynthSettings { days: 60.0, ..Default::default() }).unwrap();
        let constants = Constants::default();
        let grid = SpeedGrid::new(&field, &constants, 17).unwrap();
        let mut cells = Cells::new(&grid, &constants, &constants.base_design());
        cells.fill_slew_limit *= 0.02;
        for (k, may_bind) in cells.slew_may_bind.iter_mut().enumerate() {
            *may_bind = k > 0 && (k % 97 == 0 || k % 131 < 3);
        }
        let (steps, n) = (cells.steps, cells.depth_count());
        assert!(steps > 2 * crate::deadline::CHECK_TRANSITIONS / (n * n), "{steps} steps");
        let mut dp = DpPlanner::default();
        let path = dp.solve(&cells);

        let (mut back, mut values, mut kernel) = (Vec::new(), Vec::new(), StepKernel::default());
        prepare(&cells, steps, &mut back, &mut values, &mut kernel);
        let (mut prev, mut cur) = values.split_at_mut(n);
        start_free(&cells, prev);
        for k in 1..steps {
            advance(&cells, k, prev, cur, &mut back[k * n..(k + 1) * n], &mut kernel);
            std::mem::swap(&mut prev, &mut cur);
        }
        let mut want: Vec<usize> = back_track(&back, n, steps, shallowest_best(prev)).collect();
        want.reverse();
        assert_eq!(path, want);
        assert_eq!(dp.back, back);
        let binds = |k: usize| (0..n).any(|i| (0..n).any(|j| !cells.within_slew(k, i, j)));
        assert!((1..steps).any(|k| cells.slew_may_bind[k] && binds(k)), "the limit never binds");
    }
}
