//! Fixed constants of the CPG and of the bus (paper Table I and Section III).

/// Time constant tau of every oscillator, s. The period is 2 pi tau = 2 s (paper Table I).
pub const TAU: f64 = 1.0 / std::f64::consts::PI;

/// Oscillation period 2 pi tau, s.
pub const PERIOD: f64 = 2.0;

/// alpha: strength of the attraction to the limit cycle, dimensionless (paper Table I).
pub const ALPHA: f64 = 1.0;

/// w_ij: parent-to-child coupling strength, dimensionless (paper Table I).
pub const COUPLING_WEIGHT: f64 = 1.5;

/// Largest allowed E, rad^2 (paper Table I: E in (0, pi/4]).
pub const MAX_ENERGY: f64 = std::f64::consts::FRAC_PI_4;

/// Smallest allowed E, rad^2 (amplitude sqrt(1e-3) = 0.032 rad, 1.8 degrees).
///
/// The paper only asks E > 0, but the oscillator (Eq. 2) pulls its state onto the cycle at the
/// rate alpha r^2 / (E tau), r^2 = x^2 + v^2: the smaller E, the stiffer the equation. The
/// explicit RKF45 integrator (module-node's `Rkf45`, tolerances 1e-9, smallest step 1e-9 s) must
/// take steps below about 1 / that rate to stay stable. From a random initial state (r^2 up to 2)
/// it needs about 40 steps for the first 10 ms window at E = 1e-3, 7,000 at 1e-6 and 700,000 at
/// 1e-8, and from E of about 3e-9 even its smallest step is unstable and the state overflows to
/// NaN. 1e-3 keeps every window cheap and is the optimiser's own lower bound, so every energy a
/// file, a scripted change or the optimiser can set lies in `[MIN_ENERGY, MAX_ENERGY]`.
pub const MIN_ENERGY: f64 = 1e-3;

/// An energy outside `[MIN_ENERGY, MAX_ENERGY]`.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error(
    "E = {} rad^2 is outside [{MIN_ENERGY}, pi/4]: pi/4 is the paper's largest energy, and below \
     {MIN_ENERGY} the oscillator's equation is too stiff for the integrator (it needs thousands of \
     steps per 10 ms window, and from about 3e-9 it diverges to NaN)",
    crate::quote::value(*.0)
)]
pub struct EnergyOutOfRange(pub f64);

/// Checks that `energy` is a finite E in `[MIN_ENERGY, MAX_ENERGY]`.
pub fn check_energy(energy: f64) -> Result<(), EnergyOutOfRange> {
    if energy.is_finite() && (MIN_ENERGY..=MAX_ENERGY).contains(&energy) {
        Ok(())
    } else {
        Err(EnergyOutOfRange(energy))
    }
}

/// Bus period: modules exchange their state every 10 ms (paper Section III.B), s.
pub const TICK: f64 = 0.01;

/// Ticks per CPG period (2 s / 10 ms).
pub const TICKS_PER_PERIOD: u64 = 200;

/// `phi` wrapped into `[0, 2 pi)` rad.
pub fn wrap_phase(phi: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let wrapped = phi.rem_euclid(tau);
    // rem_euclid of a tiny negative number rounds to 2 pi itself.
    if wrapped >= tau { 0.0 } else { wrapped }
}
