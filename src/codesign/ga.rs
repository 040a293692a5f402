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
use nalgebra::DVector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The smallest population: two binary tournaments and the elites need a few individuals.
pub const MIN_POPULATION: usize = 4;

/// A GA setting out of range: the `with_*` setter that refused it says which and why.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum GaSettingError {
    /// Fewer individuals than [`MIN_POPULATION`].
    #[error("GA population {population} is below {MIN_POPULATION}")]
    Population {
        /// The population asked for.
        population: usize,
    },
    /// As many elites as individuals or more: no child would be made.
    #[error("{elites} GA elites leave no child in a population of {population}")]
    Elites {
        /// The elites asked for.
        elites: usize,
        /// The population they would be carried over in.
        population: usize,
    },
    /// A crossover probability outside [0, 1].
    #[error("GA crossover probability {probability} is outside [0, 1]")]
    CrossoverProbability {
        /// The probability asked for.
        probability: f64,
    },
    /// A distribution index (SBX or polynomial mutation) that is negative or not finite.
    #[error("GA {operator} distribution index {index} must be a finite number >= 0")]
    DistributionIndex {
        /// `crossover` or `mutation`.
        operator: &'static str,
        /// The index asked for.
        index: f64,
    },
}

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
    /// A GA over `dim` genes, seeded, with the defaults: population 40 (the paper-scale
    /// budget of `octcd optimize`), crossover probability 0.9, SBX index 15, polynomial
    /// mutation index 20 with probability 1/dim per gene, 2 elites (Deb's usual settings for
    /// real-coded GAs). The `with_*` setters change one each and refuse values out of range.
    ///
    /// ```
    /// use octcd::codesign::ga::{GaSettingError, GeneticAlgorithm};
    ///
    /// let ga = GeneticAlgorithm::new(3, 7).with_population(20)?.with_elites(1)?;
    /// assert_eq!(ga.evaluations(10), 20 + 10 * 19);
    /// assert!(matches!(
    ///     GeneticAlgorithm::new(3, 7).with_population(3),
    ///     Err(GaSettingError::Population { population: 3 })
    /// ));
    /// # Ok::<(), GaSettingError>(())
    /// ```
    pub fn new(dim: usize, seed: u64) -> GeneticAlgorithm {
        GeneticAlgorithm {
            dim,
            population_size: 40,
            crossover_probability: 0.9,
            crossover_index: 15.0,
            mutation_index: 20.0,
            elites: 2,
            rng: ChaCha8Rng::seed_from_u64(seed),
            costs: Vec::new(),
        }
    }

    /// This GA with `population` individuals, at least [`MIN_POPULATION`] and more than the
    /// elites.
    pub fn with_population(self, population: usize) -> Result<GeneticAlgorithm, GaSettingError> {
        if population < MIN_POPULATION {
            return Err(GaSettingError::Population { population });
        }
        if self.elites >= population {
            return Err(GaSettingError::Elites { elites: self.elites, population });
        }
        Ok(GeneticAlgorithm { population_size: population, ..self })
    }

    /// This GA carrying `elites` individuals over unchanged, fewer than the population (0: no
    /// elitism; argmin's state still keeps the best individual seen).
    pub fn with_elites(self, elites: usize) -> Result<GeneticAlgorithm, GaSettingError> {
        if elites >= self.population_size {
            return Err(GaSettingError::Elites { elites, population: self.population_size });
        }
        Ok(GeneticAlgorithm { elites, ..self })
    }

    /// This GA crossing a pair of parents with `probability` in [0, 1] (else copying them).
    pub fn with_crossover_probability(
        self,
        probability: f64,
    ) -> Result<GeneticAlgorithm, GaSettingError> {
        if !(0.0..=1.0).contains(&probability) {
            return Err(GaSettingError::CrossoverProbability { probability });
        }
        Ok(GeneticAlgorithm { crossover_probability: probability, ..self })
    }

    /// This GA with SBX distribution index `index` (finite, >= 0; larger keeps children
    /// nearer their parents).
    pub fn with_crossover_index(self, index: f64) -> Result<GeneticAlgorithm, GaSettingError> {
        let crossover_index = distribution_index("crossover", index)?;
        Ok(GeneticAlgorithm { crossover_index, ..self })
    }

    /// This GA with polynomial-mutation distribution index `index` (finite, >= 0).
    pub fn with_mutation_index(self, index: f64) -> Result<GeneticAlgorithm, GaSettingError> {
        let mutation_index = distribution_index("mutation", index)?;
        Ok(GeneticAlgorithm { mutation_index, ..self })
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

    fn children(&mut self, population: &[DVector<f64>], count: usize) -> Vec<DVector<f64>> {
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

/// `index` if it is a valid distribution index of `operator`.
fn distribution_index(operator: &'static str, index: f64) -> Result<f64, GaSettingError> {
    if index.is_finite() && index >= 0.0 {
        Ok(index)
    } else {
        Err(GaSettingError::DistributionIndex { operator, index })
    }
}

/// Index of the lowest cost (the first of equals).
fn best_index(costs: &[f64]) -> usize {
    (0..costs.len()).fold(0, |best, i| if costs[i] < costs[best] { i } else { best })
}

type GaState = PopulationState<DVector<f64>, f64>;

impl<O> Solver<O, GaState> for GeneticAlgorithm
where
    O: CostFunction<Param = DVector<f64>, Output = f64> + SyncAlias,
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
            Some(p) if p.len() == self.population_size && p.iter().all(|x| x.len() == self.dim) => {
                p
            }
            _ => (0..self.population_size)
                .map(|_| DVector::from_iterator(self.dim, (0..self.dim).map(|_| self.rng.random())))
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
        let mut next: Vec<DVector<f64>> =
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
        type Param = DVector<f64>;
        type Output = f64;
        fn cost(&self, x: &DVector<f64>) -> Result<f64, Error> {
            Ok(x.iter().map(|xi| (xi - 0.3).powi(2)).sum::<f64>())
        }
    }

    #[test]
    fn finds_the_minimum_of_a_sphere_and_is_deterministic() {
        let run = || {
            Executor::new(Sphere, GeneticAlgorithm::new(3, 7).with_population(30).unwrap())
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

    #[test]
    fn setters_refuse_settings_out_of_range_and_keep_the_rest() {
        let ga = || GeneticAlgorithm::new(2, 1);
        assert_eq!(
            ga().with_population(3).unwrap_err(),
            GaSettingError::Population { population: 3 }
        );
        assert_eq!(ga().with_population(4).unwrap().evaluations(1), 4 + 2);
        assert_eq!(
            ga().with_population(4).unwrap().with_elites(4).unwrap_err(),
            GaSettingError::Elites { elites: 4, population: 4 }
        );
        assert_eq!(ga().with_elites(0).unwrap().evaluations(2), 40 + 2 * 40);
        assert_eq!(
            ga().with_elites(39).unwrap().with_population(39).unwrap_err(),
            GaSettingError::Elites { elites: 39, population: 39 }
        );
        for p in [-0.1, 1.1, f64::NAN] {
            assert!(matches!(
                ga().with_crossover_probability(p),
                Err(GaSettingError::CrossoverProbability { .. })
            ));
        }
        assert!(ga().with_crossover_probability(0.0).is_ok());
        for index in [-1.0, f64::INFINITY, f64::NAN] {
            let operator = |e| match e {
                GaSettingError::DistributionIndex { operator, .. } => operator,
                other => panic!("{other}"),
            };
            assert_eq!(operator(ga().with_crossover_index(index).unwrap_err()), "crossover");
            assert_eq!(operator(ga().with_mutation_index(index).unwrap_err()), "mutation");
        }
        assert!(ga().with_crossover_index(0.0).and_then(|g| g.with_mutation_index(100.0)).is_ok());
    }

    struct Ramp;
    impl CostFunction for Ramp {
        type Param = DVector<f64>;
        type Output = f64;
        fn cost(&self, x: &DVector<f64>) -> Result<f64, Error> {
            Ok(-x[0])
        }
    }

    #[test]
    fn reaches_a_bound_exactly() {
        let result = Executor::new(Ramp, GeneticAlgorithm::new(1, 3).with_population(20).unwrap())
            .configure(|s| s.max_iters(40))
            .run()
            .unwrap();
        assert_eq!(result.state.best_individual.unwrap().as_slice(), [1.0]);
    }
}
