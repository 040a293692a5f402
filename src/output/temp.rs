//! The temporaries an output is built in, and who removes them (docs/cli.md, "Output files").
//!
//! A temporary is a hidden sibling of its target, `.NAME.octcd-PID-N`, a file or a folder that
//! its run holds an advisory lock on (flock, released by the kernel when the process dies,
//! however it dies). So a temporary whose lock is free belongs to a dead run, and the next run
//! that writes the same target removes it ([`remove_stale`]); the PID in the name only keeps
//! names unique. The live run's temporaries are listed in one registry, which SIGINT and
//! SIGTERM empty before the process exits 130 or 143 ([`install_signal_cleanup`]).

use std::fs::{self, File};
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard};

use super::manifest::remove_set;

/// The live run's temporaries, removed on SIGINT or SIGTERM.
static REGISTRY: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Numbers this process's temporaries.
static NEXT: AtomicU64 = AtomicU64::new(0);

/// The registry, locked: a run holds it while it swaps a set in, so that a signal arriving then
/// waits until the target holds one whole set.
pub(crate) fn registry() -> MutexGuard<'static, Vec<PathBuf>> {
    REGISTRY.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Adds `path` to the temporaries a signal removes.
pub(crate) fn register(path: &Path) {
    registry().push(path.to_path_buf());
}

/// Takes `path` off the registry (it was renamed into place or removed); `list` is the locked
/// registry.
pub(crate) fn unregister(list: &mut Vec<PathBuf>, path: &Path) {
    list.retain(|p| p != path);
}

/// The folder `path` is in (`.` for a bare name).
pub(crate) fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Makes the folder `dir` and any missing parents; returns those it made, outermost first.
pub(crate) fn create_parents(dir: &Path) -> io::Result<Vec<PathBuf>> {
    let missing: Vec<&Path> = dir.ancestors().take_while(|d| !d.exists()).collect();
    fs::create_dir_all(dir)?;
    Ok(missing.into_iter().rev().map(Path::to_path_buf).collect())
}

/// The prefix of every temporary of `target`: `.NAME.octcd-`.
fn prefix(target: &Path) -> String {
    let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    format!(".{name}.octcd-")
}

/// A new temporary's path beside `target`: `.NAME.octcd-PID-N`.
pub(crate) fn temp_path(target: &Path) -> PathBuf {
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    parent_of(target).join(format!("{}{}-{n}", prefix(target), std::process::id()))
}

/// Locks the folder `dir` for this process until the returned handle is dropped, waiting for
/// another writer to finish: writers of targets in one folder clean, create and swap one at a
/// time (their long work runs in parallel).
pub(crate) fn lock_folder(dir: &Path) -> io::Result<File> {
    let handle = File::open(dir)?;
    step("lock")?;
    handle.lock()?;
    Ok(handle)
}

/// Opens `path` (a file or a folder) and takes its lock without waiting; `None` if another
/// process holds it.
pub(crate) fn try_lock(path: &Path) -> io::Result<Option<File>> {
    let handle = File::open(path)?;
    match handle.try_lock() {
        Ok(()) => Ok(Some(handle)),
        Err(fs::TryLockError::WouldBlock) => Ok(None),
        Err(fs::TryLockError::Error(e)) => Err(e),
    }
}

/// Takes a write lock on the whole of `file` without waiting (a POSIX record lock, which the
/// kernel releases when the process dies, however it dies, and which, unlike `flock`, tells who
/// holds it). `Ok(Err(pid))` when another process holds it (`None` if it let go meanwhile).
/// The lock lasts while the process keeps `file` and every other handle on the same file open:
/// closing any of them releases it.
pub(crate) fn lock_naming_holder(file: &File) -> io::Result<Result<(), Option<i32>>> {
    use std::os::fd::AsRawFd;
    // SAFETY: `flock` is a plain-data struct, valid zeroed; fcntl reads it (F_SETLK) or fills
    // it (F_GETLK) through the pointer, which outlives the call, on a descriptor `file` owns.
    unsafe {
        let mut lock: libc::flock = std::mem::zeroed();
        lock.l_type = libc::F_WRLCK as _;
        lock.l_whence = libc::SEEK_SET as _;
        if libc::fcntl(file.as_raw_fd(), libc::F_SETLK, &lock) == 0 {
            return Ok(Ok(()));
        }
        let e = io::Error::last_os_error();
        if !matches!(e.raw_os_error(), Some(libc::EACCES | libc::EAGAIN)) {
            return Err(e);
        }
        if libc::fcntl(file.as_raw_fd(), libc::F_GETLK, &mut lock) != 0 {
            return Err(io::Error::last_os_error());
        }
        let held = i32::from(lock.l_type) != libc::F_UNLCK;
        Ok(Err(held.then_some(lock.l_pid)))
    }
}

