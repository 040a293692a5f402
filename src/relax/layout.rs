//! The program's structure on one speed grid: the index arithmetic of the sparse form, the
//! constraint matrix A, the cones and P's pattern (built once), and q and b for a design
//! (docs/relaxation.md, Sparse form).

use clarabel::algebra::CscMatrix;
use clarabel::solver::SupportedConeT;

use super::{INTERIOR_MARGIN, RelaxMode, RelaxSettings};
use crate::cells::{Cells, SpeedGrid};
use crate::model::{Constants, Design, DesignVector};
use crate::smoothing::{SmoothCell, SmoothCellModel, Widths};

/// Index arithmetic of the sparse program (docs/relaxation.md, Sparse form).
#[derive(Debug, Clone, Copy)]
pub(super) struct Layout {
    pub(super) steps: usize,
    pub(super) depths: usize,
}

impl Layout {
    pub(super) fn cells(&self) -> usize {
        self.steps * self.depths
    }
    pub(super) fn moves(&self) -> usize {
        self.steps - 1
    }
    /// First column of the pump slacks h, c (after w, vbar, zbar).
    pub(super) fn slacks(&self) -> usize {
        self.cells() + 2 * self.steps
    }
    pub(super) fn variables(&self) -> usize {
        self.slacks() + 2 * self.moves()
    }
    // Rows: the zero cone first.
    pub(super) fn row_sum(&self, k: usize) -> usize {
        k
    }
    pub(super) fn row_vbar(&self, k: usize) -> usize {
        self.steps + k
    }
    pub(super) fn row_zbar(&self, k: usize) -> usize {
        2 * self.steps + k
    }
    pub(super) fn equalities(&self) -> usize {
        3 * self.steps
    }
    pub(super) fn row_lower(&self, cell: usize) -> usize {
        self.equalities() + cell
    }
    pub(super) fn row_upper(&self, cell: usize) -> usize {
        self.equalities() + self.cells() + cell
    }
    pub(super) fn row_fill_hi(&self, k: usize) -> usize {
        self.equalities() + 2 * self.cells() + k
    }
    pub(super) fn row_fill_lo(&self, k: usize) -> usize {
        self.equalities() + 2 * self.cells() + self.steps + k
    }
    pub(super) fn pump_base(&self) -> usize {
        self.equalities() + 2 * self.cells() + 2 * self.steps
    }
    pub(super) fn row_hold(&self, k: usize) -> usize {
        self.pump_base() + (k - 1)
    }
    pub(super) fn row_hold_sign(&self, k: usize) -> usize {
        self.pump_base() + self.moves() + (k - 1)
    }
    pub(super) fn row_change(&self, k: usize) -> usize {
        self.pump_base() + 2 * self.moves() + (k - 1)
    }
    pub(super) fn row_change_sign(&self, k: usize) -> usize {
        self.pump_base() + 3 * self.moves() + (k - 1)
    }
    pub(super) fn rows(&self) -> usize {
        self.pump_base() + 4 * self.moves()
    }
}

/// What does not change with the design: the grid, the constants, the settings, A, the cones and
/// per-cell precomputations.
pub(super) struct Program {
    pub(super) grid: SpeedGrid,
    pub(super) constants: Constants,
    pub(super) settings: RelaxSettings,
    pub(super) layout: Layout,
    /// A with the constants' kappa1; [`Program::set_kappa`] sets a design's.
    pub(super) a: CscMatrix<f64>,
    /// The entries of A that carry kappa1: the fill rows' and the hold pump rows' coefficients
    /// of vbar.
    pub(super) kappa_entries: Vec<KappaEntry>,
    pub(super) cones: Vec<SupportedConeT<f64>>,
}

impl Program {
    /// The structure for `grid` (at least 1 step and 2 depths; the caller checks the size).
    pub(super) fn new(
        grid: &SpeedGrid,
        constants: &Constants,
        settings: &RelaxSettings,
    ) -> Program {
        let (steps, depths) = (grid.steps(), grid.depth_count());
        let layout = Layout { steps, depths };
        let (a, kappa_entries) = constraint_matrix(&layout, grid, constants);
        let cones = vec![
            SupportedConeT::ZeroConeT(layout.equalities()),
            SupportedConeT::NonnegativeConeT(layout.rows() - layout.equalities()),
        ];
        Program {
            grid: grid.clone(),
            constants: constants.clone(),
            settings: settings.clone(),
            layout,
            a,
            kappa_entries,
            cones,
        }
    }

    /// P's pattern, the diagonal of the w block, with zero values: they are set per program
    /// (0 for the LP, 2 lambda / K for the smoothed QP) when a solver is built.
    pub(super) fn penalty_pattern(&self) -> CscMatrix<f64> {
        let (nvar, cells) = (self.layout.variables(), self.layout.cells());
        CscMatrix::new(
            nvar,
            nvar,
            (0..=nvar).map(|col| col.min(cells)).collect(),
            (0..cells).collect(),
            vec![0.0; cells],
        )
    }

