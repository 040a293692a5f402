//! The soft DP's per-cell terms (docs/model.md §7): each cell's log weight and its design
//! derivatives, from the smoothed cell model shared with the relaxation
//! ([`crate::smoothing::SmoothCellModel`]).

use super::SoftSettings;
use crate::cells::Cells;
use crate::model::{Constants, DesignVector};
use crate::smoothing::{SmoothCellModel, Widths};

/// One cell's soft data (docs/model.md §7): ln of its weight and the design derivatives.
#[derive(Debug, Clone, Copy)]
pub(super) struct CellTerms {
    /// g/gamma + ln u, -inf where the cell may not be occupied.
    pub(super) log_weight: f64,
    /// dg/d(design), kW per unit of each component.
    pub(super) dg_kw: DesignVector,
    /// d ln u / d(design), per unit of each component.
    pub(super) dlnu: DesignVector,
}

/// The per-cell terms of one design.
pub(super) struct CellModel<'c, 'g> {
    cells: &'c Cells<'g>,
    inverse_gamma: f64,
    model: SmoothCellModel,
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
            inverse_gamma: 1.0 / settings.temperature_kw,
            model: SmoothCellModel::new(constants, &cells.design, widths),
        }
    }

    /// The terms of `cell`, in a step that is `in_envelope` or not.
    #[inline]
    pub(super) fn terms(&self, in_envelope: bool, cell: usize) -> CellTerms {
        let zero = DesignVector::zeros();
        if !in_envelope {
            return CellTerms { log_weight: 0.0, dg_kw: zero, dlnu: zero };
        }
        let s = self.model.cell(self.cells, cell);
        if s.u <= 0.0 {
            return CellTerms { log_weight: f64::NEG_INFINITY, dg_kw: zero, dlnu: zero };
        }
        CellTerms {
            log_weight: s.g_kw * self.inverse_gamma + if s.u < 1.0 { s.u.ln() } else { 0.0 },
            dg_kw: s.dg_kw,
            dlnu: s.du / s.u,
        }
    }
}
