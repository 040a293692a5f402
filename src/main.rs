//! The `octcd` command line, in two stages as ripgrep parses: clap reads the raw flags
//! ([`octcd::cli`]) and each subcommand's flags become its request ([`octcd::request`]),
//! validated once; then the command runs on its session ([`octcd::session`],
//! [`octcd::commands`]) and [`Targets::show`] turns its report into stdout, `--out` and
//! `--figures`. The one error type decides the exit status (docs/cli.md): 0 on success, 2 for
//! bad input or usage, 1 for any other failure, quiet on a closed pipe, 130 or 143 on SIGINT
//! or SIGTERM. A failed write to stderr never decides it ([`octcd::diag`]); every `--out` is
//! checked before any work and written as one set ([`octcd::output`]).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches};
use octcd::cli::{Cli, Command, FiguresArg, ForceArg, SweepCommand};
use octcd::commands;
use octcd::diag;
use octcd::error::Error;
use octcd::output::{OutputFile, OutputSet, SetRequest};
use octcd::param::Param;
use octcd::plots;
use octcd::progress::{Progress, Reporter};
use octcd::report::Report;
use octcd::request::{ModelRequest, ReadRequest};
use octcd::session::Session;

fn main() -> ExitCode {
    // Without the handler a signal still ends the run; only its temporaries stay, for the next
    // run to remove (docs/cli.md, "Output files").
    let _ = octcd::output::install_signal_cleanup();
    // Unstyled: clap styles the tips inside its errors when it makes them, and a one-line
    // message must not carry their escapes (docs/cli.md, "Exit status and errors").
    let matches = match Cli::command().styles(clap::builder::Styles::plain()).try_get_matches() {
        Ok(matches) => matches,
        Err(e) => return usage(e),
    };
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(cli) => cli,
        Err(e) => return usage(e),
    };
    match run(cli) {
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
        // Help or version on stdout: a closed pipe (`--help | head`) is a success, a stdout
        // that cannot be written (`>/dev/full`) a failure.
        return match e.print() {
            Err(write) if write.kind() != std::io::ErrorKind::BrokenPipe => {
                diag!("octcd: writing to stdout: {write}");
                ExitCode::from(1)
            }
            _ => ExitCode::SUCCESS,
        };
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
    match cli.command {
        Command::Plan(a) => {
            let request = a.request();
            request.validate()?;
            let to = Destinations { out: &a.out, figures: &a.figures, force: &a.force };
            let (targets, session) = to.prepare_then_open(&request.read, &request.model, quiet)?;
            let report = enveloped(&session, quiet, commands::plan::run(&session, &request))?;
            targets.show(&report, a.setup.json, |dir| plots::plan(dir, &session, &report))
        }
        Command::Optimize(a) => {
            let request = a.request();
            request.validate()?;
            let to = Destinations { out: &a.out, figures: &a.figures, force: &a.force };
            let (targets, session) = to.prepare_then_open(&request.read, &request.model, quiet)?;
            let report = with_progress(quiet, |p| commands::optimize::run(&session, &request, p));
            let report = enveloped(&session, quiet, report)?;
            let planner = session.exact_planner()?;
            let json = a.search.setup.json;
            targets.show(&report, json, |dir| plots::optimize(dir, &session, planner, &report))
        }
        Command::Sensitivity(a) => {
            let request = a.request();
            request.validate()?;
            let to = Destinations { out: &a.out, figures: &a.figures, force: &a.force };
            let (targets, session) = to.prepare_then_open(&request.read, &request.model, quiet)?;
            let report =
                enveloped(&session, quiet, commands::sensitivity::run(&session, &request))?;
            targets.show(&report, a.setup.json, |dir| plots::sensitivity(dir, &report))
        }
        Command::Certify(a) => {
            let request = a.request();
            request.validate()?;
            let to = Destinations { out: &a.out, figures: &a.figures, force: &a.force };
            let (targets, session) = to.prepare_then_open(&request.read, &request.model, quiet)?;
            let report = with_progress(quiet, |p| commands::certify::run(&session, &request, p));
            let report = enveloped(&session, quiet, report)?;
            let json = a.search.setup.json;
            targets.show(&report, json, |dir| plots::certify(dir, &report.certificate))
        }
        Command::Sweep(a) => {
            let report = match &a.merge {
                Some(SweepCommand::Merge(m)) => {
                    let set = SetRequest {
                        force: m.force.force,
                        command: command_line(),
                        inputs: m.dirs.clone(),
                    };
                    commands::sweep::merge(&m.dirs, &m.out, set)?
                }
                None => {
                    let request = a.request();
                    commands::sweep::check(&request)?;
                    let set = SetRequest {
                        force: a.force.force,
                        command: command_line(),
                        inputs: inputs(&request.read, &request.model),
                    };
                    with_progress(quiet, |p| commands::sweep::run(&request, &a.out, set, p))?
                }
            };
            match a.search.setup.json {
                true => print_stdout(&json(&report.info)?)?,
                false => print_stdout(&(report.human() + "\n"))?,
            }
            note(report.note)
        }
        Command::Reproduce(a) => {
            let request = a.request();
            request.validate()?;
            let set = SetRequest {
                force: a.force.force,
                command: command_line(),
                inputs: inputs(&request.read, &request.model),
            };
            let out = OutputSet::prepare(&a.out, set)?;
            let session = open(&request.read, &request.model, quiet)?;
            let (results, note_text) =
                with_progress(quiet, |p| commands::reproduce::run(&session, &request, out, p))?;
            match a.setup.json {
                true => print_stdout(&json(&results)?)?,
                false => print_stdout(&results.summary_markdown(session.constants()))?,
            }
            note(note_text)?;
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
            let (design, mass) = commands::mass::run(&a.request())?;
            match a.json {
                true => print_stdout(&json(&mass)?),
                false => print_stdout(&octcd::report::mass_human(&design, &mass)),
            }
        }
        Command::Currents(a) => {
            let request = a.request();
            request.validate()?;
            let out = match &a.out {
                Some(path) => {
                    refuse_overwriting_input(path, request.read.currents.as_deref())?;
                    Some(OutputFile::prepare(path)?)
                }
                None => None,
            };
            let (summary, field) = commands::currents::run(&request)?;
            for note in &summary.provenance.notes {
                diag!("octcd: {}: {note}", octcd::input::path(&summary.currents));
            }
            if let (Some(mut file), Some(path)) = (out, &a.out) {
                let Some(field) = field else {
                    return Err(Error::input(
                        octcd::param::Param::Out,
                        format_args!(
                            "{}: the record makes no planning field to write ({})",
                            octcd::input::path(&summary.currents),
                            summary.no_field.as_deref().unwrap_or("no usable bin")
                        ),
                    ));
                };
                // Bad data, not a failed write: refused before the first byte.
                field.check_writable_times().map_err(|e| {
                    let name = octcd::input::path(&summary.currents);
                    Error::input(octcd::param::Param::Out, format_args!("{name}: {e}"))
                })?;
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
        Command::Site(a) => {
            let request = a.request();
            request.validate()?;
            if a.out.as_os_str() == "-" {
                return Err(Error::value(Param::Out, "-", "name a file: stdout has the report"));
            }
            refuse_overwriting_input(&a.out, request.read.currents.as_deref())?;
            let mut out = OutputFile::prepare(&a.out)?;
            let report = commands::site::run(&request)?;
            out.write_with(|w| w.write_all(report.scenario_toml.as_bytes()))?;
            out.commit()?;
            match a.json {
                true => print_stdout(&json(&report)?),
                false => print_stdout(&report.human()),
            }
        }
        Command::Synth(a) => {
            let request = a.request();
            // Refused before the output is prepared, as every flag that cannot be used.
            commands::synth::check(&request, &a.out)?;
            let out = OutputFile::prepare(&a.out)?;
            commands::synth::run(&request, &a.out, out, &command_line())
        }
    }
}

/// Opens the session of a planning command, after saying on stderr (unless `--quiet`) what
/// resampling did to the data.
fn open(read: &ReadRequest, model: &ModelRequest, quiet: bool) -> Result<Session, Error> {
    let session = Session::open(read, model)?;
    if !quiet {
        // What the reader assumed on a flag's word (--calendar, --allow-moving, ...).
        for note in &session.provenance.notes {
            diag!("octcd: {}: {note}", session.named);
        }
        // The grid point a --site was read at, and how far it is (docs/cli.md, "The site's
        // grid point").
        if let (Some(pick), Some(_)) = (&session.provenance.site, read.site) {
            diag!("octcd: {}: {}", session.named, pick.line());
        }
    }
    if let (Some(note), false) = (session.data_note(), quiet) {
        diag!("octcd: {note}");
    }
    Ok(session)
}

/// `result` of a command run on `session`, after saying on stderr (unless `quiet`) when most
/// steps are out of the envelope: with an answer, or with "no net power", which the envelope
/// may explain; not before a refusal, which is one line.
fn enveloped<T>(session: &Session, quiet: bool, result: Result<T, Error>) -> Result<T, Error> {
    if !quiet
        && matches!(result, Ok(_) | Err(Error::NoNetPower(_)))
        && let Some(note) = session.envelope_note()
    {
        diag!("octcd: {note}");
    }
    result
}

/// The files a request reads, which no output set may hold.
fn inputs(read: &ReadRequest, model: &ModelRequest) -> Vec<PathBuf> {
    read.currents.iter().chain(&model.scenario).cloned().collect()
}

/// The flags that say where a command's report goes besides stdout: `--out`, `--figures` and
/// `--force`.
struct Destinations<'a> {
    out: &'a Option<PathBuf>,
    figures: &'a FiguresArg,
    force: &'a ForceArg,
}

impl Destinations<'_> {
    /// The start of every command that shows a report (plan, optimize, sensitivity, certify):
    /// its [`Targets`] prepared before any work, then the session that reads `read` and
    /// `model`'s files opened ([`open`]).
    fn prepare_then_open(
        &self,
        read: &ReadRequest,
        model: &ModelRequest,
        quiet: bool,
    ) -> Result<(Targets, Session), Error> {
        let targets =
            Targets::prepare(self.out, &self.figures.figures, self.force.force, read, model)?;
        Ok((targets, open(read, model, quiet)?))
    }
}

