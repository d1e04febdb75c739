//! Mutation, and the random genomes of the first generation.
//!
//! [`Mutation::apply`] changes a genome gene by gene: control genes (E, phi, mirror phi) get a
//! Gaussian perturbation with probability `control` each; structural genes with probability
//! `structure` each: the docking face moves to a free face of the parent, the rotation turns to
//! another quarter turn, the initial angle gets a Gaussian perturbation, rigid and oscillating
//! swap, a mirror is added or removed. With probability `add_module` a random module is docked on
//! a free face, with probability `remove_module` a random subtree (never the root) is removed.
//! The result goes through [`normalise`] and must be valid, or the operator is tried again.

use super::config::{EvolutionConfig, MutationConfig};
use super::genome::{Genome, Node, degrees_of_freedom};
use super::validity::{ATTEMPTS, Assembly, MAX_ANGLE, is_valid, normalise, phenotype};
use protocol::Role;
use protocol::geometry::QuarterTurn;
use protocol::units::MAX_ENERGY;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::TAU;

/// Smallest energy of a random module, rad^2.
const RANDOM_MIN_ENERGY: f64 = 0.05;

/// A standard normal draw (Box-Muller).
pub(crate) fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = 1.0 - rng.random::<f64>();
    let v: f64 = rng.random::<f64>();
    (-2.0 * u.ln()).sqrt() * (TAU * v).cos()
}

/// The mutation operator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mutation {
    /// Rates and step sizes.
    pub rates: MutationConfig,
    /// Probability that a new limb on a mirrorable site is mirrored.
    pub symmetry: f64,
}

impl Mutation {
    /// The mutation of a GA configuration. Under `limits.symmetric` every new limb on a
    /// mirrorable site is mirrored (an unmirrored one would be refused anyway).
    pub fn of(config: &EvolutionConfig) -> Mutation {
        Mutation {
            rates: config.mutation,
            symmetry: if config.limits.symmetric {
                1.0
            } else {
                config.symmetry
            },
        }
    }

    /// A random module docked on a random free face of `parent`, if it has one: random rotation,
    /// angle uniform in `[-MAX_ANGLE, MAX_ANGLE]`, rigid with probability 1/4, E uniform in
    /// `[0.05, pi/4]`, phi uniform in `[0, 2 pi)`, mirrored (where the site allows) with
    /// probability `symmetry`. Returns whether a module was added.
    pub fn add_random_module(&self, g: &mut Genome, parent: usize, rng: &mut ChaCha8Rng) -> bool {
        let free = g.free_faces(parent);
        if free.is_empty() {
            return false;
        }
        let face = free[rng.random_range(0..free.len())];
        g.nodes.push(Node {
            parent: Some(parent),
            face,
            rotation: QuarterTurn(rng.random_range(0..4u8)),
            angle: rng.random_range(-MAX_ANGLE..=MAX_ANGLE),
            role: if rng.random_bool(0.25) {
                Role::Rigid
            } else {
                Role::Oscillating
            },
            energy: rng.random_range(RANDOM_MIN_ENERGY..=MAX_ENERGY),
            phase: rng.random_range(0.0..TAU),
            mirror_phase: None,
        });
        let i = g.nodes.len() - 1;
        if g.can_mirror(i) && rng.random_bool(self.symmetry) {
            g.nodes[i].mirror_phase = Some(rng.random_range(0.0..TAU));
        }
        true
    }

    /// A random valid genome of 1 to `max_nodes` nodes: a random root, then modules added one by
    /// one on random nodes, each kept only if the genome stays valid. With an exact number of
    /// oscillating modules (`limits.dof`), modules are added (each kept if the genome stays
    /// within [`Limits::growing`]) until the robot has exactly that many, whatever `max_nodes`;
    /// a genome that gets stuck short of it is started again, at most [`ATTEMPTS`] times. If
    /// every try got stuck, the result is not valid (see [`Evolution::new`]).
    ///
    /// [`Limits::growing`]: super::config::Limits::growing
    /// [`Evolution::new`]: super::Evolution::new
    pub fn random_genome(
        &self,
        max_nodes: usize,
        limits: &super::config::Limits,
        assembly: Assembly,
        rng: &mut ChaCha8Rng,
    ) -> Genome {
        let Some(dof) = limits.dof else {
            let root = Genome::single(rng.random_range(RANDOM_MIN_ENERGY..=MAX_ENERGY));
            let target = rng.random_range(1..=max_nodes.max(1));
            return self.grow(root, target, limits, assembly, rng, |_| false);
        };
        let growing = limits.growing();
        let mut g = Genome::single(MAX_ENERGY);
        for _ in 0..ATTEMPTS {
            let root = Genome::single(rng.random_range(RANDOM_MIN_ENERGY..=MAX_ENERGY));
            g = self.grow(root, limits.max_modules, &growing, assembly, rng, |robot| {
                degrees_of_freedom(robot) >= dof
            });
            if is_valid(&g, limits, assembly) {
                break;
            }
        }
        g
    }

