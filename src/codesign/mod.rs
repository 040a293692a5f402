//! The outer loop (docs/model.md §8): maximize P(upsilon) / m_t(upsilon) over the design box, for any
//! subset of (d, Pg, nu), with argmin's executor driving every optimizer.
//!
//! Optimizers work in *normalized coordinates*: each free variable x in [lo, hi] (0.1–1.1 x base,
//! docs/model.md §2) is u = (x - lo) / (hi - lo) in [0, 1]. How each method keeps to the box:
//! - the GA and PSO draw and clamp their populations in [0, 1];
//! - Nelder-Mead evaluates the objective at the projection clamp(u, 0, 1), so a simplex that
//!   leaves the box sees the value on its face and an optimum can sit exactly on a bound; the
//!   reported design is the projected point;
//! - L-BFGS (unconstrained) works in y with u = (1 + sin y) / 2, so every y is inside the box
//!   and u = 1 (or 0) is a regular stationary point of the transformed problem.
//!
//! Costs are minimized, so every objective returns -P/m_t in W/kg (kW/kg x 1000, which keeps
//! argmin's absolute tolerances meaningful).

pub mod certify;
pub mod ga;
pub mod methods;
pub mod smoothed;

use std::str::FromStr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use argmin::core::observers::Observe;
use argmin::core::{CostFunction, Error, State};
use serde::Serialize;

use crate::cells::{Cells, SpeedGrid};
use crate::model::{Constants, Design, DesignBox};
use crate::plan::{Deadline, DeadlinePassed, PlanError, PlannerKind, evaluate};

pub use crate::model::DesignVar;

/// A non-empty set of free design variables, in the table's order. Serialized as on the command
/// line, e.g. `"d,pg,nu"`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct VarSet(Vec<DesignVar>);

impl Serialize for VarSet {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(&self.label())
    }
}

impl std::fmt::Display for VarSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.label())
    }
}

impl VarSet {
    /// Every variable of the design table.
    pub fn all() -> VarSet {
        VarSet(DesignVar::ALL.to_vec())
    }

    /// The paper's variables: every one `--design` requires (d, Pg, nu), the default of
    /// `--vars`.
    pub fn paper() -> VarSet {
        VarSet(DesignVar::ALL.into_iter().filter(|v| !v.optional()).collect())
    }

    /// [`VarSet::paper`] as written on the command line.
    pub fn paper_label() -> &'static str {
        static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
        TEXT.get_or_init(|| VarSet::paper().label())
    }

    /// One variable alone.
    pub fn single(var: DesignVar) -> VarSet {
        VarSet(vec![var])
    }

    /// The free variables.
    pub fn vars(&self) -> &[DesignVar] {
        &self.0
    }

    /// As written on the command line, e.g. `d,pg,nu`.
    pub fn label(&self) -> String {
        self.0.iter().map(|v| v.name()).collect::<Vec<_>>().join(",")
    }
}

impl FromStr for VarSet {
    type Err = String;

    /// Parses every variable's name, comma-separated, or any non-empty subset, in any order, without repeats; each name
    /// exactly as written here (lower case, no spaces), so `D` and ` d` are refused.
    fn from_str(text: &str) -> Result<VarSet, String> {
        let names = || DesignVar::names(", ");
        let mut vars = Vec::new();
        for name in text.split(',') {
            let var = DesignVar::from_name(name).ok_or_else(|| {
                format!(
                    "unknown design variable `{}` (use {}, lower case, without spaces)",
                    crate::input::echo(name),
                    names()
                )
            })?;
            if vars.contains(&var) {
                return Err(format!("design variable `{name}` given twice"));
            }
            vars.push(var);
        }
        vars.sort();
        Ok(VarSet(vars))
    }
}

/// The design box of docs/model.md §2 restricted to the free variables, in normalized coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignSpace {
    /// Values of the held variables (and the base of the free ones).
    pub base: Design,
    /// Lower corner of the box.
    pub lower: Design,
    /// Upper corner of the box.
    pub upper: Design,
    /// The free variables.
    pub vars: VarSet,
}

impl DesignSpace {
    /// The default box of `constants` (each component's table factors of its base, the
    /// paper's 0.1–1.1) around its base design.
    pub fn new(constants: &Constants, vars: VarSet) -> DesignSpace {
        DesignSpace::with_box(constants.base_design(), constants.design_box(), vars)
    }

    /// The box `bounds` around `base`.
    pub fn with_box(base: Design, bounds: DesignBox, vars: VarSet) -> DesignSpace {
        DesignSpace { base, lower: bounds.lower, upper: bounds.upper, vars }
    }

    /// The box as a [`DesignBox`].
    pub fn bounds(&self) -> DesignBox {
        DesignBox { lower: self.lower, upper: self.upper }
    }

    /// Number of free variables.
    pub fn dim(&self) -> usize {
        self.vars.vars().len()
    }

    /// The design at normalized coordinates `u`, each clamped to [0, 1] (the projection).
    pub fn design(&self, u: &[f64]) -> Design {
        let mut x = self.base;
        for (&var, &ui) in self.vars.vars().iter().zip(u) {
            x[var] = self.lower[var] + ui.clamp(0.0, 1.0) * (self.upper[var] - self.lower[var]);
        }
        x
    }

    /// Normalized coordinates of `design`'s free variables.
    pub fn coords(&self, design: &Design) -> Vec<f64> {
        self.vars
            .vars()
            .iter()
            .map(|&v| (design[v] - self.lower[v]) / (self.upper[v] - self.lower[v]))
            .collect()
    }

