//! A folder of outputs (`--out DIR`) as one set (docs/cli.md, "Output files"): checked before
//! any work, built whole in a locked temporary folder beside the target, then swapped in with
//! one atomic step, so the target is at every moment either the old set or the new one.
//!
//! A set carries a manifest ([`MANIFEST`]: its files, the command, the version). A folder is
//! replaced only when it is empty or is a set whose manifest lists everything in it; anything
//! else is a folder octcd did not write, refused unless `--force`, and even then nothing in it
//! is deleted: it is moved aside whole. Removing an old set removes only what its manifest
//! lists.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use super::manifest::{MANIFEST, Manifest, read_manifest, remove_set};
use super::temp::{self, parent_of, step};
use super::{resolve_links, shown};
use crate::error::Error;

/// What [`OutputSet::prepare`] needs besides the target.
#[derive(Debug, Clone, Default)]
pub struct SetRequest {
    /// `--force`: replace a folder octcd did not write, moving it aside whole.
    pub force: bool,
    /// The command line, for the manifest.
    pub command: String,
    /// The files the command reads (`--currents`, `--scenario`): the target may not hold them.
    pub inputs: Vec<PathBuf>,
}

/// What is at a target.
#[derive(Debug)]
enum Found {
    /// Nothing.
    Absent,
    /// An empty folder, or a set whose manifest lists all it holds.
    Replaceable,
    /// A folder holding `entry`, which no manifest lists; `manifest` tells whether it has one.
    Foreign { entry: String, manifest: Listing },
}

/// The manifest a folder has, for [`Found::Foreign`].
#[derive(Debug, Clone, Copy, PartialEq)]
enum Listing {
    /// A readable manifest.
    Read,
    /// None.
    Absent,
    /// A file of the manifest's name that is not one (empty, cut short, not JSON).
    Damaged,
}

/// An output folder being built (see the module docs). Dropped without [`OutputSet::commit`], it
/// removes its temporary folder and leaves the target as it was.
#[derive(Debug)]
pub struct OutputSet {
    /// The folder the set ends up at (links resolved).
    target: PathBuf,
    /// `--out DIR` as the user wrote it, for messages.
    flag: String,
    /// The temporary folder the set is built in.
    fresh: PathBuf,
    /// The lock on `fresh` that marks this run alive.
    _alive: File,
    /// The folders above the target that `prepare` made, outermost first: removed again, when
    /// empty, if the set is never committed.
    made: Vec<PathBuf>,
    /// See [`SetRequest`].
    request: SetRequest,
    /// Whether the set was swapped in.
    done: bool,
}

impl OutputSet {
    /// Checks `target` before any work (its kind, that it is not the working folder, one of its
    /// parents or a folder holding the inputs, that it may be replaced), removes what dead runs
    /// left beside it, and makes the locked temporary folder the set is built in (which checks
    /// that the folder is writable).
    pub fn prepare(target: &Path, request: SetRequest) -> Result<OutputSet, Error> {
        OutputSet::prepare_for("--out", target, request)
    }

    /// [`OutputSet::prepare`] of the folder a flag other than `--out` names (`--figures`),
    /// which every message names.
    pub fn prepare_for(flag: &str, target: &Path, request: SetRequest) -> Result<OutputSet, Error> {
        let flag = shown(flag, target);
        let io = |e: io::Error| Error::io(&flag, e);
        let resolved = resolve_links(target, &flag)?;
        check_place(&resolved, &flag, &request)?;
        if let found @ Found::Foreign { .. } = inspect(&resolved).map_err(io)?
            && !request.force
        {
            return Err(foreign(&flag, &found));
        }
        let parent = parent_of(&resolved);
        let made = temp::create_parents(parent).map_err(io)?;
        let _folder = temp::lock_folder(parent).map_err(io)?;
        temp::remove_stale(&resolved).map_err(io)?;
        let fresh = temp::temp_path(&resolved);
        step("create").and_then(|()| fs::create_dir(&fresh)).map_err(io)?;
        let alive = match temp::try_lock(&fresh) {
            Ok(Some(lock)) => lock,
            other => {
                let _ = fs::remove_dir(&fresh);
                let e = other.err().unwrap_or_else(|| io::Error::other("locked by another run"));
                return Err(io(e));
            }
        };
        temp::register(&fresh);
        Ok(OutputSet { target: resolved, flag, fresh, _alive: alive, made, request, done: false })
    }

    /// The folder to write the set's files into.
    pub fn dir(&self) -> &Path {
        &self.fresh
    }

