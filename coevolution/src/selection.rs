//! Selection (tournament) and replacement (elitist).

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// Tournament selection: the fittest of `size` individuals drawn with replacement.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Selection {
    /// Tournament size, >= 1.
    pub size: usize,
}

impl Selection {
    /// Index of the winner among `fitness` (m/s; higher is better, ties go to the lower index).
    /// `fitness` must not be empty.
    pub fn pick(&self, fitness: &[f64], rng: &mut ChaCha8Rng) -> usize {
        let mut best = rng.random_range(0..fitness.len());
        for _ in 1..self.size.max(1) {
            let c = rng.random_range(0..fitness.len());
            if fitness[c] > fitness[best] || (fitness[c] == fitness[best] && c < best) {
                best = c;
            }
        }
        best
    }
}

/// Elitist replacement: the indices of the `elite` fittest individuals, fittest first (ties in
/// index order). They go on to the next generation unchanged, with their fitness.
pub fn elites(fitness: &[f64], elite: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..fitness.len()).collect();
    order.sort_by(|&a, &b| fitness[b].total_cmp(&fitness[a]).then(a.cmp(&b)));
    order.truncate(elite);
    order
}