    /// Width hi - lo of each free variable, for the chain rule to normalized coordinates.
    pub fn widths(&self) -> Vec<f64> {
        self.vars.vars().iter().map(|&v| self.upper[v] - self.lower[v]).collect()
    }
}

/// A design evaluated exactly: the numbers the tables compare (docs/model.md §8).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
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
    /// [`PlanError`] for which [`PlanError::is_deadline_passed`] holds.
    pub deadline: Deadline,
    /// The best point evaluated so far, shared by the clones: what a search cut short by the
    /// deadline still has, each value exact.
    best: Arc<Mutex<Option<ExactPoint>>>,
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
        }
    }

    /// This objective with evaluations that give up once `deadline` passes.
    pub fn with_deadline(self, deadline: Deadline) -> ExactObjective<'a> {
        ExactObjective { deadline, ..self }
    }

    /// Plans `design` exactly and evaluates its path (one inner solve; none once the deadline
    /// has passed).
    pub fn point(&self, design: &Design) -> Result<ExactPoint, PlanError> {
        self.deadline.check().map_err(|e: DeadlinePassed| PlanError::from(e))?;
        self.counter.tick();
        let cells = Cells::new(self.grid, self.constants, design);
        let path = self.planner.planner_until(self.deadline).plan(&cells)?;
        let summary = evaluate(&cells, &path);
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
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> Result<f64, Error> {
        Ok(cost_of(self.point(&self.space.design(u))?.power_to_weight_kw_per_kg))
    }
}

/// What an optimizer had reached after some iteration.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// Inner solves spent so far.
    pub evaluations: usize,
    /// Wall-clock time since the run started, s.
    pub wall_s: f64,
    /// Best cost so far (exact or smoothed, as the method's objective).
    pub best_cost: f64,
    /// Normalized coordinates of the best point so far.
    pub best_coords: Vec<f64>,
}

/// An argmin observer that records a [`Snapshot`] after initialization and every iteration:
/// the history behind the convergence figure.
pub struct Recorder<I> {
    counter: Counter,
    started: Instant,
    snapshots: Arc<Mutex<Vec<Snapshot>>>,
    coords_of: fn(&I) -> Option<Vec<f64>>,
}

impl<I> Recorder<I> {
    /// Records against `counter` and the clock of a run `started` then, reading the best point
    /// of a state with `coords_of`; the snapshots land in the returned shared vector.
    pub fn new(
        counter: Counter,
        started: Instant,
        coords_of: fn(&I) -> Option<Vec<f64>>,
    ) -> (Self, Arc<Mutex<Vec<Snapshot>>>) {
        let snapshots = Arc::new(Mutex::new(Vec::new()));
        (Recorder { counter, started, snapshots: snapshots.clone(), coords_of }, snapshots)
    }

    fn record(&self, state: &I)
    where
        I: State<Float = f64>,
    {
        let Some(best_coords) = (self.coords_of)(state) else { return };
        let snapshot = Snapshot {
            evaluations: self.counter.get(),
            wall_s: self.started.elapsed().as_secs_f64(),
            best_cost: state.get_best_cost(),
            best_coords,
        };
        if let Ok(mut s) = self.snapshots.lock() {
            s.push(snapshot);
        }
    }
}

impl<I: State<Float = f64>> Observe<I> for Recorder<I> {
    fn observe_init(
        &mut self,
        _name: &str,
        state: &I,
        _kv: &argmin::core::KV,
    ) -> Result<(), Error> {
        self.record(state);
        Ok(())
    }

    fn observe_iter(&mut self, state: &I, _kv: &argmin::core::KV) -> Result<(), Error> {
        self.record(state);
        Ok(())
    }
}

/// One point of a convergence history (docs/cli.md `history`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HistoryPoint {
    /// Inner solves spent.
    pub evaluations: usize,
    /// Wall-clock time since the run started, s.
    pub wall_s: f64,
    /// Best exact P/m_t found with that many, kW/kg.
    pub best_power_to_weight_kw_per_kg: f64,
}

/// One point of the sensitivity sweep (paper Fig. 5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SensitivityPoint {
    /// The variable changed (the others at base).
    pub var: DesignVar,
    /// Its change from base, percent.
    pub change_percent: f64,
    /// The design, evaluated exactly.
    #[serde(flatten)]
    pub point: ExactPoint,
}

/// The designs a sweep of ±`span` (a fraction, 0.1 = ±10%) around `base` evaluates: each
/// variable in `points` evenly spaced values, the others held at base, with its change from
/// base (a fraction).
pub fn sensitivity_designs(
    base: &Design,
    span: f64,
    points: usize,
) -> Vec<(DesignVar, f64, Design)> {
    let base = base.to_array();
    let steps = points.max(2) - 1;
    DesignVar::ALL
        .iter()
        .flat_map(|&var| {
            (0..=steps).map(move |i| {
                let change = -span + 2.0 * span * i as f64 / steps as f64;
                let mut x = base;
                x[var.index()] *= 1.0 + change;
                (var, change, Design::from_array(x))
            })
        })
        .collect()
}

/// Sweeps each design variable over ±`span` (a fraction, 0.1 = ±10%) of its base in `points`
/// evenly spaced values, the others held at base, each evaluated exactly (in parallel): the
/// designs of [`sensitivity_designs`].
pub fn sensitivity(
    objective: &ExactObjective<'_>,
    span: f64,
    points: usize,
) -> Result<Vec<SensitivityPoint>, PlanError> {
    use rayon::prelude::*;
    let jobs = sensitivity_designs(&objective.space.base, span, points);
    jobs.par_iter()
        .map(|&(var, change, design)| {
            Ok(SensitivityPoint {
                var,
                change_percent: 100.0 * change,
                point: objective.point(&design)?,
            })
        })
        .collect()
}
