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
    /// The bins do not reach the operating band.
    #[error(
        "the depth bins span {shallowest_m}–{deepest_m} m and do not cover the operating band \
         {min_depth_m}–{max_depth_m} m"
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
        let mut speed_m_s = Vec::with_capacity(field.steps() * depth_count);
        for k in 0..field.steps() {
            let v = field.speeds_at(k);
            speed_m_s.extend(stencil.iter().map(|&(i, w)| w * v[i] + (1.0 - w) * v[i + 1]));
        }
        Ok(SpeedGrid { depths_m, dt_h: field.dt_h, speed_m_s })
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
}

/// The envelope rule of one design (docs/model.md §5, §11): a cell is allowed when its fill
/// fraction is within the tanks' bounds and its depth below the cable's reach.
struct Envelope<'c> {
    constants: &'c Constants,
    fill_per_speed_s_per_m: f64,
    reach_top_m: f64,
    fill_bounds: (f64, f64),
}

impl<'c> Envelope<'c> {
    fn new(constants: &'c Constants, design: &Design) -> Envelope<'c> {
        Envelope {
            constants,
            fill_per_speed_s_per_m: constants.fill_per_speed(design).0,
            reach_top_m: constants.reach_top_depth_m(design),
            fill_bounds: constants.fill_bounds(design.tank_volume_m3()),
        }
    }

    /// The fill fraction of the cell at speed `v` (m/s) and depth `z` (m), and whether the
    /// rule allows it.
    fn cell(&self, v: f64, z: f64) -> (f64, bool) {
        let b = self.constants.fill_fraction_with(self.fill_per_speed_s_per_m, v, z);
        let (lo, hi) = self.fill_bounds;
        (b, lo <= b && b <= hi && z >= self.reach_top_m)
    }
}

impl<'g> Cells<'g> {
    /// The number of steps of `grid` out of the envelope for `design` (no cell is allowed),
    /// decided as [`Cells::new`] decides it, without building the cells.
    pub fn count_out_of_envelope(
        grid: &SpeedGrid,
        constants: &Constants,
        design: &Design,
    ) -> usize {
        let envelope = Envelope::new(constants, design);
        let n = grid.depth_count();
        (0..grid.steps())
            .filter(|&k| {
                let row = &grid.speed_m_s[k * n..(k + 1) * n];
                !row.iter().zip(&grid.depths_m).any(|(&v, &z)| envelope.cell(v, z).1)
            })
            .count()
    }

    /// Builds the cells of `design` on `grid`.
    pub fn new(grid: &'g SpeedGrid, constants: &Constants, design: &Design) -> Cells<'g> {
        let n = grid.depth_count();
        let steps = grid.steps();
        let c = constants;
        let power_kw_per_v3 = c.rotor_power_per_speed_cubed_kw(design.rotor_diameter_m());
        let (kappa1, dkappa1) = c.fill_per_speed(design);
        let envelope = Envelope::new(c, design);

        let mut p_oct_kw = Vec::with_capacity(steps * n);
        let mut fill_fraction = Vec::with_capacity(steps * n);
        let mut allowed = Vec::with_capacity(steps * n);
        let mut in_envelope = Vec::with_capacity(steps);
        for k in 0..steps {
            let v_row = &grid.speed_m_s[k * n..(k + 1) * n];
            let first = fill_fraction.len();
            for (&v, &z) in v_row.iter().zip(&grid.depths_m) {
                let (b, allows) = envelope.cell(v, z);
                fill_fraction.push(b);
                allowed.push(allows);
                p_oct_kw.push((power_kw_per_v3 * v * v * v).min(design.generator_rating_kw()));
            }
            let inside = allowed[first..].iter().any(|&a| a);
            in_envelope.push(inside);
            if !inside {
                allowed[first..].fill(true);
                p_oct_kw[first..].fill(0.0);
            }
        }

        let fill_slew_limit = c.fill_slew_limit(grid.dt_h);
        let fill_range = |k: usize| {
            let row = (k * n)..((k + 1) * n);
            fill_fraction[row.clone()]
                .iter()
                .zip(&allowed[row])
                .filter(|&(_, &a)| a)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (&b, _)| {
                    (lo.min(b), hi.max(b))
                })
        };
        let ranges: Vec<(f64, f64)> = (0..steps).map(fill_range).collect();
        let slew_may_bind = (0..steps)
            .map(|k| {
                k > 0 && {
                    let ((lo0, hi0), (lo1, hi1)) = (ranges[k - 1], ranges[k]);
                    (hi1 - lo0).max(hi0 - lo1) > fill_slew_limit
                }
            })
            .collect();

        let zeta = c.pump_energy_full_change_kwh;
        let mut change_pump_kw = vec![0.0; n * n];
        for (to, &z_to) in grid.depths_m.iter().enumerate() {
            for (from, &z_from) in grid.depths_m.iter().enumerate() {
                let dz = z_to - z_from;
                if dz < 0.0 {
                    change_pump_kw[to * n + from] = zeta * c.fill_per_depth_per_m * dz / grid.dt_h;
                }
            }
        }

        Cells {
            grid,
            design: *design,
            steps,
            p_oct_kw,
            fill_fraction,
            allowed,
            in_envelope,
            fill_slew_limit,
            slew_may_bind,
            hold_pump_kw_per_m_s: zeta * kappa1 / grid.dt_h,
            fill_per_speed_s_per_m: kappa1,
            fill_per_speed_gradient: dkappa1,
            hold_pump_gradient: dkappa1 * (zeta / grid.dt_h),
            change_pump_kw,
        }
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
