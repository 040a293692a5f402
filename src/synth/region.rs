//! A synthetic region around the site (docs/model.md §10, "A synthetic region"): the same
//! regional processes drive a regular latitude–longitude grid of water columns, shaped like
//! the Florida Strait (`octcd synth --region`).
//!
//! A column at cross-stream distance `x` from the site (east positive, in jet half-widths)
//! and `n` km north of it sees
//!
//! ```text
//! J(t)   = (U + sigma_U m_u(t)) exp(-(lambda m_x(t - n / c) - x)^2)   the axis meanders as a whole
//! z_c(t) = Z exp(g x) exp(sigma_z m_z(t)) + eta(t)                     the core deepens eastward
//! seabed = H + s j,  j the grid columns east of the site              the seabed shoals westward
//! ```
//!
//! with the tides, noise, heave and near-inertial current of the site everywhere, and no
//! speed below the seabed. At the site (`x = 0`, `n = 0`) every term is the single-column
//! record's, bit for bit: the site column of the region is `octcd synth`'s record, to the
//! packing's 0.5 mm/s, down to the site's seabed (325 m, `Constants::seabed_depth_m`); the
//! record's bins from 330 to 400 m, below that seabed, are missing.

use super::{BIN_COUNT, Column, Regional, SynthError, SynthSettings};
use crate::currents::PackedSpeedGrid;
use crate::model::Constants;

/// Spacing of the grid in latitude and longitude (degrees): 0.04°, 4.0 km east–west and
/// 4.4 km north–south at 26°N, a few columns across the jet's half-width (this project's
/// choice, near HYCOM's 1/25° grid).
pub const GRID_SPACING_DEG: f64 = 0.04;

/// Default grid: 11 × 11 columns, 0.4° (40 km) square around the site.
pub const DEFAULT_GRID: GridSize = GridSize { rows: 11, columns: 11 };

/// Most rows, and most columns, of a grid.
pub const MAX_GRID_SIDE: usize = 201;

/// Most cells (steps × 79 bins × rows × columns) of a region: 200 million, 400 MB of packed
/// speeds; with the encoder's copies and the encoded file the peak is about 10 bytes a cell
/// (measured, docs/cli.md `synth --region`), 2 GB. At 30 hourly days (56 880 cells a column)
/// that is 3516 columns, a 59 × 59 grid, so the 50 × 50 region of the sweep's benchmark fits;
/// an 11 × 11 grid is 6.9 million cells (14 MB).
pub const MAX_REGION_CELLS: u64 = 200_000_000;

/// E-folding half-width of the jet across the stream (km): the Florida Current is about 80 km
/// wide in the Strait (docs/model.md §10); this project's choice.
pub const JET_HALF_WIDTH_KM: f64 = 25.0;

/// Eastward deepening of the core: `g` in `Z exp(g x)`, per jet half-width. The Florida
/// Current's fastest water is shallow over the western slope and deeper towards the Strait's
/// axis; with 0.4 the median core is 35 m one half-width west of the site and 78 m one east
/// (this project's choice).
pub const CORE_DEPTH_LOG_SLOPE: f64 = 0.4;

/// Speed at which the lateral meanders travel downstream (northward), km/h: 40 km/day, as
/// the Florida Current's frontal meanders (this project's choice).
pub const MEANDER_SPEED_KM_H: f64 = 40.0 / 24.0;

/// Westward shoaling of the seabed (m per grid spacing, 0.04° of longitude, so 1875 m per
/// degree): the seabed is 325 m at the site, 100 m (shallower than the 150 m bottom of the
/// band) three columns west and above the top bin (land) five columns west; eastward it
/// deepens the same way (this project's choice; past the deepest bin, 400 m, it changes
/// nothing in the file).
pub const SEABED_SLOPE_M_PER_NODE: f64 = 75.0;

/// Kilometres per degree of latitude (mean Earth radius 6371.0088 km, IUGG), as the reader's
/// distances.
const KM_PER_DEG: f64 = 6371.0088 * std::f64::consts::PI / 180.0;

/// The size of a region's grid, `ROWSxCOLS` (`--grid`): rows of latitude, columns of
/// longitude, each 1 to [`MAX_GRID_SIDE`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GridSize {
    /// Rows (latitudes).
    pub rows: usize,
    /// Columns (longitudes).
    pub columns: usize,
}