/// Where a command's report goes besides stdout: its `--out` set and its `--figures`,
/// prepared (checked, and their temporaries made) before any work.
struct Targets {
    out: Option<OutputSet>,
    figures: Figures,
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

impl Targets {
    /// Prepares `--out` and `--figures` (the `--out` set when it names the same folder) for a
    /// command that reads `read` and `model`'s files.
    fn prepare(
        out: &Option<PathBuf>,
        figures: &Option<PathBuf>,
        force: bool,
        read: &ReadRequest,
        model: &ModelRequest,
    ) -> Result<Targets, Error> {
        let set = |flag: &str, dir: &Path| {
            let request =
                SetRequest { force, command: command_line(), inputs: inputs(read, model) };
            OutputSet::prepare_for(flag, dir, request)
        };
        if let (Some(f), Some(o)) = (figures, out) {
            refuse_nested(f, o)?;
        }
        let out_set = out.as_deref().map(|o| set("--out", o)).transpose()?;
        let figures = match (figures, out) {
            (Some(f), Some(o)) if same_folder(f, o) => Figures::InOut,
            (Some(f), _) => Figures::Own(set("--figures", f)?),
            (None, _) => Figures::None,
        };
        Ok(Targets { out: out_set, figures })
    }

    /// Draws the figures with `draw`, writes the report's files and JSON into the `--out` set
    /// and swaps it in, then prints the JSON or the human summary on stdout. Each file is
    /// streamed to its place; nothing is made that is not written.
    fn show<R: Report>(
        self,
        report: &R,
        as_json: bool,
        draw: impl FnOnce(&Path) -> Result<(), Error>,
    ) -> Result<(), Error> {
        match (self.figures, &self.out) {
            (Figures::None, _) => {}
            (Figures::Own(set), _) => {
                set.in_dir(draw)?;
                note(set.commit()?)?;
            }
            (Figures::InOut, Some(out)) => out.in_dir(draw)?,
            (Figures::InOut, None) => {
                return Err(Error::Failed("--figures names --out, which is not given".into()));
            }
        }
        if let Some(set) = self.out {
            for (name, write) in report.files() {
                set.write_with(name, |w| write(w))?;
            }
            set.write_with(R::JSON_NAME, |w| write_json(w, report))?;
            note(set.commit()?)?;
        }
        if as_json {
            let mut stdout = std::io::BufWriter::new(std::io::stdout().lock());
            write_json(&mut stdout, report)
                .and_then(|()| stdout.flush())
                .map_err(|e| Error::io("stdout", e))
        } else {
            print_stdout(&report.human())
        }
    }
}

/// Says a set's note on stderr, if it has one (something of the user's moved aside).
fn note(note: Option<String>) -> Result<(), Error> {
    if let Some(note) = note {
        diag!("octcd: {note}");
    }
    Ok(())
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

/// Refuses `--figures` inside `--out` or `--out` inside `--figures`, before any work: the
/// inner folder would be a stranger in the outer set, refused when it is swapped in (and by
/// every rerun). The same folder is fine (the figures join the set).
fn refuse_nested(figures: &Path, out: &Path) -> Result<(), Error> {
    let (f, o) = (resolved(figures), resolved(out));
    let shown = |p: &Path| octcd::input::path(&p.display().to_string());
    let message = match (f.starts_with(&o) && f != o, o.starts_with(&f) && f != o) {
        (true, _) => format!(
            "is inside --out {}: give --figures the --out folder itself (the figures join the \
             set) or a folder outside it",
            shown(out)
        ),
        (_, true) => format!(
            "holds --out {}: give --figures the --out folder itself or a folder beside it",
            shown(out)
        ),
        _ => return Ok(()),
    };
    Err(Error::value(Param::Figures, shown(figures), message))
}

/// `path` made absolute, its longest existing part with the links resolved (what does not
/// exist yet is appended as given).
fn resolved(path: &Path) -> PathBuf {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut rest = Vec::new();
    let mut head = absolute.as_path();
    loop {
        if let Ok(real) = std::fs::canonicalize(head) {
            return rest.iter().rev().fold(real, |p, part| p.join(part));
        }
        match (head.parent(), head.file_name()) {
            (Some(parent), Some(name)) => {
                rest.push(name.to_os_string());
                head = parent;
            }
            _ => return absolute,
        }
    }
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
        return Err(Error::value(
            Param::Out,
            octcd::input::path(&out.display().to_string()),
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

/// Prints to stdout, reporting a closed pipe as an error the caller ends quietly on.
fn print_stdout(text: &str) -> Result<(), Error> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes()).and_then(|()| out.flush()).map_err(|e| Error::io("stdout", e))
}
