//! The optimizers compared on equal terms (docs/model.md §8): each run is an argmin executor over one
//! objective, recorded by a [`Recorder`], and its best design is verified by the exact planner.

use std::sync::Mutex;
use std::time::Instant;

use argmin::core::observers::ObserverMode;
use argmin::core::{
    CostFunction, Error, Executor, Gradient, IterState, PopulationState, Solver, State,
};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::{Particle, ParticleSwarm};
use argmin::solver::quasinewton::{BFGS, LBFGS};
use argmin_math::ArgminEye;
use nalgebra::DVector;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::ga::GeneticAlgorithm;
use super::smoothed::{BoxMap, Guarded, SmoothedObjective, Surrogate, SurrogateKind};
use super::{
    Counter, ExactObjective, ExactPoint, HistoryPoint, Recorder, Snapshot, VarSet,
    power_to_weight_of,
};
use crate::plan::Deadline;

/// An outer optimizer: the one method enum (docs/cli.md `--method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The paper's real-coded GA on the exact objective.
    Ga,
    /// argmin's Nelder-Mead on the smoothed objective, then an exact polish.
    NelderMead,
    /// argmin's L-BFGS (More-Thuente) on the smoothed objective and its gradient, then an
    /// exact polish.
    Lbfgs,
    /// argmin's BFGS (More-Thuente, a dense inverse Hessian starting at the identity) on the
    /// smoothed objective and its gradient, then an exact polish.
    Bfgs,
    /// argmin's particle swarm on the exact objective.
    Pso,
}

impl Method {
    /// Every method, in the order of the comparison table.
    pub const ALL: [Method; 5] =
        [Method::Ga, Method::Pso, Method::NelderMead, Method::Lbfgs, Method::Bfgs];

    /// Whether the method optimizes a smoothed surrogate (and so needs one).
    pub fn is_smoothed(self) -> bool {
        matches!(self, Method::NelderMead | Method::Lbfgs | Method::Bfgs)
    }

    /// Name as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::Ga => "ga",
            Method::NelderMead => "nelder-mead",
            Method::Lbfgs => "lbfgs",
            Method::Bfgs => "bfgs",
            Method::Pso => "pso",
        }
    }
}

impl crate::names::Named for Method {
    const WHAT: &'static str = "methods";
    const ALL: &'static [Method] = &Method::ALL;

    fn name(self) -> &'static str {
        Method::name(self)
    }

    fn help(self) -> &'static str {
        match self {
            Method::Ga => "The paper's real-coded GA on the exact objective",
            Method::NelderMead => {
                "argmin's Nelder-Mead on the smoothed objective, then an exact polish"
            }
            Method::Lbfgs => {
                "argmin's L-BFGS (More-Thuente) on the smoothed objective and its gradient, then an exact polish"
            }
            Method::Bfgs => {
                "argmin's BFGS (More-Thuente, a dense inverse Hessian starting at the identity) on the smoothed objective and its gradient, then an exact polish"
            }
            Method::Pso => "argmin's particle swarm on the exact objective",
        }
    }
}

crate::named_words!(Method);

/// What a method optimized: the exact planner's value, or a smoothed surrogate of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// The exact planner (DP or MPC).
    Exact,
    /// A smoothed surrogate, then an exact polish.
    Smoothed,
}

impl std::fmt::Display for Objective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Objective::Exact => "exact",
            Objective::Smoothed => "smoothed",
        })
    }
}

/// Iteration budgets and seeds of the optimizers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimizeSettings {
    /// Seed of every random choice.
    pub seed: u64,
    /// GA population (paper-scale default 40).
    pub ga_population: usize,
    /// GA generations (default 60).
    pub ga_generations: u64,
    /// PSO particles (default 40).
    pub pso_particles: usize,
    /// PSO iterations (default 60).
    pub pso_iterations: u64,
    /// Iteration limit of Nelder-Mead on the smoothed objective (default 200).
    pub nelder_mead_iterations: u64,
    /// Iteration limit of L-BFGS (default 100).
    pub lbfgs_iterations: u64,
    /// Iteration limit of BFGS (default 100).
    pub bfgs_iterations: u64,
    /// Iteration limit of the exact Nelder-Mead polish (default 30).
    pub polish_iterations: u64,
    /// Edge of the polish simplex in normalized coordinates (default 0.01, i.e. 1% of the box).
    pub polish_step: f64,
    /// The polish stops when the standard deviation of its simplex's costs falls below this,
    /// W/kg (default 1e-9).
    pub polish_tolerance: f64,
}

