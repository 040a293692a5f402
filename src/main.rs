//! The `octcd` command line, in two stages as ripgrep parses: clap reads the raw flags
//! ([`octcd::cli`]), then each subcommand's flags become a validated request for one function of
//! [`octcd::commands`]; the report is printed, and the one error type decides the exit status
//! (docs/cli.md): 0 on success, 2 for bad input or usage, 1 for any other failure, quiet on a
//! closed pipe.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use octcd::cli::{Cli, Command};
use octcd::codesign::certify::CertifySettings;
use octcd::commands::{self, CertifyRequest, OptimizeRequest, Progress, ReproduceRequest, Setup};
use octcd::error::Error;
use octcd::output::write_file_with;
use octcd::synth::SynthSettings;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage(e),
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is_broken_pipe() => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("octcd: {}", e.one_line());
            ExitCode::from(e.exit_code())
        }
    }
}

/// Help and version go to stdout (exit 0); a usage error is one line on stderr (exit 2).
fn usage(e: clap::Error) -> ExitCode {
    if !e.use_stderr() {
        let _ = e.print();
        return ExitCode::SUCCESS;
    }
    if e.kind() == clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
        let _ = e.print();
        return ExitCode::from(2);
    }
    // Clap's message spans several lines (a list indented by two spaces, then usage) and
    // quotes the bad value whole, in single quotes: one line, each quote cut as an echo.
    let rendered = e.render().to_string();
    let message = rendered.strip_prefix("error: ").unwrap_or(&rendered);
    let message = message.split("\n\nUsage").next().unwrap_or(message);
    let message = message.split("\n\nFor more").next().unwrap_or(message);
    let message = message.trim_end().replace("\n\n  ", "; ").replace("\n  ", " ");
    let quoted: Vec<String> = message
        .split('\'')
        .enumerate()
        .map(|(i, part)| if i % 2 == 1 { octcd::input::echo(part) } else { part.to_string() })
        .collect();
    let line = format!("{} (see octcd --help)", quoted.join("'"));
    eprintln!("octcd: {}", octcd::input::clean_message(&line));
    ExitCode::from(2)
}

fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Plan(a) => {
            let inputs = a.setup.setup(a.design.design, a.planner).load()?;
            let report = commands::plan(&inputs)?;
            let path_csv = |out: &mut dyn Write| report.write_path_csv(out).map_err(csv_io);
            emit(
                &report,
                report.human(),
                a.setup.json,
                a.out,
                "plan.json",
                [("path.csv", &path_csv)],
            )
        }
        Command::Optimize(a) => {
            let (inputs, m) = (a.search.load()?, &a.search.methods);
            let request = OptimizeRequest {
                methods: a.method.methods(),
                vars: m.vars.clone(),
                surrogate: m.surrogate,
                settings: m.settings(),
                threads: m.threads,
            };
            let report = with_progress(|p| commands::optimize(&inputs, &request, p))?;
            let runs = |out: &mut dyn Write| write_text(out, report.runs_csv());
            let history = |out: &mut dyn Write| write_text(out, report.history_csv());
            let files: [(&str, &Writes); 2] = [("runs.csv", &runs), ("history.csv", &history)];
            emit(&report, report.human(), a.search.setup.json, a.out, "optimize.json", files)
        }
        Command::Sensitivity(a) => {
            let report = commands::sensitivity_sweep(
                &a.setup.setup(a.design.design, a.planner.name()).load()?,
                a.span,
                a.points,
            )?;
            let csv = |out: &mut dyn Write| write_text(out, report.csv());
            emit(
                &report,
                report.human(),
                a.setup.json,
                a.out,
                "sensitivity.json",
                [("sensitivity.csv", &csv)],
            )
        }
        Command::Certify(a) => {
            let (inputs, m) = (a.search.load()?, &a.search.methods);
            let request = CertifyRequest {
                vars: m.vars.clone(),
                settings: CertifySettings {
                    tolerance: a.tolerance,
                    max_boxes: a.max_boxes,
                    time_limit_s: a.time_limit_s,
                    ..CertifySettings::default()
                },
                seed_from: a.seed_from.clone(),
                surrogate: m.surrogate,
                optimize: m.settings(),
                threads: m.threads,
            };
            let report = with_progress(|p| commands::certify(&inputs, &request, p))?;
            emit(&report, report.human(), a.search.setup.json, a.out, "certify.json", [])
        }
        Command::Reproduce(a) => {
            let inputs = a.setup.setup(None, a.planner.name()).load()?;
            let request = ReproduceRequest { out: a.out, seed: a.seed, threads: a.threads };
            eprintln!(
                "octcd reproduce: {} ({} steps), exact planner {}",
                inputs.source,
                inputs.grid.steps(),
                inputs.exact_planner()?
            );
            let results = commands::reproduce(&inputs, &request, &mut |p| {
                if let Progress::Line(line) = p {
                    eprintln!("  {line}");
                }
            })?;
            match a.setup.json {
                true => print_stdout(&json(&results)?)?,
                false => print_stdout(&results.summary_markdown(&inputs.scenario.constants))?,
            }
            eprintln!(
                "octcd reproduce: wrote tables and figures to {} in {:.1} s",
                request.out.display(),
                results.wall_s
            );
            Ok(())
        }
        Command::Mass(a) => {
            let setup = Setup { scenario: a.scenario, design: a.design.design, ..Setup::default() };
            let (design, mass) = commands::mass(&setup)?;
            let text =
                if a.json { json(&mass)? } else { octcd::report::mass_human(&design, &mass) };
            print_stdout(&text)
        }
        Command::Synth(a) => {
            let settings = SynthSettings {
                days: a.days,
                step_minutes: a.step_minutes,
                seed: a.seed,
                profile: a.profile.site(),
                ..Default::default()
            };
            let field = commands::synth(&settings, &a.out)?;
            eprintln!(
                "octcd: wrote {} ({} steps of {} min, {} depth bins, seed {})",
                a.out.display(),
                field.steps(),
                a.step_minutes,
                field.bin_depths_m.len(),
                a.seed
            );
            Ok(())
        }
    }
}

