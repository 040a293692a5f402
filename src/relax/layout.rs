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
    /// Per step: (min_j B_kj - 1, max_j B_kj + 1), the slack fill bounds of out-of-envelope steps.
    pub(super) slack_fill_bounds: Vec<(f64, f64)>,
    /// B0 = B_eq - kappa1 v_eq - kappa2 z_eq, so that Bbar = B0 + kappa1 vbar + kappa2 zbar.
    pub(super) fill_offset: f64,
    pub(super) a: CscMatrix<f64>,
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
        let c = constants;
        let fill_fraction: Vec<f64> = grid
            .speed_m_s
            .iter()
            .enumerate()
            .map(|(cell, &v)| c.fill_fraction(v, grid.depths_m[cell % depths]))
            .collect();
        let slack_fill_bounds = fill_fraction
            .chunks(depths)
            .map(|row| {
                let (lo, hi) =
                    row.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &b| {
                        (lo.min(b), hi.max(b))
                    });
                (lo - 1.0, hi + 1.0)
            })
            .collect();
        // B0 = B(v = 0, z = 0), so that Bbar = B0 + kappa1 vbar + kappa2 zbar.
        let fill_offset = c.fill_fraction(0.0, 0.0);
        let a = constraint_matrix(&layout, grid, constants);
        let cones = vec![
            SupportedConeT::ZeroConeT(layout.equalities()),
            SupportedConeT::NonnegativeConeT(layout.rows() - layout.equalities()),
        ];
        Program {
            grid: grid.clone(),
            constants: constants.clone(),
            settings: settings.clone(),
            layout,
            slack_fill_bounds,
            fill_offset,
            a,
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
        let s = model.cell(cells.grid.speed_m_s[cell], cells.fill_fraction[cell]);
        if s.u < INTERIOR_MARGIN {
            SmoothCell { u: INTERIOR_MARGIN, du: DesignVector::zeros(), ..s }
        } else {
            s
        }
    }

    /// Sets q and b for `design` (A and the cones never change).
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
            let (lo, hi) = if inside { (fill_lo, fill_hi) } else { self.slack_fill_bounds[k] };
            b[l.row_fill_hi(k)] = hi - self.fill_offset;
            b[l.row_fill_lo(k)] = self.fill_offset - lo;
        }
        q[l.cells()..l.slacks()].fill(0.0);
        q[l.slacks()..].fill(k_inv);
    }
}

/// A, column by column (docs/relaxation.md, Sparse form); rows within a column are increasing.
fn constraint_matrix(l: &Layout, grid: &SpeedGrid, c: &Constants) -> CscMatrix<f64> {
    let nvar = l.variables();
    let nnz = 5 * l.cells() + 2 * (3 * l.steps + 2 * l.moves()) + 4 * l.moves();
    let mut colptr = Vec::with_capacity(nvar + 1);
    let mut rowval = Vec::with_capacity(nnz);
    let mut nzval = Vec::with_capacity(nnz);
    colptr.push(0);
    let mut column = |entries: &[(usize, f64)]| {
        for &(row, value) in entries {
            rowval.push(row);
            nzval.push(value);
        }
        colptr.push(rowval.len());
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
    for (definition_row, pump_row, fill_coeff, pump_coeff) in means {
        for k in 0..l.steps {
            let mut entries = vec![
                (definition_row(l, k), -1.0),
                (l.row_fill_hi(k), fill_coeff),
                (l.row_fill_lo(k), -fill_coeff),
            ];
            if k >= 1 {
                entries.push((pump_row(l, k), pump_coeff));
            }
            if k + 1 < l.steps {
                entries.push((pump_row(l, k + 1), -pump_coeff));
            }
            column(&entries);
        }
    }
    for k in 1..l.steps {
        column(&[(l.row_hold(k), -1.0), (l.row_hold_sign(k), -1.0)]);
    }
    for k in 1..l.steps {
        column(&[(l.row_change(k), -1.0), (l.row_change_sign(k), -1.0)]);
    }
    CscMatrix::new(l.rows(), nvar, colptr, rowval, nzval)
}
