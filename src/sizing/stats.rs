//! The record's statistics at a depth (docs/model.md §12): speeds interpolated between levels
//! as the planners interpolate them (docs/model.md §4), and their order statistics by nearest
//! rank.

use super::{RATED_SPEED_PERCENTILE, SizingError};
use crate::cells::SpeedGrid;
use crate::field::CurrentField;
use crate::model::Constants;

/// The speeds at depth `depth_m` over the record, interpolated between the neighbouring levels
/// as the planners do (docs/model.md §4), with `constants`' band replaced by the three planning
/// depths whose middle is `depth_m`'s band middle: `band` must lie within the field's levels.
pub(super) fn speeds_at_middle(
    field: &CurrentField,
    constants: &Constants,
    band: (f64, f64),
) -> Result<(f64, Vec<f64>), SizingError> {
    let mut c = constants.clone();
    (c.min_depth_m, c.max_depth_m) = band;
    // Three planning depths over the band: the middle one is the band's middle, interpolated
    // by the planners' own grid.
    let grid = SpeedGrid::new(field, &c, 3).map_err(|e| SizingError::Levels(e.to_string()))?;
    let z = grid.depths_m.get(1).copied().unwrap_or(f64::NAN);
    let speeds = grid.speed_m_s.chunks(3).filter_map(|row| row.get(1).copied()).collect();
    Ok((z, speeds))
}

/// The value of the ascending order statistic at fraction `p` of `values` by nearest rank (as
/// `octcd currents`' p95): the ⌈p n⌉-th smallest. NaN for no value.
pub(super) fn nearest_rank(values: &[f64], p: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut sorted = values.to_vec();
    let rank = ((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    let (_, value, _) = sorted.select_nth_unstable_by(rank - 1, f64::total_cmp);
    *value
}

/// v_r: the [`RATED_SPEED_PERCENTILE`] speed (nearest rank) at `depth_m` over the record of
/// `field`, m/s, interpolated between levels as the planners do; `None` when the field's
/// levels do not reach `depth_m`. For the default record at its nominal depth (50 m) it is
/// v_r,FL of docs/model.md §12.
pub fn rated_speed_m_s(field: &CurrentField, depth_m: f64) -> Option<f64> {
    let bins = &field.bin_depths_m;
    let (first, last) = (*bins.first()?, *bins.last()?);
    if !(first..=last).contains(&depth_m) {
        return None;
    }
    let mut c = Constants::default();
    // A band from depth_m down (or up, at the deepest level): its first (last) planning depth
    // is depth_m itself.
    let (band, index) = if depth_m < last { ((depth_m, last), 0) } else { ((first, depth_m), 1) };
    (c.min_depth_m, c.max_depth_m) = band;
    let grid = SpeedGrid::new(field, &c, 2).ok()?;
    let speeds: Vec<f64> =
        grid.speed_m_s.chunks(2).filter_map(|row| row.get(index).copied()).collect();
    Some(nearest_rank(&speeds, RATED_SPEED_PERCENTILE))
}