    /// Runs `work` on [`OutputSet::dir`], a failed write of a file in it named as the user's
    /// flag names it (`--figures f/resource.png`, not the temporary `.f.octcd-PID-1/...`).
    pub fn in_dir<T>(&self, work: impl FnOnce(&Path) -> Result<T, Error>) -> Result<T, Error> {
        work(&self.fresh).map_err(|e| match e {
            Error::Io { what, source } => {
                let fresh = self.fresh.display().to_string();
                let what = match what.strip_prefix(&fresh) {
                    Some(rest) => format!("{}{rest}", self.flag),
                    None => what,
                };
                Error::Io { what, source }
            }
            other => other,
        })
    }

    /// Writes the file `name` of the set through `write`, buffered, flushed and synced.
    pub fn write_with(
        &self,
        name: &str,
        write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
    ) -> Result<(), Error> {
        let path = self.fresh.join(name);
        let what = format!("{}/{name}", self.flag);
        let result = (|| {
            let mut out = BufWriter::new(File::create(&path)?);
            write(&mut out)?;
            out.into_inner().map_err(|e| e.into_error())?.sync_all()
        })();
        result.map_err(|e| Error::io(what, e))
    }

    /// Writes the manifest, then puts the set at the target in one atomic step and removes the
    /// old set. Returns a note for the user when something of theirs was moved aside.
    pub fn commit(mut self) -> Result<Option<String>, Error> {
        let flag = self.flag.clone();
        let io = |e: io::Error| Error::io(&flag, e);
        self.write_manifest().map_err(io)?;
        let _folder = temp::lock_folder(parent_of(&self.target)).map_err(io)?;
        // A signal now waits until the target holds one whole set (docs/cli.md).
        let mut registry = temp::registry();
        let note = match inspect(&self.target).map_err(io)? {
            Found::Absent => {
                step("rename").and_then(|()| rename_new(&self.fresh, &self.target)).map_err(io)?;
                None
            }
            Found::Replaceable => {
                step("exchange").and_then(|()| exchange(&self.fresh, &self.target)).map_err(io)?;
                // `fresh` now holds the old set; a failure to remove it leaves it for the next
                // run to remove, by its manifest.
                match step("remove-old").and_then(|()| remove_old(&self.fresh)) {
                    Ok(true) | Err(_) => None,
                    Ok(false) => Some(self.keep_aside(&self.fresh.clone()).map_err(io)?),
                }
            }
            found @ Found::Foreign { .. } if !self.request.force => {
                return Err(foreign(&flag, &found));
            }
            Found::Foreign { .. } => {
                let note = self.keep_aside(&self.target.clone()).map_err(io)?;
                step("rename").and_then(|()| rename_new(&self.fresh, &self.target)).map_err(io)?;
                Some(note)
            }
        };
        temp::unregister(&mut registry, &self.fresh);
        self.done = true;
        Ok(note)
    }

    /// Lists the set's files in its manifest.
    fn write_manifest(&self) -> io::Result<()> {
        step("manifest")?;
        let mut files = Vec::new();
        for entry in fs::read_dir(&self.fresh)? {
            files.push(entry?.file_name().to_string_lossy().into_owned());
        }
        files.sort();
        let manifest = Manifest {
            octcd_version: env!("CARGO_PKG_VERSION").to_string(),
            command: self.request.command.clone(),
            files,
        };
        let text = serde_json::to_string_pretty(&manifest).map_err(io::Error::other)? + "\n";
        fs::write(self.fresh.join(MANIFEST), text)
    }

    /// Moves the folder at `from` (whose contents octcd did not all write) to a visible
    /// `NAME.old`, `NAME.old-2`, ... beside the target; returns the note that says where.
    fn keep_aside(&self, from: &Path) -> io::Result<String> {
        let name = self.target.file_name().map(|n| n.to_string_lossy().into_owned());
        let name = name.unwrap_or_default();
        for n in 1..1000 {
            let suffix = if n == 1 { ".old".to_string() } else { format!(".old-{n}") };
            let aside = self.target.with_file_name(format!("{name}{suffix}"));
            if fs::symlink_metadata(&aside).is_err() {
                rename_new(from, &aside)?;
                return Ok(format!(
                    "{}: it held files octcd did not write; they are kept, whole, in {}",
                    self.flag,
                    crate::input::path(&aside.display().to_string())
                ));
            }
        }
        Err(io::Error::other("no free NAME.old-N name beside it"))
    }
}

impl Drop for OutputSet {
    fn drop(&mut self) {
        if !self.done {
            let mut registry = temp::registry();
            let _ = fs::remove_dir_all(&self.fresh);
            temp::unregister(&mut registry, &self.fresh);
            for dir in self.made.iter().rev() {
                let _ = fs::remove_dir(dir);
            }
        }
    }
}

