//! The one cancellation token of long work: a [`Deadline`] that the planners and the searches
//! over them read between steps, and the process-wide [`interrupt`] that also passes it. It
//! sits below every planner; [`crate::plan`] is where it is named.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// A planner (or a search) stopped because its [`Deadline`] passed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the time limit passed before the work was done")]
pub struct DeadlinePassed;

/// A wall-clock instant after which long work gives up, or none: the one cancellation token of
/// the planners and of the searches over them ([`Planner`](crate::plan::Planner)). Copy it
/// freely; reading it costs one clock read, so the recursions read it every
/// [`CHECK_TRANSITIONS`] transitions or so, never in their inner loops.
///
/// Every deadline but [`Deadline::NONE`] also passes once [`interrupt`] is called: the host of
/// the library (the Python package, on Ctrl-C) stops the work in progress with it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Deadline {
    at: Option<Instant>,
    interruptible: bool,
}

/// Set by [`interrupt`], read by every interruptible [`Deadline`].
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Stops the interruptible work of this process (`true`) at its next reading of its deadline,
/// as if its time limit had passed; `false` lets new work run again. The Python package calls
/// it when Ctrl-C arrives during a long call, and again once the call has returned.
pub fn interrupt(on: bool) {
    INTERRUPTED.store(on, Ordering::Relaxed);
}

/// Whether [`interrupt`] is on.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::Relaxed)
}

/// About how many transitions (about 1 ns each, docs/cli.md "Limits") a recursion makes between
/// two readings of its [`Deadline`]: a reading costs about 25 ns, so under 0.1 % of the work,
/// and a passed deadline is seen within about 0.1 ms.
pub const CHECK_TRANSITIONS: usize = 1 << 17;

impl Deadline {
    /// No deadline, and no [`interrupt`] either: the work always finishes.
    pub const NONE: Deadline = Deadline { at: None, interruptible: false };

    /// No time limit, but the work stops on [`interrupt`]: the commands' long work.
    pub const INTERRUPTIBLE: Deadline = Deadline { at: None, interruptible: true };

    /// `seconds` after `start` (none if that is not a representable instant: an infinite
    /// limit), and on [`interrupt`].
    pub fn after(start: Instant, seconds: f64) -> Deadline {
        let instant = Duration::try_from_secs_f64(seconds).ok().and_then(|d| start.checked_add(d));
        Deadline { at: instant, interruptible: true }
    }

    /// Whether there is a deadline and it has passed, or the work was interrupted.
    #[inline]
    pub fn passed(self) -> bool {
        (self.interruptible && interrupted()) || self.at.is_some_and(|at| Instant::now() >= at)
    }

    /// The time left (zero once passed); `None` without a deadline.
    pub fn remaining(self) -> Option<Duration> {
        self.at.map(|at| at.saturating_duration_since(Instant::now()))
    }

    /// `Err(DeadlinePassed)` once the deadline has passed.
    pub fn check(self) -> Result<(), DeadlinePassed> {
        if self.passed() { Err(DeadlinePassed) } else { Ok(()) }
    }
}

/// Counts steps of a recursion down to the next reading of a [`Deadline`]: one reading per
/// about [`CHECK_TRANSITIONS`] transitions, a step making `transitions_per_step`.
pub(crate) struct DeadlineTicker {
    deadline: Deadline,
    every: usize,
    left: usize,
}

impl DeadlineTicker {
    pub(crate) fn new(deadline: Deadline, transitions_per_step: usize) -> DeadlineTicker {
        let every = (CHECK_TRANSITIONS / transitions_per_step.max(1)).max(1);
        DeadlineTicker { deadline, every, left: 0 }
    }

    /// Called once per step: reads the deadline on the first call and every `every` steps.
    #[inline]
    pub(crate) fn step(&mut self) -> Result<(), DeadlinePassed> {
        if self.left == 0 {
            self.left = self.every;
            self.deadline.check()?;
        }
        self.left -= 1;
        Ok(())
    }

    /// How many more steps can be taken, after the last [`DeadlineTicker::step`], before the
    /// next reading of the deadline is due.
    #[inline]
    pub(crate) fn quiet_steps(&self) -> usize {
        self.left
    }

    /// Takes `count` steps (at most [`DeadlineTicker::quiet_steps`]) that read no deadline.
    #[inline]
    pub(crate) fn pass(&mut self, count: usize) {
        self.left -= count;
    }
}
