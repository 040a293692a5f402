//! The smoothed cell model shared by the smoothed relaxation and the soft DP (docs/model.md §7):
//! each cell's generated power g and feasibility factor u as smooth functions of the design,
//! with their design gradients, built from two kernels: a smooth minimum for the generator cap
//! and a smooth ramp for the fill masks. Both kernels are C¹ and equal their hard counterparts
//! outside a band of the given width; a width of 0 gives the hard function itself (min and the
//! 0/1 mask), which is how the soft DP's exact limit is tested.

use crate::cells::Cells;
use crate::model::{Constants, Design, DesignVar, DesignVector};

/// Quadratic-blend smooth minimum of `x` and `cap` with width `mu` >= 0, and its partial
/// derivative with respect to `x` (the one with respect to `cap` is 1 minus it).
///
/// Equal to min(x, cap) when |x - cap| >= mu; otherwise min - mu h²/4 with h = 1 - |x - cap|/mu,
/// at most mu/4 below the minimum. C¹: the weight on the smaller argument is 1 - h/2, on the
/// larger h/2, both 1/2 at x = cap. With mu = 0 it is min(x, cap), derivative 1 below the cap
/// and 0 at or above it.
pub fn smooth_min(x: f64, cap: f64, mu: f64) -> (f64, f64) {
    let gap = (x - cap).abs();
    if gap >= mu {
        return if x < cap { (x, 1.0) } else { (cap, 0.0) };
    }
    let h = 1.0 - gap / mu;
    let value = x.min(cap) - mu * h * h / 4.0;
    (value, if x < cap { 1.0 - h / 2.0 } else { h / 2.0 })
}

/// The smooth cell factor of a fill margin `margin` (>= 0 where the cell is feasible) with width
/// `tau` >= 0, and its derivative with respect to the margin.
///
/// 1 for margin >= 0, 0 for margin <= -tau, and the cubic smoothstep 1 - 3t² + 2t³,
/// t = -margin/tau, in between: C¹, nondecreasing, and equal to the hard mask outside the band
/// (-tau, 0), so it converges to it pointwise (including at margin = 0) as tau goes to 0. With
/// tau = 0 it is the hard mask.
pub fn fill_ramp(margin: f64, tau: f64) -> (f64, f64) {
    if margin >= 0.0 {
        return (1.0, 0.0);
    }
    if margin <= -tau {
        return (0.0, 0.0);
    }
    let t = -margin / tau;
    (1.0 - t * t * (3.0 - 2.0 * t), 6.0 * t * (1.0 - t) / tau)
}

/// Widths of the two kernels: the generator cap's mu, kW, and the fill masks' tau (a fill
/// fraction). Read from the relaxation's or the soft DP's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Widths {
    /// mu, kW ([`smooth_min`]).
    pub generator_kw: f64,
    /// tau, fill fraction ([`fill_ramp`]).
    pub fill: f64,
}

/// The reach ramp's width, m: `fill_width` (tau, a fill fraction) as a depth through kappa2
/// (tau / |kappa2|: 19.2 m at Table I's kappa2 and tau = 0.05), at most the band's height; 0
/// with tau = 0 (the hard mask).
fn reach_width_m(c: &Constants, fill_width: f64) -> f64 {
    let band_m = c.max_depth_m - c.min_depth_m;
    if c.fill_per_depth_per_m == 0.0 {
        return if fill_width == 0.0 { 0.0 } else { band_m };
    }
    (fill_width / c.fill_per_depth_per_m.abs()).min(band_m)
}

/// One cell's smoothed data: g and u, with their design gradients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothCell {
    /// Smoothed generated power g, kW: smooth_min(P_rotor, Pg).
    pub g_kw: f64,
    /// dg/d(design), kW per unit of each component.
    pub dg_kw: DesignVector,
    /// Smoothed feasibility u in [0, 1]: the product of the fill masks' ramps.
    pub u: f64,
    /// du/d(design), per unit of each component.
    pub du: DesignVector,
}

