//! The `octcd` command line, in two stages as ripgrep parses: clap reads the raw flags
//! ([`octcd::cli`]), then each subcommand's flags become a validated request for one function of
//! [`octcd::commands`]; the report is printed, and the one error type decides the exit status
//! (docs/cli.md): 0 on success, 2 for bad input or usage, 1 for any other failure, quiet on a
//! closed pipe, 130 or 143 on SIGINT or SIGTERM. A failed write to stderr never decides it
//! ([`octcd::diag`]); every `--out` is checked before any work and written as one set
//! ([`octcd::output`]).

use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches};
use octcd::cli::{Cli, Command, SetupArgs};
use octcd::commands::{self, Progress, Setup};
use octcd::diag;
use octcd::error::Error;
use octcd::output::{OutputFile, OutputSet, SetRequest};
use octcd::plots;
use octcd::progress::Reporter;
use octcd::synth::SynthSettings;

fn main() -> ExitCode {
    // Without the handler a signal still ends the run; only its temporaries stay, for the next
    // run to remove (docs/cli.md, "Output files").
    let _ = octcd::output::install_signal_cleanup();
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
            diag!("octcd: {}", e.one_line());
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
        diag!(
            "usage: octcd <COMMAND> [OPTIONS], a command of {}; try octcd --help",
            commands.join(", ")
        );
        return ExitCode::from(2);
    }
    let line = octcd::cli::usage_line(e);
    diag!("octcd: {line}");
    ExitCode::from(2)
}

