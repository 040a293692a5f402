//! The soft DP's per-cell terms (docs/model.md §7): each cell's log weight and its design
//! derivatives, from the smoothed cell model shared with the relaxation
//! ([`crate::smoothing::SmoothCellModel`]).

use super::SoftSettings;
use crate::cells::Cells;
use crate::model::Constants;
use crate::smoothing::{CellSlopes, SmoothCellModel, Widths};

/// One cell's soft data (docs/model.md §7): ln of its weight and the coefficients of the design
/// gradient of gamma times it, dg + gamma d ln u ([`CellSlopes`], the u-terms times gamma/u).
#[derive(Debug, Clone, Copy)]
pub(super) struct CellTerms {
    /// g/gamma + ln u, -inf where the cell may not be occupied.
    pub(super) log_weight: f64,
    /// dg/d(design) and gamma d ln u/d(design) as coefficients ([`SmoothCellModel::gradients`]).
    pub(super) slopes: CellSlopes,
}

/// The per-cell terms of one design.
pub(super) struct CellModel<'c, 'g> {
    cells: &'c Cells<'g>,
    gamma: f64,
    inverse_gamma: f64,
    pub(super) model: SmoothCellModel,
}

impl<'c, 'g> CellModel<'c, 'g> {
    pub(super) fn new(
        cells: &'c Cells<'g>,
        constants: &Constants,
        settings: &'c SoftSettings,
    ) -> Self {
        let widths =
            Widths { generator_kw: settings.generator_smoothing_kw, fill: settings.fill_smoothing };
        CellModel {
            cells,
            gamma: settings.temperature_kw,
            inverse_gamma: 1.0 / settings.temperature_kw,
            model: SmoothCellModel::new(constants, &cells.design, widths),
        }
    }

    /// The terms of `cell`, in a step that is `in_envelope` or not.
    #[inline]
    pub(super) fn terms(&self, in_envelope: bool, cell: usize) -> CellTerms {
        if !in_envelope {
            return CellTerms { log_weight: 0.0, slopes: CellSlopes::ZERO };
        }
        let c = self.model.coefficients(self.cells, cell);
        if c.u <= 0.0 {
            return CellTerms { log_weight: f64::NEG_INFINITY, slopes: CellSlopes::ZERO };
        }
        let s = c.slopes;
        // gamma d ln u = (gamma/u) du; at u = 1 no division (the same value) and ln u = 0.
        let (ln_u, u_factor) =
            if c.u >= 1.0 { (0.0, self.gamma) } else { (c.u.ln(), self.gamma / c.u) };
        CellTerms {
            log_weight: c.g_kw * self.inverse_gamma + ln_u,
            slopes: CellSlopes {
                du_fill_hi: s.du_fill_hi * u_factor,
                du_fill_lo: s.du_fill_lo * u_factor,
                du_kappa1: s.du_kappa1 * u_factor,
                du_reach: s.du_reach * u_factor,
                ..s
            },
        }
    }
}