/// The smoothed cells of one design (docs/model.md §7): one formula for g and u and their design
/// gradients, used by the relaxation (which floors u at its interior margin) and the soft DP
/// (which takes ln u).
///
/// The upper fill mask B <= B_max nu/nu_b gets the ramp. The lower one, B >= B_min nu/nu_b,
/// gets the same ramp when B_min > 0, so that its dependence on the tank enters the gradient;
/// with B_min = 0 (Table I) it does not move with the design and stays hard. The cable's reach
/// mask z >= H - L gets the ramp too, with the fill ramp's width as a depth (docs/model.md
/// §11), and B moves with L through kappa1.
#[derive(Debug, Clone)]
pub struct SmoothCellModel {
    widths: Widths,
    rotor_kw_per_v3: f64,
    two_over_d: f64,
    generator_rating_kw: f64,
    fill_lo: f64,
    fill_hi: f64,
    /// The fill bounds' derivatives with respect to the design.
    dfill_lo: DesignVector,
    dfill_hi: DesignVector,
    hard_lower: bool,
    /// d kappa1 / d(design): a cell's fill fraction moves by it times (v - v_eq).
    dkappa1: DesignVector,
    nominal_speed_m_s: f64,
    /// The cable's reach H - L, m: cells above it get the reach ramp.
    reach_top_m: f64,
    /// Width of the reach ramp, m: the fill ramp's tau as a depth, tau / |kappa2| (a fill
    /// bound is a depth bound through kappa2), at most the band's height.
    reach_width_m: f64,
}

impl SmoothCellModel {
    /// The model of `design` under `constants` with kernel `widths`.
    pub fn new(constants: &Constants, design: &Design, widths: Widths) -> SmoothCellModel {
        let c = constants;
        let (fill_lo, fill_hi) = c.fill_bounds(design.tank_volume_m3());
        let nu = DesignVar::TankVolume.index();
        let mut dfill_lo = DesignVector::zeros();
        let mut dfill_hi = DesignVector::zeros();
        dfill_lo[nu] = c.min_fill_fraction / c.base_tank_volume_m3;
        dfill_hi[nu] = c.max_fill_fraction / c.base_tank_volume_m3;
        SmoothCellModel {
            widths,
            rotor_kw_per_v3: c.rotor_power_per_speed_cubed_kw(design.rotor_diameter_m()),
            two_over_d: 2.0 / design.rotor_diameter_m(),
            generator_rating_kw: design.generator_rating_kw(),
            fill_lo,
            fill_hi,
            dfill_lo,
            dfill_hi,
            hard_lower: c.min_fill_fraction == 0.0,
            dkappa1: c.fill_per_speed(design).1,
            nominal_speed_m_s: c.nominal_speed_m_s,
            reach_top_m: c.reach_top_depth_m(design),
            reach_width_m: reach_width_m(c, widths.fill),
        }
    }

    /// The fill bounds (B_min nu/nu_b, B_max nu/nu_b) and their design gradients.
    pub fn fill_bounds(&self) -> ((f64, f64), (DesignVector, DesignVector)) {
        ((self.fill_lo, self.fill_hi), (self.dfill_lo, self.dfill_hi))
    }

    /// The smoothed data of cell `cell` of `cells` (the cells of this model's design), in a
    /// step in the envelope.
    #[inline]
    pub fn cell(&self, cells: &Cells<'_>, cell: usize) -> SmoothCell {
        let c = self.coefficients(cells, cell);
        let (dg_kw, du) = self.gradients(&c.slopes);
        SmoothCell { g_kw: c.g_kw, dg_kw, u: c.u, du }
    }

