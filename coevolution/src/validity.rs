//! What makes a genome valid, and the repair every operator's output goes through.
//!
//! A genome is valid when its robot file resolves (protocol's validation and symmetric mapping),
//! the phenotype respects the [`Limits`] (modules, oscillating modules, exactly `dof` of them
//! when set, symmetric about the spine when `symmetric` is set), and the caller's assembly check accepts it. The
//! protocol does not check whether modules overlap in space; the physics server refuses robots
//! whose parts interpenetrate in the initial pose. So the genetic algorithm takes the assembly
//! check as a function ([`Assembly`]); `yamor evolve` passes the physics server's. An offspring
//! that fails any check is discarded and the operator tried again (at most [`ATTEMPTS`] times),
//! after which the unmodified parent is kept: every genome in a population is valid.

use super::config::Limits;
use super::genome::{Genome, degrees_of_freedom};
use protocol::Robot;
use protocol::geometry::Face;
use protocol::units::MAX_ENERGY;
use protocol::units::{MIN_ENERGY, wrap_phase};
use std::collections::BTreeSet;

/// Tries of an operator before it gives up and keeps the parent.
pub const ATTEMPTS: usize = 16;

/// Largest initial joint angle an operator sets, rad (inside the hinge limit of 93 degrees).
pub const MAX_ANGLE: f64 = std::f64::consts::FRAC_PI_2;

/// Whether a robot can be assembled (no parts overlap): true if it can.
pub type Assembly<'a> = &'a (dyn Fn(&Robot) -> bool + Sync);

/// Accepts every robot: for tests of the operators alone.
pub fn any_assembly(_: &Robot) -> bool {
    true
}

/// Puts every gene back into its range and removes conflicts, deterministically, in node order:
/// energies are clamped into `[MIN_ENERGY, MAX_ENERGY]`, phases wrapped into `[0, 2 pi)`, angles
/// clamped to `[-MAX_ANGLE, MAX_ANGLE]`; the root takes no face, rotation, phase or mirror; a node
/// docked on a face that an earlier sibling (or its mirror image) holds, or on the `body_back` of
/// a non-root parent, is dropped with its subtree; a mirror whose site does not allow it is
/// removed.
pub fn normalise(genome: &Genome) -> Genome {
    let mut g = genome.clone();
    for n in &mut g.nodes {
        n.energy = if n.energy.is_finite() {
            n.energy.clamp(MIN_ENERGY, MAX_ENERGY)
        } else {
            MAX_ENERGY / 2.0
        };
        n.phase = finite_phase(n.phase);
        n.mirror_phase = n.mirror_phase.map(finite_phase);
        n.angle = if n.angle.is_finite() {
            n.angle.clamp(-MAX_ANGLE, MAX_ANGLE)
        } else {
            0.0
        };
        n.rotation.0 %= 4;
    }
    if let Some(root) = g.nodes.first_mut() {
        root.parent = None;
        root.face = Face::BodyBack;
        root.rotation.0 = 0;
        root.phase = 0.0;
        root.mirror_phase = None;
    }
    let mut keep = vec![true; g.nodes.len()];
    let mut taken: BTreeSet<(usize, Face)> = BTreeSet::new();
    for i in 1..g.nodes.len() {
        let Some(p) = g.nodes[i].parent.filter(|&p| p < i && keep[p]) else {
            keep[i] = false;
            continue;
        };
        let face = g.nodes[i].face;
        let own_back = face == Face::BodyBack && p != 0;
        if own_back || taken.contains(&(p, face)) {
            keep[i] = false;
            continue;
        }
        taken.insert((p, face));
        if g.nodes[i].mirror_phase.is_some() {
            let site = face.is_side() && g.in_plane(p) && !taken.contains(&(p, face.mirrored()));
            if site {
                taken.insert((p, face.mirrored()));
            } else {
                g.nodes[i].mirror_phase = None;
            }
        }
    }
    g.retain(&keep)
}

fn finite_phase(phi: f64) -> f64 {
    if phi.is_finite() {
        wrap_phase(phi)
    } else {
        0.0
    }
}

/// The phenotype of a valid genome, or `None` if it does not resolve, breaks a limit or cannot
/// be assembled.
pub fn phenotype(genome: &Genome, limits: &Limits, assembly: Assembly) -> Option<Robot> {
    if genome.is_empty() {
        return None;
    }
    let robot = genome.to_robot("genome").ok()?;
    let dof = degrees_of_freedom(&robot);
    let fits = robot.len() <= limits.max_modules
        && dof <= limits.max_dof
        && limits.dof.is_none_or(|d| dof == d)
        && (!limits.symmetric || genome.is_symmetric());
    (fits && assembly(&robot)).then_some(robot)
}

/// Whether a genome is valid (see the [module docs](self)).
pub fn is_valid(genome: &Genome, limits: &Limits, assembly: Assembly) -> bool {
    phenotype(genome, limits, assembly).is_some()
}

/// Whether a genome is already in normal form (what [`normalise`] returns for it).
pub fn is_normal(genome: &Genome) -> bool {
    normalise(genome) == *genome
}
