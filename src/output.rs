//! Writing output files so that a reader never sees a half-written one (docs/cli.md, "Output
//! files"): a regular file is written to a temporary file beside it and renamed into place; a
//! symbolic link is followed and its target written the same way; a device or FIFO (say
//! `/dev/null`) is written directly, never replaced; a results folder is built beside the old
//! one and swapped in whole.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use crate::error::Error;

/// Writes `contents` to `path` (see the module docs), leaving no temporary file behind on an
/// error.
pub fn write_file(path: &Path, contents: &[u8]) -> io::Result<()> {
    write_file_with(path, |out| out.write_all(contents))
}

/// [`write_file`] of what `write` writes, streamed through a buffer (a report of millions of
/// rows is never held whole).
pub fn write_file_with(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    match fs::metadata(path) {
        Ok(meta) if meta.is_dir() => {
            return Err(io::Error::new(io::ErrorKind::IsADirectory, "is a folder"));
        }
        // A device, FIFO or socket: write into it, as a shell redirection would.
        Ok(meta) if !meta.is_file() => {
            let mut file = io::BufWriter::new(fs::OpenOptions::new().write(true).open(path)?);
            write(&mut file)?;
            return file.flush();
        }
        _ => {}
    }
    write_atomically_with(&resolve_links(path)?, write)
}

/// Writes `contents` to `path` through a temporary file in the same folder, then renames it
/// into place, so an interrupted run leaves either the old file or the new one. `path` itself
/// is replaced: [`write_file`] resolves links first.
pub fn write_atomically(path: &Path, contents: &[u8]) -> io::Result<()> {
    write_atomically_with(path, |out| out.write_all(contents))
}

/// [`write_atomically`] of what `write` writes, through a buffer.
fn write_atomically_with(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    let temp = sibling(path, "tmp");
    let result = (|| {
        let mut file = io::BufWriter::new(fs::File::create(&temp)?);
        write(&mut file)?;
        let file = file.into_inner().map_err(io::IntoInnerError::into_error)?;
        file.sync_all()?;
        fs::rename(&temp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&temp);
    }
    result
}

/// The file a chain of symbolic links at `path` ends at (which need not exist yet), or `path`.
fn resolve_links(path: &Path) -> io::Result<PathBuf> {
    let mut current = path.to_path_buf();
    for _ in 0..40 {
        match fs::symlink_metadata(&current) {
            Ok(meta) if meta.file_type().is_symlink() => {
                let target = fs::read_link(&current)?;
                current = match current.parent() {
                    Some(parent) if target.is_relative() => parent.join(target),
                    _ => target,
                };
            }
            _ => return Ok(current),
        }
    }
    Err(io::Error::other("too many levels of symbolic links"))
}

/// A hidden sibling of `path` for a temporary: `.NAME.KIND-PID`.
fn sibling(path: &Path, kind: &str) -> PathBuf {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    dir.join(format!(".{name}.{kind}-{}", std::process::id()))
}

/// Fills a new folder with `fill`, then puts it at `dir` in place of whatever was there: the
/// folder ends up either the complete new set or, on any error, as it was, and no temporary
/// folder is left behind on a handled error.
pub fn replace_folder(
    dir: &Path,
    fill: impl FnOnce(&Path) -> Result<(), Error>,
) -> Result<(), Error> {
    let dir =
        resolve_links(dir).map_err(|e| Error::io(format_args!("--out {}", dir.display()), e))?;
    let named = |what: &Path| format!("--out {}", what.display());
    if let Some(parent) = dir.parent().filter(|p| !p.as_os_str().is_empty()) {
        fs::create_dir_all(parent).map_err(|e| Error::io(named(parent), e))?;
    }
    let fresh = sibling(&dir, "new");
    let _ = fs::remove_dir_all(&fresh);
    fs::create_dir(&fresh).map_err(|e| Error::io(named(&fresh), e))?;
    let swap = || -> Result<(), Error> {
        fill(&fresh)?;
        match fs::symlink_metadata(&dir) {
            Ok(meta) if meta.is_dir() => {
                let old = sibling(&dir, "old");
                let _ = fs::remove_dir_all(&old);
                fs::rename(&dir, &old).map_err(|e| Error::io(named(&dir), e))?;
                if let Err(e) = fs::rename(&fresh, &dir) {
                    let _ = fs::rename(&old, &dir);
                    return Err(Error::io(named(&dir), e));
                }
                let _ = fs::remove_dir_all(&old);
                Ok(())
            }
            Ok(_) => Err(Error::io(
                named(&dir),
                io::Error::new(io::ErrorKind::AlreadyExists, "exists and is not a folder"),
            )),
            Err(_) => fs::rename(&fresh, &dir).map_err(|e| Error::io(named(&dir), e)),
        }
    };
    let result = swap();
    if result.is_err() {
        let _ = fs::remove_dir_all(&fresh);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_link_is_followed_and_kept() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("target.csv");
        fs::write(&target, "old").unwrap();
        let link = dir.path().join("link.csv");
        std::os::unix::fs::symlink("target.csv", &link).unwrap();
        write_file(&link, b"new").unwrap();
        assert!(fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "still a link");
        assert_eq!(fs::read_to_string(&target).unwrap(), "new");
        let leftovers = fs::read_dir(dir.path()).unwrap().count();
        assert_eq!(leftovers, 2, "no temporary left");
    }

    #[test]
    fn a_device_is_written_not_replaced() {
        write_file(Path::new("/dev/null"), b"anything").unwrap();
        let meta = fs::metadata("/dev/null").unwrap();
        assert!(!meta.is_file(), "/dev/null is still a device");
    }

    #[test]
    fn a_folder_is_replaced_whole_or_not_at_all() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("results");
        fs::create_dir(&out).unwrap();
        fs::write(out.join("old.md"), "old").unwrap();
        let failed = replace_folder(&out, |d| {
            fs::write(d.join("half.md"), "half").unwrap();
            Err(Error::Failed("stopped".into()))
        });
        assert!(failed.is_err());
        assert_eq!(fs::read_to_string(out.join("old.md")).unwrap(), "old", "left untouched");
        assert!(!out.join("half.md").exists());
        replace_folder(&out, |d| {
            fs::write(d.join("new.md"), "new").map_err(|e| Error::io("new", e))
        })
        .unwrap();
        assert!(out.join("new.md").exists() && !out.join("old.md").exists(), "the new set");
        let names: Vec<_> =
            fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, vec![std::ffi::OsString::from("results")], "nothing hidden left");
    }
}
