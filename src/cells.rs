//! The depth-time grid of cells (docs/model.md §4–§6): what one design can do at each depth and step.
//!
//! [`SpeedGrid`] holds what does not depend on the design (speeds at the planning depths); a
//! [`Cells`] adds what does (power, fill fraction, the envelope rule) and the move costs, all as
//! flat per-step arrays so the planners' recursions touch nothing else.

use crate::field::CurrentField;
use crate::model::{Constants, Design, DesignVector};

/// Current speeds interpolated to the planning depth grid (docs/model.md §4).
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedGrid {
    /// Planning depths z_j, m, evenly spaced from z_min to z_max inclusive.
    pub depths_m: Vec<f64>,
    /// Time step, h.
    pub dt_h: f64,
    /// Speed v_kj, m/s, row-major `[step * depths + j]`.
    pub speed_m_s: Vec<f64>,
}

/// Why a current field cannot be put on a depth grid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GridError {
    /// Fewer than two planning depths.
    #[error("the depth grid needs at least 2 depths, got {0}")]
    TooFewDepths(usize),
    /// A single-depth field, which has no band to plan in.
    #[error(
        "a single-depth record (at {} m) has no band of depths to plan in; {}",
        crate::input::approx(*.0),
        crate::field::HOLD_HINT
    )]
    SingleDepth(f64),
    /// A depth to hold outside the bins.
    #[error(
        "the depth {} m to hold is outside the data, {}",
        crate::input::approx(*held_m),
        match shallowest_m == deepest_m {
            true => format!("a single-depth record at {} m", crate::input::approx(*shallowest_m)),
            false => format!(
                "whose bins span {}–{} m",
                crate::input::approx(*shallowest_m),
                crate::input::approx(*deepest_m)
            ),
        }
    )]
    HeldOutside {
        /// The depth held, m.
        held_m: f64,
        /// Shallowest bin, m.
        shallowest_m: f64,
        /// Deepest bin, m.
        deepest_m: f64,
    },
    /// The bins do not reach the operating band.
    #[error(
        "the depth bins span {}–{} m and do not cover the operating band {}–{} m",
        crate::input::approx(*shallowest_m),
        crate::input::approx(*deepest_m),
        crate::input::number(*min_depth_m),
        crate::input::number(*max_depth_m)
    )]
    BandNotCovered {
        /// Shallowest bin, m.
        shallowest_m: f64,
        /// Deepest bin, m.
        deepest_m: f64,
        /// z_min, m.
        min_depth_m: f64,
        /// z_max, m.
        max_depth_m: f64,
    },
}

impl SpeedGrid {
    /// Interpolates `field` linearly between neighbouring bins at `depth_count` depths evenly
    /// spaced over [z_min, z_max] (paper: 17 depths, 6.25 m apart).
    pub fn new(
        field: &CurrentField,
        constants: &Constants,
        depth_count: usize,
    ) -> Result<SpeedGrid, GridError> {
        if depth_count < 2 {
            return Err(GridError::TooFewDepths(depth_count));
        }
        let (z_min, z_max) = (constants.min_depth_m, constants.max_depth_m);
        let bins = &field.bin_depths_m;
        if let [only] = bins.as_slice() {
            return Err(GridError::SingleDepth(*only));
        }
        let (shallowest_m, deepest_m) = (bins[0], bins[bins.len() - 1]);
        if shallowest_m > z_min || deepest_m < z_max {
            return Err(GridError::BandNotCovered {
                shallowest_m,
                deepest_m,
                min_depth_m: z_min,
                max_depth_m: z_max,
            });
        }
        let depths_m: Vec<f64> = (0..depth_count)
            .map(|j| z_min + (z_max - z_min) * j as f64 / (depth_count - 1) as f64)
            .collect();
        Ok(SpeedGrid::interpolated(field, depths_m))
    }