    /// `root`, then modules added on random nodes, each kept if the genome stays valid under
    /// `limits`, until it has `target` nodes, its phenotype satisfies `done`, or [`ATTEMPTS`]
    /// tries per node went by.
    fn grow(
        &self,
        root: Genome,
        target: usize,
        limits: &super::config::Limits,
        assembly: Assembly,
        rng: &mut ChaCha8Rng,
        done: impl Fn(&protocol::Robot) -> bool,
    ) -> Genome {
        let mut g = root;
        let mut tries = 0;
        while g.len() < target && tries < ATTEMPTS * target {
            tries += 1;
            let mut next = g.clone();
            let parent = rng.random_range(0..next.len());
            if self.add_random_module(&mut next, parent, rng) {
                let next = normalise(&next);
                if let Some(robot) = phenotype(&next, limits, assembly) {
                    g = next;
                    if done(&robot) {
                        break;
                    }
                }
            }
        }
        g
    }

    /// One mutation of `g`, normalised but not checked.
    pub fn mutate(&self, g: &Genome, rng: &mut ChaCha8Rng) -> Genome {
        let r = self.rates;
        let mut g = g.clone();
        for i in 0..g.len() {
            let docked = g.nodes[i].parent.is_some();
            if rng.random_bool(r.control) {
                g.nodes[i].energy += r.energy_sigma * gaussian(rng);
            }
            if docked && rng.random_bool(r.control) {
                g.nodes[i].phase += r.phase_sigma * gaussian(rng);
            }
            if g.nodes[i].mirror_phase.is_some() && rng.random_bool(r.control) {
                let step = r.phase_sigma * gaussian(rng);
                g.nodes[i].mirror_phase = g.nodes[i].mirror_phase.map(|phi| phi + step);
            }
            if rng.random_bool(r.structure) {
                g.nodes[i].angle += r.angle_sigma * gaussian(rng);
            }
            if rng.random_bool(r.structure) {
                g.nodes[i].role = match g.nodes[i].role {
                    Role::Oscillating => Role::Rigid,
                    Role::Rigid => Role::Oscillating,
                };
            }
            let Some(parent) = g.nodes[i].parent else {
                continue;
            };
            if rng.random_bool(r.structure) {
                let free = g.free_faces(parent);
                if !free.is_empty() {
                    g.nodes[i].face = free[rng.random_range(0..free.len())];
                }
            }
            if rng.random_bool(r.structure) {
                let turn = rng.random_range(1..4u8);
                g.nodes[i].rotation = QuarterTurn((g.nodes[i].rotation.0 + turn) % 4);
            }
            if rng.random_bool(r.structure) {
                g.nodes[i].mirror_phase = match g.nodes[i].mirror_phase {
                    Some(_) => None,
                    None if g.can_mirror(i) => Some(rng.random_range(0.0..TAU)),
                    None => None,
                };
            }
        }
        if rng.random_bool(r.add_module) {
            let parent = rng.random_range(0..g.len());
            self.add_random_module(&mut g, parent, rng);
        }
        if g.len() > 1 && rng.random_bool(r.remove_module) {
            let i = rng.random_range(1..g.len());
            g = g.without_subtree(i);
        }
        normalise(&g)
    }

    /// A valid mutation of the valid genome `g`: [`mutate`](Self::mutate) until the result is
    /// valid, at most [`ATTEMPTS`] times, else `g` itself.
    pub fn apply(
        &self,
        g: &Genome,
        limits: &super::config::Limits,
        assembly: Assembly,
        rng: &mut ChaCha8Rng,
    ) -> Genome {
        for _ in 0..ATTEMPTS {
            let m = self.mutate(g, rng);
            if is_valid(&m, limits, assembly) {
                return m;
            }
        }
        g.clone()
    }
}
