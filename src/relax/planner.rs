//! [`RelaxedPlanner`]: the relaxation behind the crate's one inner-loop interface
//! ([`Planner`]), rounded to the grid.

use super::{RelaxError, RelaxMode, RelaxSettings, RelaxSolution, Relaxation};
use crate::cells::Cells;
use crate::model::{Constants, Design};
use crate::plan::{PlanError, Planner};

/// The relaxation as a [`Planner`]: solves the LP or the smoothed program at its design and
/// returns the rounded path ([`RelaxSolution::rounded_path`]).
///
/// When the solver stops without a solution (or the cells were not built from this planner's
/// design) `plan` returns the error; [`RelaxedPlanner::last`] keeps the last outcome and
/// [`RelaxedPlanner::try_plan`] also returns the solution (bound, gradient, status).
#[derive(Debug)]
pub struct RelaxedPlanner {
    constants: Constants,
    design: Design,
    settings: RelaxSettings,
    mode: RelaxMode,
    relaxation: Option<Relaxation>,
    last: Option<Result<RelaxSolution, RelaxError>>,
}

impl RelaxedPlanner {
    /// A planner for `design`; the relaxation is built on the first grid it sees and reused
    /// while the grid stays the same.
    pub fn new(
        constants: Constants,
        design: Design,
        settings: RelaxSettings,
        mode: RelaxMode,
    ) -> RelaxedPlanner {
        RelaxedPlanner { constants, design, settings, mode, relaxation: None, last: None }
    }

    /// Sets the design for the next plans (the structure is kept).
    pub fn set_design(&mut self, design: Design) {
        self.design = design;
    }

    /// The outcome of the last solve.
    pub fn last(&self) -> Option<&Result<RelaxSolution, RelaxError>> {
        self.last.as_ref()
    }

    /// Solves the relaxation for `cells` (which must be built from this planner's design) and
    /// returns the rounded path with the solution.
    pub fn try_plan(
        &mut self,
        cells: &Cells<'_>,
    ) -> Result<(Vec<usize>, RelaxSolution), RelaxError> {
        let own = Cells::new(cells.grid, &self.constants, &self.design);
        if own.allowed != cells.allowed || own.p_oct_kw != cells.p_oct_kw {
            return Err(RelaxError::CellsMismatch);
        }
        let relaxation = match &mut self.relaxation {
            Some(r) if *r.grid() == *cells.grid => r,
            slot => slot.insert(Relaxation::new(cells.grid, &self.constants, &self.settings)?),
        };
        let solution = relaxation.solve(&self.design, self.mode)?;
        Ok((solution.rounded_path(cells), solution))
    }
}

impl Planner for RelaxedPlanner {
    fn plan(&mut self, cells: &Cells<'_>) -> Result<Vec<usize>, PlanError> {
        let outcome = self.try_plan(cells);
        let path = outcome
            .as_ref()
            .map(|(path, _)| path.clone())
            .map_err(|e| PlanError(Box::new(e.clone())));
        self.last = Some(outcome.map(|(_, solution)| solution));
        path
    }
}
