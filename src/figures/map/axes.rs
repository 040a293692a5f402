//! The grid's axes: each cell's edges, the degrees and hemispheres of the ticks and lists,
//! and the checks of the centres.

use super::FIG;
use crate::figures::FigureError;
use crate::figures::heatmap::cell_edges;

/// The size of a single cell's side, degrees, when neither axis has a spacing.
const SINGLE_CELL_DEG: f64 = 0.1;

/// `v` degrees with its hemisphere, `decimals` decimals: `26.09°N`, `79.80°W`, `0°`.
pub(super) fn degrees(v: f64, decimals: usize, positive: char, negative: char) -> String {
    hemisphere(&format!("{:.decimals$}", v.abs()), v, positive, negative)
}

/// A longitude in (-180, 180]: 280°E is 80°W.
pub(super) fn wrapped_lon(lon_deg: f64) -> f64 {
    if lon_deg > -180.0 && lon_deg <= 180.0 {
        return lon_deg; // as given, without the rounding of a round trip
    }
    let w = lon_deg.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
}

/// The fewest decimals (at most 4) that write every centre exactly: 26.09 needs 2.
pub(super) fn coordinate_decimals(centres: &[f64]) -> usize {
    let exact = |d: usize| {
        centres.iter().all(|c| {
            let shown: f64 = format!("{c:.d$}").parse().unwrap_or(f64::NAN);
            (shown - c).abs() <= 1e-7
        })
    };
    (0..=4).find(|&d| exact(d)).unwrap_or(4)
}

/// The spacings between consecutive centres, absolute, degrees.
fn spacings(centres: &[f64]) -> Vec<f64> {
    centres.windows(2).map(|w| (w[1] - w[0]).abs()).collect()
}

/// The spacing if every step is the same (to 1e-6 of it), for the note.
pub(super) fn uniform_spacing(centres: &[f64]) -> Option<f64> {
    let s = spacings(centres);
    let first = *s.first()?;
    s.iter().all(|d| (d - first).abs() <= 1e-6 * first).then_some(first)
}

/// The cells' edges along one axis, in the centres' order: halfway between centres, the outer
/// ones half a spacing out; a single centre is `single_deg` wide.
pub(super) fn edges(centres: &[f64], single_deg: f64) -> Vec<f64> {
    if centres.len() == 1 {
        let c = centres[0];
        vec![c - single_deg / 2.0, c + single_deg / 2.0]
    } else {
        cell_edges(centres)
    }
}

/// The width of a lone row or column: the other axis' smallest spacing, else a fixed size.
pub(super) fn single_width(other: &[f64]) -> f64 {
    spacings(other)
        .into_iter()
        .fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.min(d))))
        .unwrap_or(SINGLE_CELL_DEG)
}

/// A grid axis is finite and strictly ascending or strictly descending.
pub(super) fn check_axis(name: &str, centres: &[f64]) -> Result<(), FigureError> {
    let finite = centres.iter().all(|c| c.is_finite());
    let up = centres.windows(2).all(|w| w[1] > w[0]);
    let down = centres.windows(2).all(|w| w[1] < w[0]);
    if finite && (up || down) {
        Ok(())
    } else {
        Err(FigureError::Invalid {
            figure: FIG,
            message: format!("the {name} must be finite and strictly ascending or descending"),
        })
    }
}

/// `shown` (a magnitude) with the hemisphere of `v`'s sign; none at 0.
pub(super) fn hemisphere(shown: &str, v: f64, positive: char, negative: char) -> String {
    let zero = shown.chars().all(|c| c == '0' || c == '.');
    match () {
        _ if zero => format!("{shown}°"),
        _ if v > 0.0 => format!("{shown}°{positive}"),
        _ => format!("{shown}°{negative}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degrees_name_their_hemisphere() {
        assert_eq!(degrees(26.09, 2, 'N', 'S'), "26.09°N");
        assert_eq!(degrees(-79.8, 1, 'E', 'W'), "79.8°W");
        assert_eq!(degrees(0.0, 1, 'E', 'W'), "0.0°");
        assert_eq!(degrees(-0.001, 1, 'N', 'S'), "0.0°");
        assert_eq!(wrapped_lon(280.2), 280.2 - 360.0);
        assert_eq!(wrapped_lon(-79.8), -79.8);
        assert_eq!(wrapped_lon(180.0), 180.0);
        assert_eq!(wrapped_lon(-180.0), 180.0);
        assert_eq!(wrapped_lon(-540.5), 179.5);
        assert_eq!(hemisphere("79.8", -79.8, 'E', 'W'), "79.8°W");
    }

    #[test]
    fn edges_lie_halfway_and_half_a_spacing_out() {
        assert_eq!(edges(&[1.0, 2.0, 4.0], 0.1), vec![0.5, 1.5, 3.0, 5.0]);
        assert_eq!(edges(&[4.0, 2.0], 0.1), vec![5.0, 3.0, 1.0]);
        assert_eq!(edges(&[26.0], 0.04), vec![25.98, 26.02]);
        assert_eq!(single_width(&[1.0, 1.5, 1.75]), 0.25);
        assert_eq!(single_width(&[3.0]), SINGLE_CELL_DEG);
    }

    #[test]
    fn coordinates_keep_the_decimals_they_need() {
        assert_eq!(coordinate_decimals(&[25.89, 25.93, 26.1]), 2);
        assert_eq!(coordinate_decimals(&[-80.0, -79.5]), 1);
        assert_eq!(coordinate_decimals(&[1.0 / 3.0]), 4);
        assert_eq!(uniform_spacing(&[26.0, 26.04, 26.08]), Some(26.04 - 26.0));
        assert_eq!(uniform_spacing(&[26.0, 26.04, 26.1]), None);
    }
}
