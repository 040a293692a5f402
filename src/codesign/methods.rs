//! The optimizers compared on equal terms (MODEL §8): each run is an argmin executor over one
//! objective, recorded by a [`Recorder`], and its best design is verified by the exact planner.

use std::sync::{Arc, Mutex};
use std::time::Instant;

use argmin::core::{CostFunction, Executor, PopulationState, State};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::{Particle, ParticleSwarm};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::ga::GeneticAlgorithm;
use super::{ExactObjective, ExactPoint, HistoryPoint, Recorder, Snapshot, power_to_weight_of};
use crate::relax::Relaxation;

/// An outer optimizer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// The paper's real-coded GA on the exact objective.
    Ga,
    /// argmin's Nelder-Mead on the smoothed objective, then an exact polish.
    NelderMead,
    /// argmin's L-BFGS (More-Thuente) on the smoothed objective and its gradient, then an
    /// exact polish.
    Lbfgs,
    /// argmin's particle swarm on the exact objective.
    Pso,
}

impl Method {
    /// Every method, in the order of the comparison table.
    pub const ALL: [Method; 4] = [Method::Ga, Method::Pso, Method::NelderMead, Method::Lbfgs];

    /// Whether the method optimizes the smoothed relaxation (and so needs one).
    pub fn is_smoothed(self) -> bool {
        matches!(self, Method::NelderMead | Method::Lbfgs)
    }

    /// Name as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::Ga => "ga",
            Method::NelderMead => "nelder-mead",
            Method::Lbfgs => "lbfgs",
            Method::Pso => "pso",
        }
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
    /// Iteration limit of the exact Nelder-Mead polish (default 40).
    pub polish_iterations: u64,
    /// Edge of the polish simplex in normalized coordinates (default 0.01, i.e. 1% of the box).
    pub polish_step: f64,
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
            polish_iterations: 40,
            polish_step: 0.01,
        }
    }
}

/// The result of one method (CONTRACT `optimize --json`, one entry of `runs`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodRun {
    /// The method.
    pub method: Method,
    /// The free variables, e.g. `d,pg,nu`.
    pub vars: String,
    /// `exact` or `smoothed`: what the method optimized.
    pub objective: &'static str,
    /// The best design, with the exact planner's values.
    pub best: ExactPoint,
    /// For the smoothed methods: the best of their iterates by exact value, before the polish.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub before_polish: Option<ExactPoint>,
    /// Inner solves: every planner run and QP solve the method made, polish and verification
    /// included.
    pub inner_evaluations: usize,
    /// Of those, QP solves of the smoothed relaxation (0 for the exact-objective methods).
    pub qp_solves: usize,
    /// Wall-clock time, s.
    pub wall_s: f64,
    /// Best exact P/m_t against inner solves.
    pub history: Vec<HistoryPoint>,
}

/// History of an exact-objective run: the best cost of each snapshot is exact.
fn exact_history(snapshots: &[Snapshot]) -> Vec<HistoryPoint> {
    snapshots
        .iter()
        .map(|s| HistoryPoint {
            evaluations: s.evaluations,
            best_power_to_weight_kw_per_kg: power_to_weight_of(s.best_cost),
        })
        .collect()
}

fn taken(snapshots: &Arc<Mutex<Vec<Snapshot>>>) -> Vec<Snapshot> {
    snapshots.lock().map(|mut s| std::mem::take(&mut *s)).unwrap_or_default()
}

/// The paper's GA on the exact objective.
pub fn run_ga(
    objective: &ExactObjective<'_>,
    settings: &OptimizeSettings,
) -> Result<MethodRun, argmin::core::Error> {
    let started = Instant::now();
    let solver =
        GeneticAlgorithm::new(objective.space.dim(), settings.ga_population, settings.seed);
    let (recorder, snapshots) =
        Recorder::new(objective.counter.clone(), |s: &PopulationState<Vec<f64>, f64>| {
            s.get_best_param().cloned()
        });
    let result = Executor::new(objective.clone(), solver)
        .configure(|s| s.max_iters(settings.ga_generations))
        .add_observer(recorder, argmin::core::observers::ObserverMode::Always)
        .run()?;
    let best = result
        .state
        .get_best_param()
        .cloned()
        .ok_or_else(|| argmin::core::Error::msg("GA found nothing"))?;
    Ok(finish(
        objective,
        Method::Ga,
        "exact",
        &best,
        None,
        started,
        exact_history(&taken(&snapshots)),
    ))
}