    /// The grid of one depth, `held_m`, of `--planner hold` (docs/model.md §7, "The
    /// fixed-depth evaluation"): a single-depth field's own speeds at its depth, else the
    /// field interpolated linearly between the two bins around `held_m`, which must lie
    /// within the bins. Only the fixed-depth evaluation plans on it: the other planners need
    /// at least 2 depths ([`SpeedGrid::new`]).
    pub fn held(field: &CurrentField, held_m: f64) -> Result<SpeedGrid, GridError> {
        let bins = &field.bin_depths_m;
        let (shallowest_m, deepest_m) = (bins[0], bins[bins.len() - 1]);
        if !(shallowest_m <= held_m && held_m <= deepest_m) {
            return Err(GridError::HeldOutside { held_m, shallowest_m, deepest_m });
        }
        if bins.len() == 1 {
            let speed_m_s = field.speed_m_s.clone();
            return Ok(SpeedGrid { depths_m: vec![held_m], dt_h: field.dt_h, speed_m_s });
        }
        Ok(SpeedGrid::interpolated(field, vec![held_m]))
    }

    /// `field` (of at least 2 bins) interpolated linearly between neighbouring bins at
    /// `depths_m`, each within the bins.
    fn interpolated(field: &CurrentField, depths_m: Vec<f64>) -> SpeedGrid {
        let bins = &field.bin_depths_m;
        // For each planning depth: the bin below which it lies and the weight of that bin.
        let stencil: Vec<(usize, f64)> = depths_m
            .iter()
            .map(|&z| {
                let upper = bins.partition_point(|&b| b < z).clamp(1, bins.len() - 1);
                let lower = upper - 1;
                let w = (bins[upper] - z) / (bins[upper] - bins[lower]);
                (lower, w)
            })
            .collect();
        let mut speed_m_s = Vec::with_capacity(field.steps() * depths_m.len());
        for k in 0..field.steps() {
            let v = field.speeds_at(k);
            speed_m_s.extend(stencil.iter().map(|&(i, w)| w * v[i] + (1.0 - w) * v[i + 1]));
        }
        SpeedGrid { depths_m, dt_h: field.dt_h, speed_m_s }
    }

    /// Number of time steps K.
    pub fn steps(&self) -> usize {
        self.speed_m_s.len() / self.depths_m.len()
    }

    /// Number of planning depths n_z.
    pub fn depth_count(&self) -> usize {
        self.depths_m.len()
    }
}

/// Everything the planners need for one design on one speed grid (docs/model.md §5–§6).
///
/// Arrays are row-major `[step * depths + j]`. In a step out of the envelope every cell is
/// allowed and `p_oct_kw` is 0 there.
#[derive(Debug, Clone, PartialEq)]
pub struct Cells<'g> {
    /// The speeds and depths these cells were built on.
    pub grid: &'g SpeedGrid,
    /// The design these cells belong to.
    pub design: Design,
    /// Number of time steps K.
    pub steps: usize,
    /// Generated power g_kj, kW: min(½ rho pi (d/2)² cp v³, Pg), and 0 out of the envelope.
    pub p_oct_kw: Vec<f64>,
    /// Fill fraction B_kj needed to hold the cell.
    pub fill_fraction: Vec<f64>,
    /// Whether the envelope rule lets the turbine occupy the cell: its fill fraction within the
    /// tanks' bounds and its depth within the cable's reach (z >= H - L, docs/model.md §11).
    pub allowed: Vec<bool>,
    /// Whether step k is in the envelope (some cell is feasible).
    pub in_envelope: Vec<bool>,
    /// Largest fill-fraction change allowed between two steps: Bdot_max dt 3600.
    pub fill_slew_limit: f64,
    /// Whether the slew limit can forbid some move into step k (never at k = 0). Lets the
    /// recursion skip the check where it cannot bind, which is every step at hourly data.
    pub slew_may_bind: Vec<bool>,
    /// P_HD per unit speed increase, kW/(m/s): zeta kappa1 / dt.
    pub hold_pump_kw_per_m_s: f64,
    /// The design's fill fraction per speed change kappa1, s/m ([`Constants::fill_per_speed`]).
    pub fill_per_speed_s_per_m: f64,
    /// d kappa1 / d(design), s/m per unit of each component.
    pub fill_per_speed_gradient: DesignVector,
    /// d(hold_pump_kw_per_m_s) / d(design): zeta (d kappa1/d design) / dt.
    pub hold_pump_gradient: DesignVector,
    /// P_CD of each move, kW, indexed `[to * depths + from]`: zeta kappa2 dz / dt when rising.
    pub change_pump_kw: Vec<f64>,
    /// The constants `fill_fraction` was computed with (kappa1, B_eq, v_eq, kappa2, z_eq, as
    /// bits), so that [`Cells::rebuild`] computes it again only when one of them changes.
    fill_key: [u64; 5],
}