    /// b with the design-independent entries set (the step sums); [`Program::set_values`] sets
    /// the rest.
    pub(super) fn initial_b(&self) -> Vec<f64> {
        let mut b = vec![0.0; self.layout.rows()];
        b[..self.layout.steps].fill(1.0);
        b
    }

    /// The smoothed cell model of `design` with this program's kernel widths.
    pub(super) fn smooth_model(&self, design: &Design) -> SmoothCellModel {
        let s = &self.settings;
        let widths = Widths { generator_kw: s.generator_smoothing_kw, fill: s.fill_smoothing };
        SmoothCellModel::new(&self.constants, design, widths)
    }

    /// The data of cell `cell` of `cells` for the smoothed program: g, u and their design
    /// gradients, with u floored at [`INTERIOR_MARGIN`] (where it does not move).
    pub(super) fn smooth_cell(
        model: &SmoothCellModel,
        cells: &Cells<'_>,
        in_envelope: bool,
        cell: usize,
    ) -> SmoothCell {
        if !in_envelope {
            let zero = DesignVector::zeros();
            return SmoothCell { g_kw: 0.0, dg_kw: zero, u: 1.0, du: zero };
        }
        let s = model.cell(cells, cell);
        if s.u < INTERIOR_MARGIN {
            SmoothCell { u: INTERIOR_MARGIN, du: DesignVector::zeros(), ..s }
        } else {
            s
        }
    }

    /// Sets the entries of `a` that carry kappa1 to `kappa1` (the design's, s/m), with the
    /// arithmetic of [`constraint_matrix`]; returns whether any value changed.
    pub(super) fn set_kappa(&self, a: &mut CscMatrix<f64>, kappa1: f64) -> bool {
        let hold = self.constants.pump_energy_full_change_kwh * kappa1 / self.grid.dt_h;
        let mut changed = false;
        for e in &self.kappa_entries {
            let value = e.role.value(kappa1, hold);
            changed |= a.nzval[e.nz].to_bits() != value.to_bits();
            a.nzval[e.nz] = value;
        }
        changed
    }

    /// Sets q and b for `design` (the cones never change; A's kappa1 entries are set by
    /// [`Program::set_kappa`]).
    pub(super) fn set_values(
        &self,
        design: &Design,
        cells: &Cells<'_>,
        mode: RelaxMode,
        q: &mut [f64],
        b: &mut [f64],
    ) {
        let l = self.layout;
        let k_inv = 1.0 / l.steps as f64;
        let model = self.smooth_model(design);
        let ((fill_lo, fill_hi), _) = model.fill_bounds();
        // B0 = B(v = 0, z = 0), so that Bbar = B0 + kappa1 vbar + kappa2 zbar.
        let fill_offset = self.fill_offset(cells);
        for k in 0..l.steps {
            let inside = cells.in_envelope[k];
            for j in 0..l.depths {
                let cell = k * l.depths + j;
                let (g_kw, u) = match mode {
                    // A forbidden cell may hold INTERIOR_MARGIN of the step and earns nothing
                    // there: a superset of the masked LP, so still an upper bound.
                    RelaxMode::Bound => match cells.allowed[cell] {
                        true => (cells.p_oct_kw[cell], 1.0),
                        false => (0.0, INTERIOR_MARGIN),
                    },
                    RelaxMode::Smoothed => {
                        let s = Program::smooth_cell(&model, cells, inside, cell);
                        (s.g_kw, s.u)
                    }
                };
                q[cell] = -g_kw * k_inv;
                b[l.row_upper(cell)] = u;
            }
            let (lo, hi) = if inside { (fill_lo, fill_hi) } else { slack_fill_bounds(cells, k) };
            b[l.row_fill_hi(k)] = hi - fill_offset;
            b[l.row_fill_lo(k)] = fill_offset - lo;
        }
        q[l.cells()..l.slacks()].fill(0.0);
        q[l.slacks()..].fill(k_inv);
    }
}

impl Program {
    /// B0 = B(v = 0, z = 0) of the design of `cells`, so that Bbar = B0 + kappa1 vbar + kappa2
    /// zbar.
    pub(super) fn fill_offset(&self, cells: &Cells<'_>) -> f64 {
        self.constants.fill_fraction_with(cells.fill_per_speed_s_per_m, 0.0, 0.0)
    }

    /// dB0 / d(design) = -v_eq d kappa1 / d(design).
    pub(super) fn fill_offset_gradient(&self, cells: &Cells<'_>) -> DesignVector {
        -cells.fill_per_speed_gradient * self.constants.nominal_speed_m_s
    }
}

/// The slack fill bounds of an out-of-envelope step k: (min_j B_kj - 1, max_j B_kj + 1), which
/// no mean fill fraction of the step can reach.
fn slack_fill_bounds(cells: &Cells<'_>, k: usize) -> (f64, f64) {
    let n = cells.depth_count();
    let (lo, hi) = cells.fill_fraction[k * n..(k + 1) * n]
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &b| (lo.min(b), hi.max(b)));
    (lo - 1.0, hi + 1.0)
}

