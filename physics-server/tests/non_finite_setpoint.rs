//! A setpoint carrying NaN or infinity never reaches a servo or the telemetry: the previous
//! setpoint stays in force, as for a lost packet.
mod common;
use common::*;
use physics_server::{ServerCore, WorldConfig};
use protocol::message::SetpointMessage;

#[test]
fn a_setpoint_with_a_non_finite_number_is_ignored_and_the_previous_one_stays() {
    let robot = snake(2);
    let mut core = ServerCore::new(&robot, &WorldConfig::default()).expect("builds");
    let good = SetpointMessage {
        target: 0.3,
        rate: 0.0,
        x: 0.3,
        v: 0.1,
        parent_age: 0,
        master_seq: 0,
    };
    core.begin_tick();
    assert!(core.apply(1, &good));
    core.finish_tick();
    for bad in [
        SetpointMessage {
            target: f64::NAN,
            ..good
        },
        SetpointMessage {
            rate: f64::INFINITY,
            ..good
        },
        SetpointMessage {
            x: f64::NAN,
            ..good
        },
        SetpointMessage {
            v: f64::NEG_INFINITY,
            ..good
        },
    ] {
        core.begin_tick();
        assert!(!core.apply(1, &bad), "{bad:?}");
        let row = core.row();
        assert_eq!((row.targets[1], row.x[1], row.v[1]), (0.3, 0.3, 0.1));
        core.finish_tick();
    }
    core.begin_tick();
    assert!(core.row().angles.iter().all(|a| a.is_finite()));
}