/// argmin's particle swarm on the exact objective, in the unit box.
pub fn run_pso(
    objective: &ExactObjective<'_>,
    settings: &OptimizeSettings,
) -> Result<MethodRun, argmin::core::Error> {
    let started = Instant::now();
    let dim = objective.space.dim();
    let solver = ParticleSwarm::new((vec![0.0; dim], vec![1.0; dim]), settings.pso_particles)
        .with_rng_generator(ChaCha8Rng::seed_from_u64(settings.seed));
    type PsoState = PopulationState<Particle<Vec<f64>, f64>, f64>;
    let (recorder, snapshots) = Recorder::new(objective.counter.clone(), |s: &PsoState| {
        s.get_best_param().map(|p| p.position.clone())
    });
    let result = Executor::new(objective.clone(), solver)
        .configure(|s| s.max_iters(settings.pso_iterations))
        .add_observer(recorder, argmin::core::observers::ObserverMode::Always)
        .run()?;
    let best = result
        .state
        .get_best_param()
        .map(|p| p.position.clone())
        .ok_or_else(|| argmin::core::Error::msg("PSO found nothing"))?;
    Ok(finish(
        objective,
        Method::Pso,
        "exact",
        &best,
        None,
        started,
        exact_history(&taken(&snapshots)),
    ))
}

/// A short Nelder-Mead on the exact objective from `start` (normalized), with a simplex of edge
/// `settings.polish_step` pointing into the box. Returns the best point and its snapshots.
pub fn polish<O>(
    objective: &O,
    counter: &super::Counter,
    start: &[f64],
    settings: &OptimizeSettings,
) -> Result<(Vec<f64>, Vec<Snapshot>), argmin::core::Error>
where
    O: CostFunction<Param = Vec<f64>, Output = f64> + Clone,
{
    let solver =
        NelderMead::new(inward_simplex(start, settings.polish_step)).with_sd_tolerance(1e-9)?;
    let (recorder, snapshots) = Recorder::new(
        counter.clone(),
        |s: &argmin::core::IterState<Vec<f64>, (), (), (), (), f64>| s.get_best_param().cloned(),
    );
    let result = Executor::new(objective.clone(), solver)
        .configure(|s| s.max_iters(settings.polish_iterations))
        .add_observer(recorder, argmin::core::observers::ObserverMode::Always)
        .run()?;
    let best = result.state.get_best_param().cloned().unwrap_or_else(|| start.to_vec());
    // Nelder-Mead may step outside the box; the objective saw the projection, so report it.
    let best = best.iter().map(|u| u.clamp(0.0, 1.0)).collect();
    Ok((best, taken(&snapshots)))
}

/// A Nelder-Mead simplex at `start` (normalized) with edges of length `edge` along each axis,
/// each pointing into the unit box.
fn inward_simplex(start: &[f64], edge: f64) -> Vec<Vec<f64>> {
    let mut simplex = vec![start.to_vec()];
    for i in 0..start.len() {
        let mut vertex = start.to_vec();
        vertex[i] += if start[i] + edge <= 1.0 { edge } else { -edge };
        simplex.push(vertex);
    }
    simplex
}

/// Verifies `best` (normalized) with one more exact solve and packs the run.
pub(crate) fn finish(
    objective: &ExactObjective<'_>,
    method: Method,
    kind: &'static str,
    best: &[f64],
    before_polish: Option<ExactPoint>,
    started: Instant,
    mut history: Vec<HistoryPoint>,
) -> MethodRun {
    let point = objective.point(&objective.space.design(best));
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
    history.push(HistoryPoint { evaluations, best_power_to_weight_kw_per_kg: last });
    MethodRun {
        method,
        vars: objective.space.vars.label(),
        objective: kind,
        best: point,
        before_polish,
        inner_evaluations: evaluations,
        qp_solves: 0,
        wall_s: started.elapsed().as_secs_f64(),
        history,
    }
}

/// Runs `method` on `exact` (the smoothed methods also on `relaxation`, which they require).
pub fn run(
    method: Method,
    exact: &ExactObjective<'_>,
    relaxation: Option<&Mutex<Relaxation>>,
    settings: &OptimizeSettings,
) -> Result<MethodRun, argmin::core::Error> {
    match (method, relaxation) {
        (Method::Ga, _) => run_ga(exact, settings),
        (Method::Pso, _) => run_pso(exact, settings),
        (_, Some(relaxation)) => run_smoothed(method, exact, relaxation, settings),
        (_, None) => {
            Err(argmin::core::Error::msg(format!("{} needs the relaxation", method.name())))
        }
    }
}