impl Default for OptimizeSettings {
    fn default() -> Self {
        OptimizeSettings {
            seed: 1,
            ga_population: 40,
            ga_generations: 60,
            pso_particles: 40,
            pso_iterations: 60,
            nelder_mead_iterations: 200,
            lbfgs_iterations: 100,
            bfgs_iterations: 100,
            polish_iterations: 30,
            polish_step: 0.01,
            polish_tolerance: 1e-9,
        }
    }
}

/// The result of one method (docs/cli.md `optimize --json`, one entry of `runs`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodRun {
    /// The method.
    pub method: Method,
    /// The free variables, e.g. `d,pg,nu`.
    pub vars: VarSet,
    /// What the method optimized.
    pub objective: Objective,
    /// For the smoothed methods: which surrogate.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub surrogate: Option<SurrogateKind>,
    /// The best design, with the exact planner's values.
    pub best: ExactPoint,
    /// For the smoothed methods: the best of their iterates by exact value, before the polish.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub before_polish: Option<ExactPoint>,
    /// Inner solves: every planner run and surrogate solve the method made, polish and
    /// verification included.
    pub inner_evaluations: usize,
    /// Of those, QP solves of the smoothed relaxation.
    pub qp_solves: usize,
    /// Of those, soft DP solves.
    pub soft_solves: usize,
    /// Wall-clock time, s.
    pub wall_s: f64,
    /// Best exact P/m_t against inner solves and time.
    pub history: Vec<HistoryPoint>,
}

impl MethodRun {
    /// A name for tables and legends, e.g. `L-BFGS + polish (soft)`.
    pub fn label(&self) -> String {
        label(self.method, self.surrogate)
    }
}

/// A name for tables and legends: `GA`, `PSO`, `Nelder-Mead + polish (soft)`, ...
pub fn label(method: Method, surrogate: Option<SurrogateKind>) -> String {
    let base = match method {
        Method::Ga => "GA",
        Method::Pso => "PSO",
        Method::NelderMead => "Nelder-Mead + polish",
        Method::Lbfgs => "L-BFGS + polish",
        Method::Bfgs => "BFGS + polish",
    };
    match surrogate {
        Some(kind) if method.is_smoothed() => format!("{base} ({kind})"),
        _ => base.to_string(),
    }
}

/// History of an exact-objective run: the best cost of each snapshot is exact.
fn exact_history(snapshots: &[Snapshot]) -> Vec<HistoryPoint> {
    snapshots
        .iter()
        .map(|s| HistoryPoint {
            evaluations: s.evaluations,
            wall_s: s.wall_s,
            best_power_to_weight_kw_per_kg: power_to_weight_of(s.best_cost),
        })
        .collect()
}

/// Runs `solver` on `problem` in argmin's executor with a [`Recorder`] on `counter` and the
/// clock `started`; `configure` sets the initial state, `best_of` reads a state's best point.
/// With a `deadline`, the executor's timeout (checked after each iteration) stops the run at
/// the first iteration that ends past it. Returns the final state and the snapshots.
fn recorded<O, S, I>(
    problem: O,
    solver: S,
    (counter, started, deadline): (&Counter, Instant, Deadline),
    configure: impl FnOnce(I) -> I,
    best_of: fn(&I) -> Option<DVector<f64>>,
) -> Result<(I, Vec<Snapshot>), Error>
where
    S: Solver<O, I>,
    I: State<Float = f64> + 'static,
{
    let (result, snapshots) =
        recorded_run(problem, solver, (counter, started, deadline), configure, best_of);
    Ok((result?, snapshots))
}

/// [`recorded`], with the snapshots kept when the run fails: what the run reached before its
/// error.
fn recorded_run<O, S, I>(
    problem: O,
    solver: S,
    (counter, started, deadline): (&Counter, Instant, Deadline),
    configure: impl FnOnce(I) -> I,
    best_of: fn(&I) -> Option<DVector<f64>>,
) -> (Result<I, Error>, Vec<Snapshot>)
where
    S: Solver<O, I>,
    I: State<Float = f64> + 'static,
{
    let (recorder, snapshots) = Recorder::new(counter.clone(), started, best_of);
    let mut executor = Executor::new(problem, solver)
        .configure(configure)
        .add_observer(recorder, ObserverMode::Always);
    if let Some(left) = deadline.remaining() {
        executor = executor.timeout(left);
    }
    let result = executor.run().map(|r| r.state);
    let snapshots = snapshots.lock().map(|mut s| std::mem::take(&mut *s)).unwrap_or_default();
    (result, snapshots)
}

