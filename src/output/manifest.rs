//! The manifest every output set carries (docs/cli.md, "Output files"): its files, the command
//! and the version; and the removal of a set, which deletes only what its manifest lists. Both
//! the sets ([`super::set`]) and the removal of dead runs' temporaries ([`super::temp`]) use
//! them.

use std::fs;
use std::io;
use std::path::Path;

use serde::{Deserialize, Serialize};

/// The manifest's name in every set.
pub const MANIFEST: &str = ".octcd-manifest.json";

/// What a set says of itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The octcd version that wrote the set.
    pub octcd_version: String,
    /// The command line that wrote it.
    pub command: String,
    /// The set's files, sorted (the manifest itself not among them).
    pub files: Vec<String>,
}

/// The manifest of the set at `dir`, if it has a readable one.
pub(crate) fn read_manifest(dir: &Path) -> Option<Manifest> {
    let text = fs::read_to_string(dir.join(MANIFEST)).ok()?;
    serde_json::from_str(&text).ok()
}

/// Removes the set at `dir`: with a manifest, only the files it lists and the manifest, then the
/// folder if that left it empty; without one (a set still being built, all of it this run's),
/// all of it. Returns whether the folder is gone.
pub(crate) fn remove_set(dir: &Path) -> io::Result<bool> {
    let Some(manifest) = read_manifest(dir) else {
        fs::remove_dir_all(dir)?;
        return Ok(true);
    };
    // A set holds files only, each named by one plain component: a manifest naming anything
    // else (a folder, `..`, a path) was not written by octcd, and that entry is left alone.
    for name in manifest.files.iter().filter(|n| is_plain_name(n)) {
        let path = dir.join(name);
        match fs::symlink_metadata(&path) {
            Ok(meta) if !meta.is_dir() => fs::remove_file(&path)?,
            _ => {}
        }
    }
    fs::remove_file(dir.join(MANIFEST))?;
    Ok(fs::remove_dir(dir).is_ok())
}

/// Whether `name` is one plain file name (not `.`, `..` or a path).
fn is_plain_name(name: &str) -> bool {
    let mut parts = Path::new(name).components();
    matches!((parts.next(), parts.next()), (Some(std::path::Component::Normal(_)), None))
        && !name.contains('/')
}
