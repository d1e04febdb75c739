//! The genetic algorithm as an ask/tell state machine, like [`crate::optimize::Powell`].
//!
//! [`Evolution::next`] gives the genomes of the current generation that have no fitness yet;
//! [`Evolution::tell`] reports their fitnesses (m/s, in the same order) and breeds the next
//! generation: the `elite` fittest survive unchanged with their fitness (elitist replacement),
//! the rest are offspring of parents chosen by tournament ([`Selection`]), crossed over with
//! probability `crossover` ([`Crossover`]) and mutated ([`Mutation`]).
//!
//! Every random choice of generation `g` comes from a generator seeded by `(seed, g)`, so the
//! state holds no generator: a deserialised checkpoint continues exactly as the run it came from.

use super::config::{ConfigError, EvolutionConfig};
use super::crossover::Crossover;
use super::genome::{Genome, degrees_of_freedom};
use super::mutation::Mutation;
use super::selection::{Selection, elites};
use super::validity::{ATTEMPTS, Assembly, is_valid, phenotype};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// A genome and, once evaluated, its fitness (m/s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Individual {
    /// The genotype.
    pub genome: Genome,
    /// Its fitness, m/s; `None` until told.
    pub fitness: Option<f64>,
}

/// What one generation reached.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenerationStats {
    /// Generation number, from 0 (the random start).
    pub generation: usize,
    /// Best fitness of the generation, m/s.
    pub best: f64,
    /// Mean fitness, m/s.
    pub mean: f64,
    /// Worst fitness, m/s.
    pub worst: f64,
    /// Fitness evaluations so far (elites are not evaluated again).
    pub evaluations: usize,
    /// The generation's best genome.
    pub best_genome: Genome,
    /// Its phenotype's modules and oscillating modules.
    pub best_modules: usize,
    /// Its phenotype's degrees of freedom.
    pub best_dof: usize,
}

/// What the genetic algorithm wants next.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum EvolutionAsk {
    /// Evaluate these genomes and [`Evolution::tell`] their fitnesses in this order.
    Evaluate {
        /// The generation they belong to.
        generation: usize,
        /// The genomes.
        genomes: Vec<Genome>,
    },
    /// Every generation has been evaluated.
    Done,
}

/// Fitnesses could not be told.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvolutionTellError {
    #[error("the evolution is finished and asked for no fitness")]
    Finished,
    #[error("{got} fitnesses told for {expected} genomes")]
    Count { expected: usize, got: usize },
    #[error("fitness {value} of genome {index} is not a finite number")]
    NotFinite { index: usize, value: f64 },
}

/// The genetic algorithm. See the [module docs](self).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evolution {
    config: EvolutionConfig,
    /// The generation being evaluated (or the last one, when finished).
    generation: usize,
    population: Vec<Individual>,
    history: Vec<GenerationStats>,
    evaluations: usize,
    finished: bool,
}

