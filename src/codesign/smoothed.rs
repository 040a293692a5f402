//! The smoothed objective (docs/model.md §8): a *surrogate* of the inner loop whose value is
//! differentiable in the design, with the exact gradient of its power-to-weight ratio, as an
//! argmin problem. Two surrogates implement [`Surrogate`]: the soft DP ([`SoftSurrogate`], the
//! default, a few exact DPs per solve) and the smoothed Clarabel relaxation ([`Relaxation`], the
//! QP).

use std::sync::{Arc, Mutex};

use argmin::core::{CostFunction, Error, Gradient};
use nalgebra::DVector;

use super::{Counter, DesignSpace, cost_of};
use crate::cells::{Cells, SpeedGrid};
use crate::model::{Constants, Design, DesignVector};
use crate::plan::Deadline;
use crate::relax::Relaxation;
pub use crate::soft::Wanted;
use crate::soft::{SoftDp, SoftSettings};

/// Which smoothed inner solve the gradient methods optimize: the one surrogate enum
/// (docs/cli.md `--surrogate`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SurrogateKind {
    /// The soft DP (docs/model.md §7.2).
    #[default]
    Soft,
    /// The smoothed convex relaxation solved by Clarabel (a QP).
    Qp,
}

impl crate::names::Named for SurrogateKind {
    const WHAT: &'static str = "surrogates";
    const ALL: &'static [SurrogateKind] = &[SurrogateKind::Soft, SurrogateKind::Qp];

    fn name(self) -> &'static str {
        match self {
            SurrogateKind::Soft => "soft",
            SurrogateKind::Qp => "qp",
        }
    }

    fn help(self) -> &'static str {
        match self {
            SurrogateKind::Soft => "The soft DP (docs/model.md §7.2)",
            SurrogateKind::Qp => "The smoothed convex relaxation solved by Clarabel (a QP)",
        }
    }
}

crate::named_words!(SurrogateKind);

/// A smoothed value of the inner loop and its design gradient.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothedValue {
    /// The smoothed mean net power, kW.
    pub power_kw: f64,
    /// Its gradient, kW per unit of each design component.
    pub gradient_kw: DesignVector,
}

/// A differentiable stand-in for the exact planner: one solve per design.
pub trait Surrogate: Send {
    /// Which surrogate this is.
    fn kind(&self) -> SurrogateKind;

    /// The smoothed value and its gradient at `design`; a surrogate that can stop early gives
    /// up once `deadline` passes (the soft DP does, between its steps). A surrogate may leave
    /// out what `wanted` does not ask for (the soft DP does: NaN there, [`Wanted`]).
    fn evaluate(
        &mut self,
        design: &Design,
        deadline: Deadline,
        wanted: Wanted,
    ) -> Result<SmoothedValue, Error>;
}

impl<S: Surrogate + ?Sized> Surrogate for Box<S> {
    fn kind(&self) -> SurrogateKind {
        (**self).kind()
    }

    fn evaluate(
        &mut self,
        design: &Design,
        deadline: Deadline,
        wanted: Wanted,
    ) -> Result<SmoothedValue, Error> {
        (**self).evaluate(design, deadline, wanted)
    }
}

impl Surrogate for Relaxation {
    fn kind(&self) -> SurrogateKind {
        SurrogateKind::Qp
    }

    /// Clarabel's solve runs to its own iteration limit: `deadline` is read before it. Its
    /// gradient comes from the duals at no extra cost: it is always whole.
    fn evaluate(
        &mut self,
        design: &Design,
        deadline: Deadline,
        _wanted: Wanted,
    ) -> Result<SmoothedValue, Error> {
        deadline.check()?;
        let solution = self.smoothed(design)?;
        let gradient_kw = solution
            .gradient_kw
            .ok_or_else(|| Error::msg("the smoothed relaxation returned no gradient"))?;
        Ok(SmoothedValue { power_kw: solution.value_kw, gradient_kw })
    }
}

/// The soft DP on one grid as a surrogate, with the cells of its last design, rebuilt in place
/// for the next (the soft DP keeps its own arrays too).
#[derive(Debug, Clone)]
pub struct SoftSurrogate<'g> {
    grid: &'g SpeedGrid,
    constants: Constants,
    soft: SoftDp,
    cells: Option<Cells<'g>>,
}