/// What an entry of A that carries kappa1 is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum KappaRole {
    /// kappa1 in the upper fill row of its step.
    FillHigh,
    /// -kappa1 in the lower fill row.
    FillLow,
    /// zeta kappa1 / dt in the hold pump row of the move into the step.
    HoldInto,
    /// -zeta kappa1 / dt in the hold pump row of the move out of the step.
    HoldOut,
}

impl KappaRole {
    /// The entry's value at `kappa1`, with `hold` = zeta kappa1 / dt computed once.
    fn value(self, kappa1: f64, hold: f64) -> f64 {
        match self {
            KappaRole::FillHigh => kappa1,
            KappaRole::FillLow => -kappa1,
            KappaRole::HoldInto => hold,
            KappaRole::HoldOut => -hold,
        }
    }

    /// d value / d kappa1, with `hold_per_kappa` = zeta / dt.
    pub(super) fn per_kappa(self, hold_per_kappa: f64) -> f64 {
        match self {
            KappaRole::FillHigh => 1.0,
            KappaRole::FillLow => -1.0,
            KappaRole::HoldInto => hold_per_kappa,
            KappaRole::HoldOut => -hold_per_kappa,
        }
    }
}

/// An entry of A that carries kappa1: where it is in A's values, its row and column, its role.
#[derive(Debug, Clone, Copy)]
pub(super) struct KappaEntry {
    pub(super) nz: usize,
    pub(super) row: usize,
    pub(super) col: usize,
    pub(super) role: KappaRole,
}

/// A, column by column (docs/relaxation.md, Sparse form); rows within a column are increasing.
/// Also returns the entries that carry kappa1 (the constants' here).
fn constraint_matrix(
    l: &Layout,
    grid: &SpeedGrid,
    c: &Constants,
) -> (CscMatrix<f64>, Vec<KappaEntry>) {
    let nvar = l.variables();
    let nnz = 5 * l.cells() + 2 * (3 * l.steps + 2 * l.moves()) + 4 * l.moves();
    let mut colptr = Vec::with_capacity(nvar + 1);
    let mut rowval = Vec::with_capacity(nnz);
    let mut nzval = Vec::with_capacity(nnz);
    colptr.push(0);
    // Appends a column and returns the index of its first entry in A's values.
    let mut column = |entries: &[(usize, f64)]| {
        let first = rowval.len();
        for &(row, value) in entries {
            rowval.push(row);
            nzval.push(value);
        }
        colptr.push(rowval.len());
        first
    };
    for k in 0..l.steps {
        for (j, &z) in grid.depths_m.iter().enumerate() {
            let cell = k * l.depths + j;
            column(&[
                (l.row_sum(k), 1.0),
                (l.row_vbar(k), grid.speed_m_s[cell]),
                (l.row_zbar(k), z),
                (l.row_lower(cell), -1.0),
                (l.row_upper(cell), 1.0),
            ]);
        }
    }
    let zeta = c.pump_energy_full_change_kwh;
    let hold_kw_per_m_s = zeta * c.fill_per_speed_s_per_m / grid.dt_h;
    let change_kw_per_m = zeta * c.fill_per_depth_per_m / grid.dt_h;
    // vbar_k then zbar_k: the definition row, the two fill rows, and the pump rows of the moves
    // into k (coefficient +) and out of k (coefficient -).
    type RowOf = fn(&Layout, usize) -> usize;
    let means: [(RowOf, RowOf, f64, f64); 2] = [
        (Layout::row_vbar, Layout::row_hold, c.fill_per_speed_s_per_m, hold_kw_per_m_s),
        (Layout::row_zbar, Layout::row_change, c.fill_per_depth_per_m, change_kw_per_m),
    ];
    let mut kappa_entries = Vec::with_capacity(4 * l.steps);
    for (mean, (definition_row, pump_row, fill_coeff, pump_coeff)) in means.into_iter().enumerate()
    {
        for k in 0..l.steps {
            let mut entries = vec![
                (definition_row(l, k), -1.0),
                (l.row_fill_hi(k), fill_coeff),
                (l.row_fill_lo(k), -fill_coeff),
            ];
            let mut roles = vec![None, Some(KappaRole::FillHigh), Some(KappaRole::FillLow)];
            if k >= 1 {
                entries.push((pump_row(l, k), pump_coeff));
                roles.push(Some(KappaRole::HoldInto));
            }
            if k + 1 < l.steps {
                entries.push((pump_row(l, k + 1), -pump_coeff));
                roles.push(Some(KappaRole::HoldOut));
            }
            let first = column(&entries);
            // The vbar columns (the first of the two means) carry kappa1.
            if mean == 0 {
                let col = l.cells() + k;
                for (i, (&(row, _), role)) in entries.iter().zip(&roles).enumerate() {
                    if let Some(role) = *role {
                        kappa_entries.push(KappaEntry { nz: first + i, row, col, role });
                    }
                }
            }
        }
    }
    for k in 1..l.steps {
        column(&[(l.row_hold(k), -1.0), (l.row_hold_sign(k), -1.0)]);
    }
    for k in 1..l.steps {
        column(&[(l.row_change(k), -1.0), (l.row_change_sign(k), -1.0)]);
    }
    (CscMatrix::new(l.rows(), nvar, colptr, rowval, nzval), kappa_entries)
}