impl std::str::FromStr for GridSize {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        let expected = || {
            format!(
                "expected ROWSxCOLS, two whole numbers from 1 to {MAX_GRID_SIDE} (e.g. 11x11), got `{}`",
                crate::input::echo(text)
            )
        };
        let (rows, columns) = text.split_once(['x', 'X']).ok_or_else(expected)?;
        let side = |part: &str| match part.trim().parse::<usize>() {
            Ok(n) if (1..=MAX_GRID_SIDE).contains(&n) => Ok(n),
            _ => Err(expected()),
        };
        Ok(GridSize { rows: side(rows)?, columns: side(columns)? })
    }
}

impl std::fmt::Display for GridSize {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}x{}", self.rows, self.columns)
    }
}

/// A coordinate of the grid: `centre + offset × spacing`, rounded to the microdegree so it
/// reads as a decimal; the centre node is the site's coordinate exactly.
fn node_deg(centre_deg: f64, offset: isize) -> f64 {
    let raw = centre_deg + offset as f64 * GRID_SPACING_DEG;
    (raw * 1e6).round() / 1e6
}

/// Seabed depth (m, positive down) `offset` grid columns east of the site (west if negative):
/// [`SEABED_SLOPE_M_PER_NODE`] a column from the site's `Constants::seabed_depth_m`, in whole
/// metres so a bin on the seabed is not lost to rounding.
pub fn seabed_depth_m(offset: isize) -> f64 {
    Constants::default().seabed_depth_m + SEABED_SLOPE_M_PER_NODE * offset as f64
}

/// Checks `settings` and `grid` and returns the region's steps and cells (steps × bins × rows ×
/// columns): a grid side outside 1 to [`MAX_GRID_SIDE`], or more cells than
/// [`MAX_REGION_CELLS`], is refused.
pub fn region_cells(settings: &SynthSettings, grid: GridSize) -> Result<(usize, u64), SynthError> {
    let (steps, _) = settings.plan()?;
    let GridSize { rows, columns } = grid;
    if !(1..=MAX_GRID_SIDE).contains(&rows) || !(1..=MAX_GRID_SIDE).contains(&columns) {
        return Err(SynthError::GridSide { grid, max: MAX_GRID_SIDE });
    }
    // At most 100 000 × 79 × 201 × 201: far inside a u64.
    let cells = [BIN_COUNT, rows, columns].iter().fold(steps as u64, |n, &k| n * k as u64);
    if cells > MAX_REGION_CELLS {
        return Err(SynthError::RegionTooLarge { steps, grid, cells, max: MAX_REGION_CELLS });
    }
    Ok((steps, cells))
}