impl<'g> SoftSurrogate<'g> {
    /// The soft DP with `settings` on `grid`.
    pub fn new(
        grid: &'g SpeedGrid,
        constants: &Constants,
        settings: SoftSettings,
    ) -> Result<SoftSurrogate<'g>, crate::soft::SoftError> {
        let soft = SoftDp::new(settings)?;
        Ok(SoftSurrogate { grid, constants: constants.clone(), soft, cells: None })
    }
}

impl Surrogate for SoftSurrogate<'_> {
    fn kind(&self) -> SurrogateKind {
        SurrogateKind::Soft
    }

    fn evaluate(
        &mut self,
        design: &Design,
        deadline: Deadline,
        wanted: Wanted,
    ) -> Result<SmoothedValue, Error> {
        let cells = match &mut self.cells {
            Some(cells) => {
                cells.rebuild(&self.constants, design);
                cells
            }
            empty => empty.insert(Cells::new(self.grid, &self.constants, design)),
        };
        let solution = self.soft.solve_wanting(cells, &self.constants, deadline, wanted)?;
        Ok(SmoothedValue { power_kw: solution.value_kw, gradient_kw: solution.gradient_kw })
    }
}

/// How the optimizer's parameters map to normalized coordinates u in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoxMap {
    /// u = clamp(p, 0, 1): the projection, for Nelder-Mead.
    Project,
    /// u = (1 + sin p) / 2: smooth and onto, for L-BFGS and BFGS; a bound is a stationary point.
    Sine,
}

impl BoxMap {
    /// Normalized coordinates of the optimizer's parameters.
    pub fn coords(self, p: &DVector<f64>) -> DVector<f64> {
        match self {
            BoxMap::Project => p.map(|x| x.clamp(0.0, 1.0)),
            BoxMap::Sine => p.map(|x| 0.5 * (1.0 + x.sin())),
        }
    }

    /// The optimizer's parameters of normalized coordinates `u`.
    pub fn params(self, u: &DVector<f64>) -> DVector<f64> {
        match self {
            BoxMap::Project => u.clone(),
            BoxMap::Sine => u.map(|x| (2.0 * x.clamp(0.0, 1.0) - 1.0).asin()),
        }
    }

    /// du/dp per component (the projection's derivative is taken as 1 inside and on the box).
    fn derivative(self, p: &DVector<f64>) -> DVector<f64> {
        match self {
            BoxMap::Project => p.map(|x| if (0.0..=1.0).contains(&x) { 1.0 } else { 0.0 }),
            BoxMap::Sine => p.map(|x| 0.5 * x.cos()),
        }
    }
}

/// What one smoothed solve gave, kept so that argmin's separate `cost` and `gradient` calls at
/// the same point cost one solve.
#[derive(Debug, Clone)]
struct Solved {
    params: DVector<f64>,
    cost: f64,
    gradient: DVector<f64>,
}

/// -smoothed P / m_t in W/kg over the optimizer's parameters, with its gradient.
pub struct SmoothedObjective<'a> {
    surrogate: &'a Mutex<dyn Surrogate + 'a>,
    constants: &'a Constants,
    space: &'a DesignSpace,
    map: BoxMap,
    counter: Counter,
    surrogate_solves: Counter,
    deadline: Deadline,
    /// Only the value is wanted (a gradient-free method): the surrogate may skip its gradient.
    value_only: bool,
    last: Mutex<Option<Solved>>,
}

impl<'a> SmoothedObjective<'a> {
    /// The objective on `surrogate` over `space`; each solve ticks both `counter` (all inner
    /// solves of the run) and `surrogate_solves`.
    pub fn new(
        surrogate: &'a Mutex<dyn Surrogate + 'a>,
        constants: &'a Constants,
        space: &'a DesignSpace,
        map: BoxMap,
        counter: Counter,
        surrogate_solves: Counter,
    ) -> Self {
        SmoothedObjective {
            surrogate,
            constants,
            space,
            map,
            counter,
            surrogate_solves,
            deadline: Deadline::INTERRUPTIBLE,
            value_only: false,
            last: Mutex::new(None),
        }
    }

