//! A NetCDF file as a [`Source`]: NetCDF-3 (CDF-1, CDF-2, CDF-5) and NetCDF-4 (HDF5, chunked,
//! deflate and shuffle) through the pure-Rust `netcdf-reader` crate, which reads the raw values
//! of a hyperslab; the conventions are the reader's own ([`super::decode`]).

use std::path::Path;

use netcdf_reader::{
    NcAttrValue, NcAttribute, NcFile, NcFormat, NcOpenOptions, NcSliceInfo, NcSliceInfoElem,
    NcType, NcVariable,
};

use super::source::{AttrValue, Attribute, Dimension, Select, Source, StoredType, Variable};
use crate::currents::CurrentsError;
use crate::input::{self, clean_message, echo};

/// Chunk cache of NetCDF-4 files, bytes: a column is read once, so the cache only has to hold
/// the chunk being decoded; the crate's 64 MiB default would be most of the memory used.
const CHUNK_CACHE_BYTES: usize = 4 << 20;

/// An open NetCDF file and the description of its variables.
pub struct NetcdfFile {
    file: NcFile,
    /// The variables, or why they cannot be listed.
    variables: Result<Vec<Variable>, String>,
    globals: Vec<Attribute>,
}

impl NetcdfFile {
    /// Opens the NetCDF file at `path`; a damaged or truncated file is refused naming it, a
    /// mapping that fails for want of memory is the machine's failure (`out_of_memory`).
    pub fn open(path: &Path) -> Result<NetcdfFile, CurrentsError> {
        let name = input::escape(&path.display().to_string());
        let opened = NcFile::open_with_options(path, open_options());
        opened.map(NetcdfFile::new).map_err(|e| {
            let bytes = std::fs::metadata(path).map_or(0, |m| m.len());
            out_of_memory(&name, &e, bytes).unwrap_or_else(|| unopened(&name, e))
        })
    }

    /// Opens a NetCDF file held in memory (a test's, a fuzzer's) named `name` in messages.
    pub fn from_bytes(name: &str, bytes: &[u8]) -> Result<NetcdfFile, CurrentsError> {
        let opened = NcFile::from_bytes_with_options(bytes, open_options());
        opened.map(NetcdfFile::new).map_err(|e| unopened(name, e))
    }

    /// Opens a NetCDF file read into memory (from a pipe, a FIFO, stdin) named `name` in
    /// messages, without copying it.
    pub fn from_vec(name: &str, bytes: Vec<u8>) -> Result<NetcdfFile, CurrentsError> {
        let len = bytes.len() as u64;
        let opened = NcFile::from_owner(bytes, open_options());
        opened
            .map(NetcdfFile::new)
            .map_err(|e| out_of_memory(name, &e, len).unwrap_or_else(|| unopened(name, e)))
    }

    fn new(file: NcFile) -> NetcdfFile {
        let variables = match file.variables() {
            Ok(vars) => Ok(vars.iter().map(variable).collect()),
            Err(e) => Err(crate_error(&e)),
        };
        let globals = file.global_attributes().map_or_else(|_| Vec::new(), attributes);
        NetcdfFile { file, variables, globals }
    }
}

/// The error of a file named `name` that does not open.
fn unopened(name: &str, e: netcdf_reader::Error) -> CurrentsError {
    CurrentsError::Netcdf {
        file: name.to_string(),
        variable: None,
        reason: unreadable(&crate_error(&e)),
    }
}

/// The machine's failure (exit 1) of a file named `name` of `bytes` bytes that could not be
/// mapped or held for want of memory (`ulimit -v`), in the words of the other memory limits
/// ([`crate::limits::fits_address_space`]); `None` if `e` is another error.
fn out_of_memory(name: &str, e: &netcdf_reader::Error, bytes: u64) -> Option<CurrentsError> {
    let mut cause: Option<&(dyn std::error::Error + 'static)> = Some(e);
    while let Some(c) = cause {
        if let Some(io) = c.downcast_ref::<std::io::Error>()
            && io.kind() == std::io::ErrorKind::OutOfMemory
        {
            let why = crate::limits::fits_address_space(bytes).err().unwrap_or_else(|| {
                "failed: the machine is out of memory (or address space)".to_string()
            });
            return Some(CurrentsError::Memory(format!(
                "{}: mapping its {} MB {why}",
                input::path(name),
                bytes.div_ceil(1_000_000)
            )));
        }
        cause = c.source();
    }
    None
}

/// The reason of a file that cannot be read as NetCDF, from the reader's error.
pub(super) fn unreadable(error: &str) -> String {
    format!("cannot be read as NetCDF (a truncated or damaged file?): {error}")
}

/// The crate's error, one line, cut.
fn crate_error(e: &netcdf_reader::Error) -> String {
    echo(&clean_message(&e.to_string()))
}

/// The options files are opened with.
fn open_options() -> NcOpenOptions {
    NcOpenOptions { chunk_cache_bytes: CHUNK_CACHE_BYTES, ..NcOpenOptions::default() }
}

/// The format in words.
fn format_name(format: NcFormat) -> &'static str {
    match format {
        NcFormat::Classic => "NetCDF-3 classic (CDF-1)",
        NcFormat::Offset64 => "NetCDF-3 64-bit offset (CDF-2)",
        NcFormat::Cdf5 => "NetCDF-3 64-bit data (CDF-5)",
        NcFormat::Nc4 => "NetCDF-4 (HDF5)",
        NcFormat::Nc4Classic => "NetCDF-4 classic model (HDF5)",
    }
}