/// The generator of generation `g`'s random choices.
fn generator(seed: u64, generation: usize) -> ChaCha8Rng {
    let stream = (generation as u64).wrapping_add(1);
    ChaCha8Rng::seed_from_u64(seed ^ stream.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

impl Evolution {
    /// Generation 0: `config.population` random valid genomes. With an exact number of
    /// oscillating modules (`limits.dof`) that no random genome reaches under the other limits,
    /// the error names `evolution.limits.dof`.
    pub fn new(config: EvolutionConfig, assembly: Assembly) -> Result<Evolution, ConfigError> {
        config.validate()?;
        let mut rng = generator(config.seed, 0);
        let mutation = Mutation::of(&config);
        let population = (0..config.population)
            .map(|_| Individual {
                genome: mutation.random_genome(
                    config.initial_nodes,
                    &config.limits,
                    assembly,
                    &mut rng,
                ),
                fitness: None,
            })
            .collect::<Vec<Individual>>();
        if let Some(dof) = config.limits.dof
            && population
                .iter()
                .any(|i| !is_valid(&i.genome, &config.limits, assembly))
        {
            return Err(ConfigError {
                field: "evolution.limits.dof",
                problem: format!(
                    "no random genome reached exactly {dof} oscillating modules within {} modules \
                     (mirror copies included) and the other limits in {ATTEMPTS} tries",
                    config.limits.max_modules
                ),
            });
        }
        Ok(Evolution {
            config,
            generation: 0,
            population,
            history: Vec::new(),
            evaluations: 0,
            finished: false,
        })
    }

    /// The next question: genomes to evaluate, or done.
    pub fn next(&self) -> EvolutionAsk {
        if self.finished {
            return EvolutionAsk::Done;
        }
        EvolutionAsk::Evaluate {
            generation: self.generation,
            genomes: self
                .population
                .iter()
                .filter(|i| i.fitness.is_none())
                .map(|i| i.genome.clone())
                .collect(),
        }
    }

    /// Reports the fitnesses (m/s) of the genomes [`next`](Self::next) asked for, in its order;
    /// returns the generation's statistics and, unless it was the last, breeds the next one.
    pub fn tell(
        &mut self,
        fitness: &[f64],
        assembly: Assembly,
    ) -> Result<GenerationStats, EvolutionTellError> {
        if self.finished {
            return Err(EvolutionTellError::Finished);
        }
        let open: Vec<usize> = (0..self.population.len())
            .filter(|&i| self.population[i].fitness.is_none())
            .collect();
        if open.len() != fitness.len() {
            return Err(EvolutionTellError::Count {
                expected: open.len(),
                got: fitness.len(),
            });
        }
        if let Some((index, &value)) = fitness.iter().enumerate().find(|(_, f)| !f.is_finite()) {
            return Err(EvolutionTellError::NotFinite { index, value });
        }
        for (&i, &f) in open.iter().zip(fitness) {
            self.population[i].fitness = Some(f);
        }
        self.evaluations += fitness.len();
        let stats = self.statistics(assembly);
        self.history.push(stats.clone());
        if self.generation + 1 >= self.config.generations {
            self.finished = true;
        } else {
            self.breed(assembly);
        }
        Ok(stats)
    }

    fn fitnesses(&self) -> Vec<f64> {
        self.population
            .iter()
            .map(|i| i.fitness.unwrap_or(f64::NEG_INFINITY))
            .collect()
    }

    fn statistics(&self, assembly: Assembly) -> GenerationStats {
        let f = self.fitnesses();
        let best_index = elites(&f, 1).first().copied().unwrap_or(0);
        let best_genome = self.population[best_index].genome.clone();
        let robot = phenotype(&best_genome, &self.config.limits, assembly);
        GenerationStats {
            generation: self.generation,
            best: f[best_index],
            mean: f.iter().sum::<f64>() / f.len() as f64,
            worst: f.iter().copied().fold(f64::INFINITY, f64::min),
            evaluations: self.evaluations,
            best_modules: robot.as_ref().map_or(0, |r| r.len()),
            best_dof: robot.as_ref().map_or(0, degrees_of_freedom),
            best_genome,
        }
    }

    /// Replaces the evaluated population by the next generation.
    fn breed(&mut self, assembly: Assembly) {
        let c = self.config;
        let mut rng = generator(c.seed, self.generation + 1);
        let fitness = self.fitnesses();
        let mut next: Vec<Individual> = elites(&fitness, c.selection.elite)
            .into_iter()
            .map(|i| self.population[i].clone())
            .collect();
        let selection = Selection {
            size: c.selection.tournament,
        };
        let mutation = Mutation::of(&c);
        while next.len() < c.population {
            let a = &self.population[selection.pick(&fitness, &mut rng)].genome;
            let b = &self.population[selection.pick(&fitness, &mut rng)].genome;
            let (x, y) = if rand::RngExt::random_bool(&mut rng, c.selection.crossover) {
                Crossover::apply(a, b, &c.limits, assembly, &mut rng)
            } else {
                (a.clone(), b.clone())
            };
            for child in [x, y] {
                if next.len() < c.population {
                    next.push(Individual {
                        genome: mutation.apply(&child, &c.limits, assembly, &mut rng),
                        fitness: None,
                    });
                }
            }
        }
        self.population = next;
        self.generation += 1;
    }

    /// The settings.
    pub fn config(&self) -> &EvolutionConfig {
        &self.config
    }

    /// The generation under evaluation (the last one once finished).
    pub fn generation(&self) -> usize {
        self.generation
    }

    /// The current population.
    pub fn population(&self) -> &[Individual] {
        &self.population
    }

    /// Statistics of every generation evaluated so far.
    pub fn history(&self) -> &[GenerationStats] {
        &self.history
    }

    /// Fitness evaluations told so far.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// Whether every generation has been evaluated.
    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// The best genome evaluated so far and its fitness (m/s), the earliest of equals.
    pub fn best(&self) -> Option<(&Genome, f64)> {
        let mut best: Option<&GenerationStats> = None;
        for s in &self.history {
            if best.is_none_or(|b| s.best > b.best) {
                best = Some(s);
            }
        }
        best.map(|s| (&s.best_genome, s.best))
    }

    /// Lets a resumed run go on for `generations` generations in all (at least those already
    /// evaluated); the rest of the settings stay.
    pub fn extend(&mut self, generations: usize, assembly: Assembly) {
        self.config.generations = generations.max(self.history.len()).max(1);
        if self.finished && self.history.len() < self.config.generations {
            self.finished = false;
            self.breed(assembly);
        }
    }
}
