//! `yamor evolve`: offline co-evolution of configuration and control (paper Section IV).
//!
//! The genetic algorithm is `evolve`; this module evaluates its genomes by simulating
//! them in process ([`evaluate`]), in parallel on every core, and keeps the records of a run in
//! its directory, with a checkpoint after every generation ([`run`]). [`spec`] is the spec file;
//! [`generation`]: one generation's evaluations as an executor's work (threads or Slurm arrays).

pub mod evaluate;
pub mod generation;
pub mod run;
pub mod spec;

pub use evaluate::{PENALTY, can_assemble, evaluate_all, fitness, forward_speed};
pub use run::{Checkpoint, EvolveError, EvolveOptions, EvolveOutcome, fitness_plot, run_evolution};
pub use spec::{EvaluationSpec, EvolveSpec, Physics, SpecError};