/// Whether `error` is the More-Thuente line search refusing a direction that is not a descent
/// direction. Neither of argmin's quasi-Newton methods guards its update against a curvature
/// y·s <= 0 (a line search ended by its width tolerance on the smoothed objective's kinks and
/// noise), after which the inverse Hessian is indefinite and the next direction may climb: the
/// run has then converged as far as it can, and its best iterate is the result
/// (docs/model.md §8, "Gradient methods").
fn is_non_descent(error: &Error) -> bool {
    matches!(
        error.downcast_ref::<argmin::core::ArgminError>(),
        Some(argmin::core::ArgminError::ConditionViolated { text })
            if text.contains("descent direction")
    )
}

/// The snapshots of a quasi-Newton run: its error, but for a non-descent direction, where the
/// run stops at the iterate it reached ([`is_non_descent`]).
fn until_non_descent<I>(
    (result, snapshots): (Result<I, Error>, Vec<Snapshot>),
) -> Result<Vec<Snapshot>, Error> {
    match result {
        Err(e) if !is_non_descent(&e) => Err(e),
        _ => Ok(snapshots),
    }
}

/// The paper's GA on the exact objective.
pub fn run_ga(
    objective: &ExactObjective<'_>,
    settings: &OptimizeSettings,
) -> Result<MethodRun, Error> {
    type GaState = PopulationState<DVector<f64>, f64>;
    let started = Instant::now();
    let solver = GeneticAlgorithm::new(objective.space.dim(), settings.seed)
        .with_population(settings.ga_population)?;
    let (state, snapshots) = recorded(
        objective.clone(),
        solver,
        (&objective.counter, started, objective.deadline),
        |s: GaState| s.max_iters(settings.ga_generations),
        |s| s.get_best_param().cloned(),
    )?;
    let best = state.get_best_param().cloned().ok_or_else(|| Error::msg("GA found nothing"))?;
    let history = exact_history(&snapshots);
    finish(objective, Method::Ga, None, &best, None, started, history)
}

/// argmin's particle swarm on the exact objective, in the unit box.
pub fn run_pso(
    objective: &ExactObjective<'_>,
    settings: &OptimizeSettings,
) -> Result<MethodRun, Error> {
    type PsoState = PopulationState<Particle<DVector<f64>, f64>, f64>;
    let started = Instant::now();
    let dim = objective.space.dim();
    let unit_box = (DVector::zeros(dim), DVector::from_element(dim, 1.0));
    let solver = ParticleSwarm::new(unit_box, settings.pso_particles)
        .with_rng_generator(ChaCha8Rng::seed_from_u64(settings.seed));
    let (state, snapshots) = recorded(
        objective.clone(),
        solver,
        (&objective.counter, started, objective.deadline),
        |s: PsoState| s.max_iters(settings.pso_iterations),
        |s| s.get_best_param().map(|p| p.position.clone()),
    )?;
    let best = state
        .get_best_param()
        .map(|p| p.position.clone())
        .ok_or_else(|| Error::msg("PSO found nothing"))?;
    let history = exact_history(&snapshots);
    finish(objective, Method::Pso, None, &best, None, started, history)
}

type Simplex = IterState<DVector<f64>, (), (), (), (), f64>;

/// Nelder-Mead from `start` (normalized) with a simplex of edge `edge` pointing into the box, at
/// most `iterations` iterations (and none ending past `deadline`), on a guarded `objective` (a
/// failed cost ends the run with that error instead of argmin's panic). Returns the best point
/// and the snapshots.
fn nelder_mead<O>(
    objective: O,
    (counter, started, deadline): (&Counter, Instant, Deadline),
    start: &DVector<f64>,
    edge: f64,
    iterations: u64,
    sd_tolerance: f64,
) -> Result<(DVector<f64>, Vec<Snapshot>), Error>
where
    O: CostFunction<Param = DVector<f64>, Output = f64>,
{
    let (guarded, failure) = Guarded::new(objective);
    let solver = NelderMead::new(inward_simplex(start, edge)).with_sd_tolerance(sd_tolerance)?;
    let (state, snapshots) = recorded(
        guarded,
        solver,
        (counter, started, deadline),
        |s: Simplex| s.max_iters(iterations),
        |s| s.get_best_param().cloned(),
    )?;
    if let Some(message) = failure.lock().ok().and_then(|f| f.clone()) {
        return Err(Error::msg(message));
    }
    let best = state.get_best_param().cloned().unwrap_or_else(|| start.clone());
    Ok((best, snapshots))
}