/// L-BFGS (More-Thuente) or Nelder-Mead on the smoothed objective from the base design, then
/// the exact polish; both points are evaluated exactly and the better one is reported.
pub fn run_smoothed(
    method: Method,
    exact: &ExactObjective<'_>,
    relaxation: &Mutex<Relaxation>,
    settings: &OptimizeSettings,
) -> Result<MethodRun, argmin::core::Error> {
    use super::smoothed::{BoxMap, SmoothedObjective};
    use argmin::solver::linesearch::MoreThuenteLineSearch;
    use argmin::solver::quasinewton::LBFGS;
    type Iter = argmin::core::IterState<Vec<f64>, Vec<f64>, (), (), (), f64>;
    type Simplex = argmin::core::IterState<Vec<f64>, (), (), (), (), f64>;

    let started = Instant::now();
    let space = exact.space;
    let start = space.coords(&space.base);
    let qp = super::Counter::default();
    let (map, snapshots) = match method {
        Method::Lbfgs => {
            let map = BoxMap::Sine;
            let objective = SmoothedObjective::new(
                relaxation,
                exact.constants,
                space,
                map,
                exact.counter.clone(),
                qp.clone(),
            );
            // Tolerances sit just above the noise of the QP's value (its gap tolerance, about
            // 1e-9 W/kg here): tighter ones only made the line search chase noise, about half
            // the solves of a run for no measurable gain (see the README).
            let linesearch = MoreThuenteLineSearch::new().with_width_tolerance(1e-2)?;
            let solver =
                LBFGS::new(linesearch, 7).with_tolerance_grad(1e-7)?.with_tolerance_cost(1e-9)?;
            let (recorder, snapshots) =
                Recorder::new(exact.counter.clone(), |s: &Iter| s.get_best_param().cloned());
            Executor::new(objective, solver)
                .configure(|s| s.param(map.params(&start)).max_iters(settings.lbfgs_iterations))
                .add_observer(recorder, argmin::core::observers::ObserverMode::Always)
                .run()?;
            (map, snapshots)
        }
        Method::NelderMead => {
            let map = BoxMap::Project;
            let objective = SmoothedObjective::new(
                relaxation,
                exact.constants,
                space,
                map,
                exact.counter.clone(),
                qp.clone(),
            );
            // A simplex of 10% of the box.
            let solver = NelderMead::new(inward_simplex(&start, 0.1)).with_sd_tolerance(1e-8)?;
            let (recorder, snapshots) =
                Recorder::new(exact.counter.clone(), |s: &Simplex| s.get_best_param().cloned());
            Executor::new(objective, solver)
                .configure(|s| s.max_iters(settings.nelder_mead_iterations))
                .add_observer(recorder, argmin::core::observers::ObserverMode::Always)
                .run()?;
            (map, snapshots)
        }
        Method::Ga | Method::Pso => {
            return Err(argmin::core::Error::msg("not a smoothed-objective method"));
        }
    };
    let snapshots = taken(&snapshots);

    // The history: each new best point of the smoothed run, evaluated exactly (and counted).
    let mut history = Vec::new();
    let mut last_coords: Option<Vec<f64>> = None;
    let mut best_exact: Option<(ExactPoint, Vec<f64>)> = None;
    for snapshot in &snapshots {
        let u = map.coords(&snapshot.best_coords);
        if last_coords.as_ref() == Some(&u) {
            continue;
        }
        let point = exact.point(&space.design(&u));
        // Solves spent when the optimizer reached this point, plus the exact checks so far.
        history.push(HistoryPoint {
            evaluations: snapshot.evaluations + history.len() + 1,
            best_power_to_weight_kw_per_kg: point.power_to_weight_kw_per_kg,
        });
        last_coords = Some(u.clone());
        if best_exact
            .as_ref()
            .is_none_or(|(b, _)| point.power_to_weight_kw_per_kg > b.power_to_weight_kw_per_kg)
        {
            best_exact = Some((point, u));
        }
    }
    let (before_polish, smoothed_optimum) = match best_exact {
        Some(found) => found,
        None => (exact.point(&space.design(&start)), start.clone()),
    };

    // Optima sit on kinks of the exact objective (generator cap, fill bound), where the smoothed
    // optimum is slightly off: a short exact Nelder-Mead from the best iterate (by its exact
    // value, usually the smoothed optimum itself) finishes the job.
    let (polished, polish_snapshots) = polish(exact, &exact.counter, &smoothed_optimum, settings)?;
    history.extend(exact_history(&polish_snapshots));
    let mut run =
        finish(exact, method, "smoothed", &polished, Some(before_polish), started, history);
    run.qp_solves = qp.get();
    Ok(run)
}