/// The description of a variable of the file.
fn variable(var: &NcVariable) -> Variable {
    let stored = match var.dtype {
        NcType::Byte => StoredType::Byte,
        NcType::UByte => StoredType::UByte,
        NcType::Short => StoredType::Short,
        NcType::UShort => StoredType::UShort,
        NcType::Int => StoredType::Int,
        NcType::UInt => StoredType::UInt,
        NcType::Int64 => StoredType::Int64,
        NcType::UInt64 => StoredType::UInt64,
        NcType::Float => StoredType::Float,
        NcType::Double => StoredType::Double,
        NcType::Char => StoredType::Char,
        NcType::String => StoredType::String,
        _ => StoredType::Other,
    };
    Variable {
        name: var.name.clone(),
        dimensions: var
            .dimensions
            .iter()
            .map(|d| Dimension { name: d.name.clone(), size: d.size })
            .collect(),
        stored,
        attributes: attributes(&var.attributes),
    }
}

/// Attributes as the reader reads them: text, single precision kept as such, other numbers
/// widened.
fn attributes(attrs: &[NcAttribute]) -> Vec<Attribute> {
    let value = |v: &NcAttrValue| match v {
        NcAttrValue::Floats(f) => AttrValue::Floats(f.clone()),
        other => match other.as_string() {
            Some(text) => AttrValue::Text(text),
            None => other.as_f64_vec().map_or(AttrValue::Other, AttrValue::Numbers),
        },
    };
    attrs.iter().map(|a| Attribute { name: a.name.clone(), value: value(&a.value) }).collect()
}

impl Source for NetcdfFile {
    fn format(&self) -> String {
        format_name(self.file.format()).to_string()
    }

    fn variables(&self) -> Result<&[Variable], String> {
        self.variables.as_deref().map_err(Clone::clone)
    }

    fn global_attributes(&self) -> &[Attribute] {
        &self.globals
    }

    fn undeclared_dimensions(&self) -> bool {
        self.file.format() == NcFormat::Nc4 && self.file.dimensions().is_ok_and(|d| d.is_empty())
    }

    fn groups(&self) -> Vec<String> {
        let Ok(root) = self.file.root_group() else { return Vec::new() };
        let described = |g: &netcdf_reader::NcGroup| {
            let n = g.variables.len();
            format!("`{}` ({n} variable{})", echo(&g.name), if n == 1 { "" } else { "s" })
        };
        root.groups.iter().map(described).collect()
    }

    fn buffer_bytes(&self) -> u64 {
        CHUNK_CACHE_BYTES as u64
    }

    fn read_raw(&self, var: &Variable, selection: &[Select]) -> Result<Vec<f64>, String> {
        let whole = selection.len() == var.dimensions.len()
            && selection.iter().zip(&var.dimensions).all(|(s, d)| *s == Select::Range(0..d.size));
        let data = if whole {
            self.file.read_variable_as_f64(&var.name)
        } else {
            let selections = selection
                .iter()
                .map(|s| match s {
                    Select::Index(i) => NcSliceInfoElem::Index(*i),
                    Select::Range(r) => {
                        NcSliceInfoElem::Slice { start: r.start, end: r.end, step: 1 }
                    }
                })
                .collect();
            self.file.read_variable_slice_as_f64(&var.name, &NcSliceInfo { selections })
        }
        .map_err(|e| crate_error(&e))?;
        // The array's own storage when it is in order (no copy), else its values in order.
        Ok(match data.is_standard_layout() {
            true => data.into_raw_vec_and_offset().0,
            false => data.iter().copied().collect(),
        })
    }

    fn read_strings(&self, var: &Variable) -> Result<Vec<String>, String> {
        self.file.read_variable_as_strings(&var.name).map_err(|e| crate_error(&e))
    }
}