    /// This objective for a method that asks only for values (Nelder-Mead): its solves skip
    /// the surrogate's gradient where the surrogate can, and asking it for a gradient is an
    /// error.
    pub fn value_only(self) -> Self {
        SmoothedObjective { value_only: true, ..self }
    }

    /// This objective with surrogate solves that give up once `deadline` passes (default
    /// [`Deadline::INTERRUPTIBLE`]).
    pub fn with_deadline(self, deadline: Deadline) -> Self {
        SmoothedObjective { deadline, ..self }
    }

    fn solve(&self, params: &DVector<f64>) -> Result<Solved, Error> {
        if let Some(last) = self.last.lock().ok().and_then(|l| l.clone())
            && last.params == *params
        {
            return Ok(last);
        }
        let u = self.map.coords(params);
        let design = self.space.design(u.as_slice());
        let value = {
            let mut surrogate =
                self.surrogate.lock().map_err(|_| Error::msg("surrogate lock poisoned"))?;
            self.counter.tick();
            self.surrogate_solves.tick();
            // The gradient's components of the free variables only, or none.
            let wanted = Wanted {
                gradient: !self.value_only,
                cable: self.space.vars.vars().contains(&crate::model::DesignVar::CableLength),
            };
            surrogate.evaluate(&design, self.deadline, wanted)?
        };
        let mass_kg = self.constants.mass(&design).total_kg;
        let design_gradient =
            self.constants.power_to_weight_gradient(value.power_kw, &value.gradient_kw, &design);
        // The chain rule to the optimizer's parameters: d cost/dp = d cost/dx (x - lo)/du du/dp,
        // component by component over the free variables.
        let gradient = self
            .space
            .free(&design_gradient)
            .map(cost_of)
            .component_mul(&self.space.widths())
            .component_mul(&self.map.derivative(params));
        let solved =
            Solved { params: params.clone(), cost: cost_of(value.power_kw / mass_kg), gradient };
        if let Ok(mut last) = self.last.lock() {
            *last = Some(solved.clone());
        }
        Ok(solved)
    }
}

impl CostFunction for SmoothedObjective<'_> {
    type Param = DVector<f64>;
    type Output = f64;

    fn cost(&self, params: &DVector<f64>) -> Result<f64, Error> {
        Ok(self.solve(params)?.cost)
    }
}

impl Gradient for SmoothedObjective<'_> {
    type Param = DVector<f64>;
    type Gradient = DVector<f64>;

    fn gradient(&self, params: &DVector<f64>) -> Result<DVector<f64>, Error> {
        if self.value_only {
            return Err(Error::msg("a value-only smoothed objective has no gradient"));
        }
        Ok(self.solve(params)?.gradient)
    }
}

/// A cost function whose failures are kept instead of returned: argmin's Nelder-Mead unwraps
/// cost errors (a panic), so it sees +inf at a failed point (and at every point after it,
/// without solving again) and the run reports the first failure afterwards.
pub struct Guarded<O> {
    inner: O,
    failure: Arc<Mutex<Option<String>>>,
}

impl<O> Guarded<O> {
    /// Wraps `inner`; the returned handle holds the first failure once one happened.
    pub fn new(inner: O) -> (Guarded<O>, Arc<Mutex<Option<String>>>) {
        let failure = Arc::new(Mutex::new(None));
        (Guarded { inner, failure: failure.clone() }, failure)
    }
}

impl<O: CostFunction<Param = DVector<f64>, Output = f64>> CostFunction for Guarded<O> {
    type Param = DVector<f64>;
    type Output = f64;

    fn cost(&self, p: &DVector<f64>) -> Result<f64, Error> {
        let failed = || self.failure.lock().map_or(true, |f| f.is_some());
        if failed() {
            return Ok(f64::INFINITY);
        }
        self.inner.cost(p).or_else(|e| {
            if let Ok(mut f) = self.failure.lock() {
                f.get_or_insert_with(|| e.to_string());
            }
            Ok(f64::INFINITY)
        })
    }
}
