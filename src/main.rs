//! The `octcd` command line, in two stages as ripgrep parses: clap reads the raw flags
//! ([`octcd::cli`]), then each subcommand's flags become a validated request for one function of
//! [`octcd::commands`]; the report is printed, and the one error type decides the exit status
//! (docs/cli.md): 0 on success, 2 for bad input or usage, 1 for any other failure, quiet on a
//! closed pipe.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use clap::builder::{StyledStr, Styles};
use clap::{CommandFactory, FromArgMatches};
use indicatif::{ProgressBar, ProgressStyle};
use octcd::cli::{Cli, Command};
use octcd::codesign::certify::CertifySettings;
use octcd::commands::{self, CertifyRequest, OptimizeRequest, Progress, ReproduceRequest, Setup};
use octcd::error::Error;
use octcd::output::write_file;
use octcd::synth::SynthSettings;

fn main() -> ExitCode {
    let matches = match Cli::command().try_get_matches() {
        Ok(matches) => matches,
        Err(e) => return usage(e),
    };
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(cli) => cli,
        Err(e) => return usage(e),
    };
    match cli.refuse_ignored(&matches).and_then(|()| run(cli)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is_broken_pipe() => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("octcd: {}", e.one_line());
            ExitCode::from(e.exit_code())
        }
    }
}

/// Help and version go to stdout (exit 0); no command at all gets a short usage and a hint,
/// as ripgrep does; any other usage error is one line on stderr naming the flag (exit 2).
fn usage(e: clap::Error) -> ExitCode {
    if !e.use_stderr() {
        let _ = e.print();
        return ExitCode::SUCCESS;
    }
    if e.kind() == clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
        let commands: Vec<String> =
            Cli::command().get_subcommands().map(|c| c.get_name().to_string()).collect();
        eprintln!("usage: octcd <COMMAND> [OPTIONS]");
        eprintln!("commands: {}; try octcd --help", commands.join(", "));
        return ExitCode::from(2);
    }
    // Rendered without styles and read raw: the styled text's `to_string()` strips every ANSI
    // sequence, the user's own included, so that a value `ESC[31mdp` was shown as `dp`. Raw,
    // the user's escapes stay and are escaped below. Clap's message spans several blocks (the
    // error, tips indented by two spaces, usage, a pointer to --help) and quotes the bad value
    // whole, in single quotes: one line, each quote cut as an echo.
    let plain = e.with_cmd(&Cli::command().styles(Styles::plain())).render();
    let rendered = plain.ansi().to_string();
    let message = rendered.strip_prefix("error: ").unwrap_or(&rendered);
    // The usage block was styled when the error was made; it is dropped, as is the pointer.
    let kept: Vec<&str> = message
        .split("\n\n")
        .filter(|block| {
            let text = StyledStr::from(block.to_string()).to_string();
            !(text.starts_with("Usage:") || text.starts_with("For more information"))
        })
        .collect();
    let message = kept.join("\n\n");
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
            let report = commands::plan(&a.setup.setup(a.design.design, a.planner).load()?)?;
            let files = [("path.csv", report.path_csv())];
            emit(&report, report.human(), a.setup.json, a.out, "plan.json", files)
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
            let files = [("runs.csv", report.runs_csv()), ("history.csv", report.history_csv())];
            emit(&report, report.human(), a.search.setup.json, a.out, "optimize.json", files)
        }
        Command::Sensitivity(a) => {
            let report = commands::sensitivity_sweep(
                &a.setup.setup(a.design.design, a.planner.name()).load()?,
                a.span,
                a.points,
            )?;
            let files = [("sensitivity.csv", report.csv())];
            emit(&report, report.human(), a.setup.json, a.out, "sensitivity.json", files)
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

/// Writes the report's `files` and its JSON into `--out DIR` (when given), then prints the JSON
/// or the human text on stdout.
fn emit<R: serde::Serialize, const N: usize>(
    report: &R,
    human: String,
    as_json: bool,
    out: Option<PathBuf>,
    json_name: &str,
    files: [(&str, Result<String, csv::Error>); N],
) -> Result<(), Error> {
    let text = json(report)?;
    if let Some(dir) = out {
        let at = |name: &str| dir.join(name);
        std::fs::create_dir_all(&dir)
            .map_err(|e| Error::io(format_args!("--out {}", dir.display()), e))?;
        for (name, contents) in files {
            let contents = contents.map_err(|e| Error::Failed(format!("{name}: {e}")))?;
            write_file(&at(name), contents.as_bytes())
                .map_err(|e| Error::io(format_args!("--out {}", at(name).display()), e))?;
        }
        write_file(&at(json_name), text.as_bytes())
            .map_err(|e| Error::io(format_args!("--out {}", at(json_name).display()), e))?;
    }
    print_stdout(if as_json { &text } else { &human })
}

/// `value` as pretty JSON with a final newline.
fn json<T: serde::Serialize>(value: &T) -> Result<String, Error> {
    serde_json::to_string_pretty(value)
        .map(|t| t + "\n")
        .map_err(|e| Error::Failed(format!("cannot write JSON: {e}")))
}

/// Prints to stdout, reporting a closed pipe as an error the caller ends quietly on.
fn print_stdout(text: &str) -> Result<(), Error> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes()).and_then(|()| out.flush()).map_err(|e| Error::io("stdout", e))
}
