//! Random initial oscillator states, from the run seed.

use crate::oscillator::OscillatorState;
use nalgebra::Vector2;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The random initial state (x0, v0) of module `module`'s oscillator for run seed `seed`.
///
/// Each module draws from its own generator, seeded from (seed, module), so a module process can
/// compute its start alone and every mode of running agrees. x0 and v0 are uniform in [-1, 1] rad,
/// redrawn when the state is within 0.05 rad of the singular all-zero state (paper Section III).
pub fn random_initial_state(seed: u64, module: usize) -> OscillatorState {
    let stream = seed
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add((module as u64).wrapping_mul(0xD1B5_4A32_D192_ED03))
        ^ 0x5EED_CAFE;
    let mut rng = ChaCha8Rng::seed_from_u64(stream);
    loop {
        let s = Vector2::new(rng.random_range(-1.0..=1.0), rng.random_range(-1.0..=1.0));
        if s.norm() >= 0.05 {
            return s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_seed_and_module_give_the_same_state_and_others_differ() {
        assert_eq!(random_initial_state(7, 3), random_initial_state(7, 3));
        assert_ne!(random_initial_state(7, 3), random_initial_state(8, 3));
        assert_ne!(random_initial_state(7, 3), random_initial_state(7, 4));
    }
}
