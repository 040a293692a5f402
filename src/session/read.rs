//! Reading the current data as every command does, bounded by the process's memory
//! (docs/cli.md, "Limits").

use std::path::Path;

use crate::currents::{self, EMBEDDED_DEFAULT_NAME, Loaded, RawRecord, ReadOptions};
use crate::error::Error;
use crate::field::Band;
use crate::limits;
use crate::request::ReadRequest;

/// Reads the current data as every command does, the band (if any) required of the bins
/// (docs/model.md §4); returns them with their name as reports show it.
pub fn read_currents(read: &ReadRequest, band: Option<Band>) -> Result<(Loaded, String), Error> {
    let raw = read_raw(read)?;
    let how = crate::field::Resample { band, ..read.resample() };
    let loaded = raw.regularize(&how)?;
    Ok((loaded, raw.name))
}

/// Reads the current data's profiles as found, not yet on the planning step
/// ([`read_currents`] puts them there): the file bounded by the process's memory.
pub fn read_raw(read: &ReadRequest) -> Result<RawRecord, Error> {
    let options: ReadOptions = read.options();
    match &read.currents {
        Some(path) => {
            let name = crate::input::escape(&path.display().to_string());
            // Only a regular file is sniffed here: a pipe's bytes would be lost to its reader.
            let regular = std::fs::metadata(path).is_ok_and(|m| m.is_file());
            if limits::address_space_limit().is_some() && regular && !is_netcdf_path(path) {
                read_fits(path, &crate::input::path(&name))?;
            }
            Ok(RawRecord::read(path, &options)?)
        }
        None => {
            let bytes = currents::EMBEDDED_DEFAULT_CSV.as_bytes();
            Ok(RawRecord::from_csv_bytes(EMBEDDED_DEFAULT_NAME, bytes, &options)?)
        }
    }
}

fn is_netcdf_path(path: &Path) -> bool {
    use std::io::Read;
    let mut head = [0u8; 8];
    let n = std::fs::File::open(path).and_then(|mut f| f.read(&mut head)).unwrap_or(0);
    currents::is_netcdf_magic(&head[..n])
}

/// Checks that reading the current file at `path` fits the process's address-space limit:
/// its size and its lines, counted through a small buffer, give the estimate
/// ([`limits::read_memory_bytes`]). A file that cannot be read is left to the reader to report.
fn read_fits(path: &Path, name: &str) -> Result<(), Error> {
    use std::io::Read;
    // Only a regular file: a pipe's data would be consumed, a device has no end.
    match std::fs::metadata(path) {
        Ok(meta) if meta.is_file() => {}
        _ => return Ok(()),
    }
    let Ok(mut file) = std::fs::File::open(path) else { return Ok(()) };
    let (mut bytes, mut lines) = (0u64, 0u64);
    let mut buffer = vec![0u8; 1 << 16];
    loop {
        match file.read(&mut buffer) {
            Ok(0) => break,
            Ok(n) => {
                bytes += n as u64;
                lines += buffer[..n].iter().filter(|&&b| b == b'\n').count() as u64;
                // Past the reader's own limit it refuses the file by itself.
                if bytes > crate::currents::MAX_INPUT_BYTES {
                    return Ok(());
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(_) => return Ok(()),
        }
    }
    limits::fits_address_space(limits::read_memory_bytes(bytes, lines + 1))
        .map_err(|m| Error::Limit(format!("{name}: reading {bytes} bytes of {lines} lines {m}")))
}