/// A short Nelder-Mead on the exact objective from `start` (normalized), with a simplex of edge
/// `settings.polish_step` pointing into the box. Returns the best point (projected into the
/// box, which is what the objective saw) and its snapshots.
pub fn polish<O>(
    objective: &O,
    clock: (&Counter, Instant, Deadline),
    start: &DVector<f64>,
    settings: &OptimizeSettings,
) -> Result<(DVector<f64>, Vec<Snapshot>), Error>
where
    O: CostFunction<Param = DVector<f64>, Output = f64> + Clone,
{
    let (best, snapshots) = nelder_mead(
        objective.clone(),
        clock,
        start,
        settings.polish_step,
        settings.polish_iterations,
        settings.polish_tolerance,
    )?;
    Ok((best.map(|u| u.clamp(0.0, 1.0)), snapshots))
}

/// A Nelder-Mead simplex at `start` (normalized) with edges of length `edge` along each axis,
/// each pointing into the unit box.
fn inward_simplex(start: &DVector<f64>, edge: f64) -> Vec<DVector<f64>> {
    let mut simplex = vec![start.clone()];
    for i in 0..start.len() {
        let mut vertex = start.clone();
        vertex[i] += if start[i] + edge <= 1.0 { edge } else { -edge };
        simplex.push(vertex);
    }
    simplex
}

/// Verifies `best` (normalized) with one more exact solve and packs the run.
fn finish(
    objective: &ExactObjective<'_>,
    method: Method,
    surrogate: Option<SurrogateKind>,
    best: &DVector<f64>,
    before_polish: Option<ExactPoint>,
    started: Instant,
    mut history: Vec<HistoryPoint>,
) -> Result<MethodRun, Error> {
    let point = objective.point(&objective.space.design(best.as_slice()))?;
    let evaluations = objective.counter.get();
    // The history is of the best so far: keep it monotone and end it at the verified value.
    let mut best_so_far = f64::NEG_INFINITY;
    for h in history.iter_mut() {
        best_so_far = best_so_far.max(h.best_power_to_weight_kw_per_kg);
        h.best_power_to_weight_kw_per_kg = best_so_far;
    }
    // Values recovered from costs (W/kg and back) can sit an ulp above the verified value of
    // the same design; the verified value wins unless something really was better.
    let verified = point.power_to_weight_kw_per_kg;
    let last = if best_so_far > verified * (1.0 + 1e-12) { best_so_far } else { verified };
    for h in history.iter_mut() {
        h.best_power_to_weight_kw_per_kg = h.best_power_to_weight_kw_per_kg.min(last);
    }
    let wall_s = started.elapsed().as_secs_f64();
    history.push(HistoryPoint { evaluations, wall_s, best_power_to_weight_kw_per_kg: last });
    Ok(MethodRun {
        method,
        vars: objective.space.vars.clone(),
        objective: if surrogate.is_some() { Objective::Smoothed } else { Objective::Exact },
        surrogate,
        best: point,
        before_polish,
        inner_evaluations: evaluations,
        qp_solves: 0,
        soft_solves: 0,
        wall_s,
        history,
    })
}

/// Runs `method` on `exact`; the smoothed methods also need a `surrogate`.
///
/// When `exact.deadline` passes first, the run is cut short: the executor stops after the
/// iteration that ends past it, an exact evaluation gives up, and the run reports the best
/// design it had evaluated exactly by then (its value exact, its history that one point);
/// `Err` if it had evaluated none.
pub fn run(
    method: Method,
    exact: &ExactObjective<'_>,
    surrogate: Option<&Mutex<dyn Surrogate + '_>>,
    settings: &OptimizeSettings,
) -> Result<MethodRun, Error> {
    let started = Instant::now();
    let result = match (method, surrogate) {
        (Method::Ga, _) => run_ga(exact, settings),
        (Method::Pso, _) => run_pso(exact, settings),
        (_, Some(surrogate)) => run_smoothed(method, exact, surrogate, settings),
        (_, None) => Err(Error::msg(format!("{method} needs a smoothed surrogate"))),
    };
    match result {
        Err(e) if exact.deadline.passed() => {
            let kind = match surrogate {
                Some(s) if method.is_smoothed() => {
                    Some(s.lock().map_err(|_| Error::msg("surrogate lock poisoned"))?.kind())
                }
                _ => None,
            };
            cut_short(exact, method, kind, started).ok_or(e)
        }
        other => other,
    }
}

