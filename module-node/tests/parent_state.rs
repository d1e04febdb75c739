//! The firmware's parent-state policies and module clocks against the analytic predictions
//! (docs/model.md, "Module clocks and the parent's state").
//!
//! A child coupled to a parent state that is s seconds old locks to where the parent was s ago:
//! its locked phase difference grows by omega * s (omega = 1 / tau = pi rad/s). With `hold` a
//! state sent during tick k is the parent's state at t_k; it arrives at k + 1 + L (L whole ticks
//! of link latency) and is used until the next one, across the window [t_k+1+L, t_k+2+L]: its
//! age grows from d = (1 + L) T to d + T, T = 10 ms, so the lag is omega (d + T / 2) to first order
//! in omega T. `extrapolate-local` rotates it by its age since arrival (0 to T): the lag is
//! omega d. `extrapolate-synced` rotates it by its true age: no lag.
//!
//! Behind a rigid relay the child takes the relay's copy, which the relay sends in the tick it
//! arrives: the state is two hops old on arrival, 2 d, so the lags are omega (2 d + T / 2), omega 2 d
//! and 0.

use module_node::{CpgNetwork, Oscillator};
use protocol::Robot;
use protocol::clock::{ClockPlan, FirmwareTiming, ModuleClock, ParentState};
use protocol::link::{LinkPlan, LinkSpec};
use protocol::units::{COUPLING_WEIGHT, TAU, TICK, TICKS_PER_PERIOD};
use std::f64::consts::PI;

/// root -> a -> relay (rigid) -> b: b couples to a across the relay, two hops.
const CHAIN: &str = r#"
name = "chain"
[[module]]
id = "root"
energy = 0.4
[[module]]
id = "a"
parent = "root"
face = "lever_front"
energy = 0.3
phase = 1.0
[[module]]
id = "relay"
parent = "a"
face = "lever_front"
role = "rigid"
[[module]]
id = "b"
parent = "relay"
face = "lever_front"
energy = 0.5
phase = 2.5
"#;

fn chain() -> Robot {
    Robot::from_toml(CHAIN, None).expect("valid")
}

fn wrap(a: f64) -> f64 {
    (a + PI).rem_euclid(2.0 * PI) - PI
}

/// The locked phase-lock errors (theta_source - theta_child - phi, rad) of a and b after 12
/// periods, averaged over the last period.
fn locked_errors(latency_ms: f64, timing: &FirmwareTiming) -> [f64; 2] {
    let robot = chain();
    let links = LinkPlan::uniform(
        LinkSpec {
            latency: latency_ms,
            ..LinkSpec::default()
        },
        5,
    );
    let mut net = CpgNetwork::with_timing(&robot, 5, &links, timing);
    let (a, b) = (1, 3);
    let error = |net: &CpgNetwork, child: usize, source: usize| {
        let fw = net.firmwares();
        let theta = |i: usize| Oscillator::phase(&fw[i].oscillator().expect("oscillates").state);
        wrap(theta(source) - theta(child) - fw[child].coupling().phase)
    };
    let mut sums = [0.0; 2];
    let periods = 12;
    for k in 0..periods * TICKS_PER_PERIOD {
        net.step();
        if k >= (periods - 1) * TICKS_PER_PERIOD {
            sums[0] += error(&net, a, 0);
            sums[1] += error(&net, b, a);
        }
    }
    sums.map(|s| s / TICKS_PER_PERIOD as f64)
}

/// Delay of a parent state at its arrival with `latency_ms` per link, s (the bus tick included).
fn delay(latency_ms: f64) -> f64 {
    ((latency_ms / (TICK * 1e3)).floor() + 1.0) * TICK
}

/// The tolerance of the first-order prediction, rad: the held state's phase is a sawtooth of
/// height omega T = 0.031 rad, which the child follows only on average; the second-order terms
/// (omega T)^2 / 2 and the amplitude's response are below 1e-3 rad (measured: under 3e-4).
const TOLERANCE: f64 = 1e-3;