fn run(cli: Cli) -> Result<(), Error> {
    let quiet = cli.quiet;
    let set = |out: &Path, force: bool, setup: &SetupArgs| {
        let inputs = setup.data.currents.iter().chain(&setup.scenario).cloned().collect();
        OutputSet::prepare(out, SetRequest { force, command: command_line(), inputs })
    };
    let optional_set = |out: &Option<std::path::PathBuf>, force: bool, setup: &SetupArgs| {
        out.as_deref().map(|out| set(out, force, setup)).transpose()
    };
    // `--figures DIR`: its own set, or the `--out` set when it names the same folder.
    let figure_set = |figures: &Option<std::path::PathBuf>,
                      out: &Option<std::path::PathBuf>,
                      force: bool,
                      setup: &SetupArgs| match (figures, out) {
        (Some(f), Some(o)) if same_folder(f, o) => Ok(Figures::InOut),
        (Some(f), _) => set(f, force, setup).map(Figures::Own),
        (None, _) => Ok(Figures::None),
    };
    match cli.command {
        Command::Plan(a) => {
            let out = optional_set(&a.out, a.force.force, &a.setup)?;
            let figures = figure_set(&a.figures.figures, &a.out, a.force.force, &a.setup)?;
            let inputs = noted(a.setup.setup(a.design.design, a.planner_name()).load()?, quiet);
            let report = commands::plan(&inputs)?;
            figures.draw(out.as_ref(), |dir| plots::plan(dir, &inputs, &report))?;
            let path_csv = |out: &mut dyn Write| report.write_path_csv(out).map_err(csv_io);
            emit(&report, report.human(), a.setup.json, out, "plan.json", [("path.csv", &path_csv)])
        }
        Command::Optimize(a) => {
            let out = optional_set(&a.out, a.force.force, &a.search.setup)?;
            let figures = figure_set(&a.figures.figures, &a.out, a.force.force, &a.search.setup)?;
            let (inputs, request) = (noted(a.search.load()?, quiet), a.request());
            let report = with_progress(quiet, |p| commands::optimize(&inputs, &request, p))?;
            let planner = inputs.exact_planner()?;
            figures.draw(out.as_ref(), |dir| plots::optimize(dir, &inputs, planner, &report))?;
            let runs = |out: &mut dyn Write| write_text(out, report.runs_csv());
            let history = |out: &mut dyn Write| write_text(out, report.history_csv());
            let files: [(&str, &Writes); 2] = [("runs.csv", &runs), ("history.csv", &history)];
            emit(&report, report.human(), a.search.setup.json, out, "optimize.json", files)
        }
        Command::Sensitivity(a) => {
            let out = optional_set(&a.out, a.force.force, &a.setup)?;
            let figures = figure_set(&a.figures.figures, &a.out, a.force.force, &a.setup)?;
            let report = commands::sensitivity_sweep(
                &noted(a.setup.setup(a.design.design, a.planner.name()).load()?, quiet),
                a.span,
                a.points,
            )?;
            figures.draw(out.as_ref(), |dir| plots::sensitivity(dir, &report))?;
            let csv = |out: &mut dyn Write| write_text(out, report.csv());
            emit(
                &report,
                report.human(),
                a.setup.json,
                out,
                "sensitivity.json",
                [("sensitivity.csv", &csv)],
            )
        }
        Command::Certify(a) => {
            let out = optional_set(&a.out, a.force.force, &a.search.setup)?;
            let figures = figure_set(&a.figures.figures, &a.out, a.force.force, &a.search.setup)?;
            let (inputs, request) = (noted(a.search.load()?, quiet), a.request());
            let report = with_progress(quiet, |p| commands::certify(&inputs, &request, p))?;
            figures.draw(out.as_ref(), |dir| plots::certify(dir, &report.certificate))?;
            emit(&report, report.human(), a.search.setup.json, out, "certify.json", [])
        }
        Command::Sweep(a) => match &a.merge {
            Some(octcd::cli::SweepCommand::Merge(m)) => {
                let request = SetRequest {
                    force: m.force.force,
                    command: command_line(),
                    inputs: m.dirs.clone(),
                };
                let report = commands::sweep_merge(&m.dirs, &m.out, request)?;
                sweep_done(&report, a.search.setup.json)
            }
            None => {
                let request = a.request()?;
                let set_request = SetRequest {
                    force: a.force.force,
                    command: command_line(),
                    inputs: [request.currents.clone()]
                        .into_iter()
                        .chain(a.search.setup.scenario.clone())
                        .collect(),
                };
                let report =
                    with_progress(quiet, |p| commands::sweep(&request, &a.out, set_request, p))?;
                sweep_done(&report, a.search.setup.json)
            }
        },
        Command::Reproduce(a) => {
            let out = set(&a.out, a.force.force, &a.setup)?;
            let inputs = noted(a.setup.setup(None, a.planner.name()).load()?, quiet);
            let request = a.request();
            let (results, note) =
                with_progress(quiet, |p| commands::reproduce(&inputs, &request, out, p))?;
            match a.setup.json {
                true => print_stdout(&json(&results)?)?,
                false => print_stdout(&results.summary_markdown(&inputs.scenario.constants))?,
            }
            if let Some(note) = note {
                diag!("octcd: {note}");
            }
            if !quiet {
                diag!(
                    "octcd reproduce: wrote tables and figures to {} in {:.1} s",
                    octcd::input::path(&a.out.display().to_string()),
                    results.wall_s
                );
            }
            Ok(())
        }
        Command::Mass(a) => {
            let setup = Setup { scenario: a.scenario, design: a.design.design, ..Setup::default() };
            let (design, mass) = commands::mass(&setup)?;
            let text =
                if a.json { json(&mass)? } else { octcd::report::mass_human(&design, &mass) };
            print_stdout(&text)
        }
        Command::Currents(a) => {
            let out = match &a.out {
                Some(path) => {
                    refuse_overwriting_input(path, a.data.currents.as_deref())?;
                    Some(OutputFile::prepare(path)?)
                }
                None => None,
            };
            let (summary, field) = commands::currents(&a.setup())?;
            if let (Some(mut file), Some(path)) = (out, &a.out) {
                let netcdf = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("nc"));
                if netcdf {
                    let about = octcd::currents::NetcdfAbout {
                        source: summary.currents.clone(),
                        site: summary.provenance.site.map(|s| (s.grid.lat_deg, s.grid.lon_deg)),
                        history: command_line(),
                    };
                    file.write_with(|w| field.write_netcdf(w, &about))?;
                } else {
                    file.write_with(|mut w| field.write_csv(&mut w))?;
                }
                file.commit()?;
            }
            match a.json {
                true => print_stdout(&json(&summary)?),
                false => print_stdout(&summary.human()),
            }
        }
        Command::Synth(a) => {
            let format = commands::SynthFormat::for_path(&a.out);
            // Refused before the output is prepared, as every flag that cannot be used.
            let region = match (a.region, a.grid) {
                (false, None) => None,
                (false, Some(_)) => return Err(Error::input("--grid", "only --region uses it")),
                (true, grid) => Some(grid.unwrap_or(octcd::synth::DEFAULT_GRID)),
            };
            if region.is_some() && format != commands::SynthFormat::Netcdf {
                return Err(Error::input(
                    "--out",
                    format_args!(
                        "--region writes NetCDF only, and `{}` does not end in .nc",
                        octcd::input::echo(&a.out.to_string_lossy())
                    ),
                ));
            }
            let out = OutputFile::prepare(&a.out)?;
            let settings = SynthSettings {
                days: a.days,
                step_minutes: a.step_minutes,
                seed: a.seed,
                profile: a.profile.site(),
                ..Default::default()
            };
            match region {
                None => {
                    commands::synth(&settings, format, &command_line(), out)?;
                }
                Some(grid) => commands::synth_region(&settings, grid, &command_line(), out)?,
            }
            Ok(())
        }
    }
}