/// Refuses a target that is not a folder, is the working folder or one of its parents, or
/// holds one of the inputs.
fn check_place(target: &Path, flag: &str, request: &SetRequest) -> Result<(), Error> {
    if target.as_os_str().is_empty() {
        return Err(Error::at(flag, "is empty; name a folder for the set"));
    }
    let meta = match fs::symlink_metadata(target) {
        Ok(meta) => meta,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(Error::io(flag, e)),
    };
    if !meta.is_dir() {
        return Err(Error::at(flag, "exists and is not a folder; name a folder for the set"));
    }
    let canonical = fs::canonicalize(target).map_err(|e| Error::io(flag, e))?;
    if let Ok(cwd) = std::env::current_dir().and_then(fs::canonicalize)
        && cwd.starts_with(&canonical)
    {
        return Err(Error::at(
            flag,
            "is the working folder or one of its parents; name a folder of its own, e.g. --out results",
        ));
    }
    for input in &request.inputs {
        if let Ok(input_path) = fs::canonicalize(input)
            && input_path.starts_with(&canonical)
        {
            return Err(Error::at(
                flag,
                format_args!(
                    "holds the input {}; name another folder",
                    crate::input::path(&input.display().to_string())
                ),
            ));
        }
    }
    Ok(())
}

/// The error for a folder octcd did not write (`found` is [`Found::Foreign`]).
fn foreign(flag: &str, found: &Found) -> Error {
    let what = match found {
        Found::Foreign { entry, manifest: Listing::Read } => {
            format!("holds {}, which its manifest does not list", crate::input::echo(entry))
        }
        Found::Foreign { entry, manifest: Listing::Absent } => format!(
            "holds {} and no {MANIFEST}: octcd did not write it (or wrote it before sets carried a manifest)",
            crate::input::echo(entry)
        ),
        Found::Foreign { manifest: Listing::Damaged, .. } => format!(
            "has a damaged manifest ({MANIFEST} is empty or not a manifest), so octcd cannot \
             tell which of its files it wrote; if they are all octcd's outputs, remove the folder \
             and run again"
        ),
        _ => "cannot be replaced".to_string(),
    };
    Error::at(
        flag,
        format_args!(
            "{what}; name another folder, or pass --force to move the folder aside whole and write the set in its place"
        ),
    )
}

/// What is at `target` (see [`Found`]).
fn inspect(target: &Path) -> io::Result<Found> {
    let entries = match fs::read_dir(target) {
        Ok(entries) => entries,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Found::Absent),
        Err(e) => return Err(e),
    };
    let manifest = read_manifest(target);
    let listing = match &manifest {
        Some(_) => Listing::Read,
        None if fs::symlink_metadata(target.join(MANIFEST)).is_ok() => Listing::Damaged,
        None => Listing::Absent,
    };
    for entry in entries {
        let name = entry?.file_name().to_string_lossy().into_owned();
        let listed = manifest.as_ref().is_some_and(|m| name == MANIFEST || m.files.contains(&name));
        if !listed {
            return Ok(Found::Foreign { entry: name, manifest: listing });
        }
    }
    Ok(Found::Replaceable)
}

/// Removes the old set a swap left at `dir`: by its manifest, or, when it was an empty folder,
/// the folder alone. Returns whether the folder is gone.
fn remove_old(dir: &Path) -> io::Result<bool> {
    match read_manifest(dir) {
        Some(_) => remove_set(dir),
        None => Ok(fs::remove_dir(dir).is_ok()),
    }
}

/// Renames `from` to `to`, which must not exist (Linux: `renameat2(RENAME_NOREPLACE)`).
fn rename_new(from: &Path, to: &Path) -> io::Result<()> {
    #[cfg(any(target_os = "linux", target_os = "android"))]
    {
        use rustix::fs::{CWD, RenameFlags, renameat_with};
        renameat_with(CWD, from, CWD, to, RenameFlags::NOREPLACE).map_err(io::Error::from)
    }
    #[cfg(not(any(target_os = "linux", target_os = "android")))]
    {
        fs::rename(from, to)
    }
}

/// Swaps the folders `a` and `b` in one atomic step: Linux `renameat2(RENAME_EXCHANGE)`.
/// Elsewhere two renames (`b` aside, `a` in place), documented in docs/cli.md: a kill between
/// them leaves the old set in the hidden temporary and no target, which the next run removes.
fn exchange(a: &Path, b: &Path) -> io::Result<()> {
    #[cfg(any(target_os = "linux", target_os = "android"))]
    {
        use rustix::fs::{CWD, RenameFlags, renameat_with};
        renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE).map_err(io::Error::from)
    }
    #[cfg(not(any(target_os = "linux", target_os = "android")))]
    {
        let aside = temp::temp_path(b);
        fs::rename(b, &aside)?;
        fs::rename(a, b)?;
        fs::rename(&aside, a)
    }
}