/// The envelope rule (docs/model.md §5, §11): a cell of fill fraction `b` at depth `z` (m) may
/// be occupied when `b` is within the tanks' bounds `fill` and `z` is below the cable's reach
/// `reach_top_m`.
#[inline]
fn allows(b: f64, z: f64, fill: (f64, f64), reach_top_m: f64) -> bool {
    fill.0 <= b && b <= fill.1 && z >= reach_top_m
}

impl<'g> Cells<'g> {
    /// The number of steps of `grid` out of the envelope for `design` (no cell may be
    /// occupied), decided as [`Cells::new`] decides it, without building the cells.
    pub fn count_out_of_envelope(grid: &SpeedGrid, c: &Constants, design: &Design) -> usize {
        let (kappa1, _) = c.fill_per_speed(design);
        let (fill, reach_top_m) =
            (c.fill_bounds(design.tank_volume_m3()), c.reach_top_depth_m(design));
        let n = grid.depth_count();
        let inside = |v_row: &[f64]| {
            v_row
                .iter()
                .zip(&grid.depths_m)
                .any(|(&v, &z)| allows(c.fill_fraction_with(kappa1, v, z), z, fill, reach_top_m))
        };
        grid.speed_m_s.chunks_exact(n).filter(|v_row| !inside(v_row)).count()
    }

    /// Builds the cells of `design` on `grid`.
    pub fn new(grid: &'g SpeedGrid, constants: &Constants, design: &Design) -> Cells<'g> {
        let mut cells = Cells {
            grid,
            design: *design,
            steps: grid.steps(),
            p_oct_kw: Vec::new(),
            fill_fraction: Vec::new(),
            allowed: Vec::new(),
            in_envelope: Vec::new(),
            fill_slew_limit: 0.0,
            slew_may_bind: Vec::new(),
            hold_pump_kw_per_m_s: 0.0,
            fill_per_speed_s_per_m: f64::NAN,
            fill_per_speed_gradient: DesignVector::zeros(),
            hold_pump_gradient: DesignVector::zeros(),
            change_pump_kw: Vec::new(),
            fill_key: [0; 5],
        };
        cells.rebuild(constants, design);
        cells
    }

    /// Makes these cells those of `design` on the same grid, in place: the arrays are reused
    /// (a year of cells is 2.5 MB, which a fresh allocation touches page by page), and the
    /// fill fractions, which depend on the design only through kappa1, are kept when kappa1 is
    /// the same. The result equals [`Cells::new`]'s.
    pub fn rebuild(&mut self, constants: &Constants, design: &Design) {
        let grid = self.grid;
        let (n, steps) = (grid.depth_count(), grid.steps());
        let c = constants;
        let power_kw_per_v3 = c.rotor_power_per_speed_cubed_kw(design.rotor_diameter_m());
        let rating_kw = design.generator_rating_kw();
        let (kappa1, dkappa1) = c.fill_per_speed(design);
        let reach_top_m = c.reach_top_depth_m(design);
        let (fill_lo, fill_hi) = c.fill_bounds(design.tank_volume_m3());
        let cells = steps * n;
        self.design = *design;
        self.steps = steps;
        self.p_oct_kw.resize(cells, 0.0);
        self.allowed.resize(cells, false);
        self.in_envelope.resize(steps, false);
        self.slew_may_bind.resize(steps, false);
        let fill_key = [
            kappa1,
            c.nominal_fill_fraction,
            c.nominal_speed_m_s,
            c.fill_per_depth_per_m,
            c.nominal_depth_m,
        ]
        .map(f64::to_bits);
        if self.fill_fraction.len() != cells || self.fill_key != fill_key {
            self.fill_key = fill_key;
            self.fill_fraction.resize(cells, 0.0);
            for (row, v_row) in
                self.fill_fraction.chunks_exact_mut(n).zip(grid.speed_m_s.chunks_exact(n))
            {
                for ((b, &v), &z) in row.iter_mut().zip(v_row).zip(&grid.depths_m) {
                    *b = c.fill_fraction_with(kappa1, v, z);
                }
            }
        }
        let rows = self
            .p_oct_kw
            .chunks_exact_mut(n)
            .zip(self.allowed.chunks_exact_mut(n))
            .zip(self.fill_fraction.chunks_exact(n))
            .zip(grid.speed_m_s.chunks_exact(n));
        for ((((p_row, a_row), b_row), v_row), inside) in rows.zip(self.in_envelope.iter_mut()) {
            let mut any = false;
            for ((((p, a), &b), &v), &z) in
                p_row.iter_mut().zip(a_row.iter_mut()).zip(b_row).zip(v_row).zip(&grid.depths_m)
            {
                let feasible = allows(b, z, (fill_lo, fill_hi), reach_top_m);
                *a = feasible;
                any |= feasible;
                *p = (power_kw_per_v3 * v * v * v).min(rating_kw);
            }
            *inside = any;
            if !any {
                a_row.fill(true);
                p_row.fill(0.0);
            }
        }

        let fill_slew_limit = c.fill_slew_limit(grid.dt_h);
        // The range of the occupiable cells' fill fractions of each step: the slew limit can
        // bind into step k only if two of them, one at k-1 and one at k, are farther apart.
        let mut previous = (f64::INFINITY, f64::NEG_INFINITY);
        let rows = self.fill_fraction.chunks_exact(n).zip(self.allowed.chunks_exact(n));
        for (k, (b_row, a_row)) in rows.enumerate() {
            let range = b_row
                .iter()
                .zip(a_row)
                .filter(|&(_, &a)| a)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (&b, _)| {
                    (lo.min(b), hi.max(b))
                });
            let ((lo0, hi0), (lo1, hi1)) = (previous, range);
            self.slew_may_bind[k] = k > 0 && (hi1 - lo0).max(hi0 - lo1) > fill_slew_limit;
            previous = range;
        }

        let zeta = c.pump_energy_full_change_kwh;
        self.change_pump_kw.resize(n * n, 0.0);
        for (to, &z_to) in grid.depths_m.iter().enumerate() {
            for (from, &z_from) in grid.depths_m.iter().enumerate() {
                let dz = z_to - z_from;
                self.change_pump_kw[to * n + from] =
                    if dz < 0.0 { zeta * c.fill_per_depth_per_m * dz / grid.dt_h } else { 0.0 };
            }
        }
        self.fill_slew_limit = fill_slew_limit;
        self.hold_pump_kw_per_m_s = zeta * kappa1 / grid.dt_h;
        self.fill_per_speed_s_per_m = kappa1;
        self.fill_per_speed_gradient = dkappa1;
        self.hold_pump_gradient = dkappa1 * (zeta / grid.dt_h);
    }