/// The run of `method` stopped by the deadline: the best point `exact` evaluated, if any.
fn cut_short(
    exact: &ExactObjective<'_>,
    method: Method,
    surrogate: Option<SurrogateKind>,
    started: Instant,
) -> Option<MethodRun> {
    let best = exact.best_point()?;
    let (evaluations, wall_s) = (exact.counter.get(), started.elapsed().as_secs_f64());
    Some(MethodRun {
        method,
        vars: exact.space.vars.clone(),
        objective: if surrogate.is_some() { Objective::Smoothed } else { Objective::Exact },
        surrogate,
        best,
        before_polish: None,
        inner_evaluations: evaluations,
        qp_solves: 0,
        soft_solves: 0,
        wall_s,
        history: vec![HistoryPoint {
            evaluations,
            wall_s,
            best_power_to_weight_kw_per_kg: best.power_to_weight_kw_per_kg,
        }],
    })
}

/// L-BFGS or BFGS (More-Thuente) or Nelder-Mead on the smoothed objective from the base
/// design, then the exact polish; both points are evaluated exactly and the better one is
/// reported.
pub fn run_smoothed(
    method: Method,
    exact: &ExactObjective<'_>,
    surrogate: &Mutex<dyn Surrogate + '_>,
    settings: &OptimizeSettings,
) -> Result<MethodRun, Error> {
    let started = Instant::now();
    let kind = surrogate.lock().map_err(|_| Error::msg("surrogate lock poisoned"))?.kind();
    let space = exact.space;
    let start = DVector::from_vec(space.coords(&space.base));
    let solves = Counter::default();
    let objective = |map| {
        SmoothedObjective::new(
            surrogate,
            exact.constants,
            space,
            map,
            exact.counter.clone(),
            solves.clone(),
        )
        .with_deadline(exact.deadline)
    };
    let clock = (&exact.counter, started, exact.deadline);
    let (map, snapshots) = match method {
        Method::Lbfgs | Method::Bfgs => {
            let map = BoxMap::Sine;
            let snapshots =
                quasi_newton(method, objective(map), clock, map.params(&start), settings)?;
            (map, snapshots)
        }
        Method::NelderMead => {
            // A simplex of 10% of the box.
            let (_, snapshots) = nelder_mead(
                objective(BoxMap::Project).value_only(),
                clock,
                &start,
                0.1,
                settings.nelder_mead_iterations,
                1e-8,
            )?;
            (BoxMap::Project, snapshots)
        }
        Method::Ga | Method::Pso => {
            return Err(Error::msg(format!("{method} is not a smoothed-objective method")));
        }
    };

    // The history: each new best point of the smoothed run, evaluated exactly (and counted).
    // The checks are independent, so they run in parallel after the run; a point's wall time
    // is when the optimizer reached it, and the checks' time counts from the polish on.
    let mut distinct: Vec<(&Snapshot, DVector<f64>)> = Vec::new();
    for snapshot in &snapshots {
        let u = map.coords(&snapshot.best_coords);
        if distinct.last().is_none_or(|(_, last)| *last != u) {
            distinct.push((snapshot, u));
        }
    }
    let checked: Vec<ExactPoint> = {
        use rayon::prelude::*;
        distinct
            .par_iter()
            .map(|(_, u)| exact.point(&space.design(u.as_slice())))
            .collect::<Result<_, _>>()?
    };
    let mut history = Vec::new();
    let mut best_exact: Option<(ExactPoint, DVector<f64>)> = None;
    for ((snapshot, u), point) in distinct.iter().zip(checked) {
        // Solves spent when the optimizer reached this point, plus the exact checks so far.
        history.push(HistoryPoint {
            evaluations: snapshot.evaluations + history.len() + 1,
            wall_s: snapshot.wall_s,
            best_power_to_weight_kw_per_kg: point.power_to_weight_kw_per_kg,
        });
        if best_exact
            .as_ref()
            .is_none_or(|(b, _)| point.power_to_weight_kw_per_kg > b.power_to_weight_kw_per_kg)
        {
            best_exact = Some((point, u.clone()));
        }
    }
    let (before_polish, smoothed_optimum) = match best_exact {
        Some(found) => found,
        None => (exact.point(&space.design(start.as_slice()))?, start.clone()),
    };

    // Optima sit on kinks of the exact objective (generator cap, fill bound), where the smoothed
    // optimum is slightly off: a short exact Nelder-Mead from the best iterate (by its exact
    // value, usually the smoothed optimum itself) finishes the job.
    let (polished, polish_snapshots) =
        polish(exact, (&exact.counter, started, exact.deadline), &smoothed_optimum, settings)?;
    history.extend(exact_history(&polish_snapshots));
    let mut run =
        finish(exact, method, Some(kind), &polished, Some(before_polish), started, history)?;
    match kind {
        SurrogateKind::Qp => run.qp_solves = solves.get(),
        SurrogateKind::Soft => run.soft_solves = solves.get(),
    }
    Ok(run)
}

