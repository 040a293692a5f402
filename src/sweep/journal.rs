//! The journal of a running sweep (docs/cli.md "sweep", "Resuming"): `DIR.sweep-journal.jsonl`
//! beside the `--out DIR` folder, one JSON line for the sweep's identity, then one per site as
//! batches finish, flushed after each batch. A sweep killed after hours, rerun with the same
//! command, reads it back and runs only the sites it lacks; a finished sweep removes it once its
//! set is in place.

use std::collections::BTreeMap;
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::identity::SweepIdentity;
use super::record::SiteRecord;
use crate::error::Error;

/// How often the journal is synced to disk (it is flushed after every batch).
const SYNC_INTERVAL: Duration = Duration::from_secs(10);

/// The journal of the sweep whose set goes to `target`.
pub fn path_for(target: &Path) -> PathBuf {
    let name =
        target.file_name().map_or_else(|| "sweep".into(), |n| n.to_string_lossy().into_owned());
    target.with_file_name(format!("{name}.sweep-journal.jsonl"))
}

/// The journal open for appending.
pub struct Journal {
    path: PathBuf,
    shown: String,
    file: File,
    synced: Instant,
}

/// What a journal held: the sites it had finished, by site index.
pub type Finished = BTreeMap<usize, SiteRecord>;

impl Journal {
    /// Opens the journal at `path` for `identity`: a new one is written with its identity; an
    /// existing one is read back, refused when it is another sweep's (naming what differs),
    /// and its sites returned. A last line cut short by a kill is dropped.
    pub fn open(path: &Path, identity: &SweepIdentity) -> Result<(Journal, Finished), Error> {
        let shown = crate::input::path(&path.display().to_string());
        let io = |e: io::Error| Error::io(&shown, e);
        let mut finished = Finished::new();
        let exists = path.try_exists().map_err(io)?;
        if exists {
            let (theirs, sites) = read(path, &shown)?;
            let differences = identity.differences(&theirs, true);
            if !differences.is_empty() {
                return Err(Error::Input(format!(
                    "{shown}: the journal of another sweep ({}); remove it, or choose another --out",
                    differences.join("; ")
                )));
            }
            finished = sites;
        }
        let mut file = OpenOptions::new().create(true).append(true).open(path).map_err(io)?;
        if !exists {
            let line = serde_json::to_string(identity).map_err(|e| Error::Failed(e.to_string()))?;
            writeln!(file, "{line}").and_then(|()| file.sync_all()).map_err(io)?;
        } else {
            // A line cut short by a kill ends without a newline: the next line starts afresh.
            let len = file.metadata().map_err(io)?.len();
            if len > 0 && !ends_with_newline(path, len).map_err(io)? {
                writeln!(file).map_err(io)?;
            }
        }
        Ok((Journal { path: path.to_path_buf(), shown, file, synced: Instant::now() }, finished))
    }

    /// Appends a batch of finished sites, flushed (and synced every [`SYNC_INTERVAL`]).
    pub fn append(&mut self, sites: &[SiteRecord]) -> Result<(), Error> {
        let mut text = String::new();
        for site in sites {
            text += &serde_json::to_string(site).map_err(|e| Error::Failed(e.to_string()))?;
            text.push('\n');
        }
        let io = |e: io::Error| Error::io(&self.shown, e);
        self.file.write_all(text.as_bytes()).and_then(|()| self.file.flush()).map_err(io)?;
        if self.synced.elapsed() >= SYNC_INTERVAL {
            self.file.sync_data().map_err(io)?;
            self.synced = Instant::now();
        }
        Ok(())
    }

    /// Removes the journal once the sweep's set is in place.
    pub fn remove(self) -> Result<(), Error> {
        drop(self.file);
        fs::remove_file(&self.path).map_err(|e| Error::io(&self.shown, e))
    }

    /// The journal as messages name it.
    pub fn shown(&self) -> &str {
        &self.shown
    }
}

/// Whether the file's last byte is a newline.
fn ends_with_newline(path: &Path, len: u64) -> io::Result<bool> {
    use std::io::{Read, Seek, SeekFrom};
    let mut f = File::open(path)?;
    f.seek(SeekFrom::Start(len - 1))?;
    let mut last = [0u8; 1];
    f.read_exact(&mut last)?;
    Ok(last[0] == b'\n')
}

/// Reads a journal: its identity and its sites. A line that is not a site is bad input
/// (naming the line), except an unterminated last one, which a kill cut short.
fn read(path: &Path, shown: &str) -> Result<(SweepIdentity, Finished), Error> {
    let io = |e: io::Error| Error::io(shown, e);
    let file = File::open(path).map_err(io)?;
    let mut lines = BufReader::new(file);
    let mut line = String::new();
    let mut number = 0usize;
    let mut identity = None;
    let mut sites = Finished::new();
    loop {
        line.clear();
        let n = lines.read_line(&mut line).map_err(io)?;
        if n == 0 {
            break;
        }
        number += 1;
        let complete = line.ends_with('\n');
        let text = line.trim_end();
        if text.is_empty() {
            continue;
        }
        let bad = |e: serde_json::Error| {
            Error::Input(format!(
                "{shown}, line {number}, column {}: not a line of a sweep's journal ({}); remove \
                 the file to start the sweep afresh",
                e.column(),
                crate::input::clean_message(&e.to_string())
            ))
        };
        match &identity {
            None => identity = Some(serde_json::from_str::<SweepIdentity>(text).map_err(bad)?),
            Some(_) => match serde_json::from_str::<SiteRecord>(text) {
                Ok(site) => {
                    sites.insert(site.site, site);
                }
                Err(_) if !complete => break,
                Err(e) => return Err(bad(e)),
            },
        }
    }
    let identity = identity.ok_or_else(|| {
        Error::Input(format!("{shown}: an empty sweep journal; remove it to start afresh"))
    })?;
    Ok((identity, sites))
}
