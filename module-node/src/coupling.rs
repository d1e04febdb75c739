//! The parent-to-child coupling of paper Eq. 3.

use crate::oscillator::OscillatorState;
use protocol::units::COUPLING_WEIGHT;

/// Smallest parent radius sqrt(x_j^2 + v_j^2) the coupling divides by, rad. Below it the parent is
/// at the singular all-zero state and carries no phase: the coupling is off.
const MIN_PARENT_RADIUS: f64 = 1e-9;

/// Coupling from parent oscillator j to child i (paper Eq. 3):
///
/// ```text
/// p_i = w_ij ((sin(phi_ij) x_j + cos(phi_ij) v_j) sqrt(x_i^2 + v_i^2) / sqrt(x_j^2 + v_j^2) - v_i)
/// ```
///
/// With x = r sin(theta), v = r cos(theta) the first term is r_i cos(theta_j - phi_ij): it pulls the
/// child towards the parent's phase minus phi_ij, so the child lags its parent by phi_ij.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coupling {
    /// phi_ij, rad: the phase by which the child lags its parent.
    pub phase: f64,
    /// w_ij, dimensionless coupling strength (paper Table I: 1.5).
    pub weight: f64,
}

impl Coupling {
    /// A coupling with phase difference `phase` (rad) and the paper's weight 1.5.
    pub fn new(phase: f64) -> Self {
        Coupling {
            phase,
            weight: COUPLING_WEIGHT,
        }
    }

    /// The perturbation p_i on `child` from `parent`, rad.
    pub fn perturbation(&self, child: &OscillatorState, parent: &OscillatorState) -> f64 {
        let rj = parent.norm();
        if rj < MIN_PARENT_RADIUS {
            return 0.0;
        }
        let (s, c) = self.phase.sin_cos();
        let ri = child.norm();
        self.weight * ((s * parent.x + c * parent.y) * ri / rj - child.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    #[test]
    fn a_child_already_lagging_by_phi_on_its_cycle_feels_no_pull() {
        let phi: f64 = 1.3;
        for k in 0..12 {
            let th = f64::from(k) * 0.5;
            let parent = Vector2::new(0.7 * th.sin(), 0.7 * th.cos());
            let child = Vector2::new(0.4 * (th - phi).sin(), 0.4 * (th - phi).cos());
            let p = Coupling::new(phi).perturbation(&child, &parent);
            assert!(p.abs() < 1e-12, "{p}");
        }
    }

    #[test]
    fn a_parent_at_the_singular_zero_state_exerts_nothing() {
        let p = Coupling::new(1.0).perturbation(&Vector2::new(0.3, 0.1), &Vector2::zeros());
        assert_eq!(p, 0.0);
    }
}
