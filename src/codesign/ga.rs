//! The paper's outer loop: a real-coded genetic algorithm, written as an argmin [`Solver`] over
//! a [`PopulationState`] so it shares the executor, iteration limits and observers of the other
//! optimizers (docs/model.md §8).
//!
//! Why not a GA crate: `metaheuristics-nature`'s `Rga` builds here but runs its own loop (no
//! argmin executor, observers or counts) and pulls a second `rand`; the operators below are
//! the standard ones (Deb's simulated binary crossover and polynomial mutation, binary
//! tournaments, elitism) and fit in a page.
//!
//! Genes are normalized coordinates in [0, 1] (see [`super::DesignSpace`]); children are clamped
//! into the box, so a bound is reachable exactly. Each generation's new children are evaluated
//! together with `bulk_cost`, in parallel under argmin's `rayon` feature; the random numbers are
//! drawn sequentially from one seeded generator, so a seed gives the same run on any number of
//! threads.

use argmin::core::{CostFunction, Error, KV, PopulationState, Problem, Solver, SyncAlias};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Real-coded GA settings and its running population.
#[derive(Debug, Clone)]
pub struct GeneticAlgorithm {
    dim: usize,
    population_size: usize,
    /// Probability that a pair of parents is crossed (else copied).
    crossover_probability: f64,
    /// SBX distribution index: larger keeps children nearer their parents.
    crossover_index: f64,
    /// Polynomial-mutation distribution index.
    mutation_index: f64,
    /// Individuals carried over unchanged to the next generation.
    elites: usize,
    rng: ChaCha8Rng,
    costs: Vec<f64>,
}

impl GeneticAlgorithm {
    /// A GA over `dim` genes with `population_size` individuals (at least 4), seeded.
    ///
    /// Defaults: crossover probability 0.9, SBX index 15, polynomial mutation index 20 with
    /// probability 1/dim per gene, 2 elites (Deb's usual settings for real-coded GAs).
    pub fn new(dim: usize, population_size: usize, seed: u64) -> GeneticAlgorithm {
        GeneticAlgorithm {
            dim,
            population_size: population_size.max(4),
            crossover_probability: 0.9,
            crossover_index: 15.0,
            mutation_index: 20.0,
            elites: 2,
            rng: ChaCha8Rng::seed_from_u64(seed),
            costs: Vec::new(),
        }
    }

    /// Inner solves one run makes: the first population, then the children of each generation.
    pub fn evaluations(&self, generations: u64) -> usize {
        self.population_size + generations as usize * (self.population_size - self.elites)
    }

    fn tournament(&mut self) -> usize {
        let a = self.rng.random_range(0..self.population_size);
        let b = self.rng.random_range(0..self.population_size);
        if self.costs[b] < self.costs[a] { b } else { a }
    }

    /// Simulated binary crossover of one gene pair (Deb & Agrawal 1995).
    fn sbx(&mut self, x1: f64, x2: f64) -> (f64, f64) {
        let u: f64 = self.rng.random();
        let exponent = 1.0 / (self.crossover_index + 1.0);
        let beta =
            if u <= 0.5 { (2.0 * u).powf(exponent) } else { (0.5 / (1.0 - u)).powf(exponent) };
        (
            0.5 * ((1.0 + beta) * x1 + (1.0 - beta) * x2),
            0.5 * ((1.0 - beta) * x1 + (1.0 + beta) * x2),
        )
    }

    /// Polynomial mutation of one gene on the unit range (Deb & Goyal 1996).
    fn mutate(&mut self, x: f64) -> f64 {
        let u: f64 = self.rng.random();
        let exponent = 1.0 / (self.mutation_index + 1.0);
        let delta = if u < 0.5 {
            (2.0 * u).powf(exponent) - 1.0
        } else {
            1.0 - (2.0 * (1.0 - u)).powf(exponent)
        };
        x + delta
    }

