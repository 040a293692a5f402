//! The journal of a running sweep (docs/cli.md "sweep", "Resuming"): `DIR.sweep-journal.jsonl`
//! beside the `--out DIR` folder, one JSON line for the sweep's identity, then one per site as
//! batches finish, flushed after each batch. A sweep killed after hours, rerun with the same
//! command, reads it back and runs only the sites it lacks; a finished sweep removes it once its
//! set is in place.

use std::collections::BTreeMap;
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufRead, BufReader, Seek, Write};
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
    /// Opens the journal at `path` for `identity` and locks it for this run: a journal another
    /// live sweep holds is refused at once, naming its PID. A new one is written with its
    /// identity; an existing one is read back, refused when it is another sweep's (naming what
    /// differs) or when two of its lines give one site different values (naming the line), and
    /// its sites returned. A last line cut short by a kill is dropped, from the file too.
    pub fn open(path: &Path, identity: &SweepIdentity) -> Result<(Journal, Finished), Error> {
        let shown = crate::input::path(&path.display().to_string());
        let io = |e: io::Error| Error::io(&shown, e);
        // One handle, for the lock, the reading and the appending: closing another handle on
        // the file would release the lock (`lock_naming_holder`).
        let mut file = lock(path, &shown)?;
        // A journal without a whole first line is one whose run was killed before it wrote it.
        let (theirs, finished, whole_lines) = read(&file, &shown)?;
        let exists = theirs.is_some();
        if let Some(theirs) = theirs {
            let differences = identity.differences(&theirs, true);
            if !differences.is_empty() {
                return Err(Error::Data(format!(
                    "{shown}: the journal of another sweep ({}); remove it, or choose another --out",
                    differences.join("; ")
                )));
            }
        }
        if !exists {
            file.set_len(0).map_err(io)?;
            let line = serde_json::to_string(identity).map_err(|e| Error::Failed(e.to_string()))?;
            writeln!(file, "{line}").and_then(|()| file.sync_all()).map_err(io)?;
        } else if file.metadata().map_err(io)?.len() > whole_lines {
            // A line cut short by a kill, dropped so that the next one starts afresh.
            file.set_len(whole_lines).map_err(io)?;
        }
        Ok((Journal { path: path.to_path_buf(), shown, file, synced: Instant::now() }, finished))
    }

    /// Appends a batch of finished sites, flushed (and synced to disk every 10 s).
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

    /// Removes the journal once the sweep's set is in place, still locked, so that no other
    /// sweep takes the lock of a journal about to go.
    pub fn remove(self) -> Result<(), Error> {
        let removed = fs::remove_file(&self.path).map_err(|e| Error::io(&self.shown, e));
        drop(self.file);
        removed
    }

    /// The journal as messages name it.
    pub fn shown(&self) -> &str {
        &self.shown
    }
}

/// Opens (or creates) the journal at `path` and locks it, refusing one another live sweep
/// holds, naming its PID. The lock is of the file at `path` now: one a finishing sweep
/// removed between the opening and the locking is opened afresh.
fn lock(path: &Path, shown: &str) -> Result<File, Error> {
    use std::os::unix::fs::MetadataExt;
    let io = |e: io::Error| Error::io(shown, e);
    loop {
        let file =
            OpenOptions::new().create(true).read(true).append(true).open(path).map_err(io)?;
        if let Err(pid) = crate::output::lock_naming_holder(&file).map_err(io)? {
            let who = pid.map_or_else(|| "another sweep".to_string(), |p| format!("PID {p}"));
            return Err(Error::Data(format!(
                "{shown}: another sweep ({who}) is running on this --out; wait for it to end, or \
                 choose another --out"
            )));
        }
        let (ours, now) = (file.metadata().map_err(io)?, fs::metadata(path));
        if now.is_ok_and(|now| (now.dev(), now.ino()) == (ours.dev(), ours.ino())) {
            return Ok(file);
        }
    }
}

