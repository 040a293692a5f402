//! The exact objective of the outer loop (docs/model.md §8): the configured exact planner on
//! every design, counted, and the conversion between P/m_t and the minimized cost.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use argmin::core::{CostFunction, Error};
use nalgebra::DVector;
use serde::Serialize;

use super::DesignSpace;
use crate::cells::{Cells, SpeedGrid};
use crate::model::{Constants, Design, Metrics};
use crate::plan::{Deadline, PlanError, Planner, PlannerKind, evaluate};

/// A design evaluated exactly: the numbers the tables compare (docs/model.md §8). Its JSON
/// also carries the [`Metrics`] of its power (§8.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(into = "ExactPointJson")]
pub struct ExactPoint {
    /// The design.
    pub design: Design,
    /// P(upsilon) by the exact planner, kW.
    pub power_kw: f64,
    /// m_t(upsilon), kg.
    pub total_mass_kg: f64,
    /// P / m_t, kW/kg.
    pub power_to_weight_kw_per_kg: f64,
    /// Moves over the slew limit on the planner's path (docs/model.md §6); not in the JSON.
    #[serde(skip)]
    pub slew_overrides: usize,
}

impl ExactPoint {
    /// The figures of merit of its power: W/kg, AEP and capacity factor.
    pub fn metrics(&self) -> Metrics {
        Metrics::of(&self.design, self.power_kw, self.total_mass_kg)
    }
}

/// [`ExactPoint`] as JSON: its fields (the slew overrides left out) and its metrics.
#[derive(Serialize)]
struct ExactPointJson {
    design: Design,
    power_kw: f64,
    total_mass_kg: f64,
    power_to_weight_kw_per_kg: f64,
    #[serde(flatten)]
    metrics: Metrics,
}

impl From<ExactPoint> for ExactPointJson {
    fn from(p: ExactPoint) -> ExactPointJson {
        ExactPointJson {
            design: p.design,
            power_kw: p.power_kw,
            total_mass_kg: p.total_mass_kg,
            power_to_weight_kw_per_kg: p.power_to_weight_kw_per_kg,
            metrics: p.metrics(),
        }
    }
}

/// Counts inner solves (planner runs and QP solves) across threads.
#[derive(Debug, Clone, Default)]
pub struct Counter(Arc<AtomicUsize>);

impl Counter {
    /// Adds one.
    pub fn tick(&self) {
        self.0.fetch_add(1, Ordering::Relaxed);
    }

    /// The count so far.
    pub fn get(&self) -> usize {
        self.0.load(Ordering::Relaxed)
    }
}

/// The exact objective: the configured planner (DP or MPC) on every design, counted. Cheap to
/// clone: clones share the counter and the best point.
#[derive(Clone)]
pub struct ExactObjective<'a> {
    /// Speeds on the planning depth grid.
    pub grid: &'a SpeedGrid,
    /// Model constants.
    pub constants: &'a Constants,
    /// The box and free variables.
    pub space: &'a DesignSpace,
    /// The exact planner.
    pub planner: PlannerKind,
    /// Inner solves so far.
    pub counter: Counter,
    /// When evaluations give up ([`Deadline`]): one that starts or runs past it returns a
    /// [`PlanError::DeadlinePassed`].
    pub deadline: Deadline,
    /// The best point evaluated so far, shared by the clones: what a search cut short by the
    /// deadline still has, each value exact.
    best: Arc<Mutex<Option<ExactPoint>>>,
    /// Cells and planners of finished evaluations, shared by the clones: each evaluation takes
    /// one (or makes one) and puts it back, so that the arrays of a year of cells are reused
    /// instead of allocated and touched again at every design.
    spare: Arc<Mutex<Vec<Workspace<'a>>>>,
}

/// What one exact evaluation works in: the cells of its design, rebuilt in place, and the
/// planner with its tables, made for `deadline`.
struct Workspace<'a> {
    cells: Cells<'a>,
    planner: Box<dyn Planner + Send>,
    kind: PlannerKind,
    deadline: Deadline,
}

impl<'a> ExactObjective<'a> {
    /// The objective of `planner` on `grid` over `space`, with a fresh counter.
    pub fn new(
        grid: &'a SpeedGrid,
        constants: &'a Constants,
        space: &'a DesignSpace,
        planner: PlannerKind,
    ) -> ExactObjective<'a> {
        ExactObjective {
            grid,
            constants,
            space,
            planner,
            counter: Counter::default(),
            deadline: Deadline::NONE,
            best: Arc::default(),
            spare: Arc::default(),
        }
    }

    /// This objective with evaluations that give up once `deadline` passes.
    pub fn with_deadline(self, deadline: Deadline) -> ExactObjective<'a> {
        ExactObjective { deadline, ..self }
    }

    /// This objective counting its solves on `counter`, which may be shared with others.
    pub fn with_counter(self, counter: Counter) -> ExactObjective<'a> {
        ExactObjective { counter, ..self }
    }

    /// Plans `design` exactly and evaluates its path (one inner solve; none once the deadline
    /// has passed).
    pub fn point(&self, design: &Design) -> Result<ExactPoint, PlanError> {
        self.deadline.check().map_err(PlanError::DeadlinePassed)?;
        self.counter.tick();
        let spare = self.spare.lock().ok().and_then(|mut s| s.pop());
        let mut work = match spare {
            Some(mut w) => {
                w.cells.rebuild(self.constants, design);
                if (w.kind, w.deadline) != (self.planner, self.deadline) {
                    w.planner = self.planner.planner_until(self.deadline);
                    (w.kind, w.deadline) = (self.planner, self.deadline);
                }
                w
            }
            None => Workspace {
                cells: Cells::new(self.grid, self.constants, design),
                planner: self.planner.planner_until(self.deadline),
                kind: self.planner,
                deadline: self.deadline,
            },
        };
        let planned = work.planner.plan(&work.cells);
        let summary = planned.map(|path| evaluate(&work.cells, &path));
        if let Ok(mut s) = self.spare.lock() {
            s.push(work);
        }
        let summary = summary?;
        let power_kw = summary.mean_net_power_kw;
        let total_mass_kg = self.constants.mass(design).total_kg;
        let point = ExactPoint {
            design: *design,
            power_kw,
            total_mass_kg,
            power_to_weight_kw_per_kg: power_kw / total_mass_kg,
            slew_overrides: summary.slew_overrides,
        };
        if let Ok(mut best) = self.best.lock()
            && best.is_none_or(|b| point.power_to_weight_kw_per_kg > b.power_to_weight_kw_per_kg)
        {
            *best = Some(point);
        }
        Ok(point)
    }

    /// The best point evaluated so far by this objective and its clones.
    pub fn best_point(&self) -> Option<ExactPoint> {
        self.best.lock().ok().and_then(|b| *b)
    }
}

/// Converts P/m_t in kW/kg to the minimized cost (-W/kg) and back.
pub fn cost_of(power_to_weight_kw_per_kg: f64) -> f64 {
    -1000.0 * power_to_weight_kw_per_kg
}

/// The inverse of [`cost_of`].
pub fn power_to_weight_of(cost: f64) -> f64 {
    -cost / 1000.0
}

impl CostFunction for ExactObjective<'_> {
    /// Normalized coordinates of the free variables.
    type Param = DVector<f64>;
    type Output = f64;

    fn cost(&self, u: &DVector<f64>) -> Result<f64, Error> {
        Ok(cost_of(self.point(&self.space.design(u.as_slice()))?.power_to_weight_kw_per_kg))
    }
}
