//! No NaN or infinity reaches a servo or a record: energies below `protocol::units::MIN_ENERGY`
//! and non-finite parent states are refused by the firmware.

use module_node::{Firmware, FirmwareConfig, Inbound, ParameterRejected};
use nalgebra::Vector2;
use protocol::Role;
use protocol::clock::{ModuleClock, ParentState};
use protocol::message::{ParameterMessage, StateMessage};
use protocol::units::MIN_ENERGY;

fn child() -> Firmware {
    Firmware::new(FirmwareConfig {
        index: 1,
        role: Role::Oscillating,
        has_oscillator: true,
        coupling_source: Some(0),
        delivery_parent: Some(0),
        offset: 0.0,
        energy: 0.3,
        phase: 1.0,
        initial: Vector2::new(0.9, 0.9),
        parent_state: ParentState::Hold,
        clock: ModuleClock::IDEAL,
    })
}

#[test]
fn an_energy_below_the_lower_bound_from_the_master_is_refused_and_the_output_stays_finite() {
    let mut fw = child();
    let tiny = ParameterMessage {
        module: 1,
        energy: 3e-10,
        phase: 1.0,
    };
    let err = fw
        .apply_parameters(tiny)
        .expect_err("3e-10 is below MIN_ENERGY");
    assert!(matches!(err, ParameterRejected::Energy(_)));
    assert!(err.to_string().contains(&MIN_ENERGY.to_string()), "{err}");
    for tick in 0..50 {
        let out = fw.step(tick, &[Inbound::Parameters(tiny)]);
        let s = out.setpoint;
        assert!(
            s.target.is_finite() && s.rate.is_finite(),
            "tick {tick}: {s:?}"
        );
        assert!(s.x.is_finite() && s.v.is_finite(), "tick {tick}: {s:?}");
    }
    assert_eq!(fw.rejected(), 50);
    assert_eq!(fw.oscillator().map(|o| o.energy), Some(0.3));
    // The bound itself is accepted.
    assert!(
        fw.apply_parameters(ParameterMessage {
            energy: MIN_ENERGY,
            ..tiny
        })
        .is_ok()
    );
}

#[test]
fn a_non_finite_parent_state_is_refused_and_never_reaches_the_setpoint() {
    let mut fw = child();
    let bad = [
        (f64::NAN, 0.1),
        (0.1, f64::INFINITY),
        (f64::MAX, f64::MAX),
        (f64::NEG_INFINITY, f64::NAN),
    ];
    for (tick, &(x, v)) in bad.iter().cycle().take(40).enumerate() {
        let tick = tick as u64;
        let state = StateMessage {
            origin: 0,
            stamp: tick,
            x,
            v,
        };
        let out = fw.step(tick, &[Inbound::State { from: 0, state }]);
        let s = out.setpoint;
        assert!(
            s.target.is_finite() && s.rate.is_finite(),
            "tick {tick}: {s:?}"
        );
        assert!(s.x.is_finite() && s.v.is_finite(), "tick {tick}: {s:?}");
        // A refused state is not relayed to the children either.
        assert!(out.state.is_none_or(|m| m.x.is_finite() && m.v.is_finite()));
    }
    assert_eq!(fw.rejected(), 40);
}