/// Reads a journal from the start of `file`: its identity (`None` when a kill cut its first
/// line short), its sites and the length of its whole lines, bytes. A line that is not a site
/// is bad input (naming the line), except an unterminated last one, which a kill cut short; so
/// is a line that gives a site other values than an earlier line did (the wall time aside).
fn read(file: &File, shown: &str) -> Result<(Option<SweepIdentity>, Finished, u64), Error> {
    let io = |e: io::Error| Error::io(shown, e);
    let mut lines = BufReader::new(file);
    lines.seek(io::SeekFrom::Start(0)).map_err(io)?;
    let mut bytes = Vec::new();
    let mut number = 0usize;
    let mut identity = None;
    let mut sites = Finished::new();
    let mut whole = 0u64;
    loop {
        bytes.clear();
        let n = lines.read_until(b'\n', &mut bytes).map_err(io)?;
        if n == 0 {
            break;
        }
        number += 1;
        // A line without its newline was cut short by a kill, whole or not (even inside a
        // character): it ends the journal.
        if bytes.last() != Some(&b'\n') {
            break;
        }
        let line = std::str::from_utf8(&bytes).map_err(|_| {
            Error::Data(format!(
                "{shown}, line {number}: not a sweep's journal (not UTF-8 text); remove the file \
                 to start the sweep afresh"
            ))
        })?;
        let text = line.trim_end();
        if text.is_empty() {
            whole += n as u64;
            continue;
        }
        let bad = |e: serde_json::Error| {
            Error::Data(format!(
                "{shown}, line {number}, column {}: not a line of a sweep's journal ({}); remove \
                 the file to start the sweep afresh",
                e.column(),
                crate::input::clean_message(&e.to_string())
            ))
        };
        match &identity {
            None => identity = Some(serde_json::from_str::<SweepIdentity>(text).map_err(bad)?),
            Some(_) => {
                let site = serde_json::from_str::<SiteRecord>(text).map_err(bad)?;
                if let Some(earlier) = sites.get(&site.site)
                    && (SiteRecord { wall_s: earlier.wall_s, ..site.clone() }) != *earlier
                {
                    return Err(Error::Data(format!(
                        "{shown}, line {number}: site {} again, with other values than an \
                         earlier line (two sweeps wrote this journal?); remove the file to start \
                         the sweep afresh",
                        site.site
                    )));
                }
                sites.entry(site.site).or_insert(site);
            }
        }
        whole += n as u64;
    }
    Ok((identity, sites, whole))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::identity::{DataIdentity, Shard};

    fn identity() -> SweepIdentity {
        SweepIdentity {
            octcd_version: "0.1.0".into(),
            data: DataIdentity {
                file: "r.nc".into(),
                bytes: 1,
                crc32: "00000000".into(),
                velocity: "speed".into(),
                grid: (1, 3),
            },
            settings: BTreeMap::new(),
            shard: Shard::WHOLE,
        }
    }

    #[test]
    fn a_journal_is_read_back_and_a_cut_last_line_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.sweep-journal.jsonl");
        let (mut journal, done) = Journal::open(&path, &identity()).unwrap();
        assert!(done.is_empty());
        let sites: Vec<SiteRecord> =
            (0..3).map(|k| SiteRecord::at(k, 0, k, 26.0, -79.9 + 0.04 * k as f64)).collect();
        journal.append(&sites[..2]).unwrap();
        drop(journal);
        // A kill in the middle of the third line.
        let line = serde_json::to_string(&sites[2]).unwrap();
        let mut f = OpenOptions::new().append(true).open(&path).unwrap();
        f.write_all(&line.as_bytes()[..20]).unwrap();
        drop(f);
        let (mut journal, done) = Journal::open(&path, &identity()).unwrap();
        assert_eq!(done.values().cloned().collect::<Vec<_>>(), sites[..2]);
        journal.append(&sites[2..]).unwrap();
        drop(journal);
        let (journal, done) = Journal::open(&path, &identity()).unwrap();
        assert_eq!(done.values().cloned().collect::<Vec<_>>(), sites, "the cut line is skipped");
        journal.remove().unwrap();
        assert!(!path.exists());
    }

    #[test]
    fn a_damaged_line_or_another_sweep_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.sweep-journal.jsonl");
        let first = serde_json::to_string(&identity()).unwrap();
        std::fs::write(&path, format!("{first}\n{{\"site\": 1}}\n\n")).unwrap();
        let Err(Error::Data(m)) = Journal::open(&path, &identity()) else { panic!() };
        assert!(m.contains("line 2, column"), "{m}");
        let mut other = identity();
        other.data.crc32 = "ffffffff".into();
        std::fs::write(&path, format!("{first}\n")).unwrap();
        let Err(Error::Data(m)) = Journal::open(&path, &other) else { panic!() };
        assert!(m.contains("the journal of another sweep (data"), "{m}");
        // Issue 31, item 8: a line giving a site other values than an earlier one is refused,
        // naming it; the same values again (but the wall time) are the same site.
        let site = SiteRecord::at(1, 0, 1, 26.0, -79.86);
        let mut again = site.clone();
        again.wall_s += 1.0;
        let mut other = site.clone();
        other.power_kw = Some(999.5);
        let line = |r: &SiteRecord| serde_json::to_string(r).unwrap() + "\n";
        std::fs::write(&path, format!("{first}\n{}{}", line(&site), line(&again))).unwrap();
        let (_, done) = Journal::open(&path, &identity()).unwrap();
        assert_eq!(done.values().cloned().collect::<Vec<_>>(), std::slice::from_ref(&site));
        std::fs::write(&path, format!("{first}\n{}{}{}", line(&site), line(&again), line(&other)))
            .unwrap();
        let Err(Error::Data(m)) = Journal::open(&path, &identity()) else { panic!() };
        assert!(m.contains("line 4: site 1 again, with other values"), "{m}");
        // A run killed before its first line was whole: a journal afresh.
        for cut in ["", &first[..30]] {
            std::fs::write(&path, cut).unwrap();
            let (_, done) = Journal::open(&path, &identity()).unwrap();
            assert!(done.is_empty());
            let text = std::fs::read_to_string(&path).unwrap();
            assert_eq!(text, format!("{first}\n"));
        }
    }
}
