//! The cell model of docs/model.md §5–§6 written out again from the formulas, independently of
//! src/cells.rs and src/plan.rs: the fill, the envelope, the rotor power, the cost of a move and
//! the slew rule with its override. The brute forces of the exact planners (tests/planners.rs)
//! and of the soft DP (tests/soft.rs) enumerate paths over it.

use octcd::cells::SpeedGrid;
use octcd::model::{Constants, Design};

/// One instance (constants, design, grid) cell by cell.
pub struct CellModel<'a> {
    c: &'a Constants,
    design: &'a Design,
    grid: &'a SpeedGrid,
    /// Planning depths n_z.
    pub n: usize,
    /// Steps K.
    pub steps: usize,
    in_envelope: Vec<bool>,
}

/// `permitted[k][i][j]`: whether the move (k-1, i) -> (k, j) is permitted (k >= 1).
pub type Moves = Vec<Vec<Vec<bool>>>;

impl<'a> CellModel<'a> {
    pub fn new(c: &'a Constants, design: &'a Design, grid: &'a SpeedGrid) -> CellModel<'a> {
        let n = grid.depths_m.len();
        let steps = grid.speed_m_s.len() / n;
        let mut model = CellModel { c, design, grid, n, steps, in_envelope: Vec::new() };
        model.in_envelope = (0..steps).map(|k| (0..n).any(|j| model.feasible(k, j))).collect();
        model
    }

    /// v_kj, m/s.
    pub fn speed_m_s(&self, k: usize, j: usize) -> f64 {
        self.grid.speed_m_s[k * self.n + j]
    }

    /// z_j, m.
    pub fn depth_m(&self, j: usize) -> f64 {
        self.grid.depths_m[j]
    }

    /// The design's fill per speed change: kappa1 in proportion to the cable's length (§11).
    pub fn kappa1(&self) -> f64 {
        self.c.fill_per_speed_s_per_m * self.design.cable_length_m() / self.c.base_cable_length_m
    }

    /// The shallowest depth the cable reaches, H - L, m (§11).
    pub fn reach_m(&self) -> f64 {
        self.c.seabed_depth_m - self.design.cable_length_m()
    }

    /// The fill B_kj that holds depth j at step k (§5).
    pub fn fill(&self, k: usize, j: usize) -> f64 {
        let c = self.c;
        c.nominal_fill_fraction
            + self.kappa1() * (self.speed_m_s(k, j) - c.nominal_speed_m_s)
            + c.fill_per_depth_per_m * (self.depth_m(j) - c.nominal_depth_m)
    }

    /// The fill range of the design's tanks, (B_min, B_max) · ν/ν_b.
    pub fn fill_bounds(&self) -> (f64, f64) {
        let ratio = self.design.tank_volume_m3() / self.c.base_tank_volume_m3;
        (self.c.min_fill_fraction * ratio, self.c.max_fill_fraction * ratio)
    }

    /// Whether the tanks can hold cell (k, j) and the cable reaches it.
    pub fn feasible(&self, k: usize, j: usize) -> bool {
        let (lo, hi) = self.fill_bounds();
        let b = self.fill(k, j);
        lo <= b && b <= hi && self.depth_m(j) >= self.reach_m()
    }

    /// Whether step k has a feasible cell (otherwise it generates nothing and allows every
    /// depth).
    pub fn in_envelope(&self, k: usize) -> bool {
        self.in_envelope[k]
    }

    /// The rotor's power at cell (k, j) before the generator's cap, kW.
    pub fn rotor_kw(&self, k: usize, j: usize) -> f64 {
        let c = self.c;
        let area = std::f64::consts::PI * (self.design.rotor_diameter_m() / 2.0).powi(2);
        0.5 * c.water_density_kg_m3 * area * c.power_coefficient * self.speed_m_s(k, j).powi(3)
            / 1000.0
    }

    /// The design's generator rating, kW.
    pub fn generator_rating_kw(&self) -> f64 {
        self.design.generator_rating_kw()
    }

    /// The pumping power of the move (k-1, i) -> (k, j), P_HD + P_CD, kW (§6).
    pub fn move_cost_kw(&self, k: usize, i: usize, j: usize) -> f64 {
        let (c, dt_h) = (self.c, self.grid.dt_h);
        let dv = self.speed_m_s(k, j) - self.speed_m_s(k - 1, i);
        let dz = self.depth_m(j) - self.depth_m(i);
        let hold =
            if dv > 0.0 { c.pump_energy_full_change_kwh * self.kappa1() * dv / dt_h } else { 0.0 };
        let change = if dz < 0.0 {
            c.pump_energy_full_change_kwh * c.fill_per_depth_per_m * dz / dt_h
        } else {
            0.0
        };
        hold + change
    }

    /// Whether the move (k-1, i) -> (k, j) changes the fill within the slew limit.
    pub fn slew_ok(&self, k: usize, i: usize, j: usize) -> bool {
        let limit = self.c.max_fill_rate_per_s * self.grid.dt_h * 3600.0;
        (self.fill(k, j) - self.fill(k - 1, i)).abs() <= limit
    }

    /// The permitted moves between the cells `occupiable` allows, the slew override decided on
    /// the cells reached so far: a step with no move within the limit permits every move
    /// between occupiable cells. Returns the moves and the number of steps that used the
    /// override.
    pub fn permitted_moves(&self, occupiable: impl Fn(usize, usize) -> bool) -> (Moves, usize) {
        let n = self.n;
        let mut reached: Vec<bool> = (0..n).map(|j| occupiable(0, j)).collect();
        let mut permitted = vec![vec![vec![false; n]; n]; self.steps];
        let mut overrides = 0;
        for (k, moves) in permitted.iter_mut().enumerate().skip(1) {
            let within =
                |i: usize, j: usize| reached[i] && occupiable(k, j) && self.slew_ok(k, i, j);
            let any = (0..n).any(|i| (0..n).any(|j| within(i, j)));
            overrides += usize::from(!any);
            *moves = (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| reached[i] && occupiable(k, j) && (!any || self.slew_ok(k, i, j)))
                        .collect()
                })
                .collect();
            reached = (0..n).map(|j| (0..n).any(|i| moves[i][j])).collect();
        }
        (permitted, overrides)
    }
}