#[test]
fn hold_with_100_ms_latency_shifts_the_locked_phase_by_omega_times_the_delay() {
    let [a, b] = locked_errors(100.0, &FirmwareTiming::with_policy(ParentState::Hold));
    let predicted = (delay(100.0) + TICK / 2.0) / TAU;
    let behind_relay = (2.0 * delay(100.0) + TICK / 2.0) / TAU;
    println!(
        "hold, 100 ms: a {a:.5} rad, predicted {predicted:.5} rad; \
         b {b:.5} rad, predicted {behind_relay:.5} rad"
    );
    assert!((a - predicted).abs() < TOLERANCE, "a: {a} vs {predicted}");
    // b takes a's state as the relay forwards it: the relay's hop adds its own delay.
    assert!(
        (b - behind_relay).abs() < TOLERANCE,
        "b: {b} vs {behind_relay}"
    );
}

#[test]
fn hold_on_the_plain_bus_lags_by_one_and_a_half_ticks_and_a_relay_adds_one_more() {
    let [a, b] = locked_errors(0.0, &FirmwareTiming::with_policy(ParentState::Hold));
    let predicted = 1.5 * TICK / TAU;
    let behind_relay = 2.5 * TICK / TAU;
    assert!((a - predicted).abs() < TOLERANCE, "a: {a} vs {predicted}");
    assert!(
        (b - behind_relay).abs() < TOLERANCE,
        "b: {b} vs {behind_relay}"
    );
}

#[test]
fn extrapolate_local_with_100_ms_latency_lags_by_omega_times_the_transit_delay_only() {
    let timing = FirmwareTiming::with_policy(ParentState::ExtrapolateLocal);
    let [a, b] = locked_errors(100.0, &timing);
    let predicted = delay(100.0) / TAU;
    let behind_relay = 2.0 * delay(100.0) / TAU;
    println!(
        "extrapolate-local, 100 ms: a {a:.5} rad, predicted {predicted:.5}; \
         b {b:.5} rad, predicted {behind_relay:.5}"
    );
    assert!((a - predicted).abs() < TOLERANCE, "a: {a} vs {predicted}");
    assert!(
        (b - behind_relay).abs() < TOLERANCE,
        "b: {b} vs {behind_relay}"
    );
}

#[test]
fn extrapolate_synced_locks_to_phi_exactly_at_any_latency() {
    let timing = FirmwareTiming::with_policy(ParentState::ExtrapolateSynced);
    for latency in [0.0, 100.0, 200.0] {
        let [a, b] = locked_errors(latency, &timing);
        assert!(a.abs() < 1e-5 && b.abs() < 1e-5, "{latency} ms: {a}, {b}");
    }
}

/// Module a's clock `ppm` fast, every other clock ideal.
fn a_fast_by(ppm: f64, parent_state: ParentState) -> FirmwareTiming {
    let mut clocks = vec![ModuleClock::IDEAL; 4];
    clocks[1] = ModuleClock {
        rate: ppm,
        offset: 0.25,
    };
    FirmwareTiming {
        parent_state,
        clocks: ClockPlan { clocks },
    }
}

/// A child whose clock runs rho fast has a natural frequency omega (1 + rho): the averaged phase
/// equation d(delta)/dt = omega rho - (w / 2 tau) sin(delta - delta_0) locks it
/// 2 rho / w rad further ahead (1.3e-4 rad at 100 ppm), and the same in every run.
#[test]
fn a_100_ppm_clock_error_shifts_the_locked_phase_by_2_rho_over_w_the_same_every_run() {
    for policy in ParentState::ALL {
        let ideal = locked_errors(0.0, &FirmwareTiming::with_policy(policy));
        let fast = locked_errors(0.0, &a_fast_by(100.0, policy));
        assert_eq!(
            fast,
            locked_errors(0.0, &a_fast_by(100.0, policy)),
            "{policy}"
        );
        let shift = fast[0] - ideal[0];
        let predicted = -2.0 * 100e-6 / COUPLING_WEIGHT;
        println!("{policy}: shift {shift:.3e} rad, predicted {predicted:.3e} rad");
        assert!(
            (shift - predicted).abs() < 0.1 * predicted.abs(),
            "{policy}: {shift} vs {predicted}"
        );
    }
}