/// Runs a long command with a progress line on stderr (hidden when stderr is not a terminal):
/// the stage and its inner solves, or the branch and bound's boxes and gap.
fn with_progress<T>(
    command: impl FnOnce(&mut (dyn FnMut(Progress<'_>) + Send)) -> Result<T, Error>,
) -> Result<T, Error> {
    let bar = ProgressBar::new_spinner();
    let mut stage = String::new();
    let result = command(&mut |p| match p {
        Progress::Stage { label, counter } => {
            stage = label;
            let stage = stage.clone();
            let style = ProgressStyle::with_template("{spinner} {msg} {solves} [{elapsed}]")
                .unwrap_or_else(|_| ProgressStyle::default_spinner())
                .with_key(
                    "solves",
                    move |_: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                        let _ = write!(w, "{} inner solves", counter.get());
                    },
                );
            bar.set_style(style);
            bar.set_message(stage);
            bar.enable_steady_tick(Duration::from_millis(100));
        }
        Progress::Line(line) => bar.println(line),
        Progress::Certify(c) => bar.set_message(format!(
            "{stage}: {} boxes, best {:.6e}, bound {:.6e} kW/kg",
            c.boxes, c.best_power_to_weight_kw_per_kg, c.upper_bound_kw_per_kg
        )),
    });
    bar.finish_and_clear();
    result
}

/// What writes one output file's contents.
type Writes<'a> = dyn Fn(&mut dyn Write) -> std::io::Result<()> + 'a;

/// Writes the report's `files` and its JSON into `--out DIR` (when given), then prints the JSON
/// or the human text on stdout. Each is streamed to its file or to stdout; nothing is made that
/// is not written.
fn emit<R: serde::Serialize, const N: usize>(
    report: &R,
    human: String,
    as_json: bool,
    out: Option<PathBuf>,
    json_name: &str,
    files: [(&str, &Writes<'_>); N],
) -> Result<(), Error> {
    if let Some(dir) = out {
        let at = |name: &str| dir.join(name);
        std::fs::create_dir_all(&dir)
            .map_err(|e| Error::io(format_args!("--out {}", dir.display()), e))?;
        for (name, write) in files {
            write_file_with(&at(name), write)
                .map_err(|e| Error::io(format_args!("--out {}", at(name).display()), e))?;
        }
        write_file_with(&at(json_name), |w| write_json(w, report))
            .map_err(|e| Error::io(format_args!("--out {}", at(json_name).display()), e))?;
    }
    if as_json {
        let mut stdout = std::io::BufWriter::new(std::io::stdout().lock());
        write_json(&mut stdout, report)
            .and_then(|()| stdout.flush())
            .map_err(|e| Error::io("stdout", e))
    } else {
        print_stdout(&human)
    }
}

/// Writes `value` to `out` as pretty JSON with a final newline.
fn write_json<T: serde::Serialize>(mut out: &mut dyn Write, value: &T) -> std::io::Result<()> {
    serde_json::to_writer_pretty(&mut out, value).map_err(std::io::Error::from)?;
    out.write_all(b"\n")
}

/// `value` as pretty JSON with a final newline.
fn json<T: serde::Serialize>(value: &T) -> Result<String, Error> {
    serde_json::to_string_pretty(value)
        .map(|t| t + "\n")
        .map_err(|e| Error::Failed(format!("cannot write JSON: {e}")))
}

/// Writes a table made whole (a few rows) to `out`.
fn write_text(out: &mut dyn Write, text: Result<String, csv::Error>) -> std::io::Result<()> {
    out.write_all(text.map_err(csv_io)?.as_bytes())
}

/// A CSV writer's error as an I/O error.
fn csv_io(e: csv::Error) -> std::io::Error {
    let message = e.to_string();
    match e.into_kind() {
        csv::ErrorKind::Io(e) => e,
        _ => std::io::Error::other(message),
    }
}

/// Prints to stdout, reporting a closed pipe as an error the caller ends quietly on.
fn print_stdout(text: &str) -> Result<(), Error> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes()).and_then(|()| out.flush()).map_err(|e| Error::io("stdout", e))
}