/// The quasi-Newton methods' tolerances on the norm of the gradient (W/kg per unit of the
/// sine-mapped parameters) and on the change of the cost (W/kg) from one iteration to the
/// next. They sit just above the noise of the QP's value (its gap tolerance, about 1e-9 W/kg
/// here): tighter ones only made the line search chase noise (docs/model.md §8, "Outer loop").
const QUASI_NEWTON_TOLERANCES: (f64, f64) = (1e-7, 1e-9);

/// L-BFGS (memory 7) or BFGS, each with argmin's More-Thuente line search, on `objective` from
/// `start` (sine-mapped parameters), at most `settings.lbfgs_iterations` or
/// `settings.bfgs_iterations` iterations. Returns the snapshots of the run.
fn quasi_newton(
    method: Method,
    objective: SmoothedObjective<'_>,
    clock: (&Counter, Instant, Deadline),
    start: DVector<f64>,
    settings: &OptimizeSettings,
) -> Result<Vec<Snapshot>, Error> {
    let (gradient_tolerance, cost_tolerance) = QUASI_NEWTON_TOLERANCES;
    if method == Method::Bfgs {
        // argmin's BFGS needs the outer product s y^T of two parameter vectors
        // (`ArgminDot<P, H>` for P: ArgminDot<G, H>), which argmin-math's nalgebra backend
        // lacks: it implements `ArgminDot<DVector, DMatrix>` for no vector type, so BFGS over
        // `DVector` does not compile. BFGS runs on argmin-math's Vec backend instead,
        // `Vec<f64>` parameters and a `Vec<Vec<f64>>` inverse Hessian, through [`VecParams`].
        type Iter = IterState<Vec<f64>, Vec<f64>, (), Vec<Vec<f64>>, (), f64>;
        // The initial inverse Hessian is the identity in the sine-mapped parameters.
        let identity = <Vec<Vec<f64>> as ArgminEye>::eye(start.len());
        let linesearch = MoreThuenteLineSearch::new().with_width_tolerance(1e-2)?;
        let solver = BFGS::new(linesearch)
            .with_tolerance_grad(gradient_tolerance)?
            .with_tolerance_cost(cost_tolerance)?;
        until_non_descent(recorded_run(
            VecParams(objective),
            solver,
            clock,
            |s: Iter| {
                s.param(start.as_slice().to_vec())
                    .inv_hessian(identity)
                    .max_iters(settings.bfgs_iterations)
            },
            |s| s.get_best_param().map(|p| DVector::from_column_slice(p)),
        ))
    } else {
        type Iter = IterState<DVector<f64>, DVector<f64>, (), (), (), f64>;
        let linesearch = MoreThuenteLineSearch::new().with_width_tolerance(1e-2)?;
        let solver = LBFGS::new(linesearch, 7)
            .with_tolerance_grad(gradient_tolerance)?
            .with_tolerance_cost(cost_tolerance)?;
        until_non_descent(recorded_run(
            objective,
            solver,
            clock,
            |s: Iter| s.param(start).max_iters(settings.lbfgs_iterations),
            |s| s.get_best_param().cloned(),
        ))
    }
}

/// A problem over nalgebra vectors seen by argmin over `Vec<f64>`: for the solvers whose
/// operations argmin-math's nalgebra backend lacks (BFGS, see [`quasi_newton`]).
struct VecParams<O>(O);

impl<O: CostFunction<Param = DVector<f64>, Output = f64>> CostFunction for VecParams<O> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, p: &Vec<f64>) -> Result<f64, Error> {
        self.0.cost(&DVector::from_column_slice(p))
    }
}

impl<O: Gradient<Param = DVector<f64>, Gradient = DVector<f64>>> Gradient for VecParams<O> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;

    fn gradient(&self, p: &Vec<f64>) -> Result<Vec<f64>, Error> {
        Ok(self.0.gradient(&DVector::from_column_slice(p))?.data.into())
    }
}