/// Where a command's figures go (`--figures DIR`).
enum Figures {
    /// Not asked for.
    None,
    /// Their own set, committed once they are all drawn.
    Own(OutputSet),
    /// The `--out` set: committed with the rest of it.
    InOut,
}

impl Figures {
    /// Draws the figures with `draw` into their folder: their own set, committed here, or the
    /// `--out` set `out`, which the caller commits.
    fn draw(
        self,
        out: Option<&OutputSet>,
        draw: impl FnOnce(&Path) -> Result<(), Error>,
    ) -> Result<(), Error> {
        match (self, out) {
            (Figures::None, _) => Ok(()),
            (Figures::Own(set), _) => {
                draw(set.dir())?;
                if let Some(note) = set.commit()? {
                    diag!("octcd: {note}");
                }
                Ok(())
            }
            (Figures::InOut, Some(out)) => draw(out.dir()),
            (Figures::InOut, None) => {
                Err(Error::Failed("--figures names --out, which is not given".into()))
            }
        }
    }
}

/// Whether two folder names are one folder: the same absolute path, or, when both exist, the
/// same folder after links.
fn same_folder(a: &Path, b: &Path) -> bool {
    match (std::path::absolute(a), std::path::absolute(b)) {
        (Ok(x), Ok(y)) if x.components().eq(y.components()) => return true,
        _ => {}
    }
    matches!((std::fs::canonicalize(a), std::fs::canonicalize(b)), (Ok(x), Ok(y)) if x == y)
}

/// The inputs, after saying on stderr (unless `--quiet`) what resampling did to the data.
fn noted(inputs: commands::Inputs, quiet: bool) -> commands::Inputs {
    if let (Some(note), false) = (inputs.data_note(), quiet) {
        diag!("octcd: {note}");
    }
    inputs
}

/// Refuses an `--out` that is the `--currents` file itself: the data would be replaced by
/// what was read from them.
fn refuse_overwriting_input(out: &Path, input: Option<&Path>) -> Result<(), Error> {
    let Some(input) = input else { return Ok(()) };
    let same = match (std::fs::canonicalize(out), std::fs::canonicalize(input)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if same {
        return Err(Error::input(
            format_args!("--out {}", octcd::input::path(&out.display().to_string())),
            "is the --currents file itself; name another file",
        ));
    }
    Ok(())
}

/// The command line as a set's manifest records it: `octcd` and the arguments, escaped.
fn command_line() -> String {
    let args = std::env::args_os().skip(1).map(|a| octcd::input::escape(&a.to_string_lossy()));
    std::iter::once("octcd".to_string()).chain(args).collect::<Vec<_>>().join(" ")
}

/// Runs a long command with its progress on stderr ([`Reporter`]: a spinner on a terminal, a
/// plain line every 10 s elsewhere, nothing with `--quiet`).
fn with_progress<T>(
    quiet: bool,
    command: impl FnOnce(&mut (dyn FnMut(Progress<'_>) + Send)) -> Result<T, Error>,
) -> Result<T, Error> {
    let mut reporter = Reporter::new(quiet);
    command(&mut |p| reporter.report(p))
}

/// Prints a sweep's description as JSON, or its human summary, and any note.
fn sweep_done(report: &commands::SweepReport, as_json: bool) -> Result<(), Error> {
    match as_json {
        true => print_stdout(&json(&report.info)?)?,
        false => print_stdout(&(report.human() + "\n"))?,
    }
    if let Some(note) = &report.note {
        diag!("octcd: {note}");
    }
    Ok(())
}

/// What writes one output file's contents.
type Writes<'a> = dyn Fn(&mut dyn Write) -> std::io::Result<()> + 'a;

/// Writes the report's `files` and its JSON into the `--out` set (when given) and swaps it in,
/// then prints the JSON or the human text on stdout. Each is streamed to its file or to stdout;
/// nothing is made that is not written.
fn emit<R: serde::Serialize, const N: usize>(
    report: &R,
    human: String,
    as_json: bool,
    out: Option<OutputSet>,
    json_name: &str,
    files: [(&str, &Writes<'_>); N],
) -> Result<(), Error> {
    if let Some(set) = out {
        for (name, write) in files {
            set.write_with(name, write)?;
        }
        set.write_with(json_name, |w| write_json(w, report))?;
        if let Some(note) = set.commit()? {
            diag!("octcd: {note}");
        }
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
