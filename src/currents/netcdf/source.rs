//! What the NetCDF reader reads from: a [`Source`] of variables, described by their names,
//! dimensions, stored types and attributes, whose raw values it reads one hyperslab at a time.
//! A NetCDF file is one ([`super::NetcdfFile`]); the arrays a host hands over are another (the
//! Python package's xarray objects, each variable encoded as it would be on disk). The reader's
//! conventions ([`super::decode`], [`crate::currents::cf`]) run on the raw values whatever the
//! source, so that a file and its copy in memory read alike, bit for bit.

use std::ops::Range;

/// How a variable's values are stored: its NetCDF type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StoredType {
    /// Signed 8-bit integer (`byte`).
    Byte,
    /// Unsigned 8-bit integer (`ubyte`).
    UByte,
    /// Signed 16-bit integer (`short`).
    Short,
    /// Unsigned 16-bit integer (`ushort`).
    UShort,
    /// Signed 32-bit integer (`int`).
    Int,
    /// Unsigned 32-bit integer (`uint`).
    UInt,
    /// Signed 64-bit integer (`int64`).
    Int64,
    /// Unsigned 64-bit integer (`uint64`).
    UInt64,
    /// Single precision (`float`).
    Float,
    /// Double precision (`double`).
    Double,
    /// Characters (`char`).
    Char,
    /// Strings (`string`).
    String,
    /// Anything else (compound, enum, opaque, variable-length types).
    Other,
}

impl StoredType {
    /// The bits of an integer type and whether it is unsigned; `None` for other types.
    pub fn integer(self) -> Option<(i32, bool)> {
        match self {
            StoredType::Byte => Some((8, false)),
            StoredType::Short => Some((16, false)),
            StoredType::Int => Some((32, false)),
            StoredType::Int64 => Some((64, false)),
            StoredType::UByte => Some((8, true)),
            StoredType::UShort => Some((16, true)),
            StoredType::UInt => Some((32, true)),
            StoredType::UInt64 => Some((64, true)),
            _ => None,
        }
    }
}

/// The value of an attribute.
#[derive(Debug, Clone, PartialEq)]
pub enum AttrValue {
    /// Text (`char`, or a single `string`).
    Text(String),
    /// Single-precision numbers, kept as such: a report shows them as the file's writer meant
    /// them (0.001, not 0.0010000000474974513).
    Floats(Vec<f32>),
    /// Any other numbers, widened to f64.
    Numbers(Vec<f64>),
    /// Anything else (several strings, user-defined types): read as neither text nor numbers.
    Other,
}

impl AttrValue {
    /// The text, if the attribute is text.
    pub fn text(&self) -> Option<&str> {
        match self {
            AttrValue::Text(s) => Some(s),
            _ => None,
        }
    }

    /// The first number, if the attribute holds numbers.
    pub fn first_number(&self) -> Option<f64> {
        match self {
            AttrValue::Floats(v) => v.first().map(|&x| f64::from(x)),
            AttrValue::Numbers(v) => v.first().copied(),
            _ => None,
        }
    }

    /// Every number, if the attribute holds numbers.
    pub fn numbers(&self) -> Option<Vec<f64>> {
        match self {
            AttrValue::Floats(v) => Some(v.iter().map(|&x| f64::from(x)).collect()),
            AttrValue::Numbers(v) => Some(v.clone()),
            _ => None,
        }
    }
}

/// A named attribute.
#[derive(Debug, Clone, PartialEq)]
pub struct Attribute {
    /// Its name.
    pub name: String,
    /// Its value.
    pub value: AttrValue,
}

/// A dimension of a variable.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Dimension {
    /// Its name.
    pub name: String,
    /// Its length.
    pub size: u64,
}

/// A variable as the reader first sees it: everything but its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Its name.
    pub name: String,
    /// Its dimensions, outermost first (C order); none for a scalar.
    pub dimensions: Vec<Dimension>,
    /// How its values are stored.
    pub stored: StoredType,
    /// Its attributes, as stored (packing, fill values and time units included).
    pub attributes: Vec<Attribute>,
}

impl Variable {
    /// The value of attribute `name`.
    pub fn attribute(&self, name: &str) -> Option<&AttrValue> {
        self.attributes.iter().find(|a| a.name == name).map(|a| &a.value)
    }

    /// Number of values, the product of the dimensions' lengths (`None` past `u64`).
    pub fn elements(&self) -> Option<u64> {
        self.dimensions.iter().try_fold(1u64, |n, d| n.checked_mul(d.size))
    }
}

/// Where along one dimension a read takes its values.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Select {
    /// One index: the dimension is dropped from the values read.
    Index(u64),
    /// The indices `start..end`.
    Range(Range<u64>),
}

/// A source of variables the NetCDF reader reads (the module's documentation). It is read in
/// two phases: first [`Source::variables`] and [`Source::global_attributes`], from which the
/// reader picks the velocity, its layout and the site, reading only the small coordinate axes;
/// then the hyperslab of one water column of each variable it needs.
pub trait Source {
    /// The format in words, as reports give it (`NetCDF-4 (HDF5)`, `xarray Dataset`).
    fn format(&self) -> String;

    /// Every variable; the error, if they cannot be listed, in words (one line, echoed).
    fn variables(&self) -> Result<&[Variable], String>;

    /// The global attributes.
    fn global_attributes(&self) -> &[Attribute];

    /// Whether the source is HDF5 that declares no dimensions (not written as NetCDF-4, e.g. by
    /// h5py): then a reader names axes after their sizes, and a missing velocity says why.
    fn undeclared_dimensions(&self) -> bool {
        false
    }

    /// The groups below the root (NetCDF-4), each as `name (N variables)`: the reader reads
    /// the root's variables only, and a file without a velocity there names them.
    fn groups(&self) -> Vec<String> {
        Vec::new()
    }

    /// Bytes the source holds while it reads, besides the values it returns (a chunk cache).
    fn buffer_bytes(&self) -> u64 {
        0
    }

    /// The raw values of `variable` (one of [`Source::variables`]) where `selection` says, one
    /// [`Select`] per dimension: as stored (packed, fill values in place), widened to f64, in C
    /// order over the ranges (dimensions of an [`Select::Index`] dropped). The error in words
    /// (one line, echoed).
    fn read_raw(&self, variable: &Variable, selection: &[Select]) -> Result<Vec<f64>, String>;

    /// The values of a text variable (`char` or `string`), one string per element (the last
    /// dimension of a `char` variable is the length of its strings).
    fn read_strings(&self, variable: &Variable) -> Result<Vec<String>, String>;
}
