//! Crossover: two parents exchange subtrees (paper Section IV, after Marbach & Ijspeert 2004).
//!
//! A random non-root node is chosen in each parent; each child is its parent with the chosen
//! subtree replaced by the other parent's, docked where the replaced one was (same parent node,
//! face and rotation). Children go through [`normalise`] and must be valid; up to [`ATTEMPTS`]
//! pairs of cut points are tried, and a child that stays invalid is a copy of its parent.

use super::config::Limits;
use super::genome::Genome;
use super::validity::{ATTEMPTS, Assembly, is_valid, normalise};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// The crossover operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Crossover;

impl Crossover {
    /// `a` with its subtree at `at` (not the root) replaced by `b`'s subtree at `from`,
    /// normalised but not checked.
    pub fn exchange(a: &Genome, at: usize, b: &Genome, from: usize) -> Genome {
        let slot = &a.nodes[at];
        let (Some(parent), face, rotation) = (slot.parent, slot.face, slot.rotation) else {
            return a.clone();
        };
        let branch = b.extract(from);
        // The parent precedes `at`, so removing the subtree at `at` keeps its index.
        let mut child = a.without_subtree(at);
        child.graft(parent, face, rotation, &branch);
        normalise(&child)
    }

    /// Two valid children of the valid parents `a` and `b`. Parents with no node besides the
    /// root have no subtree to give and are copied.
    pub fn apply(
        a: &Genome,
        b: &Genome,
        limits: &Limits,
        assembly: Assembly,
        rng: &mut ChaCha8Rng,
    ) -> (Genome, Genome) {
        let (mut first, mut second) = (None, None);
        if a.len() > 1 && b.len() > 1 {
            for _ in 0..ATTEMPTS {
                if first.is_some() && second.is_some() {
                    break;
                }
                let i = rng.random_range(1..a.len());
                let j = rng.random_range(1..b.len());
                if first.is_none() {
                    let c = Crossover::exchange(a, i, b, j);
                    if is_valid(&c, limits, assembly) {
                        first = Some(c);
                    }
                }
                if second.is_none() {
                    let c = Crossover::exchange(b, j, a, i);
                    if is_valid(&c, limits, assembly) {
                        second = Some(c);
                    }
                }
            }
        }
        (
            first.unwrap_or_else(|| a.clone()),
            second.unwrap_or_else(|| b.clone()),
        )
    }
}
