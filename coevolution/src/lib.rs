//! Offline co-evolution of configuration and control (paper Section IV): a genetic algorithm over
//! tree genomes.
//!
//! - [`Genome`]: the tree of [`Node`]s, each with structural genes (docking face, rotation,
//!   initial joint angle, rigid or oscillating) and control genes (E, phi, and the mirror limb's
//!   own first phase); it decodes into a protocol robot file whose `mirror` sections are
//!   protocol's symmetric mapping, and resolves into a [`protocol::Robot`].
//! - [`validity`]: what a valid genome is (it resolves, fits the [`Limits`], can be assembled)
//!   and the repair ([`normalise`]) every operator's output goes through.
//! - The operators: [`Mutation`], [`Crossover`] (subtree exchange), [`Selection`] (tournament)
//!   and elitist replacement ([`elites`]).
//! - [`Evolution`]: the generations as an ask/tell state machine, serialisable for checkpoints.
//!
//! Like `master_node::optimize`, nothing here does I/O or runs a simulation: the caller evaluates the
//! genomes (`yamor evolve` simulates each one) and tells their fitnesses.

mod config;
mod crossover;
mod evolution;
mod genome;
mod mutation;
mod selection;
pub mod validity;

pub use config::{ConfigError, EvolutionConfig, Limits, MutationConfig, SelectionConfig};
pub use crossover::Crossover;
pub use evolution::{Evolution, EvolutionAsk, EvolutionTellError, GenerationStats, Individual};
pub use genome::{Genome, Node, degrees_of_freedom};
pub use mutation::Mutation;
pub use selection::{Selection, elites};
pub use validity::{ATTEMPTS, Assembly, MAX_ANGLE, any_assembly, is_valid, normalise, phenotype};