    /// [`SmoothCellModel::cell`] with its gradients as the coefficients of a few directions
    /// fixed by the design ([`CellSlopes`]): what a caller that sums gradients over many cells
    /// (the soft DP) weights and adds before it forms vectors, once per design.
    #[inline]
    pub fn coefficients(&self, cells: &Cells<'_>, cell: usize) -> CellCoefficients {
        let v = cells.grid.speed_m_s[cell];
        let rotor_kw = self.rotor_kw_per_v3 * v * v * v;
        let (g_kw, dg_dx) =
            smooth_min(rotor_kw, self.generator_rating_kw, self.widths.generator_kw);
        let b = cells.fill_fraction[cell];
        let (upper, dupper) = fill_ramp(self.fill_hi - b, self.widths.fill);
        let (lower, dlower) = if self.hard_lower {
            (if b >= self.fill_lo { 1.0 } else { 0.0 }, 0.0)
        } else {
            fill_ramp(b - self.fill_lo, self.widths.fill)
        };
        // The cable's reach: the ramp of the margin z - (H - L), whose derivative in L is 1.
        let z = cells.grid.depths_m[cell % cells.depth_count()];
        let (reach, dreach) = fill_ramp(z - self.reach_top_m, self.reach_width_m);
        let u = upper * lower * reach;
        // u = upper(B_hi - B) lower(B - B_lo) reach, B = B_eq + kappa1 (v - v_eq): d u =
        // a (d B_hi - d B) + b (d B - d B_lo) + c d L, d B = (v - v_eq) d kappa1.
        let slopes = if u > 0.0 {
            let (a, b) = (dupper * lower * reach, upper * dlower * reach);
            CellSlopes {
                dg_rotor_kw: dg_dx * rotor_kw,
                dg_generator: 1.0 - dg_dx,
                du_fill_hi: a,
                du_fill_lo: -b,
                du_kappa1: (b - a) * (v - self.nominal_speed_m_s),
                du_reach: upper * lower * dreach,
            }
        } else {
            CellSlopes {
                dg_rotor_kw: dg_dx * rotor_kw,
                dg_generator: 1.0 - dg_dx,
                ..CellSlopes::ZERO
            }
        };
        CellCoefficients { g_kw, u, slopes }
    }

    /// dg/d(design) and du/d(design) of one cell's slopes, or of a weighted sum of cells' slopes
    /// (the map is linear).
    #[inline]
    pub fn gradients(&self, s: &CellSlopes) -> (DesignVector, DesignVector) {
        let mut dg_kw = DesignVector::zeros();
        dg_kw[DesignVar::RotorDiameter.index()] = s.dg_rotor_kw * self.two_over_d;
        dg_kw[DesignVar::GeneratorRating.index()] = s.dg_generator;
        let mut du = self.dfill_hi * s.du_fill_hi
            + self.dfill_lo * s.du_fill_lo
            + self.dkappa1 * s.du_kappa1;
        du[DesignVar::CableLength.index()] += s.du_reach;
        (dg_kw, du)
    }
}

/// A cell's smoothed g and u with the coefficients of their gradients
/// ([`SmoothCellModel::coefficients`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellCoefficients {
    /// Smoothed generated power g, kW.
    pub g_kw: f64,
    /// Smoothed feasibility u in [0, 1].
    pub u: f64,
    /// The coefficients of dg and du.
    pub slopes: CellSlopes,
}

/// The gradients of a cell's g and u as coefficients of the design's fixed directions
/// ([`SmoothCellModel::gradients`]): dg = dg_rotor_kw (2/d) e_d + dg_generator e_Pg and du =
/// du_fill_hi dB_hi + du_fill_lo dB_lo + du_kappa1 dkappa1 + du_reach e_L, where dB_hi and
/// dB_lo are the fill bounds' design gradients and dkappa1 the blow-down's.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CellSlopes {
    /// (dg/dP_rotor) P_rotor, kW: dg/dd is this times 2/d.
    pub dg_rotor_kw: f64,
    /// dg/dPg.
    pub dg_generator: f64,
    /// The coefficient of the upper fill bound's gradient dB_hi in du.
    pub du_fill_hi: f64,
    /// The coefficient of the lower fill bound's gradient dB_lo in du.
    pub du_fill_lo: f64,
    /// The coefficient of dkappa1 in du, s/m times (v - v_eq).
    pub du_kappa1: f64,
    /// du/dL, 1/m.
    pub du_reach: f64,
}

