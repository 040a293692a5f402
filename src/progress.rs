//! Progress of long commands: what a command tells its caller while it runs ([`Progress`]),
//! and how the binary shows it on stderr (docs/cli.md, "Progress"): on a terminal, indicatif's
//! spinner with the stage, its inner solves and the elapsed time; elsewhere (a log file, CI, a
//! batch job) a plain line about every [`LOG_INTERVAL`], like cargo or pip in a log; nothing with
//! `--quiet`. A failed write never stops the run ([`crate::diag`](mod@crate::diag)).

use std::io::{IsTerminal, Write};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

use crate::codesign::{Counter, certify};
use crate::sweep::SweepProgress;

/// What a long command tells its caller while it runs.
pub enum Progress<'a> {
    /// A method (or another stage) starts; `counter` counts its inner solves.
    Stage {
        /// What runs, e.g. `L-BFGS + polish (soft)`.
        label: String,
        /// Its inner solves so far.
        counter: Counter,
    },
    /// A line of news, e.g. one stage's result.
    Line(String),
    /// The branch and bound's state after a batch.
    Certify(&'a certify::Progress),
    /// A sweep's state after a batch of sites.
    Sweep(&'a SweepProgress),
}

/// How often a plain progress line is written when stderr is not a terminal.
pub const LOG_INTERVAL: Duration = Duration::from_secs(10);

/// Where plain lines go: stderr, or a test's buffer.
type Sink = Arc<Mutex<dyn Write + Send>>;

/// What the progress shows: the stage, its solves, the branch and bound's state.
#[derive(Default)]
struct State {
    /// The stage running, e.g. `L-BFGS + polish (soft)`.
    stage: String,
    /// Its inner solves so far.
    counter: Option<Counter>,
    /// The branch and bound's boxes, incumbent and bound.
    certify: Option<String>,
}

impl State {
    /// The state as one line's text.
    fn describe(&self) -> String {
        let mut s = self.stage.clone();
        if let Some(c) = &self.certify {
            s += &format!(": {c}");
        }
        if let Some(counter) = &self.counter {
            let sep = if self.certify.is_some() { "," } else { ":" };
            s += &format!("{sep} {} inner solves", counter.get());
        }
        s
    }
}

/// The plain-line writer's shared state.
struct Log {
    /// What the next line says.
    state: Mutex<State>,
    /// Set when the command ends.
    done: Mutex<bool>,
    /// Wakes the writer at the end.
    wake: Condvar,
    /// Where the lines go.
    sink: Sink,
    /// When the command started.
    started: Instant,
}

impl Log {
    /// Writes one line, ignoring a failed write.
    fn write(&self, text: &str) {
        let mut sink = self.sink.lock().unwrap_or_else(|p| p.into_inner());
        let _ = writeln!(sink, "{text}");
        let _ = sink.flush();
    }
}

/// How progress is shown.
enum Mode {
    /// `--quiet`.
    Quiet,
    /// stderr is a terminal: a spinner, and its stage.
    Terminal(ProgressBar, String),
    /// Plain lines, and the thread that writes them.
    Log(Arc<Log>, Option<JoinHandle<()>>),
}

/// Shows a long command's [`Progress`] (see the module docs); dropping it clears the spinner or
/// stops the line writer.
pub struct Reporter {
    /// How.
    mode: Mode,
}

impl Reporter {
    /// A spinner when stderr is a terminal, plain lines every [`LOG_INTERVAL`] otherwise, nothing
    /// when `quiet`.
    pub fn new(quiet: bool) -> Reporter {
        if quiet {
            return Reporter { mode: Mode::Quiet };
        }
        if std::io::stderr().is_terminal() {
            return Reporter { mode: Mode::Terminal(ProgressBar::new_spinner(), String::new()) };
        }
        Reporter::log_to(Arc::new(Mutex::new(std::io::stderr())), LOG_INTERVAL)
    }

    /// Plain lines into `sink` every `interval`.
    fn log_to(sink: Sink, interval: Duration) -> Reporter {
        let log = Arc::new(Log {
            state: Mutex::new(State::default()),
            done: Mutex::new(false),
            wake: Condvar::new(),
            sink,
            started: Instant::now(),
        });
        let writer = Arc::clone(&log);
        let thread = std::thread::Builder::new().name("octcd-progress".into()).spawn(move || {
            let mut done = writer.done.lock().unwrap_or_else(|p| p.into_inner());
            loop {
                let (guard, timeout) = writer
                    .wake
                    .wait_timeout_while(done, interval, |done| !*done)
                    .unwrap_or_else(|p| p.into_inner());
                done = guard;
                if !timeout.timed_out() {
                    return;
                }
                let text = writer.state.lock().unwrap_or_else(|p| p.into_inner()).describe();
                if !text.is_empty() {
                    let elapsed = writer.started.elapsed().as_secs();
                    writer.write(&format!("octcd: {elapsed} s, {text}"));
                }
            }
        });
        // Without the thread (none could be started) the lines are lost, not the run.
        Reporter { mode: Mode::Log(log, thread.ok()) }
    }

    /// Takes one piece of progress.
    pub fn report(&mut self, progress: Progress<'_>) {
        match (&mut self.mode, progress) {
            (Mode::Quiet, _) => {}
            (Mode::Terminal(bar, stage), Progress::Stage { label, counter }) => {
                stage.clone_from(&label);
                let style = ProgressStyle::with_template("{spinner} {msg} {solves} [{elapsed}]")
                    .unwrap_or_else(|_| ProgressStyle::default_spinner())
                    .with_key(
                        "solves",
                        move |_: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                            let _ = write!(w, "{} inner solves", counter.get());
                        },
                    );
                bar.set_style(style);
                bar.set_message(label);
                bar.enable_steady_tick(Duration::from_millis(100));
            }
            (Mode::Terminal(bar, _), Progress::Line(line)) => bar.println(line),
            (Mode::Terminal(bar, stage), Progress::Sweep(s)) => {
                if stage != "sweep" {
                    *stage = "sweep".into();
                    let style = ProgressStyle::with_template("{spinner} {msg} [{elapsed}]")
                        .unwrap_or_else(|_| ProgressStyle::default_spinner());
                    bar.set_style(style);
                    bar.enable_steady_tick(Duration::from_millis(100));
                }
                bar.set_message(s.line());
            }
            // The stage's style adds the inner solves after the comma.
            (Mode::Terminal(bar, stage), Progress::Certify(c)) => bar.set_message(format!(
                "{stage}: {} boxes, best {:.6e}, bound {:.6e} kW/kg,",
                c.boxes, c.best_power_to_weight_kw_per_kg, c.upper_bound_kw_per_kg
            )),
            (Mode::Log(log, _), p) => {
                let mut state = log.state.lock().unwrap_or_else(|p| p.into_inner());
                match p {
                    Progress::Stage { label, counter } => {
                        *state = State { stage: label, counter: Some(counter), certify: None };
                    }
                    Progress::Line(line) => {
                        drop(state);
                        log.write(&line);
                    }
                    Progress::Sweep(s) => {
                        *state = State { stage: s.line(), counter: None, certify: None };
                    }
                    Progress::Certify(c) => {
                        state.certify = Some(format!(
                            "{} boxes, best {:.6e}, bound {:.6e} kW/kg",
                            c.boxes, c.best_power_to_weight_kw_per_kg, c.upper_bound_kw_per_kg
                        ));
                    }
                }
            }
        }
    }
}