/// Generates the region of `settings` on a `grid` centred on the site (module documentation):
/// speeds below the seabed are missing. The site is node (rows / 2, columns / 2). The size is
/// checked against [`MAX_REGION_CELLS`] before anything is allocated.
pub fn generate_region(
    settings: &SynthSettings,
    grid: GridSize,
) -> Result<PackedSpeedGrid, SynthError> {
    let (steps, cells) = region_cells(settings, grid)?;
    let GridSize { rows, columns } = grid;
    let p = settings.profile.parameters();
    let (site_lat, site_lon) = (p.latitude_deg, super::LONGITUDE_DEG);
    let lat_deg: Vec<f64> =
        (0..rows).map(|i| node_deg(site_lat, i as isize - (rows / 2) as isize)).collect();
    let lon_offsets: Vec<isize> =
        (0..columns).map(|j| j as isize - (columns / 2) as isize).collect();
    let lon_deg: Vec<f64> = lon_offsets.iter().map(|&j| node_deg(site_lon, j)).collect();
    // Row-major (lat, lon), as the file's last two dimensions.
    let mut nodes = Vec::with_capacity(rows * columns);
    for &lat in &lat_deg {
        let km_per_deg_lon = KM_PER_DEG * lat.to_radians().cos();
        for (&lon, &offset) in lon_deg.iter().zip(&lon_offsets) {
            let cross_stream = (lon - site_lon) * km_per_deg_lon / JET_HALF_WIDTH_KM;
            let column = Column {
                cross_stream,
                core_depth_factor: (CORE_DEPTH_LOG_SLOPE * cross_stream).exp(),
                meander_delay_h: (lat - site_lat) * KM_PER_DEG / MEANDER_SPEED_KM_H,
            };
            nodes.push((column, seabed_depth_m(offset)));
        }
    }

    let mut regional = Regional::new(settings, &p)?;
    let mut time_labels = Vec::with_capacity(steps);
    let mut times_h = Vec::with_capacity(steps);
    let mut packed_speed = vec![0_i16; cells as usize];
    let mut speeds = vec![0.0; BIN_COUNT];
    let per_step = BIN_COUNT * nodes.len();
    for k in 0..steps {
        let step = regional.step(k);
        let block = &mut packed_speed[k * per_step..(k + 1) * per_step];
        for (n, (column, seabed_m)) in nodes.iter().enumerate() {
            step.column(column, &mut speeds);
            for (i, (&v, z)) in speeds.iter().zip(&step.regional.bin_depths_m).enumerate() {
                let value = (z <= seabed_m).then_some(v);
                block[i * nodes.len() + n] = PackedSpeedGrid::pack(value);
            }
        }
        time_labels.push(step.label);
        times_h.push(step.t_h);
    }
    Ok(PackedSpeedGrid {
        time_labels,
        times_h,
        bin_depths_m: regional.bin_depths_m,
        lat_deg,
        lon_deg,
        packed_speed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::currents::SPEED_FILL;

    #[test]
    fn grid_sizes_parse_and_refuse_with_the_expected_form() {
        assert_eq!("11x11".parse(), Ok(GridSize { rows: 11, columns: 11 }));
        assert_eq!("3X201".parse(), Ok(GridSize { rows: 3, columns: 201 }));
        for bad in ["0x5", "5", "5x0", "202x1", "x", "5x5x5", "-1x3", ""] {
            let e = bad.parse::<GridSize>().unwrap_err();
            assert!(e.contains("ROWSxCOLS"), "{bad}: {e}");
        }
    }

    #[test]
    fn the_centre_node_is_the_site_and_the_nodes_are_decimals() {
        let p = SynthSettings::default().profile.parameters();
        assert_eq!(node_deg(p.latitude_deg, 0), 26.09);
        assert_eq!(node_deg(super::super::LONGITUDE_DEG, 0), -79.80);
        assert_eq!(node_deg(-79.80, -3), -79.92);
        assert_eq!(node_deg(26.09, 5), 26.29);
        assert_eq!(seabed_depth_m(0), 325.0);
        assert_eq!(seabed_depth_m(-3), 100.0);
        assert!(seabed_depth_m(-2) > 150.0);
        assert!(seabed_depth_m(-5) < 10.0, "land");
    }

    #[test]
    fn a_region_too_large_is_refused_before_it_is_made() {
        let settings = SynthSettings::default();
        let grid = GridSize { rows: 60, columns: 60 };
        match generate_region(&settings, grid) {
            Err(SynthError::RegionTooLarge { steps: 720, cells, .. }) => {
                assert_eq!(cells, 720 * 79 * 3600)
            }
            other => panic!("{other:?}"),
        }
        let grid = GridSize { rows: 0, columns: 3 };
        assert!(matches!(generate_region(&settings, grid), Err(SynthError::GridSide { .. })));
    }

    #[test]
    fn the_site_column_is_the_record_and_deep_bins_west_are_missing() {
        let settings = SynthSettings { days: 2.0, ..SynthSettings::default() };
        let grid = GridSize { rows: 3, columns: 7 };
        let region = generate_region(&settings, grid).unwrap();
        let field = super::super::generate(&settings).unwrap();
        assert_eq!(region.time_labels, field.time_labels);
        assert_eq!(region.times_h, field.times_h);
        let (steps, bins, nodes) = (field.steps(), BIN_COUNT, 21);
        assert_eq!(region.packed_speed.len(), steps * bins * nodes);
        let at = |k: usize, i: usize, row: usize, col: usize| {
            region.packed_speed[(k * bins + i) * nodes + row * 7 + col]
        };
        // The site's seabed is 325 m: the record's bins above it, none below.
        for k in 0..steps {
            for (i, (&v, &z)) in field.speeds_at(k).iter().zip(&field.bin_depths_m).enumerate() {
                let want = PackedSpeedGrid::pack((z <= 325.0).then_some(v));
                assert_eq!(at(k, i, 1, 3), want, "step {k} bin {i}");
            }
        }
        // Column 0 is three spacings west: seabed 100 m, so bins from 105 m are missing.
        let bin_100 = region.bin_depths_m.iter().position(|&z| z == 100.0).unwrap();
        for k in 0..steps {
            assert_ne!(at(k, bin_100, 1, 0), SPEED_FILL);
            assert_eq!(at(k, bin_100 + 1, 1, 0), SPEED_FILL);
        }
    }
}