impl CellSlopes {
    /// All coefficients 0.
    pub const ZERO: CellSlopes = CellSlopes {
        dg_rotor_kw: 0.0,
        dg_generator: 0.0,
        du_fill_hi: 0.0,
        du_fill_lo: 0.0,
        du_kappa1: 0.0,
        du_reach: 0.0,
    };

    /// self + w other, coefficient by coefficient.
    #[inline]
    pub fn add_scaled(&mut self, other: &CellSlopes, w: f64) {
        self.dg_rotor_kw += w * other.dg_rotor_kw;
        self.dg_generator += w * other.dg_generator;
        self.du_fill_hi += w * other.du_fill_hi;
        self.du_fill_lo += w * other.du_fill_lo;
        self.du_kappa1 += w * other.du_kappa1;
        self.du_reach += w * other.du_reach;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Central differences of the two smoothing kernels against their analytic derivatives,
    /// across the blend bands and at their edges.
    #[test]
    fn kernels_are_c1_with_the_stated_derivatives() {
        let h = 1e-6;
        for x in [-3.0, -1.0, -0.5, -0.1, 0.0, 0.3, 0.99, 1.0, 2.0].map(|t: f64| 100.0 + 4.0 * t) {
            let (_, d) = smooth_min(x, 100.0, 4.0);
            let fd =
                (smooth_min(x + h, 100.0, 4.0).0 - smooth_min(x - h, 100.0, 4.0).0) / (2.0 * h);
            assert!((d - fd).abs() < 1e-6, "smooth_min'({x}) = {d}, fd {fd}");
            let fd_cap =
                (smooth_min(x, 100.0 + h, 4.0).0 - smooth_min(x, 100.0 - h, 4.0).0) / (2.0 * h);
            assert!((1.0 - d - fd_cap).abs() < 1e-6);
            let (v, _) = smooth_min(x, 100.0, 4.0);
            assert!(v <= x.min(100.0) && v >= x.min(100.0) - 1.0, "at most mu/4 below");
        }
        assert_eq!(smooth_min(90.0, 100.0, 4.0), (90.0, 1.0));
        assert_eq!(smooth_min(110.0, 100.0, 4.0), (100.0, 0.0));
        assert_eq!(smooth_min(100.0, 100.0, 4.0), (99.0, 0.5));
        for m in [-0.03, -0.02, -0.015, -0.01, -0.001, 0.0, 0.01] {
            let (_, d) = fill_ramp(m, 0.02);
            let fd =
                (fill_ramp(m + h * 1e-2, 0.02).0 - fill_ramp(m - h * 1e-2, 0.02).0) / (2e-2 * h);
            assert!((d - fd).abs() < 1e-4, "ramp'({m}) = {d}, fd {fd}");
        }
        assert_eq!(fill_ramp(0.0, 0.02), (1.0, 0.0));
        assert_eq!(fill_ramp(-0.02, 0.02), (0.0, 0.0));
        assert!((fill_ramp(-0.01, 0.02).0 - 0.5).abs() < 1e-12);
    }

    #[test]
    fn zero_width_is_the_hard_function() {
        assert_eq!(smooth_min(90.0, 100.0, 0.0), (90.0, 1.0));
        assert_eq!(smooth_min(100.0, 100.0, 0.0), (100.0, 0.0));
        assert_eq!(smooth_min(120.0, 100.0, 0.0), (100.0, 0.0));
        assert_eq!(fill_ramp(0.0, 0.0), (1.0, 0.0));
        assert_eq!(fill_ramp(1e-12, 0.0), (1.0, 0.0));
        assert_eq!(fill_ramp(-1e-12, 0.0), (0.0, 0.0));
    }
}