/// Removes the temporaries of `target` left by dead runs (their lock is free). The caller holds
/// the folder's lock ([`lock_folder`]), so no live run is between creating a temporary and
/// locking it. Returns the temporaries kept because they hold files octcd did not write.
pub(crate) fn remove_stale(target: &Path) -> io::Result<Vec<PathBuf>> {
    let prefix = prefix(target);
    let mut kept = Vec::new();
    for entry in fs::read_dir(parent_of(target))? {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if !name.strip_prefix(&prefix).is_some_and(is_pid_and_number) {
            continue;
        }
        let path = entry.path();
        let Ok(Some(_lock)) = try_lock(&path) else { continue };
        if entry.file_type()?.is_dir() {
            if !remove_set(&path)? {
                kept.push(path);
            }
        } else {
            fs::remove_file(&path)?;
        }
    }
    Ok(kept)
}

/// Whether `text` is `PID-N`, the end of a temporary's name ([`temp_path`]): nothing else
/// beside a target is taken for a temporary.
fn is_pid_and_number(text: &str) -> bool {
    let digits = |part: &str| !part.is_empty() && part.bytes().all(|b| b.is_ascii_digit());
    text.split_once('-').is_some_and(|(pid, n)| digits(pid) && digits(n))
}

/// Removes one registered temporary: a folder being filled holds only what this run wrote.
fn remove_temp(path: &Path) {
    let _ = match fs::symlink_metadata(path) {
        Ok(meta) if meta.is_dir() => fs::remove_dir_all(path),
        Ok(_) => fs::remove_file(path),
        Err(_) => Ok(()),
    };
}

/// Removes every registered temporary (a handled error's or a signal's cleanup).
pub(crate) fn remove_registered() {
    let mut list = registry();
    for path in list.drain(..) {
        remove_temp(&path);
    }
}

/// Starts the thread that, on SIGINT, SIGTERM or SIGHUP (a closed terminal), removes the run's
/// temporaries and exits with 128 + the signal's number (130, 143, 129), as a shell reports a
/// process the signal ended. A SIGHUP the process was started ignoring (`nohup`) stays ignored.
pub fn install_signal_cleanup() -> io::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let mut handled = vec![SIGINT, SIGTERM];
    if !ignored(SIGHUP) {
        handled.push(SIGHUP);
    }
    let mut signals = signal_hook::iterator::Signals::new(handled)?;
    std::thread::Builder::new().name("octcd-signals".into()).spawn(move || {
        if let Some(signal) = signals.forever().next() {
            remove_registered();
            std::process::exit(128 + signal);
        }
    })?;
    Ok(())
}

/// Whether `signal`'s disposition is to be ignored (as `nohup` leaves SIGHUP).
fn ignored(signal: i32) -> bool {
    // SAFETY: sigaction with a null new action only reads the current one into `old`, a
    // zeroed plain-data struct it fills.
    unsafe {
        let mut old: libc::sigaction = std::mem::zeroed();
        libc::sigaction(signal, std::ptr::null(), &mut old) == 0
            && old.sa_sigaction == libc::SIG_IGN
    }
}

/// A step of building or swapping an output that a test can make fail
/// ([`fault::fail_at`]); in a normal build, nothing.
pub(crate) fn step(name: &'static str) -> io::Result<()> {
    #[cfg(test)]
    if fault::AT.with(|at| at.get()) == Some(name) {
        return Err(io::Error::other(format!("injected fault at {name}")));
    }
    let _ = name;
    Ok(())
}

/// The test hook of [`step`]: the steps of this thread's outputs that fail.
#[cfg(test)]
pub(crate) mod fault {
    use std::cell::Cell;

    thread_local! {
        /// The step that fails, if any.
        pub(crate) static AT: Cell<Option<&'static str>> = const { Cell::new(None) };
    }

    /// Makes `step` fail on this thread until the next call.
    pub(crate) fn fail_at(step: Option<&'static str>) {
        AT.with(|at| at.set(step));
    }
}
