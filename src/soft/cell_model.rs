//! The soft DP's per-cell formulas (docs/model.md §7): each cell's log weight and its design
//! derivatives.

use super::SoftSettings;
use crate::cells::Cells;
use crate::model::Constants;
use crate::smoothing::{fill_ramp, smooth_min};

/// One cell's soft data (docs/model.md §7): ln of its weight and the design derivatives.
#[derive(Debug, Clone, Copy)]
pub(super) struct CellTerms {
    /// g/gamma + ln u, -inf where the cell may not be occupied.
    pub(super) log_weight: f64,
    /// dg/dd, kW/m.
    pub(super) dg_dd: f64,
    /// dg/dPg.
    pub(super) dg_dpg: f64,
    /// d ln u / d nu, 1/m³.
    pub(super) dlnu_dnu: f64,
}

/// The per-cell formulas of one design.
pub(super) struct CellModel<'c, 'g> {
    cells: &'c Cells<'g>,
    inverse_gamma: f64,
    two_over_d: f64,
    settings: &'c SoftSettings,
    rotor_kw_per_v3: f64,
    fill_lo: f64,
    fill_hi: f64,
    /// d(B_max nu/nu_b)/d nu.
    dfill_hi_dnu: f64,
}

impl<'c, 'g> CellModel<'c, 'g> {
    pub(super) fn new(
        cells: &'c Cells<'g>,
        constants: &Constants,
        settings: &'c SoftSettings,
    ) -> Self {
        let design = &cells.design;
        let (fill_lo, fill_hi) = constants.fill_bounds(design.tank_volume_m3);
        CellModel {
            cells,
            inverse_gamma: 1.0 / settings.temperature_kw,
            two_over_d: 2.0 / design.rotor_diameter_m,
            settings,
            rotor_kw_per_v3: constants.rotor_power_per_speed_cubed_kw(design.rotor_diameter_m),
            fill_lo,
            fill_hi,
            dfill_hi_dnu: constants.max_fill_fraction / constants.base_tank_volume_m3,
        }
    }

    /// The terms of `cell`, in a step that is `in_envelope` or not.
    #[inline]
    pub(super) fn terms(&self, in_envelope: bool, cell: usize) -> CellTerms {
        if !in_envelope {
            return CellTerms { log_weight: 0.0, dg_dd: 0.0, dg_dpg: 0.0, dlnu_dnu: 0.0 };
        }
        let design = &self.cells.design;
        let v = self.cells.grid.speed_m_s[cell];
        let rotor_kw = self.rotor_kw_per_v3 * v * v * v;
        let (g_kw, dg_dx) =
            smooth_min(rotor_kw, design.generator_rating_kw, self.settings.generator_smoothing_kw);
        let b = self.cells.fill_fraction[cell];
        let (u, du_dmargin) = if b >= self.fill_lo {
            fill_ramp(self.fill_hi - b, self.settings.fill_smoothing)
        } else {
            (0.0, 0.0)
        };
        if u <= 0.0 {
            return CellTerms {
                log_weight: f64::NEG_INFINITY,
                dg_dd: 0.0,
                dg_dpg: 0.0,
                dlnu_dnu: 0.0,
            };
        }
        CellTerms {
            log_weight: g_kw * self.inverse_gamma + if u < 1.0 { u.ln() } else { 0.0 },
            dg_dd: dg_dx * rotor_kw * self.two_over_d,
            dg_dpg: 1.0 - dg_dx,
            dlnu_dnu: du_dmargin * self.dfill_hi_dnu / u,
        }
    }
}
