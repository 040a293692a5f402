//! Reading the column: the axes whole, and a velocity component's hyperslab at the site, one
//! block of times at a time, decoded, in m/s, its flagged values masked ([`super::qc`]).

use std::ops::Range;

use super::decode::{Decoding, as_written};
use super::layout::{Axis, Layout};
use super::qc::Flags;
use super::source::{Select, Source, Variable};
use super::{MAX_AXIS_LENGTH, Problem, at_var};

/// Every index of every dimension of `var`: the whole variable.
pub(super) fn whole(var: &Variable) -> Vec<Select> {
    var.dimensions.iter().map(|d| Select::Range(0..d.size)).collect()
}

/// Reads a 1-D axis variable, decoded (masked and unpacked, single precision as written), after
/// checking its length.
pub(super) fn read_axis(source: &dyn Source, var: &Variable) -> Result<Vec<f64>, Problem> {
    let n = var.dimensions.first().map_or(1, |d| d.size);
    if n > MAX_AXIS_LENGTH {
        return Err(at_var(
            &var.name,
            format!("{n} values, more than the limit of {MAX_AXIS_LENGTH} for one axis"),
        ));
    }
    let mut values = source.read_raw(var, &whole(var)).map_err(|e| at_var(&var.name, e))?;
    Decoding::of(var)?.apply(&mut values);
    as_written(var, &mut values);
    Ok(values)
}

/// The indices of the column read along the dimensions that are not time or depth.
#[derive(Debug, Clone, Copy)]
pub(super) struct Pick {
    pub(super) lat: u64,
    pub(super) lon: u64,
    /// dolfyn's component along `dir`.
    pub(super) dir: u64,
}

impl Pick {
    /// The index along a dimension of role `axis`.
    fn index(&self, axis: Axis) -> u64 {
        match axis {
            Axis::Lat => self.lat,
            Axis::Lon => self.lon,
            Axis::Dir => self.dir,
            _ => 0,
        }
    }
}

/// Times read at once, in cells (times × depths): the column is read in blocks of 128 kB of
/// f64, so that what is held besides the speeds stays small.
pub(super) const BLOCK_CELLS: u64 = 1 << 14;

/// Reads times `times` of the variable's column at `pick`: the values as `[time][depth]`,
/// unpacked and masked, or as stored when `raw` (flags are compared as stored).
fn read_column_values(
    source: &dyn Source,
    var: &Variable,
    layout: &Layout<'_>,
    pick: Pick,
    raw: bool,
    times: Range<u64>,
) -> Result<Vec<f64>, Problem> {
    let nz = layout.size(Axis::Depth) as u64;
    let selection: Vec<Select> = layout
        .roles
        .iter()
        .map(|&r| match r {
            Axis::Time => Select::Range(times.clone()),
            Axis::Depth => Select::Range(0..nz),
            other => Select::Index(pick.index(other)),
        })
        .collect();
    let mut flat = source.read_raw(var, &selection).map_err(|e| at_var(&var.name, e))?;
    if !raw {
        Decoding::of(var)?.apply(&mut flat);
    }
    let (nz, nt) = (nz as usize, (times.end - times.start) as usize);
    if Some(flat.len()) != nz.checked_mul(nt) {
        return Err(at_var(
            &var.name,
            format!("the column read has {} values, not {nt} times × {nz} depths", flat.len()),
        ));
    }
    // The remaining axes, in the variable's order, are time and depth.
    let time_first =
        layout.roles.iter().find(|r| matches!(r, Axis::Time | Axis::Depth)) == Some(&Axis::Time);
    if time_first {
        return Ok(flat);
    }
    let mut out = vec![f64::NAN; flat.len()];
    for z in 0..nz {
        for t in 0..nt {
            if let (Some(o), Some(&v)) = (out.get_mut(t * nz + z), flat.get(z * nt + t)) {
                *o = v;
            }
        }
    }
    Ok(out)
}

/// One velocity component (or the speed) as it is read: the variable, where, its unit's factor
/// and its flags.
pub(super) struct Component<'f> {
    pub(super) var: &'f Variable,
    pub(super) pick: Pick,
    pub(super) factor: f64,
    pub(super) flags: Option<Flags<'f>>,
}

impl Component<'_> {
    /// Times `times` of the component, in m/s, flagged values masked.
    pub(super) fn read(
        &mut self,
        source: &dyn Source,
        layout: &Layout<'_>,
        times: Range<u64>,
    ) -> Result<Vec<f64>, Problem> {
        let mut values =
            read_column_values(source, self.var, layout, self.pick, false, times.clone())?;
        if self.factor != 1.0 {
            values.iter_mut().for_each(|v| *v *= self.factor);
        }
        if let Some(flags) = &mut self.flags {
            let raw = read_column_values(source, flags.var, layout, self.pick, true, times)?;
            for (v, f) in values.iter_mut().zip(&raw) {
                if !v.is_nan() && !flags.keep.contains(f) {
                    *v = f64::NAN;
                    flags.masked += 1;
                }
            }
        }
        Ok(values)
    }

    /// The note of the values the flags masked, once the column is read.
    pub(super) fn flags_note(&self) -> Option<String> {
        self.flags.as_ref().map(|f| {
            format!(
                "{}: kept flags {}; {} values of {} flagged otherwise masked",
                f.var.name, f.kept_meanings, f.masked, self.var.name
            )
        })
    }
}