    /// Number of planning depths n_z.
    pub fn depth_count(&self) -> usize {
        self.grid.depth_count()
    }

    /// Flat index of cell (step, depth).
    #[inline]
    pub fn at(&self, step: usize, depth: usize) -> usize {
        step * self.grid.depth_count() + depth
    }

    /// P_HD of the move from depth `from` at step k-1 to depth `to` at step k, kW.
    #[inline]
    pub fn hold_pump_kw(&self, k: usize, from: usize, to: usize) -> f64 {
        let dv = self.grid.speed_m_s[self.at(k, to)] - self.grid.speed_m_s[self.at(k - 1, from)];
        self.hold_pump_kw_per_m_s * dv.max(0.0)
    }

    /// P_CD of the move from depth `from` to depth `to`, kW.
    #[inline]
    pub fn change_pump_kw(&self, from: usize, to: usize) -> f64 {
        self.change_pump_kw[to * self.grid.depth_count() + from]
    }

    /// Whether the move from depth `from` at step k-1 to `to` at step k keeps within the slew
    /// limit on the fill fraction.
    #[inline]
    pub fn within_slew(&self, k: usize, from: usize, to: usize) -> bool {
        let db = self.fill_fraction[self.at(k, to)] - self.fill_fraction[self.at(k - 1, from)];
        db.abs() <= self.fill_slew_limit
    }

    /// Number of steps out of the envelope.
    pub fn out_of_envelope_steps(&self) -> usize {
        self.in_envelope.iter().filter(|&&inside| !inside).count()
    }
}