    fn children(&mut self, population: &[Vec<f64>], count: usize) -> Vec<Vec<f64>> {
        let mut children = Vec::with_capacity(count + 1);
        while children.len() < count {
            let (a, b) = (self.tournament(), self.tournament());
            let (mut c1, mut c2) = (population[a].clone(), population[b].clone());
            if self.rng.random::<f64>() < self.crossover_probability {
                for g in 0..self.dim {
                    if self.rng.random::<f64>() < 0.5 {
                        (c1[g], c2[g]) = self.sbx(c1[g], c2[g]);
                    }
                }
            }
            let mutation_probability = 1.0 / self.dim as f64;
            for child in [&mut c1, &mut c2] {
                for gene in child.iter_mut() {
                    if self.rng.random::<f64>() < mutation_probability {
                        *gene = self.mutate(*gene);
                    }
                    *gene = gene.clamp(0.0, 1.0);
                }
            }
            children.push(c1);
            children.push(c2);
        }
        children.truncate(count);
        children
    }
}

/// Index of the lowest cost (the first of equals).
fn best_index(costs: &[f64]) -> usize {
    (0..costs.len()).fold(0, |best, i| if costs[i] < costs[best] { i } else { best })
}

type GaState = PopulationState<Vec<f64>, f64>;

impl<O> Solver<O, GaState> for GeneticAlgorithm
where
    O: CostFunction<Param = Vec<f64>, Output = f64> + SyncAlias,
{
    fn name(&self) -> &str {
        "Real-coded genetic algorithm"
    }

    fn init(
        &mut self,
        problem: &mut Problem<O>,
        mut state: GaState,
    ) -> Result<(GaState, Option<KV>), Error> {
        let population = match state.take_population() {
            Some(p) if p.len() == self.population_size => p,
            _ => (0..self.population_size)
                .map(|_| (0..self.dim).map(|_| self.rng.random::<f64>()).collect())
                .collect(),
        };
        self.costs = problem.bulk_cost(&population)?;
        let best = best_index(&self.costs);
        Ok((
            state
                .individual(population[best].clone())
                .cost(self.costs[best])
                .population(population),
            None,
        ))
    }

    fn next_iter(
        &mut self,
        problem: &mut Problem<O>,
        mut state: GaState,
    ) -> Result<(GaState, Option<KV>), Error> {
        let population =
            state.take_population().ok_or_else(|| Error::msg("GA state has no population"))?;
        let mut order: Vec<usize> = (0..population.len()).collect();
        order.sort_by(|&a, &b| self.costs[a].total_cmp(&self.costs[b]).then(a.cmp(&b)));
        let children = self.children(&population, self.population_size - self.elites);
        let child_costs = problem.bulk_cost(&children)?;
        let mut next: Vec<Vec<f64>> =
            order[..self.elites].iter().map(|&i| population[i].clone()).collect();
        let mut costs: Vec<f64> = order[..self.elites].iter().map(|&i| self.costs[i]).collect();
        next.extend(children);
        costs.extend(child_costs);
        self.costs = costs;
        let best = best_index(&self.costs);
        Ok((state.individual(next[best].clone()).cost(self.costs[best]).population(next), None))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use argmin::core::Executor;

    struct Sphere;
    impl CostFunction for Sphere {
        type Param = Vec<f64>;
        type Output = f64;
        fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
            Ok(x.iter().map(|xi| (xi - 0.3).powi(2)).sum::<f64>())
        }
    }

    #[test]
    fn finds_the_minimum_of_a_sphere_and_is_deterministic() {
        let run = || {
            Executor::new(Sphere, GeneticAlgorithm::new(3, 30, 7))
                .configure(|s| s.max_iters(60))
                .run()
                .unwrap()
                .state
                .best_individual
                .unwrap()
        };
        let best = run();
        assert!(best.iter().all(|x| (x - 0.3).abs() < 0.02), "{best:?}");
        assert_eq!(best, run());
    }

    struct Ramp;
    impl CostFunction for Ramp {
        type Param = Vec<f64>;
        type Output = f64;
        fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
            Ok(-x[0])
        }
    }

    #[test]
    fn reaches_a_bound_exactly() {
        let result = Executor::new(Ramp, GeneticAlgorithm::new(1, 20, 3))
            .configure(|s| s.max_iters(40))
            .run()
            .unwrap();
        assert_eq!(result.state.best_individual.unwrap(), vec![1.0]);
    }
}
