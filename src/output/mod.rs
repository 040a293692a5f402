//! Writing outputs so that nothing of a user's is lost and nothing is half-written
//! (docs/cli.md, "Output files"):
//! - a single file (`synth --out FILE`) is written to a locked temporary beside it and renamed
//!   into place ([`OutputFile`]); a symbolic link is followed and its target written that way;
//!   a device or FIFO (say `/dev/null`) is written directly, never replaced; `-` is stdout;
//! - a folder (`--out DIR`) is one set, built whole beside its target and swapped in with one
//!   atomic step, never replacing a folder octcd did not write ([`OutputSet`]);
//! - temporaries are removed on a handled error, on SIGINT and SIGTERM
//!   ([`install_signal_cleanup`]), and, after a kill, by the next run that finds their lock free
//!   (`temp.rs`).
//!
//! Every output is checked before any work: `prepare` refuses a target of the wrong kind, or
//! one that cannot be written, before the command starts computing.

mod manifest;
mod set;
mod temp;

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

pub use manifest::{MANIFEST, Manifest};
pub use set::{OutputSet, SetRequest};
pub use temp::install_signal_cleanup;
pub(crate) use temp::lock_naming_holder;

use crate::error::Error;

/// `--out PATH` as messages show it.
fn shown(flag: &str, path: &Path) -> String {
    format!("{flag} {}", crate::input::path(&path.display().to_string()))
}

/// A single output file being written (see the module docs). Dropped without
/// [`OutputFile::commit`], it removes its temporary and leaves the target as it was.
#[derive(Debug)]
pub struct OutputFile {
    /// `--out FILE` as the user wrote it, for messages.
    flag: String,
    /// Where the file goes (links resolved), and its temporary, if it is a regular file.
    rename: Option<(PathBuf, PathBuf)>,
    /// The temporary (locked: the lock marks this run alive), the device itself, or stdout.
    out: Option<Sink>,
}

/// Where an [`OutputFile`]'s bytes go.
#[derive(Debug)]
enum Sink {
    /// A temporary beside the target, or a device.
    File(BufWriter<File>),
    /// Standard output (`--out -`).
    Stdout(BufWriter<io::Stdout>),
}

impl OutputFile {
    /// Checks `target` before any work (not a folder; its folder writable, shown by creating
    /// the temporary), and removes what dead runs left beside it.
    pub fn prepare(target: &Path) -> Result<OutputFile, Error> {
        let flag = shown("--out", target);
        let io = |e: io::Error| Error::io(&flag, e);
        if target.as_os_str().is_empty() {
            return Err(Error::at(&flag, "is empty; name a file"));
        }
        if target.as_os_str() == "-" {
            let stdout = Sink::Stdout(BufWriter::new(io::stdout()));
            return Ok(OutputFile { flag, rename: None, out: Some(stdout) });
        }
        match fs::metadata(target) {
            Ok(meta) if meta.is_dir() => {
                return Err(Error::at(&flag, "is a folder; name a file"));
            }
            // A device, FIFO or socket: written into, as a shell redirection would.
            Ok(meta) if !meta.is_file() => {
                let device = fs::OpenOptions::new().write(true).open(target).map_err(io)?;
                let out = Some(Sink::File(BufWriter::new(device)));
                return Ok(OutputFile { flag, rename: None, out });
            }
            _ => {}
        }
        let resolved = resolve_links(target, &flag)?;
        let _folder = temp::lock_folder(temp::parent_of(&resolved)).map_err(io)?;
        temp::remove_stale(&resolved).map_err(io)?;
        let temp = temp::temp_path(&resolved);
        let file = File::create_new(&temp).map_err(io)?;
        temp::register(&temp);
        if let Err(e) = file.try_lock() {
            let _ = fs::remove_file(&temp);
            return Err(io(io::Error::other(e.to_string())));
        }
        let out = Some(Sink::File(BufWriter::new(file)));
        Ok(OutputFile { flag, rename: Some((resolved, temp)), out })
    }

    /// Writes the contents through `write`, buffered.
    pub fn write_with(
        &mut self,
        write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
    ) -> Result<(), Error> {
        let out: &mut dyn Write = match self.out.as_mut() {
            Some(Sink::File(file)) => file,
            Some(Sink::Stdout(stdout)) => stdout,
            None => return Err(Error::Failed("written twice".into())),
        };
        write(out).map_err(|e| Error::io(&self.flag, e))
    }

    /// Flushes and syncs the file and renames it into place.
    pub fn commit(mut self) -> Result<(), Error> {
        let io = |e: io::Error| Error::io(&self.flag, e);
        let out = match self.out.take() {
            Some(Sink::File(file)) => file,
            Some(Sink::Stdout(mut stdout)) => return stdout.flush().map_err(io),
            None => return Err(Error::Failed("committed twice".into())),
        };
        let file = out.into_inner().map_err(|e| io(e.into_error()))?;
        if let Some((target, temp)) = &self.rename {
            file.sync_all().map_err(io)?;
            let mut registry = temp::registry();
            temp::step("rename").and_then(|()| fs::rename(temp, target)).map_err(io)?;
            temp::unregister(&mut registry, temp);
            self.rename = None;
        }
        Ok(())
    }
}

impl Drop for OutputFile {
    fn drop(&mut self) {
        if let Some((_, temp)) = &self.rename {
            let mut registry = temp::registry();
            let _ = fs::remove_file(temp);
            temp::unregister(&mut registry, temp);
        }
    }
}

/// Writes `contents` to `path` through a temporary file in the same folder, then renames it
/// into place, so an interrupted run leaves either the old file or the new one. Used for the
/// files inside a set's private folder, where nothing else is written at the same time.
pub fn write_atomically(path: &Path, contents: &[u8]) -> io::Result<()> {
    let temp = temp::temp_path(path);
    let result = (|| {
        let mut file = File::create(&temp)?;
        file.write_all(contents)?;
        file.sync_all()?;
        fs::rename(&temp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&temp);
    }
    result
}

/// The file a chain of symbolic links at `path` (named `flag` in messages) ends at (which need
/// not exist yet), or `path`. A loop of links is bad input (exit 2), not a failure.
fn resolve_links(path: &Path, flag: &str) -> Result<PathBuf, Error> {
    let mut current = path.to_path_buf();
    for _ in 0..40 {
        match fs::symlink_metadata(&current) {
            Ok(meta) if meta.file_type().is_symlink() => {
                let target = fs::read_link(&current).map_err(|e| Error::io(flag, e))?;
                current = match current.parent() {
                    Some(parent) if target.is_relative() => parent.join(target),
                    _ => target,
                };
            }
            _ => return Ok(current),
        }
    }
    Err(Error::at(
        flag,
        "is a loop of symbolic links (or a chain of more than 40): name a file or a folder, or a \
         link that ends at one",
    ))
}

#[cfg(test)]
mod tests;