impl Drop for Reporter {
    fn drop(&mut self) {
        match &mut self.mode {
            Mode::Quiet => {}
            Mode::Terminal(bar, _) => bar.finish_and_clear(),
            Mode::Log(log, thread) => {
                *log.done.lock().unwrap_or_else(|p| p.into_inner()) = true;
                log.wake.notify_all();
                if let Some(thread) = thread.take() {
                    let _ = thread.join();
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lines a reporter wrote into a buffer.
    fn lines(buffer: &Arc<Mutex<Vec<u8>>>) -> Vec<String> {
        let bytes = buffer.lock().unwrap().clone();
        String::from_utf8(bytes).unwrap().lines().map(str::to_string).collect()
    }

    #[test]
    fn without_a_terminal_a_plain_line_comes_every_interval() {
        let buffer = Arc::new(Mutex::new(Vec::new()));
        let mut reporter = Reporter::log_to(buffer.clone(), Duration::from_millis(20));
        let counter = Counter::default();
        counter.tick();
        reporter.report(Progress::Stage { label: "GA".into(), counter: counter.clone() });
        reporter.report(Progress::Line("Case I: done".into()));
        std::thread::sleep(Duration::from_millis(300));
        drop(reporter);
        let lines = lines(&buffer);
        assert!(lines.contains(&"Case I: done".to_string()), "{lines:?}");
        let ticks: Vec<_> = lines.iter().filter(|l| l.starts_with("octcd: ")).collect();
        assert!(ticks.len() >= 2, "{lines:?}");
        assert!(ticks.iter().all(|l| l.ends_with("GA: 1 inner solves")), "{lines:?}");
    }

    /// Bug: the branch and bound's progress said "0 inner solves" for the whole run.
    #[test]
    fn the_branch_and_bound_line_counts_its_solves() {
        let counter = Counter::default();
        let state = State {
            stage: "branch and bound".into(),
            counter: Some(counter.clone()),
            certify: Some("9 boxes, best 5e-4, bound 6e-4 kW/kg".into()),
        };
        (0..12).for_each(|_| counter.tick());
        assert_eq!(
            state.describe(),
            "branch and bound: 9 boxes, best 5e-4, bound 6e-4 kW/kg, 12 inner solves"
        );
    }

    #[test]
    fn a_short_command_writes_no_progress_line() {
        let buffer = Arc::new(Mutex::new(Vec::new()));
        let mut reporter = Reporter::log_to(buffer.clone(), Duration::from_secs(10));
        reporter.report(Progress::Stage { label: "GA".into(), counter: Counter::default() });
        drop(reporter); // returns at once: the writer wakes at the end
        assert!(lines(&buffer).is_empty());
    }
}
